"""The pixel inspector: its fields satisfy the contract's equation and reproduce the pixel.

Tolerances: the kernels compute in float32 (Phong) or from float32 vertex and
triangle colours (Gouraud, flat); the inspector in float64. Rounding to 8
bits can then differ by one level where 255 I sits within ~1e-5 of a half,
so the rendered pixel is reproduced within 1 level (the contract's
precision). The equation itself is recomputed from the inspector's own
fields in float64, so it must hold to 1e-9.
"""

import csv

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis.export import write_inspection_csv
from viewer.analysis.inspector import (
    MODELS,
    GouraudEval,
    PointEval,
    exact_image,
    inspect,
    render_models,
)
from viewer.render.illumination import view_lights
from viewer.render.pipeline import Renderer
from viewer.render.transform import to_view

SIZE = [64, 48]
LIGHTS = {
    "point": {"kind": "point", "position": [1.5, 1.2, 2.5], "color": [1.0, 0.9, 0.8]},
    "directional": {"kind": "directional", "position": [-1.0, 1.0, 0.6], "intensity": 0.9},
}
MESHES = {
    "sphere": {"source": "sphere", "resolution": 12},
    "torus": {"source": "torus", "resolution": 16},
}
TOL_EQ = 1e-9


def scene(mesh, light, illumination="phong", perspective_correct=True, **render):
    return make_scene(
        mesh=MESHES[mesh],
        camera={"position": [0.6, 1.4, 3.4]},
        lights=[LIGHTS[light]],
        material={"specular": 0.6, "shininess": 20.0},
        render={
            "size": SIZE,
            "illumination": illumination,
            "perspective_correct": perspective_correct,
            **render,
        },
    )


def covered_pixels(renderer, k, seed=0):
    if renderer.frame.raster is None:
        renderer.render()
    rows, cols = np.nonzero(renderer.frame.raster.gbuffer.tri >= 0)
    pick = np.random.default_rng(seed).choice(rows.size, size=min(k, rows.size), replace=False)
    return list(zip(cols[pick], rows[pick], strict=True))


def check_point(p: PointEval, s, illumination):
    """The contract's equation, recomputed from the evaluation's own fields."""
    m = s.material
    lights = view_lights(s.lights, s.camera)  # no light is far enough to turn directional
    C, Cs = np.array(m.color), np.array(m.specular_color)
    assert np.linalg.norm(p.N) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(p.V, -p.P / np.linalg.norm(p.P), atol=TOL_EQ)
    np.testing.assert_allclose(p.ambient, m.ambient * C, atol=TOL_EQ)
    total = p.ambient.copy()
    assert len(p.lights) == len(s.lights)
    for lt, kind, vec, Il in zip(p.lights, lights.kind, lights.vec, lights.color, strict=True):
        L = vec if kind == 0 else (vec - p.P) / np.linalg.norm(vec - p.P)
        np.testing.assert_allclose(lt.L, L, atol=TOL_EQ)
        np.testing.assert_allclose(lt.Il, Il, atol=TOL_EQ)
        nl = float(p.N @ lt.L)
        assert lt.NdotL == pytest.approx(nl, abs=TOL_EQ)
        if illumination == "phong":
            R = 2.0 * nl * p.N - lt.L
            np.testing.assert_allclose(lt.R_or_H, R, atol=TOL_EQ)
            sd = float(R @ p.V)
        else:
            H = (lt.L + p.V) / np.linalg.norm(lt.L + p.V)
            np.testing.assert_allclose(lt.R_or_H, H, atol=TOL_EQ)
            sd = float(p.N @ H)
        assert lt.spec_dot == pytest.approx(sd, abs=TOL_EQ)
        S = max(sd, 0.0) ** m.shininess if nl > 0 else 0.0  # sd <= 1 up to rounding
        assert lt.S == pytest.approx(S, abs=TOL_EQ)
        np.testing.assert_allclose(lt.diffuse, m.diffuse * max(nl, 0.0) * C * Il, atol=TOL_EQ)
        np.testing.assert_allclose(lt.specular, m.specular * S * Cs * Il, atol=TOL_EQ)
        total = total + lt.diffuse + lt.specular
    np.testing.assert_allclose(p.total, total, atol=TOL_EQ)
    np.testing.assert_allclose(p.color, np.clip(total, 0, 1), atol=TOL_EQ)
    np.testing.assert_array_equal(p.color_8bit, np.floor(np.clip(total, 0, 1) * 255 + 0.5))


