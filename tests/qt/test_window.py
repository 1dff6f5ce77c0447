"""The window: both panels painted, view modes, rendering on demand, shortcuts, help."""

import time

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from tests.qt.helpers import background_fraction, settle, software
from viewer.qt.panels import ShadingPanel
from viewer.qt.view_modes import VIEW_MODES
from viewer.qt.viewport import qimage_to_array


def painted(vp) -> np.ndarray:
    """What the widget put on screen (its own paintEvent, grabbed)."""
    return qimage_to_array(vp.grab().toImage().convertToFormat(QImage.Format_RGB888))


def test_both_panels_are_painted_with_the_object(make_window):
    w = make_window()
    assert w.mode == "side-by-side"
    sw_vp, ref_vp = w.page.viewports()
    for vp in (sw_vp, ref_vp):
        img = vp.image_array()
        # both render at the primary viewport's size (the reference is scaled to fit its panel)
        assert img is not None and img.shape[:2] == sw_vp.render_size()[::-1]
        # the sphere covers a good part of each image, and the widget shows it
        assert 0.2 < 1.0 - background_fraction(img) < 0.95
        shown = painted(vp)
        assert np.count_nonzero(np.any(shown > 40, axis=-1)) > 0.1 * shown[..., 0].size
    # one camera, one size: the two renderers agree except for a few rounding levels
    diff = np.abs(sw_vp.image_array().astype(int) - ref_vp.image_array().astype(int))
    assert np.mean(diff.max(axis=-1) <= 1) > 0.99
    assert w.controller.scene.config.render.size == sw_vp.render_size()


def test_panel_labels_name_the_model(make_window):
    w = make_window({"render": {"shading": "gouraud", "perspective_correct": False}})
    sw_vp, ref_vp = w.page.viewports()
    assert sw_vp.label == "Software · Gouraud · screen-space"
    assert ref_vp.label == "Reference · true Gouraud"
    assert "vertex colours" in ref_vp.caption


@pytest.mark.parametrize("mode", list(VIEW_MODES))
def test_every_view_mode_renders(make_window, mode):
    w = make_window(mode=mode)
    assert w.mode == mode
    for vp in w.page.viewports():
        img = vp.image_array()
        assert img is not None, vp.label
        assert background_fraction(img, (0, 0, 0)) < 0.95
    if mode == "triptych":
        flat, gouraud, phong = (vp.image_array() for vp in w.page.viewports())
        assert not np.array_equal(flat, gouraud) and not np.array_equal(gouraud, phong)
        # flat shading gives few distinct colours, Phong many
        assert len(np.unique(flat.reshape(-1, 3), axis=0)) < len(
            np.unique(phong.reshape(-1, 3), axis=0)
        )
    if mode == "diff":
        cmp = w.page.comparison
        assert cmp is not None and cmp.inside.max <= 2
        assert "RMSE" in w.page.figures.text()


def test_nothing_renders_while_idle(make_window):
    from viewer.reference import reference_renderer

    w = make_window()
    rr = reference_renderer(w.controller.scene)
    frames, deferred, renders = w.scheduler.frames, w.scheduler.deferred_runs, rr.stats["renders"]
    t = time.perf_counter()
    while time.perf_counter() - t < 0.4:
        QApplication.processEvents()
    assert (w.scheduler.frames, w.scheduler.deferred_runs) == (frames, deferred)
    assert rr.stats["renders"] == renders
    assert w.status.fps.text() == "idle" or "fps" in w.status.fps.text()


def test_a_burst_of_slider_events_renders_once(make_window):
    w = make_window()
    frames = w.scheduler.frames
    ka = w.panel(ShadingPanel).sliders["ambient"]
    for v in np.linspace(0.1, 0.6, 25):  # 25 events before the event loop runs
        ka.slider.setValue(ka.position_of(v))
    settle(w)
    assert w.scheduler.frames == frames + 1
    assert w.controller.scene.config.material.ambient == pytest.approx(0.6, abs=1e-3)
    assert w.controller.renderer.stats["stages_run"] == ["shade"]


