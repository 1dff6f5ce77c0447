"""Light handles never cover the object: lesson 02, the default scene, the triptych.

A handle is painted, on its own, into a transparent image of the frame's
size with the viewport's scale (so it has the size it has on screen);
every pixel it touches must lie outside the G-buffer's coverage.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtGui import QImage, QPainter

from tests.qt.helpers import settle
from viewer.analysis import handle_layout as layout
from viewer.scene import load_scene

LESSON_02 = Path(__file__).parents[2] / "assets" / "scenes" / "02_gouraud_misses_highlight.toml"


def handle_pixels(w, vp) -> np.ndarray:
    """(H, W) bool: the image pixels the light handles paint over ``vp``'s image."""
    wi, hi = vp.image_size()
    img = QImage(wi, hi, QImage.Format_RGBA8888)
    img.fill(0)
    p = QPainter(img)
    p.setRenderHint(QPainter.Antialiasing, True)
    w.view_context.handles.draw(p, vp)
    p.end()
    buf = np.frombuffer(img.constBits(), dtype=np.uint8, count=img.bytesPerLine() * hi)
    return buf.reshape(hi, img.bytesPerLine())[:, : 4 * wi].reshape(hi, wi, 4)[..., 3] > 0


def coverage(w) -> np.ndarray:
    return np.asarray(w.controller.renderer.frame.raster.gbuffer.mask)


def lesson_02(resolution: int | None = None) -> dict:
    data = load_scene(LESSON_02).to_dict()
    if resolution is not None:
        data["mesh"]["resolution"] = resolution
    return data


def at_size(w, width, height):
    """Show the software view alone, drawn 1:1 at width x height."""
    w.set_view_mode("software")
    vp = w.page.primary()
    vp.setFixedSize(width, height)
    settle(w)
    assert tuple(w.controller.scene.config.render.size) == (width, height)
    assert vp.image_size() == (width, height)
    return vp


@pytest.mark.parametrize("size", [(480, 360), (1600, 1000)])
@pytest.mark.parametrize("scene", ["lesson 02", "lesson 02 at 28", "default"])
def test_no_handle_pixel_lies_on_the_object(make_window, scene, size):
    data = {"lesson 02": lesson_02(), "lesson 02 at 28": lesson_02(28), "default": None}[scene]
    w = make_window(data) if data else make_window({})
    vp = at_size(w, *size)
    drawn = handle_pixels(w, vp)
    cov = coverage(w)
    assert drawn.sum() > 200  # a handle of 11 px radius, its number, its arrow
    assert cov.sum() > 0.1 * cov.size  # the object is there
    assert not np.any(drawn & cov)
    (h,) = w.view_context.handles.handles()
    assert not h.crowded


def test_no_handle_covers_the_triptych(make_window):
    w = make_window(lesson_02(28))
    assert w.mode == "triptych"
    cov = coverage(w)
    for vp in w.page.viewports():
        assert vp.image_size() == cov.shape[::-1]
        drawn = handle_pixels(w, vp)
        assert drawn.sum() > 50 and not np.any(drawn & cov)


def test_the_phong_highlight_of_lesson_02_is_in_plain_view(make_window):
    # the issue: the "1" badge sat on the highlight and hid it at resolution 24-32
    w = make_window(lesson_02(28))
    phong = w.page.viewports()[2]
    img = phong.image_array().astype(int)
    peak = np.unravel_index(np.argmax(img.sum(axis=-1)), img.shape[:2])
    drawn = handle_pixels(w, phong)
    rows, cols = np.nonzero(drawn)
    nearest = np.min(np.hypot(rows - peak[0], cols - peak[1]))
    assert nearest > 20  # pixels from the brightest pixel to the nearest handle pixel


def test_a_light_from_the_side_has_a_longer_arrow_than_one_from_the_eye(make_window):
    w = make_window({"lights": [{"position": [0.0, 0.0, 1.0]}, {"position": [1.0, 0.0, 0.0]}]})
    at_size(w, 800, 600)  # room beside the object for the whole arrow
    front, side = w.view_context.handles.handles()
    cov = coverage(w)
    for h in (front, side):
        assert not cov[int(h.y), int(h.x)]
    length = [math.hypot(h.x - h.ax, h.y - h.ay) for h in (front, side)]
    assert length[1] - length[0] == pytest.approx(layout.REACH_PX, abs=1.0)
    assert side.x > front.x  # the light from +x (the right) sits right of the object
    assert abs(side.y - side.ay) < 1.0  # ... level with its centre


def test_a_light_behind_the_object_is_hollow(make_window):
    w = make_window({"lights": [{"position": [0.3, 0.4, -1.0]}]})
    (h,) = w.view_context.handles.handles()
    assert not h.front
    assert not coverage(w)[int(h.y), int(h.x)]
