"""Fast Phong (Bishop and Weimer 1986, issue 20): its pieces exact, its error measured.

The pictures are compared with the textbook's exact Phong with screen-space
interpolation (``perspective_correct = false``), the interpolation the 1986
method expands. Figures: ``docs/ISSUE20_PROGRESS.md``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scene
from viewer.render import textbook as tb
from viewer.render.fastkernel import TABLE_SIZE, power_table
from viewer.render.fastphong import (
    TABLE_SIZE as TEXTBOOK_TABLE_SIZE,
)
from viewer.render.fastphong import Jet, PowerTable, draw_fast_phong, linear_jet, span_values
from viewer.render.pipeline import Renderer

coef = st.floats(-2.0, 2.0)


def evaluate(jet: Jet, x: float, y: float) -> float:
    c = jet.c
    return c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y


@settings(max_examples=50, deadline=None, derandomize=True, database=None)
@given(st.lists(coef, min_size=6, max_size=6), st.floats(-5, 5), st.floats(-5, 5))
def test_forward_differences_evaluate_the_quadratic(c, y, x0):
    jet = Jet(np.array(c))
    values = span_values(jet, y, x0, 12)
    direct = [evaluate(jet, x0 + i, y) for i in range(12)]
    np.testing.assert_allclose(values, direct, rtol=1e-9, atol=1e-9)


@settings(max_examples=50, deadline=None, derandomize=True, database=None)
@given(st.floats(0.5, 2.0), coef, coef, st.sampled_from([-0.5, -1.0, 2.0]))
def test_the_power_jet_is_the_taylor_expansion(c0, gx, gy, k):
    """(q)^k's jet holds q^k's value, gradient and half its Hessian (central differences)."""
    q = linear_jet(c0, gx, gy) * linear_jet(c0, gx, gy)  # a genuine quadratic, c0^2 at 0

    def f(x, y):
        return evaluate(q, x, y) ** k

    h = 1e-4
    fx = (f(h, 0) - f(-h, 0)) / (2 * h)
    fy = (f(0, h) - f(0, -h)) / (2 * h)
    fxx = (f(h, 0) - 2 * f(0, 0) + f(-h, 0)) / h**2
    fyy = (f(0, h) - 2 * f(0, 0) + f(0, -h)) / h**2
    fxy = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
    want = np.array([f(0, 0), fx, fy, fxx / 2, fxy, fyy / 2])
    scale = 1.0 + np.abs(want).max()
    np.testing.assert_allclose(q.power(k).c, want, rtol=0, atol=1e-5 * scale)


def test_the_power_table_is_close_to_the_power():
    for n in (1.0, 32.0, 200.0):
        table = PowerTable.of(n)
        s = np.linspace(0, 1, 5001)
        err = max(abs(table(x) - x**n) for x in s)
        # linear interpolation: at most h^2/8 max |(s^n)''|, h = 1/(TABLE_SIZE - 1)
        h = 1.0 / (table.values.size - 1)
        assert err <= h * h / 8.0 * n * max(n - 1.0, 0.0) + 1e-15


def picture_error(kind: str, resolution: int, shininess: float, size: int = 64) -> float:
    scene = make_scene(
        mesh={"source": kind, "resolution": resolution},
        render={"size": [size, size], "perspective_correct": False},
        material={"shininess": shininess},
    )
    phong, fast = tb.draw(scene), draw_fast_phong(scene)
    assert np.array_equal(fast.ids, phong.ids)
    covered = phong.ids >= 0
    d = fast.image.astype(float) - phong.image.astype(float)
    return float(np.sqrt(np.mean(d[covered] ** 2)))


def test_small_triangles_are_close_to_phong():
    """Triangles of a few pixels: well under one level RMSE."""
    assert picture_error("sphere", 96, 32.0) <= 0.5


@pytest.mark.parametrize("kind", ["sphere", "torus"])
def test_the_error_grows_with_the_triangles(kind):
    """The second-order expansion breaks down on large triangles."""
    errors = [picture_error(kind, res, 32.0) for res in (12, 24, 96)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] > 1.0  # large triangles: visibly off


@pytest.mark.parametrize(
    ("kind", "resolution", "illumination", "light"),
    [
        ("sphere", 12, "phong", "directional"),
        ("sphere", 48, "blinn-phong", "directional"),
        ("torus", 24, "phong", "point"),
        ("torus", 48, "blinn-phong", "point"),
    ],
)
def test_the_fast_kernel_is_the_textbook_fast_phong(kind, resolution, illumination, light):
    """The fast renderer's fast Phong draws the textbook's (fastphong.py) within one level."""
    lights = [{"kind": "directional", "position": [0.3, 0.5, 1.0]}]
    if light == "point":
        lights = [{"kind": "point", "position": [2.0, 2.0, 4.0], "color": [1.0, 0.9, 0.8]}]
    scene = make_scene(
        mesh={"source": kind, "resolution": resolution},
        render={"size": [72, 64], "illumination": illumination},
        lights=lights,
    )
    want = draw_fast_phong(scene)
    r = Renderer(scene)
    got = r.render("fast-phong")
    tri = r.frame.raster.gbuffer.tri
    # the same mesh triangle at the pixel (the two rasterizers agree but at depth ties)
    same = r.frame.raster.clipped.source[np.maximum(tri, 0)] == want.source
    same &= (tri >= 0) & (want.source >= 0)
    assert same.mean() > 0.2
    d = np.abs(got.astype(int) - want.image.astype(int))
    assert d[same].max() <= 1
    assert np.array_equal(got[tri < 0], want.image[tri < 0])


def test_the_fast_power_table_is_the_textbook_table():
    assert TABLE_SIZE == TEXTBOOK_TABLE_SIZE
    np.testing.assert_array_equal(power_table(32.0), PowerTable.of(32.0).values)
