"""The pyvista reference on its own: conventions, reuse of the Plotter, and VTK facts.

Off screen, small images. Each test that needs exact geometry swaps the
reference's mesh hook (``plotter._world_mesh``) for a hand-made mesh, so it
does not depend on the built-in sources.
"""

import gc
import weakref

import numpy as np
import pytest

import viewer
from viewer.pictures import reference_label
from viewer.reference import (
    RefModel,
    describe,
    gouraud_vertex_colors,
    reference_renderer,
    render_reference,
    resolve_model,
)
from viewer.reference import plotter as ref_plotter
from viewer.render.illumination import shade, to_8bit, view_lights
from viewer.render.transform import camera_basis, to_view
from viewer.scene import SceneError

W, H = 120, 90


def scene(**sections):
    data = {"mesh": {"source": "sphere", "resolution": 12}, "render": {"size": [W, H]}}
    for k, v in sections.items():
        data[k] = {**data.get(k, {}), **v} if isinstance(v, dict) else v
    return viewer.load_scene(data)


@pytest.fixture
def custom_mesh(monkeypatch):
    """Make the reference draw the given world-space mesh instead of the scene's."""

    def use(positions, triangles, normals):
        def world_mesh(_scene):
            return (
                np.asarray(positions, float),
                np.asarray(triangles, np.int32),
                np.asarray(normals, float),
            )

        monkeypatch.setattr(ref_plotter, "_world_mesh", world_mesh)

    return use


def pixel_camera(w, h):
    """A parallel camera looking down -z where world (x, y) = GL window pixels (y up)."""
    return {
        "position": [w / 2, h / 2, 10.0],
        "focal_point": [w / 2, h / 2, 0.0],
        "view_up": [0.0, 1.0, 0.0],
        "projection": "parallel",
        "parallel_scale": h / 2,
        "clipping_range": [1.0, 100.0],
    }


# ------------------------------------------------------------ conventions
def test_image_shape_type_and_background():
    s = scene(render={"background": [0.2, 0.4, 0.6]})
    img = render_reference(s)
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    for corner in (img[0, 0], img[0, -1], img[-1, 0], img[-1, -1]):
        np.testing.assert_array_equal(corner, (51, 102, 153))
    assert (img != (51, 102, 153)).any(axis=-1).sum() > 500  # the sphere is drawn


def test_looking_away_gives_only_background():
    s = scene(
        camera={"position": [0, 0, 5], "focal_point": [0, 0, 10]},
        render={"background": [0, 0.5, 0]},
    )
    img = render_reference(s)
    assert (img == np.array([0, 128, 0], np.uint8)).all()


def test_row_zero_is_the_top():
    # the sphere moved up in the world appears in the top half of the image
    s = scene(transform={"translate": [0.0, 0.8, 0.0], "scale": [0.5, 0.5, 0.5]})
    rows = np.nonzero((render_reference(s) != 0).any(axis=(1, 2)))[0]
    assert rows.max() < H // 2


def test_size_change_resizes_the_same_plotter():
    s = scene()
    r = reference_renderer(s)
    plotter = r.plotter
    render_reference(s)
    s.update({"render": {"size": [64, 48]}})
    assert render_reference(s).shape == (48, 64, 3)
    assert r.plotter is plotter and r.stats["rebuilds"] == 1


# ----------------------------------------------------------- reuse, cache
def test_plotter_is_reused_after_a_camera_update():
    s = scene()
    first = render_reference(s)
    r = reference_renderer(s)
    plotter = r.plotter
    s.update({"camera": {"position": [1.0, 1.0, 5.0]}})
    second = render_reference(s)
    assert reference_renderer(s) is r and r.plotter is plotter
    assert r.stats["renders"] == 2 and r.stats["rebuilds"] == 1
    assert not np.array_equal(first, second)
    assert r.plotter.camera.clipping_range == pytest.approx((0.1, 100.0))


def test_nothing_changed_means_no_render():
    s = scene()
    r = reference_renderer(s)
    a = render_reference(s)
    b = render_reference(s)
    assert b is a and r.stats["renders"] == 1 and r.stats["cache_hits"] == 1
    assert s.update({"camera": {"position": [0.0, 0.0, 5.0]}}) == set()  # the same value
    assert render_reference(s) is a and r.stats["renders"] == 1
    assert not a.flags.writeable  # the cached image cannot be edited behind the cache