def test_the_reference_renders_only_when_its_inputs_change(make_window):
    from viewer.reference import reference_renderer

    w = make_window()
    rr = reference_renderer(w.controller.scene)
    n = rr.stats["renders"]
    w.controller.set_display(wireframe=True, silhouette=True)  # an overlay: a repaint only
    settle(w)
    assert rr.stats["renders"] == n
    w.controller.apply({"material": {"shininess": 8.0}})
    settle(w)
    assert rr.stats["renders"] == n + 1
    w.set_view_mode("software")  # not shown: not rendered
    w.controller.apply({"material": {"shininess": 16.0}})
    settle(w)
    assert rr.stats["renders"] == n + 1


def test_reference_model_choice_follows_the_combo(make_window):
    w = make_window()
    combo = w.panel(ShadingPanel).reference
    combo.setCurrentIndex(combo.findData("vtk-gouraud"))
    combo.activated.emit(combo.currentIndex())
    settle(w)
    assert w.controller.display.reference_model == "vtk-gouraud"
    assert w.page.viewports()[1].label == "Reference · VTK 'Gouraud'"


def test_keyboard_shortcuts(make_window, qtbot):
    w = make_window()
    vp = w.page.viewports()[0]
    vp.setFocus()
    QTest.keyClick(w, Qt.Key_2)
    settle(w)
    assert w.controller.scene.config.render.shading.value == "gouraud"
    QTest.keyClick(w, Qt.Key_1)
    assert w.controller.scene.config.render.shading.value == "flat"
    w.controller.apply({"camera": {"position": [1.0, 2.0, 4.0]}})
    QTest.keyClick(w, Qt.Key_R)
    assert w.controller.scene.config.camera == w.controller.home
    QTest.keyClick(w, Qt.Key_5, Qt.ControlModifier)
    assert w.mode == "triptych"
    settle(w)
    QTest.keyClick(w, Qt.Key_W)
    assert w.controller.display.wireframe
    before = software(w)
    settle(w)
    assert np.array_equal(before, software(w))  # the overlay changes no rendered pixel


def test_wireframe_and_silhouette_are_drawn_from_the_gbuffer(make_window):
    from viewer.analysis.edges import wire_mask

    w = make_window({"mesh": {"source": "torus", "resolution": 16}})
    wire = wire_mask(w.controller.renderer.frame)
    cov = w.controller.renderer.frame.raster.gbuffer.mask
    assert wire[cov].mean() > 0.02  # many edges
    segs = w.overlays.silhouette()  # mesh edges between a front and a back face, as lines
    assert len(segs) >= 10
    # every segment's midpoint lies within 2 px of a change of coverage (the outline)
    edge = np.zeros_like(cov)
    edge[:, 1:] |= cov[:, 1:] != cov[:, :-1]
    edge[1:, :] |= cov[1:, :] != cov[:-1, :]
    rows, cols = np.nonzero(edge)
    mid = 0.5 * (segs[:, :2] + segs[:, 2:])
    gap = np.hypot(mid[:, None, 0] - cols - 0.5, mid[:, None, 1] - rows - 0.5).min(axis=1)
    assert gap.max() < 2.0
    vp = w.page.viewports()[0]
    plain = painted(vp)
    w.controller.set_display(silhouette=True)
    QApplication.processEvents()
    outlined = painted(vp)
    amber = np.all(np.abs(outlined.astype(int) - [255, 176, 59]) <= 2, axis=-1)
    assert amber.sum() > 200 and not np.array_equal(plain, outlined)


def test_help_lists_every_shortcut(make_window):
    from viewer.qt.actions import ACTIONS
    from viewer.qt.dialogs import ShortcutsDialog

    w = make_window()
    dlg = ShortcutsDialog(w)
    keys = {dlg.table.item(r, 0).text() for r in range(dlg.table.rowCount())}
    assert {"1", "2", "3", "R", "F11", "Ctrl+O", "Ctrl+S", "Ctrl+E", "Ctrl+Q"} <= keys
    assert all(a.shortcut in keys for a in ACTIONS if a.shortcut)


def test_presentation_mode_enlarges_the_type(make_window):
    w = make_window()
    size = QApplication.font().pointSizeF()
    w.set_presentation(True)
    assert QApplication.font().pointSizeF() > 1.3 * size
    assert w.actions_["presentation"].isChecked()
    w.set_presentation(False)
    assert QApplication.font().pointSizeF() == pytest.approx(size)
