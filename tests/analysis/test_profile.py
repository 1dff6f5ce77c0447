"""Intensity profiles: sampling, edges, overlays, and the Mach-band acceptance figures."""

import csv

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis.export import profile_columns, write_profile_csv
from viewer.analysis.perception import LateralInhibition, luminance
from viewer.analysis.profile import (
    distance_to_segment,
    profile_from_config,
    sample_line,
    scanline,
    snap_45,
)
from viewer.render.pipeline import Renderer
from viewer.scene.schema import Shading

# float32 screen barycentrics in the G-buffer: 2^-24 relative, times 255 levels and a few
# vertex colours, is ~1e-4 of a level; 1e-3 leaves a margin and is still 500x below the
# smallest slope break the cylinder shows (0.47 levels per pixel)
FLAT_TOL = 1e-3


def cylinder_scene(projection="parallel", perspective_correct=True, size=(160, 120)):
    """A faceted cylinder seen side on: Gouraud is affine in screen space on each facet.

    8 segments; crease 60 splits the caps off so the side normals are radial (the
    facets show). Parallel projection, or perspective without perspective correction,
    interpolates in screen space, so along a row the intensity is piecewise linear.
    """
    return make_scene(
        mesh={"source": "cylinder", "resolution": 8, "crease_angle": 60.0},
        camera={"projection": projection, "parallel_scale": 1.5, "position": [0.0, 0.0, 6.0]},
        lights=[{"kind": "directional", "position": [1.0, 0.5, 1.0]}],
        render={
            "shading": "gouraud",
            "size": list(size),
            "perspective_correct": perspective_correct,
        },
    )


def interior(profile):
    """Indices of the covered run, and the edges strictly inside it (not silhouettes)."""
    cov = np.flatnonzero(profile.covered)
    e = profile.edges
    inside = (e.kind == "edge") & (e.index > cov[0]) & (e.index <= cov[-1])
    return cov, e.index[inside], np.flatnonzero(inside)


