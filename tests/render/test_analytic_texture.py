"""The exact (u, v) of the ideal surfaces: the parametrisation's inverse, ray differentials."""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from viewer.render.analytic import ray_cast, render_analytic
from viewer.render.analytic_texture import exact_uv, render_analytic_textured, surface_uv
from viewer.render.texture import Texture, load_texture
from viewer.scene import SceneError, sources, uv

W, H = 64, 48


def scene(source, **sections):
    data = {"mesh": {"source": source}, "render": {"size": [W, H]},
            "camera": {"position": [1.5, 2.0, 5.0]}}  # fmt: skip
    data.update(sections)
    return viewer.load_scene(data)


@pytest.mark.parametrize("source", ["sphere", "torus", "plane", "cylinder", "prism"])
@pytest.mark.parametrize("resolution", [6, 16])
def test_surface_uv_at_the_vertices_is_the_meshes_parametrisation(source, resolution):
    mesh = sources._builtin(source, resolution)
    corners = mesh.positions[mesh.triangles]
    normals = mesh.corner_normals
    want = uv.builtin_uv(source, resolution)
    got = surface_uv(source, corners, normals)
    # the azimuth is undefined on the axis (the sphere's poles): their corners take a fan's u
    defined = np.hypot(corners[..., 0], corners[..., 2]) > 1e-12
    diff = np.mod(got - want + 0.5, 1.0) - 0.5  # u = 1 at a seam corner is u = 0 here
    assert np.abs(diff[defined]).max() < 1e-12
    assert np.abs(got[..., 1] - want[..., 1]).max() < 1e-12 or source == "torus"
    assert (0.0 <= got).all() and (got <= 1.0).all()


