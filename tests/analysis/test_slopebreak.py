"""The slope-break map: steps for flat, slope breaks for Gouraud, small ones for Phong."""

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis.inspector import exact_image, flat_colors, screen_xy
from viewer.analysis.metrics import erode
from viewer.analysis.perception import luminance
from viewer.analysis.slopebreak import (
    MIN_VMAX,
    breaks_along,
    breaks_from_image,
    overlay,
    slope_breaks,
)
from viewer.render.pipeline import Renderer

LIGHT = {"kind": "point", "position": [2.0, 2.0, 4.0]}


def sphere(resolution, size, **render):
    return make_scene(
        mesh={"source": "sphere", "resolution": resolution},
        lights=[LIGHT],
        render={"size": [size, size], **render},
    )


def core(renderer, margin=3):
    """Pixels at least ``margin`` px inside the silhouette (see the Phong test for why)."""
    m = renderer.frame.raster.gbuffer.tri >= 0
    for _ in range(margin):
        m = erode(m)
    return m


# ------------------------------------------------------------- 1D measure
def test_breaks_along_a_kink_a_step_and_a_smooth_curve():
    x = np.arange(20, dtype=np.float64)
    tri = np.where(x < 10, 0, 1)
    # a kink at the boundary between samples 9 and 10: slope 1 then 3
    kink = np.where(x < 10, x, 9.0 + 1.0 + 3.0 * (x - 10))
    b, m, s, v = breaks_along(kink, tri)
    assert np.flatnonzero(b).tolist() == [9] and m[9]
    assert s[9] == pytest.approx(2.0)
    # the kink sits on sample 10, half a step past the midpoint 9.5 where the jump is
    # measured: the value jump is -1/2 of the slope break, the bound for continuous shading
    assert v[9] == pytest.approx(-1.0)
    # a step (flat shading): no slope on either side, the jump is the whole step
    step = np.where(x < 10, 5.0, 12.0)
    b, m, s, v = breaks_along(step, tri)
    assert s[9] == 0.0 and v[9] == pytest.approx(7.0)
    # a smooth parabola: no break, the curvature is taken out (exactly, for a quadratic)
    para = 0.3 * (x - 4.0) ** 2
    b, m, s, v = breaks_along(para, tri)
    assert s[9] == pytest.approx(0.0, abs=1e-12) and v[9] == pytest.approx(0.0, abs=1e-12)
    # background and slivers: no boundary with the background; a one-sample triangle
    # has no slope of its own, so its boundaries are not measured
    t2 = np.array([-1, -1, 0, 0, 0, 1, 2, 2, 2, -1])
    b, m, s, v = breaks_along(np.arange(10.0), t2)
    assert np.flatnonzero(b).tolist() == [4, 5] and not m.any()


# --------------------------------------------------------------- the maps
def test_flat_has_value_jumps_only_and_they_are_the_colour_steps():
    s = sphere(10, 96, shading="flat")
    r = Renderer(s)
    r.render()
    sb = slope_breaks(r)
    assert sb.shading.value == "flat" and sb.method == "analytic"
    assert not sb.slope.any()  # constant per triangle: no slopes to break
    tri = r.frame.raster.gbuffer.tri
    rows, cols = np.nonzero(sb.boundary_x)
    step = luminance(255 * flat_colors(r, tri[rows, cols + 1])) - luminance(
        255 * flat_colors(r, tri[rows, cols])
    )
    np.testing.assert_allclose(sb.value_x[rows, cols], step, atol=1e-9)
    # and from the rendered 8-bit image, the pixels show the same steps to rounding
    img = slope_breaks(r, method="image")
    assert np.abs(img.value_x[rows, cols] - step).max() <= 1.0
    assert sb.at_boundaries("value").max() > 20  # the facets are plain to see