@pytest.mark.parametrize(
    "projection, perspective_correct", [("parallel", True), ("perspective", False)]
)
def test_gouraud_cylinder_profile_is_piecewise_linear_with_breaks_at_the_edges(
    projection, perspective_correct, strict_numpy
):
    s = cylinder_scene(projection, perspective_correct)
    r = Renderer(s)
    w, h = s.render.size
    pr = sample_line(r, *scanline((w, h), h // 2))
    c = pr.current
    assert c.shading is Shading.GOURAUD
    cov, ks, which = interior(pr)
    assert cov.size > 60 and ks.size >= 5  # the line crosses the side's facets
    L = c.exact_luminance
    tri = pr.triangle

    # 1. linear inside every facet: the second difference vanishes on any three samples
    #    of one triangle
    for k in range(cov[0] + 1, cov[-1]):
        if tri[k - 1] == tri[k] == tri[k + 1]:
            assert abs(L[k + 1] - 2 * L[k] + L[k - 1]) <= FLAT_TOL, k

    # 2. the derivative (central differences) changes only at samples next to an edge:
    #    d[k + 1] - d[k] reads samples k - 1 .. k + 2, so it may see an edge at k .. k + 2
    d = c.derivative
    changes = set(ks.tolist())
    for k in range(cov[0] + 1, cov[-1] - 1):
        if abs(d[k + 1] - d[k]) > FLAT_TOL:
            assert changes & {k, k + 1, k + 2}, f"slope changes at {k} with no edge near"

    # 3. and it does change at every crossed edge: the one-sided slopes (steps wholly
    #    inside either triangle) differ by at least 0.3 levels per pixel (the smallest
    #    here is 0.47), and the exact break at the crossing says the same
    breaks = []
    for j, k in zip(which, ks, strict=True):
        left = L[k - 1] - L[k - 2]  # samples k - 2, k - 1 lie in the triangle before
        right = L[k + 1] - L[k]  # samples k, k + 1 in the one after
        assert tri[k - 2] == tri[k - 1] and tri[k] == tri[k + 1]
        breaks.append(right - left)
        # exact: the same number, since both sides are affine (to the float32 barycentrics)
        assert c.edge_slope_break[j] == pytest.approx(right - left, abs=FLAT_TOL)
        # continuous across the edge: no value jump at the crossing itself
        assert abs(c.edge_value_jump[j]) <= FLAT_TOL
    assert min(abs(b) for b in breaks) >= 0.3

    # 4. the crossings lie between the two samples whose triangles differ (the sampled
    #    pixel centres are on the line here), to the rasterizer's 1/256-pixel snapping
    e = pr.edges
    assert e.exact.all()
    for k, dist in zip(e.index, e.distance, strict=True):
        assert pr.distance[k - 1] - 1 / 256 <= dist <= pr.distance[k] + 1 / 256

    # 5. the rendered 8-bit profile is that piecewise-linear one, rounded (half a level)
    assert np.abs(c.rgb - c.exact_rgb).max() <= 0.5 + FLAT_TOL


def test_phong_profile_across_a_sphere_has_only_small_slope_breaks(strict_numpy):
    """Phong's interpolated normal is continuous across an edge and only its derivative
    kinks there; Gouraud's intensity itself kinks. Measured on a fine sphere (48
    segments, 192 px), on 12 lines through and around the highlight, at every edge
    crossing more than 3 px inside the silhouette: Phong's largest exact slope break is
    0.81 levels per pixel (median 0.0013), Gouraud's 8.5 (median 0.12). Bound: 1.0 level
    per pixel. (Within 3 px of the silhouette, foreshortening makes any smooth shading's
    screen-space slope grow like 1/sqrt(1 - x^2), and the kinks with it.)
    """
    w = 192
    s = make_scene(
        mesh={"source": "sphere", "resolution": 48},
        lights=[{"kind": "point", "position": [2.0, 2.0, 4.0]}],
        render={"shading": "phong", "size": [w, w]},
    )
    r = Renderer(s)
    phong, gouraud = [], []
    for row in range(58, 134, 6):
        pr = sample_line(r, *scanline((w, w), row), overlays=["gouraud"])
        cov = np.flatnonzero(pr.covered)
        lo, hi = pr.distance[cov[0]] + 3, pr.distance[cov[-1]] - 3
        e = pr.edges
        keep = (e.kind == "edge") & (e.distance > lo) & (e.distance < hi)
        phong += list(np.abs(pr.curves[Shading.PHONG].edge_slope_break[keep]))
        gouraud += list(np.abs(pr.curves[Shading.GOURAUD].edge_slope_break[keep]))
    assert len(phong) > 300
    assert max(phong) <= 1.0
    assert np.median(phong) <= 0.01
    assert max(gouraud) >= 5 * max(phong)  # the contrast the lesson is about
    assert np.median(gouraud) >= 10 * np.median(phong)


def test_flat_overlay_steps_at_edges_and_has_no_slopes():
    s = cylinder_scene()
    r = Renderer(s)
    w, h = s.render.size
    pr = sample_line(r, *scanline((w, h), h // 2), overlays=["flat"])
    f = pr.curves[Shading.FLAT]
    cov, ks, which = interior(pr)
    np.testing.assert_array_equal(f.derivative[cov[0] + 1 : ks[0] - 1], 0.0)
    for j, k in zip(which, ks, strict=True):
        # the exact jump is the step between the two triangles' colours
        assert f.edge_value_jump[j] == pytest.approx(
            f.exact_luminance[k] - f.exact_luminance[k - 1], abs=1e-9
        )
        assert f.edge_slope_break[j] == pytest.approx(0.0, abs=1e-9)


def test_samples_read_the_image_and_gbuffer_at_pixel_centres():
    s = make_scene(mesh={"source": "torus"}, render={"size": [80, 60], "shading": "phong"})
    r = Renderer(s)
    img = r.render()
    p0, p1 = scanline((80, 60), 30)
    pr = sample_line(r, p0, p1)
    assert pr.n == 80 and pr.step == pytest.approx(1.0)
    np.testing.assert_array_equal(pr.col, np.arange(80))
    np.testing.assert_array_equal(pr.x, np.arange(80) + 0.5)
    np.testing.assert_array_equal(pr.distance, np.arange(80.0))
    np.testing.assert_array_equal(pr.current.rgb, img[30])
    np.testing.assert_allclose(pr.luminance, luminance(img[30]))
    gb = r.frame.raster.gbuffer
    np.testing.assert_array_equal(pr.triangle, gb.tri[30])
    np.testing.assert_array_equal(pr.covered, gb.tri[30] >= 0)
    src = r.frame.raster.clipped.source
    np.testing.assert_array_equal(pr.source[pr.covered], src[gb.tri[30][pr.covered]])
    assert np.all(pr.source[~pr.covered] == -1)
    assert np.abs(pr.current.exact_rgb - pr.current.rgb).max() <= 1.0
    assert not pr.distance.flags.writeable and not pr.current.rgb.flags.writeable


def test_diagonal_lines_fractions_and_clipping():
    s = make_scene(render={"size": [100, 50]})
    r = Renderer(s)
    # a diagonal: one sample per column (the major axis), each in the pixel containing it
    pr = sample_line(r, (0.5, 0.5), (99.5, 49.5))
    assert pr.n == 100
    np.testing.assert_array_equal(pr.col, np.arange(100))
    np.testing.assert_array_equal(pr.row, np.floor(pr.y).astype(int))
    assert pr.step == pytest.approx(np.hypot(99, 49) / 99)
    # fractions are of the width and height (the view.profile convention)
    pf = sample_line(r, (0.0, 0.5), (1.0, 0.5), fractions=True)
    assert pf.p0 == (0.0, 25.0) and pf.p1 == (100.0, 25.0)
    # a line dragged past the frame is cut to it; distances still count from p0
    pc = sample_line(r, (-50.0, 25.5), (150.0, 25.5))
    assert pc.start == (0.0, 25.5) and pc.end == (100.0, 25.5)
    assert pc.distance[0] == pytest.approx(50.0)
    assert pc.col.min() == 0 and pc.col.max() == 99
    # entirely outside: no samples; a point: one
    assert sample_line(r, (-5, -5), (-1, -9)).n == 0
    assert sample_line(r, (10.2, 10.7), (10.2, 10.7)).n == 1
    with pytest.raises(ValueError, match="n = 0"):
        sample_line(r, (0, 0), (10, 10), n=0)


def test_overlays_come_from_one_gbuffer_and_leave_the_frame_alone():
    s = make_scene(render={"size": [64, 48], "shading": "gouraud"})
    r = Renderer(s)
    img = r.render().copy()
    frame, stats = r.frame, dict(r.stats)
    pr = sample_line(r, (0, 24), (64, 24), overlays=["flat", "phong", "gouraud"])
    assert set(pr.curves) == {Shading.FLAT, Shading.GOURAUD, Shading.PHONG}
    assert pr.shading is Shading.GOURAUD
    assert set(pr.overlays) == {Shading.FLAT, Shading.PHONG}
    # the overlays are snapshots (Renderer.shade_as): the frame and the stats are untouched
    assert r.frame is frame and r.stats == stats and r.stats["shading"] == "gouraud"
    np.testing.assert_array_equal(r.frame.image, img)
    assert r.frame.vertex_colors is not None
    # each overlay is that model's own image along the line
    for m in (Shading.FLAT, Shading.PHONG):
        np.testing.assert_array_equal(pr.curves[m].rgb, r.render(m)[pr.row, pr.col])
    # a viewport showing another model (triptych): its curve is current; the frame stays
    shown = r.frame
    pp = sample_line(r, (0, 24), (64, 24), shading="flat", overlays=["phong"])
    assert pp.shading is Shading.FLAT and r.frame is shown  # nothing re-rendered


def test_curves_give_channels_and_perceived_with_the_chosen_model():
    s = make_scene(render={"size": [64, 48]})
    r = Renderer(s)
    model = LateralInhibition(centre=0.5, surround=3.0, strength=0.3)
    pr = sample_line(r, (0, 24), (64, 24), model=model)
    c = pr.current
    np.testing.assert_array_equal(c.values("g"), c.rgb[:, 1])
    np.testing.assert_array_equal(c.values("luminance", exact=True), c.exact_luminance)
    np.testing.assert_allclose(pr.perceived, model(pr.luminance, spacing=pr.step))
    with pytest.raises(ValueError, match="channel"):
        c.values("alpha")


def test_profile_from_the_scene_and_csv(tmp_path):
    s = make_scene(render={"size": [64, 48]}, view={"profile": [0.1, 0.5, 0.9, 0.5]})
    r = Renderer(s)
    pr = profile_from_config(r, overlays=["flat"])
    assert pr.p0 == pytest.approx((6.4, 24.0)) and pr.p1 == pytest.approx((57.6, 24.0))
    path = write_profile_csv(tmp_path / "profile.csv", pr)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# profile from (6.4, 24)")
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert len(rows) == pr.n
    cols = profile_columns(pr)
    assert list(rows[0]) == list(cols)
    assert list(cols)[11].startswith("phong_")  # the current model comes first
    for i in (0, pr.n // 2, pr.n - 1):
        assert float(rows[i]["phong_luminance"]) == pytest.approx(pr.luminance[i], rel=1e-5)
        assert float(rows[i]["flat_r"]) == pr.curves[Shading.FLAT].rgb[i, 0]
    marked = [i for i, row in enumerate(rows) if row["edge_distance"]]
    assert marked == pr.edges.index.tolist()
    assert {rows[i]["edge_kind"] for i in marked} <= {"edge", "silhouette", "clip"}
    assert profile_from_config(Renderer(make_scene())) is None
    assert not list(tmp_path.glob(".export-*"))


# ------------------------------------------------- the line tool's geometry
def test_snap_45_turns_the_end_onto_the_nearest_eighth_and_keeps_the_length():
    # 10 degrees off horizontal: horizontal; 40 degrees: the diagonal (y down)
    x, y = snap_45(1.0, 2.0, 1.0 + 5.0 * np.cos(np.radians(10)), 2.0 + 5.0 * np.sin(np.radians(10)))
    assert (x, y) == pytest.approx((6.0, 2.0))
    x, y = snap_45(0.0, 0.0, 3.0 * np.cos(np.radians(40)), 3.0 * np.sin(np.radians(40)))
    assert (x, y) == pytest.approx((3.0 / np.sqrt(2.0), 3.0 / np.sqrt(2.0)))
    x, y = snap_45(0.0, 0.0, -0.1, -4.0)  # nearly straight up: straight up
    assert (x, y) == pytest.approx((0.0, -np.hypot(0.1, 4.0)))
    assert snap_45(2.0, 3.0, 2.0, 3.0) == pytest.approx((2.0, 3.0))  # no line: no turn


def test_distance_to_segment_is_to_the_nearest_point_on_it():
    assert distance_to_segment(5.0, 3.0, 0.0, 0.0, 10.0, 0.0) == pytest.approx(3.0)  # the side
    assert distance_to_segment(13.0, 4.0, 0.0, 0.0, 10.0, 0.0) == pytest.approx(5.0)  # past b
    assert distance_to_segment(-3.0, -4.0, 0.0, 0.0, 10.0, 0.0) == pytest.approx(5.0)  # before a
    assert distance_to_segment(4.0, 5.0, 1.0, 1.0, 1.0, 1.0) == pytest.approx(5.0)  # a point