def test_the_per_scene_cache_does_not_keep_scenes_alive():
    s = scene()
    render_reference(s)
    r = weakref.ref(reference_renderer(s))
    gone = weakref.ref(s)
    del s
    gc.collect()
    assert gone() is None and r() is None


def test_light_and_material_changes_update_without_rebuilding():
    s = scene()
    r = reference_renderer(s)
    a = render_reference(s)
    s.update({"lights": [{"position": [-1.0, 0.5, 1.0]}]})
    b = render_reference(s)
    s.update({"material": {"color": [0.2, 0.6, 0.3]}})
    c = render_reference(s)
    assert r.stats == {**r.stats, "renders": 3, "rebuilds": 1}
    assert not np.array_equal(a, b) and not np.array_equal(b, c)


def test_geometry_change_rebuilds_the_mesh():
    s = scene()
    r = reference_renderer(s)
    render_reference(s)
    s.update({"mesh": {"resolution": 20}})
    render_reference(s)
    s.update({"transform": {"scale": [0.5, 0.5, 0.5]}})
    render_reference(s)
    assert r.stats["rebuilds"] == 3 and r.stats["renders"] == 3


def test_switching_models_reuses_the_mesh_and_caches_per_model():
    s = scene()
    r = reference_renderer(s)
    for m in ("phong", "flat", "vtk-gouraud", "true-gouraud", "phong"):
        render_reference(s, m)
    assert r.stats["rebuilds"] == 1 and r.stats["renders"] == 5
    render_reference(s, "phong")
    assert r.stats["renders"] == 5


def test_adding_a_light_changes_the_vtk_light_list():
    s = scene()
    r = reference_renderer(s)
    one = render_reference(s)
    s.set_lights([{"position": [1, 1, 1]}, {"kind": "point", "position": [-2, 0, 2]}])
    two = render_reference(s)
    assert len(r._lights) == 2 and r.plotter.renderer.GetLights().GetNumberOfItems() == 2
    assert two.astype(int).sum() > one.astype(int).sum()


# ------------------------------------------------------------ the models
def test_model_names_and_default():
    s = scene(render={"shading": "gouraud"})
    assert np.array_equal(render_reference(s), render_reference(s, "true-gouraud"))
    with pytest.raises(SceneError, match="'true-gouraud'"):
        render_reference(s, "gooraud")


@pytest.mark.parametrize(("shading", "words"), [("hybrid", "no hybrid"), ("fast-phong", "no fast")])
def test_vtk_has_neither_of_issue_20s_models_so_the_reference_is_phong(shading, words):
    s = scene(render={"shading": shading})
    assert resolve_model(s) is RefModel.PHONG
    assert np.array_equal(render_reference(s), render_reference(s, "phong"))
    label, caption = reference_label(s.config, None)
    assert "Phong" in label and words in caption and "exact per-pixel Phong" in caption
    # a reference chosen by hand says so too; a non-Phong one has nothing to say about it
    assert words in describe("phong", s.config) and words not in describe("flat", s.config)
    assert words not in describe("phong", scene().config)


def test_describe_says_what_vtk_computes():
    assert "18159" in describe("vtk-gouraud")
    assert "per pixel" in describe(RefModel.FLAT) and "directional" in describe("flat")
    cfg = scene(render={"illumination": "blinn-phong"}).config
    assert "no Blinn-Phong" in describe("phong", cfg)
    assert "Blinn" not in describe("true-gouraud", cfg)  # our colours honour Blinn-Phong
    assert "128" in describe("phong", scene(material={"shininess": 300.0}))


def test_vtk_gouraud_is_vtk_phong():
    """VTK's 'gouraud' interpolation is per-fragment Phong (VTK issue 18159)."""
    s = scene(material={"specular": 0.8, "shininess": 20.0})
    phong = render_reference(s, "phong")
    gouraud = render_reference(s, "vtk-gouraud")
    assert np.array_equal(phong, gouraud)
    # ...while true Gouraud really differs: the highlight is interpolated from vertices
    assert np.abs(render_reference(s, "true-gouraud").astype(int) - phong).max() > 10