def test_a_plane_facing_a_parallel_camera_has_affine_uv_and_constant_derivatives():
    s = scene("plane", camera={"position": [0.0, 0.0, 5.0], "projection": "parallel",
                               "parallel_scale": 1.5})  # fmt: skip
    ex = exact_uv(s)
    c, r = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    x = (2 * c / W - 1) * 1.5 * W / H
    y = (1 - 2 * r / H) * 1.5
    m = ex.hit
    np.testing.assert_allclose(ex.uv[m, 0], ((x + 1) / 2)[m], atol=1e-12)
    np.testing.assert_allclose(ex.uv[m, 1], ((y + 1) / 2)[m], atol=1e-12)
    np.testing.assert_allclose(ex.d_dx[m], np.broadcast_to([1.5 / H, 0.0], (m.sum(), 2)),
                               atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(ex.d_dy[m], np.broadcast_to([0.0, -1.5 / H], (m.sum(), 2)),
                               atol=1e-9)  # fmt: skip
    # the level on a 64-texel texture: log2(64 * 1.5 / 48) = 1
    np.testing.assert_allclose(ex.lod(64, 64)[m], 1.0, atol=1e-8)


@pytest.mark.parametrize("source", ["sphere", "torus", "cylinder"])
def test_ray_differentials_match_differences_between_pixels(source):
    """Central differences of the exact (u, v) over two pixels, where the surface is smooth.

    Smooth: the four neighbours see the same part of the surface (their normals within
    8 degrees of the pixel's: no silhouette, no occlusion, no cap edge), away from the
    sphere's poles, where the azimuth turns too fast for a difference over two pixels.
    Towards the silhouette (u, v) bends within two pixels and the difference, not the
    differential, is what is off: there only the median is held.
    """
    s = scene(source, render={"size": [400, 300]})
    ex = exact_uv(s)
    hits = ray_cast(s)
    n = hits.n_object
    centre = n[1:-1, 1:-1]
    smooth = ex.hit[1:-1, 1:-1].copy()
    for nb in (n[1:-1, 2:], n[1:-1, :-2], n[2:, 1:-1], n[:-2, 1:-1]):
        smooth &= np.sum(nb * centre, axis=-1) > np.cos(np.radians(8.0))
    smooth &= np.abs(ex.uv[1:-1, 1:-1, 1] - 0.5) < 0.4 if source == "sphere" else True
    assert smooth.sum() > 5000
    dx = (np.mod(ex.uv[1:-1, 2:] - ex.uv[1:-1, :-2] + 0.5, 1.0) - 0.5) / 2.0
    dy = (np.mod(ex.uv[2:, 1:-1] - ex.uv[:-2, 1:-1] + 0.5, 1.0) - 0.5) / 2.0
    mine_x, mine_y = ex.d_dx[1:-1, 1:-1], ex.d_dy[1:-1, 1:-1]
    size = np.abs(mine_x).max(-1) + np.abs(mine_y).max(-1)
    err = np.maximum(np.abs(dx - mine_x).max(-1), np.abs(dy - mine_y).max(-1))
    err /= np.where(size > 0, size, 1.0)  # misses: 0 / 1
    p, nv = hits.p_view[1:-1, 1:-1], hits.n_view[1:-1, 1:-1]
    facing = -np.sum(nv * p, axis=-1) / np.maximum(np.linalg.norm(p, axis=-1), 1e-300)
    assert np.median(err[smooth]) < 1e-3
    assert err[smooth & (facing > 0.5)].max() < 0.01  # within 60 degrees of facing the eye


def test_render_analytic_textured_with_a_white_texture_is_render_analytic_in_white():
    s = scene("torus", material={"color": [1.0, 1.0, 1.0], "specular": 0.6})
    white = Texture("white", np.ones((4, 4, 3), np.float32))
    for f in ("nearest", "bilinear", "mipmap"):
        img, mask = render_analytic_textured(s, white, f)
        want, want_mask = render_analytic(s)
        np.testing.assert_array_equal(mask, want_mask)
        np.testing.assert_array_equal(img, want)


def test_the_texel_replaces_the_colour_in_ambient_and_diffuse_only():
    grey = Texture("grey", np.full((2, 2, 3), 0.5, np.float32))
    lit = {"color": [1.0, 1.0, 1.0], "ambient": 0.1, "diffuse": 0.3}  # nothing clips below
    dull = scene("sphere", material={**lit, "specular": 0.0})
    img, mask = render_analytic_textured(dull, grey, "nearest")
    plain, _ = render_analytic(dull)
    # half the texel, half the ambient and diffuse: within the rounding of the two images
    assert np.abs(img[mask].astype(float) - plain[mask] / 2.0).max() <= 1.0
    shiny = scene("sphere", material={**lit, "specular": 0.5, "shininess": 20.0})
    img_s, _ = render_analytic_textured(shiny, grey, "nearest")
    plain_s, _ = render_analytic(shiny)
    assert plain_s.max() < 255  # no clipping: the highlight is the difference
    # the highlight is added at full strength, not halved by the texel
    highlight = img_s[mask].astype(float) - img[mask]
    assert np.abs(highlight - (plain_s[mask].astype(float) - plain[mask])).max() <= 2
    assert highlight.max() > 100


def test_earth_on_the_exact_sphere_faces_the_pacific_at_plus_z():
    s = scene("sphere", camera={"position": [0.0, 0.0, 5.0]}, material={"color": [1, 1, 1],
              "ambient": 1.0, "diffuse": 0.0, "specular": 0.0})  # fmt: skip
    img, mask = render_analytic_textured(s, load_texture("earth"), "bilinear")
    centre = img[H // 2, W // 2].astype(float)
    assert mask[H // 2, W // 2] and centre[2] > centre[0] + 20  # u = 0 at +z: the date line, sea


def test_unknown_sources_are_scene_errors():
    with pytest.raises(SceneError, match="render_analytic knows only"):
        surface_uv("teapot", np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(SceneError, match="render_analytic knows only"):
        exact_uv(scene("cone"))
