"""The stage graph: what each change re-runs, and what it skips."""

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.render.pipeline import STAGES, Renderer


@pytest.fixture
def renderer():
    s = make_scene(mesh={"resolution": 16}, render={"size": [64, 48]})
    r = Renderer(s)
    r.render()
    assert r.stats["stages_run"] == list(STAGES)
    return r


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"lights": [{"position": [2.0, 1.0, 1.0]}]}, ["shade"]),
        ({"lights": [{"color": [1.0, 0.0, 0.0], "intensity": 0.5}]}, ["shade"]),
        ({"material": {"shininess": 8.0, "color": [0.1, 0.5, 0.9]}}, ["shade"]),
        ({"render": {"shading": "gouraud"}}, ["shade"]),
        ({"render": {"illumination": "blinn-phong"}}, ["shade"]),
        ({"render": {"perspective_correct": False}}, ["shade"]),
        ({"render": {"background": [0.2, 0.2, 0.2]}}, ["shade"]),
        ({"render": {"cull_backfaces": True}}, ["raster", "shade"]),
        ({"camera": {"position": [0.5, 1.0, 5.0]}}, ["transform", "raster", "shade"]),
        ({"camera": {"view_angle": 20.0}}, ["transform", "raster", "shade"]),
        ({"render": {"size": [80, 40]}}, ["transform", "raster", "shade"]),
        ({"transform": {"rotate": [10.0, 0.0, 0.0]}}, ["transform", "raster", "shade"]),
        ({"mesh": {"crease_angle": 30.0}}, ["normals", "transform", "raster", "shade"]),
        ({"mesh": {"normal_weighting": "area"}}, ["normals", "transform", "raster", "shade"]),
        ({"mesh": {"resolution": 20}}, list(STAGES)),
        ({"mesh": {"source": "torus"}}, list(STAGES)),
    ],
)
def test_a_change_reruns_only_what_it_needs(renderer, change, expected):
    renderer.scene.update(change)
    renderer.render()
    assert renderer.stats["stages_run"] == expected
    assert set(renderer.stats["stages_skipped"]) == set(STAGES) - set(expected)
    assert set(renderer.stats["ms"]) == {*expected, "total"}


def test_nothing_changed_renders_nothing(renderer):
    renderer.render()
    assert renderer.stats["stages_run"] == []


def test_a_light_drag_never_rasterizes(renderer):
    for k in range(1, 6):
        renderer.scene.update({"lights": [{"position": [1.0, 1.0 + 0.1 * k, 1.0]}]})
        renderer.render()
        assert renderer.stats["stages_run"] == ["shade"]


def _fresh(scene):
    return Renderer(make_scene(**scene.to_dict())).render()


@pytest.mark.parametrize(
    "setting",
    [
        {},
        {"render": {"perspective_correct": False}},
        {"render": {"renormalize": False}},
        {"render": {"illumination": "blinn-phong"}},
        {"camera": {"projection": "parallel"}},
        {"lights": [{"kind": "point", "position": [1.0, 2.0, 3.0]}]},
    ],
)
def test_a_light_drag_reuses_each_pixels_p_and_n(setting):
    s = make_scene(mesh={"source": "torus", "resolution": 20}, render={"size": [64, 48]})
    s.update(setting)
    r = Renderer(s)
    r.render()
    assert r.stats["phong_geometry"] == "interpolated"  # a camera move is drawn once
    seen = []
    for k in range(1, 5):
        s.update({"lights": [{"position": [1.0, 1.0 + 0.3 * k, 1.0]}]})
        img = r.render()
        seen.append(r.stats["phong_geometry"])
        assert np.array_equal(img, _fresh(s))  # bit for bit what interpolating gives
    assert seen == ["interpolated, kept", "reused", "reused", "reused"]


