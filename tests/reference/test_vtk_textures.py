"""How VTK textures, measured: every claim of docs/VTK_TEXTURES.md, asserted.

Off screen, small images, our own textures drawn through
:mod:`viewer.reference.texture`. Most measurements draw the square
x, y in [-1, 1] (tcoords (0, 0) at the bottom left, (1, 1) at the top
right) filling a W x W window under a parallel camera, so pixel (c, r)
sees u = (c + 1/2) / W, v = 1 - (r + 1/2) / W exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import pyvista as pv

from viewer.reference.texture import VTK_FILTER, split_corners, to_8bit, vtk_texture
from viewer.render.texture import filtering, mipmap, procedural
from viewer.scene import sources, uv

RNG = np.random.default_rng(19)
QUAD_UV = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
QUAD_P = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
QUAD_T = np.array([[0, 1, 2], [0, 2, 3]])


def draw(mesh, texture, size, *, perspective=None, lit=None, anisotropy=None, light=None):
    """One off-screen frame of ``mesh`` with ``texture``; (H, W, 3) uint8.

    perspective : (position, view_angle) of a camera looking at the origin
        (None: parallel, the square filling the window).
    lit : None (lighting off: the pixel is diffuse * colour * texel) or a
        dict of ambient, diffuse, specular, color, specular_color, with a
        directional scene light from ``light`` (default: the camera) to the origin.
    texture : a ``pv.Texture``, or None for none.
    """
    w, h = size
    pl = pv.Plotter(off_screen=True, lighting="none", window_size=(w, h))
    try:
        pl.disable_anti_aliasing()
        pl.render_window.SetMultiSamples(0)
        pl.set_background((0.0, 0.0, 0.0))
        if anisotropy is not None:
            texture.SetMaximumAnisotropicFiltering(anisotropy)
        actor = pl.add_mesh(mesh, texture=texture, lighting=lit is not None)  # None: untextured
        actor.mapper.SetScalarVisibility(False)  # the material colour, never a data array
        prop = actor.GetProperty()
        lit_ = lit or {}
        prop.SetColor(*lit_.get("color", (1.0, 1.0, 1.0)))
        prop.SetSpecularColor(*lit_.get("specular_color", (1.0, 1.0, 1.0)))
        prop.SetAmbient(lit_.get("ambient", 0.0))
        prop.SetDiffuse(lit_.get("diffuse", 1.0))
        prop.SetSpecular(lit_.get("specular", 0.0))
        prop.SetSpecularPower(lit_.get("power", 1.0))
        cam = pl.camera
        position = (0.0, 0.0, 5.0) if perspective is None else perspective[0]
        if lit is not None:
            source = position if light is None else light
            pl.add_light(pv.Light(position=source, focal_point=(0, 0, 0), light_type="scene light"))
        cam.SetPosition(*position)
        cam.SetFocalPoint(0.0, 0.0, 0.0)
        cam.SetViewUp(0.0, 1.0, 0.0)
        if perspective is None:
            cam.SetParallelProjection(True)
            cam.SetParallelScale(1.0)
        else:
            cam.SetViewAngle(perspective[1])
        cam.SetClippingRange(0.1, 100.0)
        pl.render()
        return np.asarray(pl.screenshot(return_img=True))
    finally:
        pl.close()


def square(scale=1.0):
    return split_corners(QUAD_P, QUAD_T, QUAD_UV * scale)


def centres(w):
    c, r = np.meshgrid(np.arange(w) + 0.5, np.arange(w) + 0.5)
    return c / w, 1.0 - r / w


def levels_off(image, prediction):
    return np.abs(image.astype(np.float64) - np.round(255.0 * prediction))


# ------------------------------------------------------------ conventions
def test_tcoords_origin_is_the_bottom_left_texel_and_row_0_the_top():
    tex = np.array([[[1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 1, 1]]], np.float32)
    img = draw(square(), vtk_texture(tex, "nearest"), (32, 32))
    assert img[2, 2].tolist() == [255, 0, 0]  # top left: our row 0, column 0 (v = 1, u = 0)
    assert img[2, -3].tolist() == [0, 255, 0]
    assert img[-3, 2].tolist() == [0, 0, 255]  # bottom left: (u, v) = (0, 0) is row h - 1
    assert img[-3, -3].tolist() == [255, 255, 255]


def test_repeat_wraps_and_clamping_stretches_the_edge():
    tex = np.array([[[1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 1, 1]]], np.float32)
    row = draw(square(2.0), vtk_texture(tex, "nearest"), (32, 32))[2, ::8, 1].tolist()
    assert row == [0, 255, 0, 255]  # tcoords 0 .. 2: red green red green
    row = draw(square(2.0), vtk_texture(tex, "nearest", repeat=False), (32, 32))[2, ::8, 1]
    assert row.tolist() == [0, 255, 255, 255]  # past 1 the last texel is stretched
    assert vtk_texture(tex).GetRepeat() and pv.Texture(to_8bit(tex)).GetRepeat()


def test_defaults_of_a_pyvista_texture():
    tex = pv.Texture(to_8bit(RNG.random((4, 4, 3))))
    assert (tex.GetInterpolate(), tex.GetMipmap(), tex.GetRepeat()) == (0, 0, 1)
    assert tex.GetMaximumAnisotropicFiltering() == 4.0


# ------------------------------------------------------ lighting x texel
TEXEL = (128, 64, 255)


def uniform(texel=TEXEL):
    return np.full((4, 4, 3), np.array(texel) / 255.0, np.float32)


@pytest.mark.parametrize(
    ("term", "lit"),
    [
        ("ambient", {"ambient": 1.0, "diffuse": 0.0}),
        ("diffuse", {"ambient": 0.0, "diffuse": 1.0}),
        ("specular", {"ambient": 0.0, "diffuse": 0.0, "specular": 1.0, "power": 50.0}),
    ],
)
def test_the_texel_scales_every_term_of_the_lit_colour(term, lit):
    """Each term alone, untextured and with a uniform texture: textured = texel * untextured."""
    lit = {**lit, "color": (1.0, 0.5, 0.25), "specular_color": (0.2, 1.0, 0.6)}
    plain = draw(square(), vtk_texture(uniform((255, 255, 255)), "nearest"), (32, 32), lit=lit)
    textured = draw(square(), vtk_texture(uniform(), "nearest"), (32, 32), lit=lit)
    centre_plain = plain[16, 16].astype(float)
    want = {"ambient": (255, 128, 64), "diffuse": (255, 128, 64), "specular": (51, 255, 153)}
    assert np.abs(centre_plain - want[term]).max() <= 1  # the term as the contract computes it
    predicted = np.round(np.array(TEXEL) / 255.0 * plain.astype(float))
    assert np.abs(textured.astype(float) - predicted).max() <= 1


def test_unlit_the_texel_scales_diffuse_times_colour():
    img = draw(square(), vtk_texture(uniform(), "nearest"), (16, 16))
    assert img[8, 8].tolist() == list(TEXEL)  # diffuse 1, colour white: the texel itself


# --------------------------------------------------------------- filters
TEX = RNG.random((64, 64, 3)).astype(np.float32)
TEX8 = to_8bit(TEX).astype(np.float32) / 255.0  # what VTK holds
LEVELS = mipmap.mip_levels(TEX8)


@pytest.mark.parametrize("w", [64, 128, 23, 16])
def test_interpolate_off_is_nearest_even_with_mipmap_on(w):
    u, v = centres(w)
    for mip in (False, True):
        tex = vtk_texture(TEX, "nearest")
        tex.SetMipmap(mip)
        img = draw(square(), tex, (w, w))
        assert levels_off(img, filtering.nearest(TEX8, u, v)).max() == 0


@pytest.mark.parametrize("w", [128, 64, 23])
def test_interpolate_on_is_bilinear_on_level_0(w):
    u, v = centres(w)
    img = draw(square(), vtk_texture(TEX, "bilinear"), (w, w))
    assert levels_off(img, filtering.bilinear(TEX8, u, v)).max() <= 1


def test_bilinear_repeat_blends_across_the_edge():
    small = RNG.random((4, 4, 3)).astype(np.float32)
    u, v = centres(64)
    img = draw(square(2.0), vtk_texture(small, "bilinear"), (64, 64))
    pred = filtering.bilinear(to_8bit(small).astype(np.float32) / 255.0, 2.0 * u, 2.0 * v)
    assert levels_off(img, pred).max() <= 1


@pytest.mark.parametrize(("w", "lam"), [(32, 1.0), (23, math.log2(64 / 23)), (16, 2.0)])
def test_mipmap_is_trilinear_on_box_levels(w, lam):
    """Isotropic minification by 64 / w: lambda = log2(64 / w) everywhere."""
    u, v = centres(w)
    img = draw(square(), vtk_texture(TEX, "mipmap"), (w, w))
    off = levels_off(img, filtering.trilinear(LEVELS, u, v, lam))
    assert off.max() <= 2 and off.mean() <= 1.0  # VTK's levels are 8-bit, each rounded
    # and it is not level 0 (which at w = 32 happens to sample level 1's texels exactly),
    # nor the nearer level alone
    if w != 32:
        assert levels_off(img, filtering.bilinear(TEX8, u, v)).mean() > 10
    if lam % 1:
        assert levels_off(img, filtering.bilinear(LEVELS[int(lam)], u, v)).mean() > 3


def receding_floor_uv(w, h, eye, angle, repeats, size=10.0):
    """Exact (u, v) at the pixel centres of a camera at ``eye`` looking at the origin,
    on the floor y = 0, |x|, |z| <= size, tcoords (size - z, size - x) * repeats / (2 size),
    and the differences across each 2 x 2 pixel quad (what a GPU's ddx, ddy see)."""
    eye = np.asarray(eye, float)
    back = eye / np.linalg.norm(eye)
    right = np.cross([0.0, 1.0, 0.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    t = math.tan(math.radians(angle) / 2)

    def at(dx, dy):
        c, r = np.meshgrid(np.arange(w) + 0.5 + dx, np.arange(h) + 0.5 + dy)
        x, y = (2 * c / w - 1) * t * w / h, (1 - 2 * r / h) * t
        d = x[..., None] * right + y[..., None] * up - back
        s = -eye[1] / d[..., 1]
        p = eye + s[..., None] * d
        return (
            (size - p[..., 2]) * repeats / (2 * size),
            (size - p[..., 0]) * repeats / (2 * size),
            s,
        )

    u, v, s = at(0.0, 0.0)
    quads = []
    for a in (u, v):
        qx = np.repeat(np.repeat(a[0::2, 1::2] - a[0::2, 0::2], 2, 0), 2, 1)
        qy = np.repeat(np.repeat(a[1::2, 0::2] - a[0::2, 0::2], 2, 0), 2, 1)
        quads.append((qx, qy))
    exact = [(at(0.5, 0)[k] - at(-0.5, 0)[k], at(0, 0.5)[k] - at(0, -0.5)[k]) for k in (0, 1)]
    seen = (
        (s > 0) & (np.abs(u - repeats / 2) < repeats / 2) & (np.abs(v - repeats / 2) < repeats / 2)
    )
    return u, v, quads, exact, seen


def test_mipmap_level_on_a_receding_floor_and_the_default_anisotropy():
    w, h, eye, angle, repeats = 160, 120, (0.0, 1.0, 6.0), 40.0, 8.0
    tex = procedural.checker(8, 4)  # 32 x 32
    floor = pv.Plane(direction=(0, 1, 0), i_size=20, j_size=20, i_resolution=1, j_resolution=1)
    floor.active_texture_coordinates = np.asarray(floor.active_texture_coordinates) * repeats
    ours = draw(floor, vtk_texture(tex, "mipmap"), (w, h), perspective=(eye, angle))
    default = draw(floor, vtk_texture(tex, "mipmap"), (w, h), perspective=(eye, angle),
                   anisotropy=4.0)  # fmt: skip
    u, v, quads, exact, seen = receding_floor_uv(w, h, eye, angle, repeats)
    levels = mipmap.mip_levels(tex)
    results = {}
    for name, ((ux, uy), (vx, vy)) in (("quad", quads), ("exact", exact)):
        lam = filtering.lod(ux, vx, uy, vy, 32, 32)
        off = levels_off(ours, filtering.trilinear(levels, u, v, lam)).max(axis=-1)[seen]
        results[name] = off
    # with the GPU's per-quad differences our trilinear filter is VTK's to a few levels
    assert results["quad"].mean() <= 1.0 and (results["quad"] > 2).mean() <= 0.05
    assert results["quad"].max() <= 8
    # exact per-pixel derivatives move the level where it changes: a little more
    assert results["exact"].mean() <= 1.2 and (results["exact"] > 2).mean() <= 0.12
    # VTK's default anisotropic filtering (4) is not our isotropic trilinear filter
    assert np.abs(default.astype(float) - ours).max(axis=-1)[seen].mean() > 3


# ---------------------------------------------------- our texel lookup
def test_vtk_nearest_checker_on_the_plane_matches_our_texel_lookup():
    """The built-in plane with its own uv, split by corner, our checker, VTK nearest:
    at pixel centres away from texel edges VTK shows exactly our texel."""
    mesh = sources.plane(6)
    coords = uv.builtin_uv("plane", 6)
    tex = procedural.checker(4, 2)  # 8 x 8 texels
    poly = split_corners(mesh.positions, mesh.triangles, coords, np.tile([0.0, 0.0, 1.0], (49, 1)))
    assert poly.n_points == 3 * mesh.n_triangles
    w, h = 96, 72
    eye = np.array([0.8, -2.2, 2.6])
    img = draw(poly, vtk_texture(tex, "nearest"), (w, h), perspective=(eye, 40.0))
    # exact (u, v) of each pixel centre on z = 0, with the same camera basis as VTK's
    back = eye / np.linalg.norm(eye)
    right = np.cross([0.0, 1.0, 0.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    t = math.tan(math.radians(20.0))
    c, r = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    x, y = (2 * c / w - 1) * t * w / h, (1 - 2 * r / h) * t
    d = x[..., None] * right + y[..., None] * up - back
    s = -eye[2] / d[..., 2]
    p = eye + s[..., None] * d
    u, v = (p[..., 0] + 1) / 2, (p[..., 1] + 1) / 2
    inside = (s > 0) & (np.abs(p[..., 0]) < 1) & (np.abs(p[..., 1]) < 1)
    fu, fv = (u * 8) % 1, (v * 8) % 1
    away = inside & (np.minimum(fu, 1 - fu) > 0.1) & (np.minimum(fv, 1 - fv) > 0.1)
    assert away.sum() > 1500
    want = to_8bit(filtering.nearest(tex, u, v))
    np.testing.assert_array_equal(img[away], want[away])
    # near the edges they may differ, but only between the two colours of the board
    board = {
        int(to_8bit(np.float32(procedural.DARK))[0]),
        int(to_8bit(np.float32(procedural.LIGHT))[0]),
    }
    assert set(np.unique(img[inside][:, 0]).tolist()) == board


def test_split_corners_keeps_every_corner_and_checks_shapes():
    poly = split_corners(QUAD_P, QUAD_T, QUAD_UV, np.tile([0.0, 0.0, 1.0], (2, 3, 1)))
    np.testing.assert_array_equal(np.asarray(poly.points), QUAD_P[QUAD_T].reshape(-1, 3))
    np.testing.assert_array_equal(
        np.asarray(poly.active_texture_coordinates), QUAD_UV.reshape(-1, 2)
    )
    assert np.asarray(poly.point_data["Normals"]).shape == (6, 3)
    with pytest.raises(ValueError, match=r"corner_uv: expected shape \(2, 3, 2\)"):
        split_corners(QUAD_P, QUAD_T, QUAD_UV[:1])
    with pytest.raises(ValueError, match="allowed: nearest, bilinear, mipmap"):
        vtk_texture(TEX, "trilinear")
    assert set(VTK_FILTER) == set(filtering.FILTERS)


def test_two_passes_summed_draw_our_textured_phong():
    """The recipe of VTK_TEXTURES.md: textured ambient + diffuse in white, then the specular
    untextured, summed; against the exact answer (render_analytic_textured, same filter)."""
    import viewer
    from viewer.render.analytic_texture import render_analytic_textured
    from viewer.render.texture import Texture

    w, h = 96, 72
    eye, light = [0.8, -2.2, 2.6], [-0.6, 2.3, 2.6]  # the mirror image of the eye: a highlight
    ka, kd, ks, n = 0.15, 0.6, 0.5, 20.0
    tex = Texture("checker", procedural.checker(8, 4))  # 32 x 32, magnified: bilinear is smooth
    mesh = sources.plane(6)
    poly = split_corners(mesh.positions, mesh.triangles, uv.builtin_uv("plane", 6),
                         np.tile([0.0, 0.0, 1.0], (49, 1)))  # fmt: skip
    view = {"perspective": (eye, 40.0), "light": light}
    textured = draw(poly, vtk_texture(tex.image, "bilinear"), (w, h),
                    lit={"ambient": ka, "diffuse": kd}, **view)  # fmt: skip
    highlight = draw(poly, None, (w, h), lit={"ambient": 0.0, "diffuse": 0.0, "specular": ks,
                                              "power": n}, **view)  # fmt: skip
    vtk = np.minimum(textured.astype(int) + highlight, 255)
    scene = viewer.load_scene({
        "mesh": {"source": "plane"},
        "camera": {"position": eye, "focal_point": [0, 0, 0], "view_up": [0, 1, 0],
                   "view_angle": 40.0, "clipping_range": [0.1, 100.0]},
        "lights": [{"kind": "directional", "position": light}],
        "material": {"color": [1, 1, 1], "ambient": ka, "diffuse": kd, "specular": ks,
                     "shininess": n},
        "render": {"size": [w, h], "background": [0, 0, 0]},
    })  # fmt: skip
    ours, mask = render_analytic_textured(scene, tex, "bilinear")
    inner = mask.copy()
    inner[1:-1, 1:-1] &= mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
    inner[[0, -1]] = False
    inner[:, [0, -1]] = False
    off = np.abs(vtk.astype(float) - ours)[inner]
    assert inner.sum() > 2000 and highlight.max() > 100  # a highlight to get right
    assert off.max() <= 2 and off.mean() <= 0.5
