"""The textbook renderer, exactly on tiny images, and the fast renderer held to it.

The comparison (``test_the_fast_renderer_draws_the_textbook_picture``) renders
generated scenes with both and asserts, pixel by pixel:

* the same pixels are covered (exactly);
* each covered pixel shows the same mesh triangle (the fast path's
  ``clipped.source[gbuffer.tri]`` against the textbook's ``source``), except
  at a **depth tie**: both triangles cover the pixel and their depths there
  agree to float32 precision (relative 2^-20). The fast path keeps its depth
  buffer in float32 and does not rasterize the back faces of a closed solid
  seen from outside; the textbook keeps float64 and draws them all, so where
  a front and a back face meet at the silhouette either may win. Ties are
  counted: at most 2 (W + H) pixels in a scene, a few lines' worth;
* where the triangle is the same, every channel is within one 8-bit level.

``TEXTBOOK_EXAMPLES`` (an environment variable) sets how many scenes the
comparison draws (default 100); the examples are derandomized, so a run is
reproducible.
"""

from __future__ import annotations

import os
from functools import partial

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

import viewer
from tests.conftest import make_scene
from viewer.render import textbook as tb
from viewer.render.pipeline import Renderer
from viewer.render.raster import rasterize as fast_rasterize
from viewer.scene import Scene

EXAMPLES = int(os.environ.get("TEXTBOOK_EXAMPLES", "100"))
TIE = 2.0**-20  # relative depth difference the fast path's float32 depth buffer cannot see

COMPARE = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=EXAMPLES,
    print_blob=True,
    phases=(Phase.explicit, Phase.generate, Phase.shrink),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@pytest.fixture(scope="module", autouse=True)
