"""Near-plane clipping: no holes, no NaN, attributes recomputed at new vertices."""

import numpy as np

from tests.conftest import make_scene
from viewer.render.analytic import ray_cast
from viewer.render.illumination import shade, view_lights
from viewer.render.pipeline import Renderer
from viewer.render.transform import normalize


def test_camera_inside_a_sphere_sees_it_all_around(strict_numpy):
    s = make_scene(
        mesh={"resolution": 24},
        camera={"position": [0.1, 0.2, 0.0], "focal_point": [1.0, 0.3, -0.5],
                "clipping_range": [0.01, 10.0]},
        render={"size": [64, 48]},
    )  # fmt: skip
    r = Renderer(s)
    img = r.render()
    assert r.stats["covered_pixels"] == 64 * 48
    assert np.isfinite(r.frame.raster.P).all() and np.isfinite(r.frame.raster.N).all()
    assert img.max() > 0


def _plane_through_near(shading="phong"):
    # a large tilted plane passing right beside the eye: the near plane cuts it
    return make_scene(
        mesh={"source": "plane", "resolution": 2},
        transform={"scale": [4.0, 4.0, 1.0], "rotate": [-80.0, 0.0, 0.0]},
        camera={"position": [0.0, 0.3, 1.0], "focal_point": [0.0, 0.0, -1.0],
                "clipping_range": [0.8, 20.0]},
        lights=[{"kind": "point", "position": [0.0, 0.5, 0.0]}],
        render={"size": [80, 60], "shading": shading},
    )  # fmt: skip


def test_a_plane_crossing_the_near_plane_has_no_holes(strict_numpy):
    s = _plane_through_near()
    r = Renderer(s)
    r.render()
    assert r.stats["triangles_clipped"] > 0
    covered = r.frame.raster.gbuffer.mask
    exact = ray_cast(s).hit  # pixel centres whose ray meets the plane within [near, far]
    assert exact.sum() > 500
    # the clipped polygon covers the same centres up to the rounding of its new edges
    assert (covered != exact).sum() <= 0.01 * exact.sum()
    # and every row of it is one unbroken span (no cracks along the clipped edges)
    for row in covered:
        idx = np.flatnonzero(row)
        if idx.size:
            assert idx[-1] - idx[0] + 1 == idx.size
    assert np.isfinite(r.frame.raster.P).all()


def test_new_vertices_get_recomputed_attributes():
    s = _plane_through_near("gouraud")
    r = Renderer(s)
    r.render()
    ras, v = r.frame.raster, r.frame.view
    cl = ras.clipped
    n = v.P.shape[0]
    assert cl.new_source.size > 0
    tri = r.frame.normal_mesh.triangles[cl.new_source]  # (v, 3) parent vertices
    # positions and normals are the weighted parents, the normal renormalised
    np.testing.assert_allclose(ras.P[n:], np.einsum("vc,vcd->vd", cl.new_weights, v.P[tri]))
    expect_n = normalize(np.einsum("vc,vcd->vd", cl.new_weights, v.N[tri]))
    np.testing.assert_allclose(ras.N[n:], expect_n, atol=1e-12)
    # new vertices lie on the near plane
    np.testing.assert_allclose(-ras.P[n:][:, 2].min(), 0.8, rtol=1e-9)
    # Gouraud lights the new vertex itself rather than mixing its parents' colours
    front, _ = r.frame.vertex_colors
    used = np.unique(cl.triangles[ras.visible & ras.front])
    new_used = used[used >= n]
    assert new_used.size
    lights = view_lights(s.lights, s.camera)
    ref = np.clip(shade(ras.P[new_used], ras.N[new_used], lights, s.material, "phong"), 0, 1)
    np.testing.assert_allclose(front[new_used], ref, atol=1e-6)


def test_triangles_behind_the_eye_are_culled_not_drawn():
    s = make_scene(
        mesh={"resolution": 16},
        camera={"position": [0.0, 0.0, -5.0], "focal_point": [0.0, 0.0, -10.0]},
        render={"size": [32, 24]},
    )
    r = Renderer(s)
    r.render()
    assert r.stats["covered_pixels"] == 0 and r.stats["triangles_rasterized"] == 0
