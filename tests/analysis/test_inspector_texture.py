"""The inspector's texture and bump values, against an independent computation.

A face-on plane (``plane``: x, y in [-1, 1], u = (x + 1) / 2, v = (y + 1) / 2)
in a 200 x 200 image: in parallel projection with parallel_scale 1 pixel
column x sees x_world = (x + 1/2) / 100 - 1, so u = (x + 1/2) / 200 and
v = 1 - (y + 1/2) / 200 exactly; in perspective the same with the view's
half-height 5 tan 15 deg at the plane. The checker texture (256 texels a
side, 8 squares of 32) then has a known texel at every pixel, and the
footprint of a pixel is 256 / 200 texels (times the repeats).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer.analysis.inspector import inspect
from viewer.render.bumpfield import bumps
from viewer.render.pipeline import Renderer
from viewer.render.texture.procedural import DARK, LIGHT
from viewer.scene import Scene

SIZE = 200
TEXELS = 256  # the checker: 8 squares of 32 texels


def plane_scene(projection="parallel", material=None, objects=False) -> Scene:
    mat = {"texture": "checker", "specular": 0.0, **(material or {})}
    camera = {"position": [0, 0, 5], "projection": projection, "parallel_scale": 1.0,
              "view_angle": 30.0}  # fmt: skip
    base = {"render": {"size": [SIZE, SIZE], "shading": "phong"}, "camera": camera}
    plane = {"mesh": {"source": "plane", "resolution": 4}, "material": mat}
    if not objects:
        return Scene({**base, **plane})
    # an untextured ball first (drawn first, numbered first), the plane second
    ball = {"name": "ball", "mesh": {"source": "sphere", "resolution": 8},
            "transform": {"translate": [0, 0, -30]}}  # fmt: skip
    return Scene({**base, "objects": [ball, {"name": "plane", **plane}]})


def expected_uv(x: int, y: int, projection: str) -> tuple[float, float]:
    half = 1.0 if projection == "parallel" else 5.0 * math.tan(math.radians(15.0))
    xw = ((x + 0.5) / (SIZE / 2) - 1.0) * half
    yw = (1.0 - (y + 0.5) / (SIZE / 2)) * half
    return (xw + 1.0) / 2.0, (yw + 1.0) / 2.0


def checker_colour(row: int, col: int) -> tuple:
    light = ((TEXELS - 1 - row) // 32 + col // 32) % 2 == 0
    return LIGHT if light else DARK


@pytest.mark.parametrize("projection", ["parallel", "perspective"])
@pytest.mark.parametrize("objects", [False, True], ids=["classic", "second-object"])
def test_uv_texel_and_level_at_known_pixels(projection, objects):
    r = Renderer(plane_scene(projection, {"texture_filter": "nearest"}, objects))
    half = 1.0 if projection == "parallel" else 5.0 * math.tan(math.radians(15.0))
    for x, y in ((100, 100), (38, 150), (150, 63)):
        s = inspect(r, x, y)
        assert s.covered and s.texture is not None
        t = s.texture
        if objects:
            assert s.object_name == "plane"
        u, v = expected_uv(x, y, projection)
        # the rasterizer snaps the corners to 1/256 of a pixel: (u, v) is that of a point
        # within 1/256 of a pixel of the exact one (a pixel is at most 0.0067 of u)
        tol = 0.0067 / 256
        assert (t.u, t.v) == (pytest.approx(u, abs=tol), pytest.approx(v, abs=tol))
        # the texel containing (u, v); none of these pixels is near a texel edge
        assert abs(u * TEXELS - round(u * TEXELS)) > 0.05
        assert abs(v * TEXELS - round(v * TEXELS)) > 0.05
        row, col = TEXELS - 1 - math.floor(v * TEXELS), math.floor(u * TEXELS)
        assert (t.row, t.col, t.level, t.size) == (row, col, 0, (TEXELS, TEXELS))
        assert t.texel == pytest.approx(checker_colour(row, col), abs=1e-6)
        assert t.color == pytest.approx(t.texel)  # nearest: the texel itself
        # one pixel is half / 100 object units, half / 200 of u and of v (the rasterizer
        # snaps the corners to 1/256 of a pixel: a few parts in a million of the slope)
        step = half / SIZE
        assert t.derivatives == pytest.approx([step, 0.0, 0.0, -step], rel=1e-4, abs=1e-9)
        assert t.lod == pytest.approx(math.log2(TEXELS * step), abs=1e-4)
        # the Phong evaluation lights with the texel: ka C + kd (N.L) C with C the texel
        assert s.pixel is not None
        ambient = s.material.ambient * np.asarray(t.texel)
        assert s.pixel.ambient == pytest.approx(ambient, abs=1e-6)


def test_the_mip_level_follows_the_footprint_and_the_repeats():
    r = Renderer(plane_scene(material={"texture_filter": "mipmap", "texture_scale": [2, 3]}))
    t = inspect(r, 38, 150).texture
    assert t is not None
    # the footprint: 3 repeats along v win over 2 along u, 256 texels each, 1/200 a pixel
    lam = math.log2(3 * TEXELS / SIZE)
    assert t.lod == pytest.approx(lam, abs=1e-4)
    assert (t.level, t.levels) == (1, 9)  # 256 ... 1
    assert t.level_mix == pytest.approx(lam - 1.0, abs=1e-4)
    assert t.size == (128, 128)
    u, v = expected_uv(38, 150, "parallel")
    us, vs = 2 * u, 3 * v
    assert t.row == 127 - math.floor((vs % 1) * 128) and t.col == math.floor((us % 1) * 128)
    rows = dict(((g, q), val) for g, q, val in inspect(r, 38, 150).as_rows())
    assert rows[("texture", "mip level")] == (
        f"1 and 2 of 9, mixed {1 - t.level_mix:.2f} : {t.level_mix:.2f}"
    )


def test_the_bumped_normal_is_blinns_on_the_plane():
    r = Renderer(plane_scene(material={"bump": "bumps", "bump_height": 0.05}))
    x, y = 60, 140
    s = inspect(r, x, y)
    b = s.bump
    assert b is not None
    u, v = expected_uv(x, y, "parallel")
    # the slopes by central differences of the field itself (not its analytic derivative)
    e = 1e-6
    hu = 0.05 * (bumps(u + e, v)[0] - bumps(u - e, v)[0]) / (2 * e)
    hv = 0.05 * (bumps(u, v + e)[0] - bumps(u, v - e)[0]) / (2 * e)
    assert b.slopes == pytest.approx([float(hu), float(hv)], abs=1e-5)
    assert abs(hu) + abs(hv) > 0.01  # the pixel is on a dome's flank: a real tilt
    # x = 2u - 1, y = 2v - 1: P_u = (2, 0, 0), P_v = (0, 2, 0), n = (0, 0, 1), so
    # D = (h_u (n x P_v) - h_v (n x P_u)) / |P_u x P_v| = (-h_u / 2, -h_v / 2, 0)
    assert b.Pu == pytest.approx([2, 0, 0], abs=1e-9) and b.Pv == pytest.approx([0, 2, 0])
    m = np.array([-hu / 2, -hv / 2, 1.0])
    assert b.N_bumped == pytest.approx(m / np.linalg.norm(m), abs=1e-5)
    assert b.N == pytest.approx([0, 0, 1], abs=1e-9)
    assert b.tilt_deg == pytest.approx(math.degrees(math.acos(1 / np.linalg.norm(m))), abs=1e-3)
    assert s.pixel is not None and s.pixel.N == pytest.approx(b.N_bumped)  # lit with n'


def test_no_texture_no_rows_and_a_displaced_object_has_no_bump():
    plain = inspect(Renderer(plane_scene(material={"texture": ""})), 100, 100)
    assert plain.texture is None and plain.bump is None
    assert not any(g in ("texture", "bump") for g, _q, _v in plain.as_rows())
    shown = inspect(Renderer(plane_scene(material={"bump": "ripples", "displace": True})), 90, 90)
    assert shown.texture is not None and shown.bump is None


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_the_textured_colour_of_each_model_is_the_rendered_pixel(shading):
    """T A + S (texshade's rule) where each model lights, against the renderer's pixel:
    within one level (float32 kernels) at texel centres on a tilted, shiny checkerboard."""
    scene = plane_scene("perspective", {"texture_filter": "bilinear", "specular": 0.6})
    scene.update({"transform": {"rotate": [-35.0, 20.0, 0.0]}, "render": {"shading": shading}})
    r = Renderer(scene)
    img = r.render()
    mask = r.frame.raster.gbuffer.mask
    rows, cols = np.nonzero(mask)
    worst = 0
    for k in np.linspace(0, len(rows) - 1, 25).astype(int):
        s = inspect(r, cols[k], rows[k])
        assert s.texture is not None
        worst = max(worst, int(np.abs(s.color_8bit.astype(int) - img[rows[k], cols[k]]).max()))
    assert worst <= 1


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_flat_and_gouraud_list_the_parts_the_texel_multiplies(shading):
    """On a textured pixel the rows of flat and Gouraud are the parts they light, A (C = 1,
    no specular) and S, and the colour is T A + S; the terms listed are C = 1's, not the
    material colour's (which the texel replaces)."""
    mat = {"texture_filter": "nearest", "specular": 0.6, "color": [0.9, 0.2, 0.1],
           "ambient": 0.3}  # fmt: skip
    scene = plane_scene("perspective", mat)
    scene.update({"transform": {"rotate": [-35.0, 20.0, 0.0]}, "render": {"shading": shading}})
    r = Renderer(scene)
    img = r.render()
    rows, cols = np.nonzero(r.frame.raster.gbuffer.mask)
    k = len(rows) // 2
    s = inspect(r, cols[k], rows[k])
    assert s.texture is not None and s.texture_parts is not None
    T = s.texture.color
    np.testing.assert_allclose(s.flat.ambient, [0.3, 0.3, 0.3])  # ka times C = 1
    a_f, s_f = s.texture_parts["flat"]
    np.testing.assert_allclose(s.flat.color, np.clip(T * a_f + s_f, 0, 1))
    vertex_a = np.array([s.texture_parts[f"vertex {i}"][0] for i in range(3)])
    vertex_s = np.array([s.texture_parts[f"vertex {i}"][1] for i in range(3)])
    a_g, s_g = s.texture_parts["gouraud"]
    np.testing.assert_allclose(a_g, s.gouraud.weights @ vertex_a)
    np.testing.assert_allclose(s_g, s.gouraud.weights @ vertex_s)
    np.testing.assert_allclose(s.gouraud.color, np.clip(T * a_g + s_g, 0, 1))
    assert np.abs(s.color_8bit.astype(int) - img[rows[k], cols[k]]).max() <= 1
    table = s.as_rows()
    group = "flat (centroid)" if shading == "flat" else "gouraud"
    named = {(g, q) for g, q, _ in table}
    assert (group, "A (ambient + diffuse, C = 1)") in named and (group, "S (specular)") in named
    assert ("gouraud", "T A + S") in named and ("gouraud · vertex 2", "S (specular)") in named
    # an untextured pixel keeps its rows as they were
    plain = Renderer(plane_scene("perspective", {"texture": ""}))
    plain.render()
    u = inspect(plain, 100, 100)
    assert u.texture_parts is None and ("gouraud", "colour") in {(g, q) for g, q, _ in u.as_rows()}
