"""Hidden faces of closed solids are not rasterized, and the image does not change.

Lighting is two-sided, so back faces are normally drawn; but on a closed
solid seen from outside, every back face lies behind a front face. The
renderer skips them (``Renderer.hidden_side``) and counts them in
``stats["triangles_culled_hidden"]``.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scene
from viewer.render.pipeline import Renderer


def erode(mask: np.ndarray, iterations: int) -> np.ndarray:
    """Binary erosion by the 4-neighbour cross, outside the image counted as empty."""
    m = mask.copy()
    for _ in range(iterations):
        p = np.pad(m, 1, constant_values=False)
        m = m & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return m


def both(scene):
    """(skipping renderer, its image), (renderer drawing every face, its image)."""
    a = Renderer(scene)
    img_a = a.render().copy()
    b = Renderer(scene)
    b.occlusion_culling = False
    img_b = b.render().copy()
    return (a, img_a), (b, img_b)


def assert_same_picture(a, img_a, b, img_b):
    mask_a = a.frame.raster.gbuffer.tri >= 0
    mask_b = b.frame.raster.gbuffer.tri >= 0
    assert np.array_equal(mask_a, mask_b)  # coverage is exactly the same
    differ = (img_a != img_b).any(axis=2)
    if differ.any():
        # only a depth tie where a front and a back face meet, at the silhouette
        edge = mask_b & ~erode(mask_b, iterations=2)
        assert not (differ & ~edge).any()
        tri_b = b.frame.raster.gbuffer.tri[differ]
        hidden = a.hidden_side()  # the side a skipped (b skips none)
        assert hidden is not None
        assert (b.frame.raster.front[tri_b] == hidden).all()


def test_a_sphere_skips_its_back_half_and_looks_the_same():
    s = make_scene(mesh={"resolution": 32}, render={"size": [96, 80]})
    (a, img_a), (b, img_b) = both(s)
    n = a.stats["triangles"]
    assert a.stats["triangles_culled_hidden"] > 0.4 * n
    assert a.stats["triangles_rasterized"] == n - a.stats["triangles_culled_hidden"]
    assert b.stats["triangles_culled_hidden"] == 0 and b.stats["triangles_rasterized"] == n
    # in the full render no back face wins a pixel: those are the faces skipped
    assert b.frame.raster.front[b.frame.raster.visible].all()
    assert not a.frame.raster.front.any() or a.frame.raster.front.all()
    assert np.array_equal(img_a, img_b)


def test_the_skip_is_part_of_the_raster_key():
    s = make_scene(mesh={"resolution": 16}, render={"size": [48, 40]})
    r = Renderer(s)
    r.render()
    r.occlusion_culling = False
    r.render()
    assert r.stats["stages_run"] == ["raster", "shade"]
    assert r.stats["triangles_culled_hidden"] == 0


def test_a_mirroring_transform_hides_the_other_winding():
    # scale -1 turns every triangle's winding: the faces the winding calls front are
    # then the inside ones
    s = make_scene(mesh={"source": "torus", "resolution": 24}, transform={"scale": [-1, 1, 1]})
    s.update({"render": {"size": [96, 80]}})
    (a, img_a), (b, img_b) = both(s)
    assert a.hidden_side() is True
    assert a.stats["triangles_culled_hidden"] > 0.3 * a.stats["triangles"]
    assert_same_picture(a, img_a, b, img_b)


def test_a_camera_inside_the_solid_draws_every_face():
    s = make_scene(
        mesh={"resolution": 24},
        camera={"position": [0.0, 0.0, 0.3], "focal_point": [0.0, 0.0, -1.0]},
        render={"size": [64, 48]},
    )
    r = Renderer(s)
    r.render()
    assert r.hidden_side() is None
    assert r.stats["triangles_culled_hidden"] == 0
    assert r.stats["covered_pixels"] == 64 * 48  # the inside is seen everywhere


def test_a_solid_cut_by_the_near_plane_draws_every_face():
    # the eye is outside, but the near plane slices the sphere: through the cut, its
    # inside (back faces) is visible
    s = make_scene(
        mesh={"resolution": 24},
        camera={"position": [0.0, 0.0, 1.2], "clipping_range": [0.5, 10.0], "view_angle": 120},
        render={"size": [64, 48]},
    )
    r = Renderer(s)
    r.render()
    assert r.stats["triangles_clipped"] > 0
    assert r.hidden_side() is None
    back_won = ~r.frame.raster.front[r.frame.raster.gbuffer.tri[r.frame.raster.gbuffer.tri >= 0]]
    assert back_won.any()


@pytest.mark.parametrize("source", ["plane", "teapot", "corrugated"])
def test_open_surfaces_draw_both_sides(source):
    s = make_scene(mesh={"source": source, "resolution": 8}, render={"size": [48, 40]})
    r = Renderer(s)
    r.render()
    assert r.hidden_side() is None and r.stats["triangles_culled_hidden"] == 0


def test_back_face_culling_takes_over():
    s = make_scene(mesh={"resolution": 16}, render={"size": [48, 40], "cull_backfaces": True})
    r = Renderer(s)
    r.render()
    assert r.hidden_side() is None and r.stats["triangles_culled_hidden"] == 0
    assert r.stats["triangles_culled_backface"] > 0


def test_a_degenerate_transform_draws_every_face():
    # a determinant that underflows to 0: the winding says nothing
    s = make_scene(mesh={"resolution": 16}, transform={"scale": [1.0, 1e-200, 1e-200]})
    r = Renderer(s)
    r.render()
    assert r.hidden_side() is None


@settings(max_examples=40, deadline=None)
@given(
    source=st.sampled_from(["sphere", "icosphere", "torus", "cube", "cylinder", "cone"]),
    distance=st.floats(2.2, 9.0),
    azimuth=st.floats(0.0, 2 * np.pi),
    elevation=st.floats(-1.45, 1.45),
    scale=st.tuples(*[st.floats(0.4, 1.5) for _ in range(3)]),
    signs=st.tuples(*[st.sampled_from([-1.0, 1.0]) for _ in range(3)]),
    rotate=st.tuples(*[st.floats(-180.0, 180.0) for _ in range(3)]),
    parallel=st.booleans(),
)
def test_skipping_hidden_faces_never_changes_the_picture(
    source, distance, azimuth, elevation, scale, signs, rotate, parallel
):
    eye = distance * np.array(
        [
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
            np.cos(elevation) * np.cos(azimuth),
        ]
    )
    s = make_scene(
        mesh={"source": source, "resolution": 20},
        camera={
            "position": eye.tolist(),
            "projection": "parallel" if parallel else "perspective",
            "parallel_scale": 1.5,
        },
        transform={
            "scale": [a * b for a, b in zip(scale, signs, strict=True)],
            "rotate": list(rotate),
        },
        render={"size": [72, 56]},
    )
    (a, img_a), (b, img_b) = both(s)
    assert_same_picture(a, img_a, b, img_b)


@pytest.mark.parametrize("winding", ["outward", "inward"])
def test_a_closed_mesh_file_is_skipped_only_when_it_is_wound_outward(tmp_path, winding):
    """A watertight file wound inward is closed too, but its 'front' faces are the far
    half: it must not be taken for a solid, or the faces the eye sees are skipped."""
    from tests.conftest import write_obj
    from viewer.scene.sources import icosphere

    ico = icosphere(3)
    tris = ico.triangles if winding == "outward" else ico.triangles[:, ::-1]
    path = write_obj(tmp_path / f"{winding}.obj", ico.positions, tris)
    s = make_scene(mesh={"source": str(path)}, render={"size": [80, 64]})
    (a, img_a), (b, img_b) = both(s)
    assert a.frame.mesh.closed == (winding == "outward")
    assert (a.stats["triangles_culled_hidden"] > 0) == (winding == "outward")
    assert_same_picture(a, img_a, b, img_b)
