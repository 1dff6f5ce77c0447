"""The scan-conversion stepper against the renderer's own kernels.

The stepper (``viewer.analysis.stepper``) runs the lecture's scanline
algorithm: edge interpolation to P and Q, span interpolation to X, each an
incremental update. The renderer interpolates with the G-buffer's
barycentric weights. For an attribute that is linear over the triangle both
compute the same value, so with screen-space interpolation
(``perspective_correct = false``; here a parallel camera, where it makes no
difference anyway) every pixel must agree:

* coverage exactly (both use 1/256 snapping and the same tie rule);
* colours within 1 level of 8 bits: the renderer's Gouraud colours are float32
  and its Phong kernel computes in float32 (about 1e-6 relative error),
  the stepper in float64, and a value that lands within 1e-6 of a rounding
  boundary (k + 0.5) / 255 rounds either way.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import viewer
from tests.conftest import write_obj
from viewer.analysis.stepper import ScanConversion, SceneLighting, coverage, view_positions

GRID = (16, 16)
DEPTH = 5.0

LIGHTING = {
    "lights": [
        {"kind": "directional", "position": [0.4, 0.7, 1.0]},
        {"kind": "point", "position": [6.0, -3.0, 4.0], "color": [0.8, 0.9, 1.0]},
    ],
    "material": {
        "color": [0.8, 0.45, 0.25],
        "ambient": 0.1,
        "diffuse": 0.7,
        "specular": 0.6,
        "shininess": 12.0,
    },
}


def one_triangle_scene(tmp_path, screen, normals, shading):
    """A scene whose only triangle projects to ``screen`` on the 16 x 16 grid.

    The camera is :func:`view_positions`' parallel camera: one world unit per
    pixel, so screen (x, y) is world (x - 8, 8 - y, 0). The triangle is
    written counter-clockwise as seen from the camera (front facing: no
    normal flip), with the given vertex normals as file normals.
    """
    world = view_positions(screen, GRID, DEPTH) + np.array([0.0, 0.0, DEPTH])
    order = [0, 1, 2]
    if np.cross(world[1] - world[0], world[2] - world[0])[2] < 0:
        order = [0, 2, 1]
    path = write_obj(
        tmp_path / "triangle.obj", world[order], [[0, 1, 2]], np.asarray(normals)[order]
    )
    w, h = GRID
    return viewer.load_scene(
        {
            "mesh": {"source": str(path), "normals": "file"},
            "camera": {
                "position": [0.0, 0.0, DEPTH],
                "projection": "parallel",
                "parallel_scale": h / 2.0,
                "clipping_range": [0.1, 20.0],
            },
            **LIGHTING,
            "render": {"shading": shading, "perspective_correct": False, "size": [w, h]},
        }
    )


def random_normals(rng):
    n = rng.normal(size=(3, 3)) * 0.6 + np.array([0.0, 0.0, 1.0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


TRIANGLES = [
    [[2.3, 1.7], [13.6, 5.2], [6.1, 14.4]],  # general
    [[1.0, 2.0], [14.0, 2.0], [8.0, 14.0]],  # flat top: centres on a horizontal edge
    [[8.0, 1.0], [1.5, 13.0], [14.5, 13.0]],  # flat bottom
    [[0.5, 0.5], [15.5, 6.5], [3.5, 15.5]],  # pixel centres exactly on edges
    [[3.2, 0.4], [4.1, 15.7], [5.3, 8.1]],  # a sliver
]


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
@pytest.mark.parametrize("k", range(len(TRIANGLES)))
def test_stepper_pixels_equal_the_renderer(tmp_path, shading, k):
    rng = np.random.default_rng(k)
    screen = np.array(TRIANGLES[k])
    normals = random_normals(rng)
    scene = one_triangle_scene(tmp_path, screen, normals, shading)
    r = viewer.Renderer(scene)
    img = r.render().astype(int)
    mask = r.frame.raster.gbuffer.mask

    stepper = ScanConversion(
        screen, shading, GRID, normals=normals, lighting=SceneLighting.from_scene(scene)
    )
    assert np.array_equal(stepper.mask, mask), "coverage differs from the rasterizer's"
    assert mask.sum() > 3
    ours = stepper.to_bytes().astype(int)
    assert np.abs(ours - img)[mask].max() <= 1
    # the stepper's view-space vertex positions are the renderer's (V and point lights agree)
    renderer_p = {tuple(np.round(p, 6)) for p in r.frame.view.P}
    assert {tuple(np.round(p, 6)) for p in stepper.positions} == renderer_p


def test_random_triangles_match(tmp_path):
    """Seeded random triangles, both models, a few of them slivers or off the grid's edge."""
    rng = np.random.default_rng(20240)
    for i in range(6):
        screen = rng.uniform(-2.0, 18.0, size=(3, 2))
        normals = random_normals(rng)
        for shading in ("gouraud", "phong"):
            folder = tmp_path / f"{i}{shading}"
            folder.mkdir()
            scene = one_triangle_scene(folder, screen, normals, shading)
            r = viewer.Renderer(scene)
            img = r.render().astype(int)
            mask = r.frame.raster.gbuffer.mask
            st = ScanConversion(
                screen, shading, GRID, normals=normals, lighting=SceneLighting.from_scene(scene)
            )
            assert np.array_equal(st.mask, mask)
            if mask.any():
                assert np.abs(st.to_bytes().astype(int) - img)[mask].max() <= 1


