"""The lecture presets in the app: their view modes, the lesson overlays, the live error.

Uses the shipped presets (``assets/scenes``), opened the ways a teacher
opens them: the Lesson panel, the command line, File > Open.
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage
from PySide6.QtTest import QTest

import viewer
from tests.qt.helpers import settle
from viewer.analysis.lesson_geometry import clip_vertices, halfway
from viewer.analysis.metrics import compare
from viewer.assets import SCENES
from viewer.qt.lesson.panel import LessonPanel
from viewer.qt.viewport import qimage_to_array


def preset(pattern: str):
    (path,) = SCENES.glob(pattern)
    return path


def painted(vp) -> np.ndarray:
    return qimage_to_array(vp.grab().toImage().convertToFormat(QImage.Format_RGB888))


def open_from_lesson_panel(w, path) -> None:
    panel = w.panel(LessonPanel)
    rows = [panel.list.item(i).data(Qt.UserRole) for i in range(panel.list.count())]
    panel.list.setCurrentRow(rows.index(str(path)))
    panel.open_button.click()
    settle(w)


# ------------------------------------------------------------------- modes
def test_preset_01_opens_the_triptych_every_way(make_window, settings_path):
    from viewer.qt.app import make_window as app_window
    from viewer.qt.settings import Settings

    path = preset("01_*.toml")
    w = make_window({"view": {"mode": "software"}})
    open_from_lesson_panel(w, path)
    assert w.mode == "triptych" and len(w.page.viewports()) == 3
    # from another view, the stepper included, File > Open brings the preset's view
    w.set_view_mode("stepper")
    settle(w)
    w.open_path(preset("04_*.toml"))  # side by side
    settle(w)
    assert w.mode == "side-by-side"
    w.set_view_mode("stepper")
    w.open_path(path)
    settle(w)
    assert w.mode == "triptych"
    # the command line: python -m viewer assets/scenes/01_....toml
    cli = app_window(viewer.load_scene(path), str(path), Settings(settings_path))
    try:
        assert cli.mode == "triptych"
    finally:
        cli.scheduler.stop()
        cli.close()
        cli.deleteLater()


@pytest.mark.parametrize("name", ["09_*.toml", "14_*.toml"])
def test_every_preset_mode_is_honoured(make_window, name):
    w = make_window({"view": {"mode": "triptych"}})
    path = preset(name)
    w.open_path(path)
    settle(w)
    assert w.mode == viewer.load_scene(path).config.view.mode.value


# ---------------------------------------------------------------- overlays
def _overlay_on_off(w, name: str) -> tuple[np.ndarray, np.ndarray]:
    box = w.panel(LessonPanel).overlay_boxes[name]
    vp = w.page.viewports()[0]
    assert box.isChecked()  # the preset opens with it on
    on = painted(vp)
    box.setChecked(False)
    settle(w)
    assert name not in w.controller.scene.config.view.overlays
    off = painted(vp)
    box.setChecked(True)
    settle(w)
    assert np.array_equal(painted(vp), on)  # back as it was
    return on, off


def test_halfway_lines_on_the_receding_floor(make_window):
    w = make_window({"view": {"mode": "software"}})
    open_from_lesson_panel(w, preset("09_*.toml"))
    assert w.mode == "side-by-side"
    frame = w.controller.renderer.frame
    size = tuple(w.controller.scene.config.render.size)
    hw = halfway(frame, size)
    assert hw is not None and hw.recedes and hw.depth_far > 3 * hw.depth_near
    # the halfway-z line lies nearer the far vertex (the horizon) than the halfway scanline
    assert hw.far[1] < hw.depth_mid[1] < hw.screen_mid[1] - 20
    # and it is where each interpolation puts the mean of the two vertex colours
    img = w.controller.renderer.frame.image.astype(float)
    ids = [_vertex_at(w, hw.near), _vertex_at(w, hw.far)]
    mean = 255 * frame.vertex_colors[0][ids].mean(axis=0)
    x, y = (int(v) for v in hw.screen_mid)
    assert np.abs(img[y, x] - mean).max() <= 2  # screen space: at the halfway scanline
    on, off = _overlay_on_off(w, "halfway")
    changed = np.any(on != off, axis=-1)
    assert changed.sum() > 500
    # both lines are drawn: pixels change on both rows
    vp = w.page.viewports()[0]
    for mid in (hw.screen_mid, hw.depth_mid):
        row = round(vp.from_image(*mid).y())
        assert changed[row - 1 : row + 2].sum() > 50
    # the reference shares the camera: the lines are drawn over it too
    ref = w.page.viewports()[1]
    assert "lesson" in ref.overlay_names()


def _vertex_at(w, xy) -> int:
    from viewer.render.transform import clip_to_screen

    cfg = w.controller.scene.config
    s = clip_to_screen(w.controller.renderer.frame.view.clip, *cfg.render.size)[:, :2]
    return int(np.argmin(np.linalg.norm(s - xy, axis=1)))


def test_clip_vertices_of_the_near_plane(make_window):
    w = make_window({"view": {"mode": "software"}})
    open_from_lesson_panel(w, preset("14_*.toml"))
    frame = w.controller.renderer.frame
    cv = clip_vertices(frame, tuple(w.controller.scene.config.render.size))
    k0 = frame.view.P.shape[0]
    assert len(cv.screen) > 10 and cv.ids.min() >= k0
    # on the near plane: their view depth is the near distance
    near = w.controller.scene.config.camera.clipping_range[0]
    assert np.allclose(-frame.raster.P[cv.ids, 2], near, rtol=1e-9)
    assert len(cv.segments) >= len(cv.screen) // 2 - 1  # the cut's outline
    on, off = _overlay_on_off(w, "clip-vertices")
    assert np.any(on != off, axis=-1).sum() > 300


# -------------------------------------------------------------- live error
def test_live_error_for_preset_02_falls_as_the_resolution_rises(make_window):
    w = make_window({"view": {"mode": "software"}})
    open_from_lesson_panel(w, preset("02_*.toml"))
    assert w.mode == "triptych"
    live = w.live_error
    figures = live.flush()
    assert set(figures) == {"flat", "gouraud", "phong"}
    # the figure is compare's interior RMSE (analysis.metrics), not a second formula
    ideal, ideal_mask = live.ideal()
    mask = w.controller.renderer.frame.raster.gbuffer.mask
    for model, img in w.page.images().items():
        if model.startswith("software-"):
            inside = compare(img, ideal, mask_a=mask, mask_b=ideal_mask).inside
            assert figures[model.split("-", 1)[1]] == pytest.approx(inside.rmse, rel=1e-12)
    text = w.panel(LessonPanel).error.text()
    assert w.panel(LessonPanel).error.isVisibleTo(w) and "Gouraud" in text
    assert live.label.isVisibleTo(w) and "Gouraud" in live.label.text()
    errors = [figures["gouraud"]]
    for res in (16, 32):
        w.controller.apply({"mesh": {"resolution": res}})
        settle(w)
        errors.append(live.flush()["gouraud"])
    assert errors[0] > errors[1] > errors[2] and errors[2] < errors[0] / 2
    assert f"{errors[-1]:.1f}" in w.panel(LessonPanel).error.text()


def test_live_error_waits_for_the_helper_compiling_its_kernel(make_window, qtbot, monkeypatch):
    """On a first start the app's helper compiles the ray cast after the first frame: the
    live error waits for it (figures grey) instead of freezing the window to compile it."""
    from viewer.render import warmup

    w = make_window({"mesh": {"source": "sphere", "resolution": 12}, "view": {"mode": "software"}})
    live = w.live_error
    qtbot.waitUntil(lambda: live.runs >= 1, timeout=20000)
    runs = live.runs

    class Helper:
        running = True

    w.background_compile = Helper()
    monkeypatch.setattr(warmup, "ideal_surface_cached", lambda: False)
    w.controller.apply({"mesh": {"resolution": 20}})
    settle(w)
    QTest.qWait(800)
    assert live.runs == runs and live.stale  # waiting for the helper
    monkeypatch.setattr(warmup, "ideal_surface_cached", lambda: True)  # it has compiled it
    qtbot.waitUntil(lambda: live.runs == runs + 1 and not live.stale, timeout=20000)
    Helper.running = False  # and a helper that ended without it is not waited for either
    monkeypatch.setattr(warmup, "ideal_surface_cached", lambda: False)
    w.controller.apply({"mesh": {"resolution": 24}})
    qtbot.waitUntil(lambda: live.runs == runs + 2, timeout=20000)


def test_live_error_waits_for_the_drag_to_end(make_window, qtbot):
    w = make_window({"mesh": {"source": "sphere", "resolution": 12}, "view": {"mode": "software"}})
    live = w.live_error
    # waits are conditions with a generous timeout, never fixed sleeps: a loaded
    # machine makes the ray cast slower, not the behaviour different
    qtbot.waitUntil(lambda: "gouraud" in live.figures or "phong" in live.figures, timeout=20000)
    runs = live.runs
    w.scheduler.begin_interaction()  # a slider held down
    w.controller.apply({"mesh": {"resolution": 20}})
    settle(w)
    QTest.qWait(400)
    assert live.runs == runs and live.stale  # not while the hand is on the control
    w.scheduler.end_interaction()
    qtbot.waitUntil(lambda: live.runs == runs + 1 and not live.stale, timeout=20000)
    # a mesh without an ideal surface shows no figure
    w.controller.open_source("teapot")
    settle(w)
    qtbot.waitUntil(lambda: live.figures == {}, timeout=20000)
    assert not live.label.isVisibleTo(w)


def test_live_error_of_a_texture_is_against_the_exactly_textured_floor(make_window):
    """Lesson 19: the affine checkerboard is far from the exact one, the corrected one is not;
    a bump map has no ideal surface, so no figure."""
    w = make_window({"view": {"mode": "software"}})
    open_from_lesson_panel(w, preset("19_*.toml"))
    live = w.live_error
    affine = live.flush()["phong"]
    w.controller.apply({"render": {"perspective_correct": True}})
    settle(w)
    correct = live.flush()["phong"]
    assert affine > 60 and correct < 2, (affine, correct)
    w.controller.apply({"material": {"bump": "bumps"}})
    settle(w)
    assert not live.supported() and live.flush() == {} and not live.label.isVisibleTo(w)