def test_vertex_colors_follow_the_equation():
    s = scene(
        material={"color": [0.5, 0.4, 0.3], "ambient": 0.2, "diffuse": 0.6, "specular": 0.3},
        lights=[{"position": [0.0, 0.0, 1.0]}],
    )
    # a vertex facing the camera and the light: I = ka C + kd C + ks Cs
    rgb = gouraud_vertex_colors(np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]), s.config)
    expect = to_8bit(0.2 * np.array([0.5, 0.4, 0.3]) + 0.6 * np.array([0.5, 0.4, 0.3]) + 0.3)
    np.testing.assert_array_equal(rgb[0], expect)
    # and a general one is illumination.shade in view space
    cfg = s.config
    p, n = (
        np.array([[0.3, -0.2, 0.9]]),
        np.array([[0.2, 0.1, 0.97]]) / np.linalg.norm([0.2, 0.1, 0.97]),
    )
    rot = camera_basis(cfg.camera)[0]
    mine = shade(
        to_view(p, cfg.camera),
        n @ rot.T,
        view_lights(cfg.lights, cfg.camera),
        cfg.material,
        cfg.render.illumination,
    )
    np.testing.assert_array_equal(gouraud_vertex_colors(p, n, cfg)[0], to_8bit(mine)[0])


def test_true_gouraud_pixel_at_a_vertex_is_the_vertex_colour(custom_mesh):
    # a 5x4 grid of vertices exactly on pixel centres, normals fanned out so every
    # vertex has its own colour; at a vertex the interpolation weights are (1, 0, 0)
    w, h = 32, 24
    xs, ys = np.meshgrid(4.5 + 6 * np.arange(5), 3.5 + 5 * np.arange(4))
    pts = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    nrm = np.stack([(xs.ravel() - 16) / 20, (ys.ravel() - 12) / 20, np.ones(xs.size)], 1)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    tris = []
    for j in range(3):
        for i in range(4):
            a = j * 5 + i
            tris += [(a, a + 1, a + 6), (a, a + 6, a + 5)]
    custom_mesh(pts, tris, nrm)
    s = scene(
        camera=pixel_camera(w, h),
        render={"size": [w, h], "shading": "gouraud"},
        lights=[{"kind": "point", "position": [10.0, 20.0, 8.0]}],
        material={"shininess": 5.0, "specular": 0.6},
    )
    img = render_reference(s, "true-gouraud")
    colors = gouraud_vertex_colors(pts, nrm, s.config)
    assert len({tuple(c) for c in colors}) > 10
    # interior vertices only: a pixel centre on the grid's outer edge may be left out
    for k in range(len(pts)):
        x, y = pts[k, 0], pts[k, 1]
        if 4.5 < x < 28.5 and 3.5 < y < 18.5:
            row, col = int(h - 0.5 - y), int(x - 0.5)  # GL y up -> image row
            np.testing.assert_array_equal(img[row, col], colors[k], err_msg=f"vertex {k}")


# ---------------------------------------------------------------- lights
def test_follow_camera_light_is_in_view_coordinates():
    cam = {"position": [3.0, 2.0, 4.0], "view_up": [0.0, 1.0, 0.0]}
    # a light "from the eye" in view coordinates equals a world light along the view axis
    head = scene(
        camera=cam,
        lights=[{"position": [0, 0, 1], "focal_point": [0, 0, 0], "follow_camera": True}],
    )
    world = scene(camera=cam, lights=[{"position": [3.0, 2.0, 4.0], "focal_point": [0, 0, 0]}])
    a, b = render_reference(head), render_reference(world)
    assert np.abs(a.astype(int) - b).max() <= 1
    # and it moves with the camera
    head.update({"camera": {"position": [-3.0, 2.0, 4.0]}})
    world.update({"camera": {"position": [-3.0, 2.0, 4.0]}})
    assert np.abs(render_reference(head).astype(int) - render_reference(world)).max() > 50