def test_step_sequence_follows_the_lecture():
    screen = np.array(TRIANGLES[0])
    shades = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    st = ScanConversion(screen, "gouraud", GRID, shades=shades)
    kinds = [s.kind for s in st.steps]
    assert kinds[:3] == ["vertex"] * 3
    assert [s.color.tolist() for s in st.steps[:3]] == shades.tolist()
    rows = sorted({s.row for s in st.steps if s.kind == "pixel"})
    assert rows == list(np.flatnonzero(st.mask.any(axis=1)))
    # each scanline: P, Q, the span setup, then its pixels left to right
    i = 3
    for row in rows:
        p, q, span = st.steps[i : i + 3]
        assert (p.kind, p.side, q.kind, q.side, span.kind) == ("edge", "P", "edge", "Q", "span")
        assert p.x <= q.x and p.row == q.row == span.row == row
        n = int(st.mask[row].sum())
        pixels = st.steps[i + 3 : i + 3 + n]
        assert [s.kind for s in pixels] == ["pixel"] * n
        assert [s.col for s in pixels] == list(np.flatnonzero(st.mask[row]))
        # incremental: every pixel after the first adds dI/dx to its left neighbour
        for a, b in itertools.pairwise(pixels):
            assert np.allclose(b.value, a.value + span.delta)
            assert b.delta is not None and "+=" in b.text
        i += 3 + n
    assert i == len(st.steps)
    # edges: the first scanline of an edge is set up from its vertex, later ones step
    edge_steps = [s for s in st.steps if s.kind == "edge"]
    seen = set()
    for s in edge_steps:
        if s.edge in seen:
            assert s.delta is not None and "+=" in s.text
        else:
            assert s.delta is None and "starts" in s.text
            seen.add(s.edge)
    # linear interpolation reproduces the plane through the three vertex shades
    bary = _barycentric(st.corners, np.array([[s.x, s.y] for s in st.steps if s.kind == "pixel"]))
    expected = bary @ shades
    got = np.array([s.value for s in st.steps if s.kind == "pixel"])
    assert np.allclose(got, expected, atol=1e-9)


def _barycentric(tri, points):
    a, b, c = tri
    m = np.array([b - a, c - a]).T
    uv = np.linalg.solve(m, (points - a).T).T
    return np.column_stack([1.0 - uv.sum(1), uv])


def test_phong_steps_normalise_and_light_each_pixel():
    screen = np.array(TRIANGLES[0])
    normals = np.array([[-0.6, 0.0, 0.8], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])
    scene = viewer.load_scene(LIGHTING)
    st = ScanConversion(
        screen, "phong", GRID, normals=normals, lighting=SceneLighting.from_scene(scene)
    )
    pixels = [s for s in st.steps if s.kind == "pixel"]
    lengths = np.array([np.linalg.norm(s.value[:3]) for s in pixels])
    # interpolated unit normals are shorter than 1 inside the triangle: hence the renormalising
    assert lengths.max() <= 1.0 + 1e-12 and lengths.min() < 0.95
    assert all("N/|N|" in s.text for s in pixels)
    assert all(s.color is not None and np.all((0 <= s.color) & (s.color <= 1)) for s in pixels)


def test_stepping_back_and_forth():
    st = ScanConversion(np.array(TRIANGLES[2]), "gouraud", GRID, shades=np.eye(3))
    first_pixel = next(k for k, s in enumerate(st.steps) if s.kind == "pixel")
    assert np.isnan(st.image_at(first_pixel - 1)).all()
    one = st.image_at(first_pixel)
    assert (~np.isnan(one[..., 0])).sum() == 1
    full = st.image_at(len(st.steps) - 1)
    assert np.array_equal(~np.isnan(full[..., 0]), st.mask)
    assert np.array_equal(st.image_at(None), full, equal_nan=True)