@pytest.mark.parametrize("projection", ["parallel", "perspective"])
def test_gouraud_breaks_slope_at_edges_and_matches_the_pixels(projection):
    # screen-space interpolation: affine inside every triangle, so the pixel stencil
    # on the unrounded image is exact and must agree with the analytic measure
    s = make_scene(
        mesh={"source": "sphere", "resolution": 10},
        camera={"projection": projection, "parallel_scale": 1.2},
        lights=[LIGHT],
        render={"size": [128, 128], "shading": "gouraud", "perspective_correct": False},
    )
    r = Renderer(s)
    r.render()
    sb = slope_breaks(r)
    tri = r.frame.raster.gbuffer.tri
    pix = breaks_from_image(luminance(255 * exact_image(r)), tri)
    pairs = ((sb.slope_x, pix.slope_x, pix.measured_x), (sb.slope_y, pix.slope_y, pix.measured_y))
    for a, p, mk in pairs:
        assert mk.sum() > 100
        np.testing.assert_allclose(a[mk], p[mk], atol=1e-3)  # float32 barycentrics
    # breaks sit on boundaries only, and are there: median above 0.1 level/px
    touches = np.zeros(tri.shape, dtype=bool)
    touches[:, :-1] |= sb.boundary_x
    touches[:, 1:] |= sb.boundary_x
    touches[:-1, :] |= sb.boundary_y
    touches[1:, :] |= sb.boundary_y
    assert not sb.slope[~touches].any() and not sb.value[~touches].any()
    assert np.median(sb.at_boundaries("slope")) > 0.1
    # continuous colours: across a shared edge the value jump is at most half the slope
    # break (the edge passes within half a pixel of the midpoint where it is measured)
    corners = np.round(screen_xy(r) * 256).astype(np.int64)[r.frame.raster.clipped.triangles]
    rows, cols = np.nonzero(sb.boundary_x)
    a, b = corners[tri[rows, cols]], corners[tri[rows, cols + 1]]  # (e, 3, 2)
    shared = (a[:, :, None, :] == b[:, None, :, :]).all(-1).any(-1).sum(-1) == 2
    assert shared.mean() > 0.9
    jump = np.abs(sb.value_x[rows, cols][shared])
    brk = np.abs(sb.slope_x[rows, cols][shared])
    assert np.all(jump <= 0.5 * brk + 1e-6)


def test_phong_on_a_fine_sphere_breaks_little_gouraud_a_lot():
    """48 segments, 192 px, pixels 3 px or more inside the silhouette (closer in, the
    foreshortening of the limb makes every smooth shading's screen slope, and its kinks,
    grow like 1/sqrt(1 - x^2)). Measured: Phong max 1.12 levels/px (99th percentile
    0.69, median 0.026); Gouraud max 11.6 (99th 7.6, median 0.15); flat 0 (its value
    jumps reach 104 levels). Bounds: Phong max <= 1.5, 99th percentile <= 1.0; Gouraud's
    maximum at least 5 times Phong's.
    """
    s = sphere(48, 192, shading="phong")
    r = Renderer(s)
    r.render()
    inner = core(r)
    ph = slope_breaks(r, "phong").slope[inner]
    go = slope_breaks(r, "gouraud").slope[inner]
    fl = slope_breaks(r, "flat")
    assert ph.max() <= 1.5
    assert np.percentile(ph[ph > 0], 99) <= 1.0
    assert go.max() >= 5 * ph.max()
    assert np.median(go[go > 0]) >= 3 * np.median(ph[ph > 0])
    assert not fl.slope.any() and fl.value[inner].max() > 50


def test_image_method_leaves_the_frame_alone():
    s = sphere(12, 64, shading="phong")
    r = Renderer(s)
    img = r.render().copy()
    sb = slope_breaks(r, "gouraud", method="image")
    assert sb.method == "image" and sb.shading.value == "gouraud"
    np.testing.assert_array_equal(r.frame.image, img)  # left as the scene renders it
    assert r.stats["shading"] == "phong"
    with pytest.raises(ValueError, match="method"):
        slope_breaks(r, method="guess")


def test_overlay_colours_and_alpha():
    m = np.array([[0.0, 0.5, 1.0, 4.0]])
    rgba = overlay(m, vmax=2.0)
    assert rgba.shape == (1, 4, 4) and rgba.dtype == np.uint8
    np.testing.assert_array_equal(rgba[0, :, 3], [0, 64, 128, 255])  # saturates at vmax
    # default scale: the map's maximum, but never below MIN_VMAX (sub-level breaks stay faint)
    faint = overlay(np.array([[0.0, 0.1]]))
    assert faint[0, 1, 3] == round(255 * 0.1 / MIN_VMAX)
    assert overlay(np.array([[0.0, 8.0]]))[0, 1, 3] == 255
    half = overlay(np.array([[0.0, 8.0]]), opacity=0.5)
    assert half[0, 1, 3] == 128
    s = sphere(8, 48, shading="gouraud")
    r = Renderer(s)
    r.render()
    sb = slope_breaks(r)
    ov = sb.overlay(vmax=2.0)
    assert ov.shape == (48, 48, 4)
    assert np.all(ov[..., 3][sb.slope == 0] == 0)
    with pytest.raises(ValueError, match="kind"):
        sb.overlay("curvature")