def test_point_light_is_not_a_spotlight(custom_mesh):
    # a big plane lit by a point light just above it: a VTK spot (default cone 30 degrees)
    # would leave the far corners at the ambient level
    custom_mesh(
        [[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]],
        [(0, 1, 2), (0, 2, 3)],
        [[0, 0, 1]] * 4,
    )
    s = scene(
        camera={"position": [0, 0, 8], "view_angle": 60.0},
        lights=[{"kind": "point", "position": [0, 0, 0.5], "focal_point": [0, 0, 0]}],
        material={"specular": 0.0, "ambient": 0.0, "diffuse": 1.0, "color": [1, 1, 1]},
    )
    img = render_reference(s, "phong").astype(int)
    # at (3.5, 3.5, 0), N.L = 0.5 / |(3.5, 3.5, -0.5)| = 0.1005 -> 25.6 levels
    col = int(W / 2 + 3.5 / (8 * np.tan(np.radians(30))) * H / 2)
    row = int(H / 2 - 3.5 / (8 * np.tan(np.radians(30))) * H / 2)
    assert abs(img[row, col, 0] - 25.6) < 3


# --------------------------------------------------------- VTK's pixels
def test_vtk_fill_rule_left_and_bottom_edges(custom_mesh):
    """Pixel centres exactly on an edge: VTK (llvmpipe) covers them on left and *bottom* edges.

    In image coordinates (row 0 at the top) that is the top-left rule with
    the vertical sense flipped: the top edge of a square through pixel
    centres is left out, its bottom edge drawn. (llvmpipe applies top-left
    to framebuffer rows, and GL's framebuffer row 0 is the bottom one.)
    Vertices snap to 1/256 pixel: an edge 1/1024 px off a centre still ties.
    """
    w, h = 16, 16
    # image-space square from (4.5, 4.5) to (12.5, 12.5): every edge on pixel centres
    x0, x1, y0, y1 = 4.5, 12.5, h - 12.5, h - 4.5  # GL y (up)
    custom_mesh(
        [[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]],
        [(0, 1, 2), (0, 2, 3)],
        [[0, 0, 1]] * 4,
    )
    s = scene(camera=pixel_camera(w, h), render={"size": [w, h]}, material={"ambient": 1.0})
    covered = render_reference(s).any(axis=-1)
    rows, cols = np.nonzero(covered.any(axis=1))[0], np.nonzero(covered.any(axis=0))[0]
    assert (cols.min(), cols.max()) == (4, 11)  # left edge (x = 4.5) in, right (12.5) out
    assert (rows.min(), rows.max()) == (5, 12)  # top edge (y = 4.5) out, bottom (12.5) in
    assert covered.sum() == 64


def test_vtk_parallel_projection_keeps_a_local_viewer():
    """VTK's shader uses V = normalize(-P_view) in parallel projection too.

    Moving a parallel camera back (same parallel scale: the same picture
    geometrically) changes VTK's highlight, because V points at the camera
    position. The software renderer follows it (docs/ARCHITECTURE.md, "Contract:
    illumination semantics": a local viewer).
    """
    par = {"projection": "parallel", "parallel_scale": 0.8}
    near = scene(camera={**par, "position": [0, 0, 2.5]}, material={"shininess": 10.0})
    far = scene(camera={**par, "position": [0, 0, 50.0]}, material={"shininess": 10.0})
    diff = np.abs(render_reference(near).astype(int) - render_reference(far))
    assert diff.max() > 10
    # without specular the two agree: the geometry and the diffuse term do not see V
    near.update({"material": {"specular": 0.0}})
    far.update({"material": {"specular": 0.0}})
    assert np.abs(render_reference(near).astype(int) - render_reference(far)).max() <= 1


def test_shininess_is_clamped_by_vtk():
    a = scene(material={"shininess": 128.0})
    b = scene(material={"shininess": 500.0})
    assert np.array_equal(render_reference(a), render_reference(b))


def test_view_title_and_description_changes_do_not_redraw():
    s = scene()
    ref = viewer.reference.reference_renderer(s)
    ref.render()
    renders = ref.stats["renders"]
    s.update({"title": "Another title", "description": "words", "view": {"mode": "triptych"}})
    s.update({"view": {"overlays": ["wireframe"], "normals_length": 0.3}})
    ref.render()
    assert ref.stats["renders"] == renders
    s.update({"material": {"shininess": 5.0}})
    ref.render()
    assert ref.stats["renders"] == renders + 1