def one_numba_thread():
    """Tiny frames on one thread: on a busy machine a second thread only waits."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


# ---------------------------------------------------------------- exact, small images
def triangle(corners_px, depth=(1.0, 1.0, 1.0)) -> tb.Triangle:
    """A screen-space Triangle with corners given in pixels (exact in 1/256)."""
    screen = np.round(np.asarray(corners_px, float) * tb.SUBPIXEL).astype(np.int64)
    ones = np.ones(3)
    return tb.Triangle(
        0, True, screen, np.asarray(depth, float), ones, np.zeros((3, 3)), np.zeros((3, 3))
    )


def covered(tri, shape):
    rows, cols, _ = tb.fragments(tri, shape)
    mask = np.zeros(shape, bool)
    mask[rows, cols] = True
    return mask


def test_the_top_left_rule_on_a_triangle_through_pixel_centres():
    # corners on pixel centres (0, 0), (4, 0), (0, 4): the top edge and the long edge
    # pass through centres and do not own them, the left edge does
    tri = triangle([(0.5, 0.5), (4.5, 0.5), (0.5, 4.5)])
    expected = np.zeros((6, 6), bool)
    for r, c in [(1, 0), (1, 1), (1, 2), (2, 0), (2, 1), (3, 0)]:
        expected[r, c] = True
    assert np.array_equal(covered(tri, (6, 6)), expected)
    # the same triangle wound the other way covers the same pixels
    turned = triangle([(0.5, 0.5), (0.5, 4.5), (4.5, 0.5)])
    assert np.array_equal(covered(turned, (6, 6)), expected)
    # and the fast rasterizer agrees
    g = fast_rasterize(tri.screen / tb.SUBPIXEL, np.ones(3), np.array([[0, 1, 2]]), 6, 6)
    assert np.array_equal(g.tri >= 0, expected)


def test_two_triangles_sharing_edges_through_centres_cover_each_pixel_once():
    # a square whose corners are pixel centres, cut along either diagonal
    a, b, c, d = (0.5, 0.5), (4.5, 0.5), (4.5, 4.5), (0.5, 4.5)
    # the square's own top and right edges do not own their centres: rows 1-4, columns 0-3
    union = np.zeros((6, 6), bool)
    union[1:5, 0:4] = True
    for first, second in [((a, b, c), (a, c, d)), ((b, c, d), (b, d, a))]:
        one, two = covered(triangle(first), (6, 6)), covered(triangle(second), (6, 6))
        assert not (one & two).any()
        assert np.array_equal(one | two, union)


def test_the_z_buffer_keeps_the_nearer_and_gives_ties_to_the_later():
    back = triangle([(0, 0), (8, 0), (0, 8)], depth=(0.5, 0.5, 0.5))
    front = triangle([(0, 0), (8, 0), (0, 8)], depth=(0.7, 0.7, 0.7))
    ids, z = tb.rasterize([front, back], (4, 4))
    assert (ids[z > -np.inf] == 0).all() and np.allclose(z[ids >= 0], 0.7)
    ids, _ = tb.rasterize([front, front], (4, 4))
    assert (ids[ids >= 0] == 1).all()  # equal depth: the later triangle wins


def test_a_gouraud_span_is_exactly_linear():
    # corner values of a linear function f(x, y) = 0.1 + 0.03 x - 0.02 y: screen-space
    # interpolation along edges and spans must reproduce it at every pixel centre
    corners = [(1.25, 0.75), (13.5, 4.25), (3.0, 11.5)]
    tri = triangle(corners)
    f = lambda x, y: np.array([0.1 + 0.03 * x - 0.02 * y])  # noqa: E731
    A = tb.varyings(np.array([f(x, y) for x, y in corners]), tri, perspective=False)
    ids, _ = tb.rasterize([tri], (12, 14))
    seen = np.zeros((12, 14), bool)
    by_row: dict[int, list] = {}
    for r, c, a in tb.scanline(tri, A, ids, 0):
        assert a[-1] == pytest.approx(1.0, abs=1e-12)
        assert a[0] == pytest.approx(f(c + 0.5, r + 0.5)[0], abs=1e-12)
        seen[r, c] = True
        by_row.setdefault(r, []).append(a[0])
    assert np.array_equal(seen, ids == 0) and seen.sum() > 40
    for values in by_row.values():  # one constant step along each span
        assert np.allclose(np.diff(values), 0.03, atol=1e-12)


def test_perspective_correct_interpolation_is_linear_in_view_space():
    # corners at three depths: q/w and 1/w interpolate on the screen, their ratio is the
    # value at the point of the triangle seen through the pixel
    tri = triangle([(0.0, 0.0), (16.0, 0.0), (0.0, 16.0)])
    tri.inv_w = np.array([1.0, 0.25, 0.5])
    q = np.array([[0.0], [1.0], [2.0]])
    ids, _ = tb.rasterize([tri], (16, 16))
    for r, c, A in tb.scanline(tri, tb.varyings(q, tri, perspective=True), ids, 0):
        x, y = (c + 0.5) / 16.0, (r + 0.5) / 16.0  # screen-space weights of corners 1, 2
        b = np.array([1.0 - x - y, x, y]) * tri.inv_w
        assert A[0] / A[-1] == pytest.approx((b @ q[:, 0]) / b.sum(), rel=1e-12)


def _plane_through_near():
    # a large tilted plane passing right beside the eye: the near plane cuts it, and a
    # point light just above the cut lights the new corners far more than the old ones
    return make_scene(
        mesh={"source": "plane", "resolution": 1},
        transform={"scale": [4.0, 4.0, 1.0], "rotate": [-80.0, 0.0, 0.0]},
        camera={"position": [0.0, 0.3, 1.0], "focal_point": [0.0, 0.0, -1.0],
                "clipping_range": [0.8, 20.0]},
        lights=[{"kind": "point", "position": [0.0, 0.2, -0.5]}],
        material={"specular": 0.9, "shininess": 8.0},
        render={"size": [24, 18], "shading": "gouraud"},
    )  # fmt: skip


def test_a_clipped_corner_is_lit_not_interpolated():
    s = _plane_through_near()
    c = s.config
    mesh = tb.normals(tb.geometry(c.mesh, s.base_dir), c.mesh)
    mv, nmat = tb.model_view(c.transform, c.camera, c.render.normal_matrix)
    P, N, clip = tb.vertex_stage(mesh, mv, nmat, tb.projection(c.camera, 24 / 18), True)
    lights = tb.lights_in_view(c.lights, *tb.look_at(c.camera))
    light = partial(tb.illuminate, lights=lights, material=c.material, illumination="phong")
    lit, old = [], []
    for corners in mesh.triangles:
        old += [light(P[v], N[v]) for v in corners]
        for clip3, weights in tb.clip_triangle(clip[corners]):
            P3, N3 = tb.recalculate(weights, P[corners], N[corners], renormalize=True)
            for i in np.flatnonzero(weights.max(axis=1) < 1):  # a corner made by clipping
                assert tb.NEAR @ clip3[i] == pytest.approx(0.0, abs=1e-12)  # on the near plane
                assert P3[i, 2] == pytest.approx(-c.camera.clipping_range[0])
                assert np.linalg.norm(N3[i]) == pytest.approx(1.0)  # renormalised
                shade = light(P3[i], N3[i])
                blend = weights[i] @ np.array([light(P[v], N[v]) for v in corners])
                lit.append((P3[i], shade, np.abs(shade - blend).max()))
    assert len(lit) >= 2
    assert max(d for _, _, d in lit) > 0.1  # lit there: the highlight is between the corners
    # the picture shows the lit corners: interpolating the old corners' shades could
    # never be brighter than the brightest of them
    img = tb.render_textbook(s)
    assert img[..., 0].max() > 255 * max(o[0] for o in old) + 20
    # the fast renderer lit the same new vertices, to float32 precision
    r = Renderer(s)
    r.render()
    k = r.frame.view.P.shape[0]
    assert r.frame.raster.front.all()
    new_P, new_colours = r.frame.raster.P[k:], r.frame.vertex_colors[0][k:]
    for p, shade, _ in lit:
        j = np.argmin(np.linalg.norm(new_P - p, axis=1))
        assert np.allclose(new_P[j], p, atol=1e-9)
        assert np.allclose(new_colours[j], shade, atol=1e-6)


def test_render_textbook_is_the_public_api():
    s = make_scene(mesh={"resolution": 8}, render={"size": [20, 16]})
    img = viewer.render_textbook(s)
    assert img.shape == (16, 20, 3) and img.dtype == np.uint8
    assert (img != 0).any(axis=2).sum() > 50
    assert np.abs(img.astype(int) - viewer.render(s).astype(int)).max() <= 1


def test_the_benchmark_times_both_renderers_on_one_scene(capsys):
    from viewer import bench

    out = bench.textbook_speedup(size=(24, 20), resolution=8, repeats=2)
    assert out["fast_ms"] > 0 and out["textbook_ms"] > 0
    assert out["speedup"] == pytest.approx(out["textbook_ms"] / out["fast_ms"])
    printed = capsys.readouterr().out
    assert "textbook: a full frame of the sphere (res 8, phong) at 24x20" in printed


# ---------------------------------------------------------- the fast path against it
SOURCES = ("sphere", "torus", "cube", "cylinder", "prism", "plane")
# colours and coefficients away from zero, so that the pictures have something to compare
channel = st.floats(0.1, 1.0)
color = st.tuples(channel, channel, channel)


def _direction(draw):
    theta = draw(st.floats(0.0, 2 * np.pi))
    z = draw(st.floats(-1.0, 1.0))
    return np.array([np.sqrt(1 - z * z) * np.cos(theta), np.sqrt(1 - z * z) * np.sin(theta), z])


@st.composite
def cameras(draw):
    focal = np.array(draw(st.tuples(*[st.floats(-0.5, 0.5)] * 3)))
    d = _direction(draw)
    distance = draw(st.floats(0.3, 8.0))
    up = _direction(draw)
    if np.linalg.norm(np.cross(up, d)) < 0.2:
        up = np.cross(d, [1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.cross(d, [0.0, 1.0, 0.0])
    # the near plane: well in front, or through the mesh (the mesh spans about +-1.5)
    near = draw(st.one_of(st.floats(0.02, 0.5), st.floats(distance - 1.5, distance + 0.5)))
    near = max(near, 0.02)
    far = draw(st.one_of(st.just(100.0), st.floats(distance - 1.0, distance + 2.0)))
    far = max(far, near * 1.5)
    cam = {
        "position": (focal + distance * d).tolist(),
        "focal_point": focal.tolist(),
        "view_up": up.tolist(),
        "clipping_range": [near, far],
    }
    if draw(st.booleans()):
        cam["view_angle"] = draw(st.floats(10.0, 90.0))
    else:
        cam["projection"] = "parallel"
        cam["parallel_scale"] = draw(st.floats(0.3, 3.0))
    return cam


@st.composite
def lights(draw):
    # Hypothesis favours simple values: a light at the origin, in the plane of the "plane",
    # or along an axis, grazing a face of the cube. There N.L is 0 up to rounding, and the
    # model jumps (S = 0 for N.L <= 0, but R.V need not be small): which side rounding
    # takes decides the pixel, in either renderer. An offset no simple value cancels
    # keeps the lights off those planes.
    offset = np.array([0.0173, -0.0291, 0.0437])
    out = []
    for _ in range(draw(st.integers(1, 3))):
        position = np.array(draw(st.tuples(*[st.floats(-4.0, 4.0)] * 3))) + offset
        light = {
            "kind": draw(st.sampled_from(["directional", "point"])),
            "position": position.tolist(),
            "color": list(draw(color)),
            "intensity": draw(st.floats(0.2, 1.5)),
            "follow_camera": draw(st.booleans()),
        }
        if light["kind"] == "directional" and np.abs(position).max() < 0.1:
            light["position"] = [1.0, 1.0, 1.0]  # a direction needs a length
        out.append(light)
    return out


@st.composite
def scenes(draw):
    source = draw(st.sampled_from(SOURCES))
    return {
        "mesh": {
            "source": source,
            "resolution": draw(st.integers(3, 12)),
            "crease_angle": draw(st.sampled_from([180.0, 30.0, 60.0])),
            "normal_weighting": draw(st.sampled_from(["uniform", "area", "angle"])),
            "normals": draw(st.sampled_from(["computed", "analytic"])),
        },
        "transform": {
            "scale": list(draw(st.tuples(*[st.floats(0.5, 1.5)] * 3))),
            "rotate": list(draw(st.tuples(*[st.floats(-180.0, 180.0)] * 3))),
            "translate": list(draw(st.tuples(*[st.floats(-0.3, 0.3)] * 3))),
        },
        "camera": draw(cameras()),
        "lights": draw(lights()),
        "material": {
            "color": list(draw(color)),
            "ambient": draw(st.floats(0.0, 0.3)),
            "diffuse": draw(st.floats(0.2, 1.0)),
            "specular": draw(st.floats(0.0, 1.0)),
            "shininess": draw(st.floats(1.0, 100.0)),
            "specular_color": list(draw(color)),
        },
        "render": {
            "shading": draw(st.sampled_from(["flat", "gouraud", "phong"])),
            "illumination": draw(st.sampled_from(["phong", "blinn-phong"])),
            "perspective_correct": draw(st.booleans()),
            "cull_backfaces": draw(st.booleans()),
            "normal_matrix": draw(st.sampled_from(["inverse-transpose", "model"])),
            "renormalize": draw(st.booleans()),
            "size": [draw(st.integers(8, 40)), draw(st.integers(8, 40))],
            "background": list(draw(st.tuples(*[st.floats(0.0, 1.0)] * 3))),
        },
    }


def random_scene(seed: int) -> dict:
    """A scene drawn uniformly from the same ranges as ``scenes`` (hypothesis, left to
    itself, draws mostly near its simplest values: this spreads the examples out)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform
    d, up = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
    if np.linalg.norm(np.cross(up, d)) < 0.2:
        up = np.cross(d, [1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.cross(d, [0.0, 1.0, 0.0])
    focal, distance = u(-0.5, 0.5, 3), u(0.3, 8.0)
    near = max(0.02, u(0.02, 0.5) if rng.random() < 0.5 else u(distance - 1.5, distance + 0.5))
    far = 100.0 if rng.random() < 0.7 else max(near * 1.5, u(distance - 1.0, distance + 2.0))
    lens = {"view_angle": u(10.0, 90.0)}
    if rng.random() < 0.3:
        lens = {"projection": "parallel", "parallel_scale": u(0.3, 3.0)}
    pick = lambda options: options[rng.integers(len(options))]  # noqa: E731
    lights = [
        {"kind": pick(["directional", "point"]), "position": list(u(-4.0, 4.0, 3)),
         "color": list(u(0.1, 1.0, 3)), "intensity": u(0.2, 1.5),
         "follow_camera": bool(rng.random() < 0.3)}
        for _ in range(rng.integers(1, 4))
    ]  # fmt: skip
    return {
        "mesh": {"source": pick(SOURCES), "resolution": int(rng.integers(3, 16)),
                 "crease_angle": pick([180.0, 30.0, 60.0]),
                 "normal_weighting": pick(["uniform", "area", "angle"]),
                 "normals": pick(["computed", "analytic"])},
        "transform": {"scale": list(u(0.5, 1.5, 3)), "rotate": list(u(-180.0, 180.0, 3)),
                      "translate": list(u(-0.3, 0.3, 3))},
        "camera": {"position": list(focal + distance * d), "focal_point": list(focal),
                   "view_up": list(up), "clipping_range": [near, far], **lens},
        "lights": lights,
        "material": {"color": list(u(0.1, 1.0, 3)), "ambient": u(0.0, 0.3),
                     "diffuse": u(0.2, 1.0), "specular": u(0.0, 1.0),
                     "shininess": u(1.0, 100.0), "specular_color": list(u(0.1, 1.0, 3))},
        "render": {"shading": pick(["flat", "gouraud", "phong"]),
                   "illumination": pick(["phong", "blinn-phong"]),
                   "perspective_correct": bool(rng.random() < 0.5),
                   "cull_backfaces": bool(rng.random() < 0.3),
                   "normal_matrix": pick(["inverse-transpose", "model"]),
                   "renormalize": bool(rng.random() < 0.8),
                   "size": [int(rng.integers(8, 41)), int(rng.integers(8, 41))],
                   "background": list(u(0.0, 1.0, 3))},
    }  # fmt: skip


def is_tie(pic: tb.Picture, r: int, c: int, source: int) -> bool:
    """Does a textbook piece of mesh triangle ``source`` cover (r, c) at the winner's depth?"""
    z = pic.depth[r, c]
    for tri in pic.triangles:
        if tri.source != source:
            continue
        rows, cols, depth = tb.fragments(tri, pic.ids.shape)
        hit = (rows == r) & (cols == c)
        if hit.any() and abs(depth[hit][0] - z) <= TIE * max(abs(z), abs(depth[hit][0])):
            return True
    return False


def compare(scene: Scene) -> dict:
    """Render with both; assert the comparison of the module docstring; return the counts."""
    pic = tb.draw(scene)
    r = Renderer(scene)
    img = r.render()
    ras = r.frame.raster
    tri = ras.gbuffer.tri
    fast = np.append(ras.clipped.source, -1)[tri]  # the mesh triangle (-1: background)
    assert np.array_equal(fast >= 0, pic.source >= 0), "covered pixels differ"
    other = np.argwhere(fast != pic.source)
    for rr, cc in other:
        assert is_tie(pic, rr, cc, fast[rr, cc]), (
            f"pixel {rr, cc}: triangle {fast[rr, cc]} vs {pic.source[rr, cc]}"
        )
    covered = int((fast >= 0).sum())
    # a tie is where two surfaces meet: a curve, at most a few lines of pixels long
    w, h = scene.config.render.size
    assert len(other) <= 2 * (w + h), f"{len(other)} ties"
    same = fast == pic.source
    diff = np.abs(img.astype(int) - pic.image.astype(int)).max(axis=2)
    assert diff[same].max(initial=0) <= 1, f"colours differ by {diff[same].max()} levels"
    return {
        "covered": covered,
        "ties": len(other),
        "clipped": r.stats["triangles_clipped"],
        "levels": len(np.unique(pic.image[pic.source >= 0].reshape(-1, 3), axis=0)),
    }


def record(config: dict, counts: dict) -> None:
    """What the run covered, as hypothesis events (pytest --hypothesis-show-statistics)."""
    event(f"shading {config['render']['shading']}")
    event("near or far plane cuts the mesh" if counts["clipped"] else "nothing clipped")
    event("depth ties" if counts["ties"] else "no ties")
    event("at least 8 colours" if counts["levels"] >= 8 else "fewer than 8 colours")
    w, h = config["render"]["size"]
    event("a quarter covered" if counts["covered"] >= w * h / 4 else "less covered")


@COMPARE
@given(scenes())
def test_the_fast_renderer_draws_the_textbook_picture(config):
    record(config, compare(Scene(config)))


@COMPARE
@given(st.integers(0, 2**32 - 1))
def test_the_fast_renderer_draws_the_textbook_picture_of_random_scenes(seed):
    config = random_scene(seed)
    record(config, compare(Scene(config)))


TEXTURES = ("checker", "uv-grid", "bricks", "earth")
FIELDS = ("bumps", "ripples", "bricks", "noise")


def textured_scene(seed: int) -> dict:
    """``random_scene`` with a texture (any filter, scale and mapping), often a bump map,
    sometimes displaced: the fast path's texture pass held to the textbook's ``texel``."""
    config = random_scene(seed)
    rng = np.random.default_rng(seed + 2**32)
    pick = lambda options: options[rng.integers(len(options))]  # noqa: E731
    config["mesh"]["uv"] = pick(["auto", "spherical", "cylindrical", "planar"])
    material = config["material"]
    material.update(
        texture=pick(TEXTURES) if rng.random() < 0.85 else "",
        texture_filter=pick(["nearest", "bilinear", "mipmap"]),
        texture_scale=[float(rng.uniform(0.5, 3.0)), float(rng.uniform(0.5, 3.0))],
    )
    if rng.random() < 0.6:
        material.update(bump=pick(FIELDS), bump_height=float(rng.uniform(-0.06, 0.06)),
                        displace=bool(rng.random() < 0.2))  # fmt: skip
    return config


@COMPARE
@given(st.integers(0, 2**32 - 1))
def test_the_fast_renderer_draws_the_textbook_picture_of_textured_scenes(seed):
    config = textured_scene(seed)
    event(f"texture {config['material']['texture'] or 'none'}")
    event(f"bump {config['material'].get('bump', '') or 'none'}")
    record(config, compare(Scene(config)))


def test_the_textbook_textures_and_bumps_as_the_lecture_says():
    # a face-on checker under ambient light: the texel itself; a bump tilts Phong's normal
    s = Scene({"mesh": {"source": "plane", "resolution": 2},
               "camera": {"projection": "parallel"},
               "material": {"texture": "checker", "texture_filter": "nearest",
                            "ambient": 1.0, "diffuse": 0.0, "specular": 0.0},
               "render": {"size": [16, 16]}})  # fmt: skip
    pic = tb.draw(s)
    assert set(map(tuple, pic.image.reshape(-1, 3))) <= {(26, 26, 26), (229, 229, 229),
                                                         (230, 230, 230)}  # fmt: skip
    assert np.allclose(pic.uv[0, 0], (0.5 / 16, 1 - 0.5 / 16))
    lit = {"ambient": 0.0, "diffuse": 1.0, "specular": 0.0, "texture": ""}
    flat = tb.draw(Scene({**s.to_dict(), "material": lit})).image
    bumped = tb.draw(Scene({**s.to_dict(), "material": {**lit, "bump": "ripples",
                                                         "bump_height": 0.05}})).image  # fmt: skip
    assert len(np.unique(flat.reshape(-1, 3), axis=0)) <= 2
    assert len(np.unique(bumped.reshape(-1, 3), axis=0)) > 8