def test_moving_a_vertex_rebuilds_the_steps():
    scene = viewer.load_scene(LIGHTING)
    lighting = SceneLighting.from_scene(scene)
    normals = np.array([[-0.6, 0.0, 0.8], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])
    st = ScanConversion(np.array(TRIANGLES[0]), "gouraud", GRID, normals=normals, lighting=lighting)
    moved = st.with_vertex(1, (9.0, 3.0))
    assert moved.screen[1].tolist() == [9.0, 3.0]
    assert np.array_equal(moved.mask, coverage(moved.screen, GRID))
    assert not np.array_equal(moved.mask, st.mask)
    # positions follow the vertex, and the vertex's shade is relit there
    assert np.allclose(moved.positions, view_positions(moved.screen, GRID))
    assert not np.allclose(moved.shades[1], st.shades[1])
    # given shades stay given
    fixed = ScanConversion(np.array(TRIANGLES[0]), "gouraud", GRID, shades=np.eye(3))
    assert np.array_equal(fixed.with_vertex(0, (1.0, 1.0)).shades, np.eye(3))


def test_degenerate_and_bad_input():
    flat = ScanConversion(np.array([[1.0, 1.0], [5.0, 5.0], [9.0, 9.0]]), "gouraud", GRID,
                          shades=np.eye(3))  # fmt: skip
    assert not flat.mask.any() and [s.kind for s in flat.steps] == ["vertex"] * 3
    with pytest.raises(ValueError, match="flat"):
        ScanConversion(np.array(TRIANGLES[0]), "flat", GRID, shades=np.eye(3))
    with pytest.raises(ValueError, match="Phong needs"):
        ScanConversion(np.array(TRIANGLES[0]), "phong", GRID, normals=np.eye(3))
    with pytest.raises(ValueError, match="grid"):
        ScanConversion(np.array(TRIANGLES[0]), "gouraud", (0, 16), shades=np.eye(3))
    with pytest.raises(ValueError, match="screen"):
        ScanConversion(np.zeros((2, 2)), "gouraud", GRID, shades=np.eye(3))


def test_the_default_triangle_shows_a_gradient_and_a_highlight():
    """The stepper's opening triangle under the default scene's light and material.

    Its vertex shades must differ enough for the interpolation to show: at
    least half the 8-bit range in the strongest channel. That is most of
    what the material allows: the diffuse term runs from ka C (turned away
    from the light) to (ka + kd) C (facing it), a span of kd max(C) = 0.7 x
    0.8 = 56% of 255 in red for the default material (60% would need the
    specular term at a vertex, i.e. the highlight there, which Gouraud
    would then find); the assertion asks for 90% of that too. And the
    highlight stays inside, away from the vertices: Phong's brightest pixel
    is at least 3 pixels from each, and brighter than anything Gouraud draws.
    """
    from viewer.analysis.stepper_setup import START, highlight_normals, stepper_lighting

    scene = viewer.Scene()
    lighting = stepper_lighting(scene)
    normals = highlight_normals(START, lighting)
    gouraud = ScanConversion(START, "gouraud", GRID, normals=normals, lighting=lighting)
    shades = gouraud.shades * 255.0  # (3, 3) the vertex shades, 8-bit levels
    span = np.ptp(shades, axis=0).max()
    m = scene.config.material
    diffuse_reach = m.diffuse * max(m.color) * 255.0
    assert span >= 0.5 * 255 and span >= 0.9 * diffuse_reach
    c = int(np.argmax(np.ptp(shades, axis=0)))  # the strongest channel
    assert shades[:, c].max() > 140 and shades[:, c].min() < 30  # one vertex lit, one not
    phong = ScanConversion(START, "phong", GRID, normals=normals, lighting=lighting)
    img = phong.to_bytes().astype(int).sum(axis=-1)
    img[~phong.mask] = -1
    peak = np.array(np.unravel_index(np.argmax(img), img.shape))[::-1] + 0.5  # (x, y)
    assert np.linalg.norm(START - peak, axis=1).min() >= 3.0
    g = gouraud.to_bytes().astype(int).sum(axis=-1)[gouraud.mask]
    assert img.max() > g.max() + 60