def check_geometry(ins, s, r):
    w = ins.weights
    assert w.sum() == pytest.approx(1.0, abs=1e-12)
    assert ins.bary.sum() == pytest.approx(1.0, abs=1e-6)
    if ins.perspective_correct:
        # lambda_i ~ b_i / w_i, with clip w = -z_view in perspective
        q = ins.bary / -ins.vertex_positions[:, 2]
        np.testing.assert_allclose(w, q / q.sum(), atol=1e-12)
        # 1/w is affine in screen space: the depth key is 1 / depth, in units of the
        # largest 1/w drawn (a float32 key)
        ras = r.frame.raster
        top = ras.inv_w[ras.clipped.triangles].max()
        assert ins.depth_key == pytest.approx(1.0 / ins.depth / top, rel=1e-5)
    else:
        np.testing.assert_allclose(w, ins.bary, atol=1e-12)
    np.testing.assert_allclose(ins.P_view, w @ ins.vertex_positions, atol=1e-12)
    assert ins.depth == pytest.approx(-ins.P_view[2])
    np.testing.assert_allclose(to_view(ins.P_world[None], s.camera)[0], ins.P_view, atol=1e-9)
    n = w @ ins.vertex_normals
    sign = 1.0 if ins.front else -1.0
    np.testing.assert_allclose(ins.N, sign * n / np.linalg.norm(n), atol=1e-12)
    np.testing.assert_allclose(ins.pixel.P, ins.P_view)
    np.testing.assert_allclose(ins.pixel.N, ins.N)
    # flat: the centroid with the (flipped) face normal
    if not ins.clip_vertex.any():
        np.testing.assert_allclose(ins.flat.P, ins.vertex_positions.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(ins.flat.N, sign * ins.face_normal, atol=1e-12)
    # Gouraud: the vertices lit with their (flipped) normals, mixed by the weights
    g: GouraudEval = ins.gouraud
    for i, v in enumerate(g.vertices):
        np.testing.assert_allclose(v.P, ins.vertex_positions[i])
        np.testing.assert_allclose(v.N, sign * ins.vertex_normals[i])
    np.testing.assert_allclose(g.weights, w)
    mix = sum(wi * v.color for wi, v in zip(w, g.vertices, strict=True))
    np.testing.assert_allclose(g.color, mix, atol=1e-12)
    np.testing.assert_array_equal(g.color_8bit, np.floor(mix * 255 + 0.5))


@pytest.mark.parametrize("mesh", sorted(MESHES))
@pytest.mark.parametrize("light", sorted(LIGHTS))
@pytest.mark.parametrize("illumination", ["phong", "blinn-phong"])
@pytest.mark.parametrize("perspective_correct", [True, False])
def test_inspector_satisfies_the_equation_and_reproduces_every_model(
    mesh, light, illumination, perspective_correct, strict_numpy
):
    s = scene(mesh, light, illumination, perspective_correct)
    r = Renderer(s)
    images = render_models(r, MODELS)
    worst = 0
    for x, y in covered_pixels(r, 8, seed=len(mesh) + len(light)):
        for m in MODELS:
            ins = inspect(r, x, y, m)
            assert ins.covered and ins.shading is m
            np.testing.assert_array_equal(ins.rendered, images[m][y, x])
            d = np.abs(ins.color_8bit.astype(int) - ins.rendered.astype(int)).max()
            worst = max(worst, d)
            assert d <= 1, f"{m.value} at ({x}, {y}): {ins.color_8bit} vs {ins.rendered}"
            # every model's evaluation in one inspection matches that model's image
            for other, ev in (("flat", ins.flat), ("gouraud", ins.gouraud), ("phong", ins.pixel)):
                got = images[other][y, x].astype(int)
                assert np.abs(ev.color_8bit.astype(int) - got).max() <= 1
        check_geometry(ins, s, r)
        for p in (ins.pixel, ins.flat, *ins.gouraud.vertices):
            check_point(p, s, illumination)
    assert worst <= 1


def test_every_pixel_of_every_model_within_one_level():
    # the vectorised evaluator behind the profile and the slope-break map, on whole images
    s = scene("torus", "point", "phong", True)
    r = Renderer(s)
    for m, img in render_models(r, MODELS).items():
        ours = np.floor(np.clip(exact_image(r, m), 0, 1) * 255 + 0.5)
        assert np.abs(ours - img).max() <= 1, m


def test_inspect_leaves_the_frame_as_the_scene_renders_it():
    s = make_scene(mesh=MESHES["sphere"], render={"size": SIZE, "shading": "gouraud"})
    r = Renderer(s)
    img = r.render().copy()
    x, y = covered_pixels(r, 1)[0]
    frame = r.frame
    inspect(r, x, y, "phong")  # shades phong on the side (Renderer.shade_as)
    assert r.frame is frame
    ins = inspect(r, x, y)  # the scene's model
    assert ins.shading.value == "gouraud"
    np.testing.assert_array_equal(r.frame.image, img)
    assert r.frame.vertex_colors is not None


def test_near_plane_clipping_vertices_are_inspected_too():
    # the near plane (z = 0.8 in world) cuts a cap off the sphere, inside the frustum
    s = make_scene(
        mesh={"resolution": 16},
        camera={"position": [0.0, 0.3, 2.5], "clipping_range": [1.7, 10.0], "view_angle": 60.0},
        lights=[LIGHTS["point"]],
        render={"size": SIZE, "shading": "gouraud"},
    )
    r = Renderer(s)
    images = render_models(r, MODELS)
    tri = r.frame.raster.gbuffer.tri
    n_orig = r.frame.view.P.shape[0]
    has_new = (r.frame.raster.clipped.triangles >= n_orig).any(axis=1)
    rows, cols = np.nonzero((tri >= 0) & has_new[np.maximum(tri, 0)])
    assert rows.size > 20  # the cut is on screen
    for k in np.linspace(0, rows.size - 1, 12).astype(int):
        x, y = cols[k], rows[k]
        ins = inspect(r, x, y)
        assert ins.clip_vertex.any()
        check_geometry(ins, s, r)
        for m, ev in (("flat", ins.flat), ("gouraud", ins.gouraud), ("phong", ins.pixel)):
            assert np.abs(ev.color_8bit.astype(int) - images[m][y, x]).max() <= 1


def test_background_pixel_and_rows(tmp_path):
    s = make_scene(render={"size": SIZE, "background": [0.2, 0.4, 0.6]})
    r = Renderer(s)
    ins = inspect(r, 0, 0)
    assert not ins.covered and ins.triangle is None and ins.pixel is None
    np.testing.assert_array_equal(ins.color_8bit, [51, 102, 153])
    np.testing.assert_array_equal(ins.rendered, [51, 102, 153])
    assert [g for g, _, _ in ins.as_rows()] == ["pixel"] * 6
    with pytest.raises(ValueError, match="outside"):
        inspect(r, SIZE[0], 0)


def test_rows_for_the_table_and_csv(tmp_path):
    s = scene("sphere", "point", "blinn-phong", True)
    s.set_lights([LIGHTS["point"], LIGHTS["directional"]])
    r = Renderer(s)
    x, y = covered_pixels(r, 1, seed=3)[0]
    ins = inspect(r, x, y)
    ins.reference_pixel = np.array([1, 2, 3], np.uint8)  # the caller's slot
    rows = ins.as_rows()
    groups = {g for g, _, _ in rows}
    assert {"pixel", "triangle", "interpolation", "gouraud"} <= groups
    assert "phong (pixel) · light 2 (directional)" in groups
    quantities = {q for _, q, _ in rows}
    assert {"H", "N.H", "N.L", "diffuse", "specular", "reference pixel"} <= quantities
    assert "R" not in quantities  # blinn-phong shows H
    path = write_inspection_csv(tmp_path / "inspect.csv", ins)
    with path.open(newline="") as f:
        back = list(csv.reader(f))
    assert back[0] == ["group", "quantity", "value"]
    assert len(back) == len(ins.as_rows(6)) + 1
    assert ["pixel", "reference pixel", "(1, 2, 3)"] in back
    assert not list(tmp_path.glob(".export-*"))  # the temporary file was renamed away
