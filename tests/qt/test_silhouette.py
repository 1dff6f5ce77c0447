"""The silhouette overlay (E): mesh edges between a front and a back face, drawn as lines.

On a sphere seen from +z every drawn segment lies near the outline
circle, and the overlay's pixels make lines (about as many as the
outline is long, times the pen's width), never a filled region; the old
pixel-based outline filled the pole caps' triangles of lesson 11.
"""

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtGui import QImage, QPainter

from tests.qt.helpers import settle
from viewer.scene import load_scene

LESSON_11 = Path(__file__).parents[2] / "assets" / "scenes" / "11_silhouette.toml"


def painted(w, vp, draw) -> np.ndarray:
    """(H, W) uint8 alpha of what ``draw(painter, vp)`` paints over ``vp``'s image."""
    wi, hi = vp.image_size()
    img = QImage(wi, hi, QImage.Format_RGBA8888)
    img.fill(0)
    p = QPainter(img)
    p.setRenderHint(QPainter.Antialiasing, True)
    draw(p, vp)
    p.end()
    buf = np.frombuffer(img.constBits(), dtype=np.uint8, count=img.bytesPerLine() * hi)
    return buf.reshape(hi, img.bytesPerLine())[:, : 4 * wi].reshape(hi, wi, 4)[..., 3].copy()


def solid_interior(mask: np.ndarray, k: int = 2) -> int:
    """How many pixels of ``mask`` have their whole (2k+1)^2 neighbourhood in it."""
    h, w = mask.shape
    inner = np.ones((h - 2 * k, w - 2 * k), dtype=bool)
    for dr in range(2 * k + 1):
        for dc in range(2 * k + 1):
            inner &= mask[dr : dr + h - 2 * k, dc : dc + w - 2 * k]
    return int(inner.sum())


def lesson_11(resolution=None, **extra) -> dict:
    data = load_scene(LESSON_11).to_dict()
    if resolution is not None:
        data["mesh"]["resolution"] = resolution
    data.update(extra)
    return data


@pytest.mark.parametrize("resolution", [10, 24, 64])
def test_a_sphere_from_z_has_its_silhouette_on_the_outline(make_window, resolution):
    w = make_window(lesson_11(resolution), mode="software")
    assert w.controller.display.silhouette
    vp = w.page.primary()
    cov = np.asarray(w.controller.renderer.frame.raster.gbuffer.mask)
    rows, cols = np.nonzero(cov)
    cy, cx = (rows.min() + rows.max() + 1) / 2.0, (cols.min() + cols.max() + 1) / 2.0
    radius = np.hypot(rows + 0.5 - cy, cols + 0.5 - cx).max()  # the outline's, in pixels
    segs = w.overlays.silhouette()
    assert len(segs)
    ends = segs.reshape(-1, 2)
    mids = 0.5 * (segs[:, :2] + segs[:, 2:])
    # the outline polygon's corners lie on the sphere: between cos(pi / n) of the outline
    # radius (a corner off the limb, the chords' sag) and the outline itself; seen from
    # 5 radii the edges that form it lie up to 1.5% of the radius further in (their
    # rings are not all at the limb), a margin that grows with the viewport
    inner = radius * (np.cos(np.pi / resolution) - 0.015) - 1.0
    for pts in (ends, mids):
        r = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
        assert r.min() > inner and r.max() < radius + 1.5
    # drawn as lines: the whole outline, and no more pixels than a 2 px line of its length
    alpha = painted(w, vp, w.overlays.draw_edges)
    length = float(np.hypot(*(segs[:, 2:] - segs[:, :2]).T).sum())
    assert length == pytest.approx(2 * np.pi * radius, rel=0.08)
    assert (alpha > 0).sum() < 4.0 * length  # a line 2 px wide with its anti-aliased fringe
    assert solid_interior(alpha >= 128) == 0  # nowhere a filled region


def test_lesson_11_draws_no_filled_triangles_at_the_poles(make_window):
    # the pole caps sit on the outline seen from +z, and seen from above the pole too
    for camera in ({}, {"camera": {"position": [0.0, 4.0, 3.0]}}):
        w = make_window(lesson_11(**camera), mode="software")
        alpha = painted(w, w.page.primary(), w.overlays.draw_edges)
        assert (alpha > 0).sum() > 500 and solid_interior(alpha >= 128) == 0


def test_the_inner_rim_of_a_torus_is_a_silhouette_too(make_window):
    w = make_window({"mesh": {"source": "torus", "resolution": 24}, "view": {"mode": "software"}})
    w.controller.set_display(silhouette=True)
    settle(w)
    segs = w.overlays.silhouette()
    cov = np.asarray(w.controller.renderer.frame.raster.gbuffer.mask)
    mids = 0.5 * (segs[:, :2] + segs[:, 2:])
    # seen from the front the hole is background: its rim is drawn round it
    h, wd = cov.shape
    r = np.hypot(mids[:, 0] - wd / 2, mids[:, 1] - h / 2)
    outer = r.max()
    assert np.any(r < 0.6 * outer)  # pieces round the hole, well inside the outer outline
    assert solid_interior(painted(w, w.page.primary(), w.overlays.draw_edges) >= 128) == 0