def test_reused_pixel_geometry_follows_what_it_depends_on(renderer):
    s = renderer.scene
    for k in range(3):
        s.update({"material": {"shininess": 10.0 + k}})
        renderer.render()
    assert renderer.stats["phong_geometry"] == "reused"
    # perspective correction changes the interpolated values: interpolated afresh
    s.update({"render": {"perspective_correct": False}})
    assert np.array_equal(renderer.render(), _fresh(s))
    assert renderer.stats["phong_geometry"] == "interpolated"
    # another model in between, then Phong again: still the kept geometry
    renderer.render("gouraud")
    assert renderer.stats["phong_geometry"] is None
    s.update({"render": {"perspective_correct": True}})
    renderer.render()
    assert renderer.stats["phong_geometry"] == "reused"
    # a camera move makes a new G-buffer, with nothing kept
    s.update({"camera": {"position": [0.3, 0.0, 5.0]}})
    assert np.array_equal(renderer.render(), _fresh(s))
    assert renderer.stats["phong_geometry"] == "interpolated"


def test_a_camera_orbit_never_recomputes_normals(renderer):
    for k in range(3):
        renderer.scene.update({"camera": {"position": [np.sin(k), 0.0, 5 * np.cos(0.2 * k)]}})
        renderer.render()
        assert "normals" not in renderer.stats["stages_run"]
        assert "geometry" not in renderer.stats["stages_run"]


def test_another_shading_model_from_the_same_gbuffer(renderer):
    gb = renderer.frame.raster.gbuffer
    for model in ("flat", "gouraud", "phong"):
        renderer.render(model)
        assert renderer.stats["stages_run"] == ["shade"]
        assert renderer.frame.raster.gbuffer is gb


def test_zero_specular_evaluates_no_power(renderer):
    assert renderer.stats["specular_evaluations"] > 0
    renderer.scene.update({"material": {"specular": 0.0}})
    for model in ("flat", "gouraud", "phong"):
        renderer.render(model)
        assert renderer.stats["specular_evaluations"] == 0


def test_gouraud_lights_only_visible_vertices():
    s = make_scene(mesh={"resolution": 32}, render={"shading": "gouraud", "size": [64, 48]})
    r = Renderer(s)
    r.render()
    n_vertices = r.frame.normal_mesh.positions.shape[0]
    # roughly the front half of the sphere, never every vertex
    assert 0 < r.stats["points_lit"] < 0.75 * n_vertices


def test_flat_lights_once_per_visible_triangle():
    s = make_scene(mesh={"resolution": 24}, render={"shading": "flat", "size": [64, 48]})
    r = Renderer(s)
    r.render()
    assert r.stats["points_lit"] == r.stats["triangles_visible"]


def test_backface_culling_keeps_back_faces_from_the_rasterizer():
    s = make_scene(mesh={"resolution": 24}, render={"size": [64, 48]})
    r = Renderer(s)
    r.occlusion_culling = False  # or the hidden back faces of the sphere are skipped anyway
    img = r.render().copy()
    all_tris = r.stats["triangles_rasterized"]
    s.update({"render": {"cull_backfaces": True}})
    culled = r.render()
    assert r.stats["triangles_culled_backface"] > 0.4 * r.stats["triangles"]
    assert r.stats["triangles_rasterized"] <= all_tris - r.stats["triangles_culled_backface"]
    assert np.array_equal(img, culled)  # a closed convex mesh looks the same


def test_offscreen_triangles_never_reach_the_rasterizer():
    s = make_scene(
        mesh={"resolution": 24},
        camera={"position": [0.0, 0.0, 3.0], "focal_point": [3.0, 0.0, 3.0]},  # looking away
        render={"size": [64, 48]},
    )
    r = Renderer(s)
    r.render()
    assert r.stats["triangles_rasterized"] == 0
    assert r.stats["triangles_culled_frustum"] == r.stats["triangles"]
    assert r.stats["covered_pixels"] == 0


def test_same_input_same_output():
    s = make_scene(mesh={"source": "torus", "resolution": 24}, render={"size": [64, 48]})
    a = Renderer(s).render()
    b = Renderer(s).render()
    assert np.array_equal(a, b)
