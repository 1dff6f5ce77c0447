"""Mouse gestures: one shared camera, light drags that never re-rasterize."""

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QWheelEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from tests.qt.helpers import drag, point, settle
from viewer.qt.panels import LightsPanel
from viewer.reference import reference_renderer
from viewer.scene import navigation as nav


def images(w):
    return [np.array(vp.image_array()) for vp in w.page.viewports()]


@pytest.mark.parametrize("panel", [0, 1])
def test_orbit_in_either_panel_moves_both(make_window, panel):
    w = make_window()
    cam0 = w.controller.scene.config.camera
    before = images(w)
    vp = w.page.viewports()[panel]
    c = vp.rect().center()
    run = []

    def each():
        if w.scheduler.flush_frame():
            run.append(list(w.controller.renderer.stats["stages_run"]))

    drag(vp, c, c + QPoint(60, 25), each=each)
    settle(w)
    cam = w.controller.scene.config.camera
    assert cam.position != cam0.position and cam.focal_point == cam0.focal_point
    after = images(w)
    assert not np.array_equal(before[0], after[0])
    assert not np.array_equal(before[1], after[1])
    # an orbit re-runs transform, raster and shade, never the normals
    assert run and all(r == ["transform", "raster", "shade"] for r in run)


def test_pan_with_the_right_button_and_with_shift(make_window):
    w = make_window()
    vp = w.page.viewports()[0]
    c = vp.rect().center()
    focal0 = w.controller.scene.config.camera.focal_point
    drag(vp, c, c + QPoint(40, 0), button=Qt.RightButton)
    settle(w)
    focal1 = w.controller.scene.config.camera.focal_point
    assert focal1 != focal0
    drag(vp, c, c + QPoint(0, 40), modifiers=Qt.ShiftModifier)
    settle(w)
    assert w.controller.scene.config.camera.focal_point != focal1
    # the sphere followed the cursor to the right: its centre projects right of the middle
    cfg = w.controller.scene.config
    ((x, y),), _ = nav.project(cfg.camera, cfg.render.size, [[0.0, 0.0, 0.0]])
    assert x > cfg.render.size[0] / 2 + 20 and y > cfg.render.size[1] / 2 + 20


def test_wheel_dollies_and_double_click_resets(make_window):
    w = make_window()
    vp = w.page.viewports()[0]
    cam0 = w.controller.scene.config.camera
    pos = QPointF(vp.rect().center())
    ev = QWheelEvent(pos, vp.mapToGlobal(pos), QPoint(), QPoint(0, 240), Qt.NoButton,
                     Qt.NoModifier, Qt.NoScrollPhase, False)  # fmt: skip
    QApplication.sendEvent(vp, ev)
    settle(w)
    assert nav.distance(w.controller.scene.config.camera) == pytest.approx(
        nav.distance(cam0) / nav.DOLLY_PER_STEP**2
    )
    QTest.mouseDClick(vp, Qt.LeftButton, Qt.NoModifier, vp.rect().center())
    settle(w)
    assert w.controller.scene.config.camera == cam0


def light_drag_checks(w):
    """A callback for drag(): render each frame at once and collect its stats."""
    run = []

    def each():
        if w.scheduler.flush_frame():
            run.append(list(w.controller.renderer.stats["stages_run"]))

    return run, each


def test_ctrl_drag_moves_the_light_and_runs_the_shade_stage_only(make_window):
    w = make_window({"mesh": {"resolution": 142}})  # ~20k triangles
    rr = reference_renderer(w.controller.scene)
    renders, previews, full = rr.stats["renders"], w.scheduler.previews, w.scheduler.deferred_runs
    light0 = w.controller.scene.config.lights[0]
    before = images(w)
    vp = w.page.viewports()[0]
    c = vp.rect().center()
    run, each = light_drag_checks(w)
    drag(vp, c, c + QPoint(-80, 30), steps=8, modifiers=Qt.ControlModifier, each=each)
    # while the mouse moved the reference drew previews only, never a full frame
    assert rr.stats["renders"] - renders == w.scheduler.previews - previews
    assert w.scheduler.deferred_runs == full
    renders = rr.stats["renders"]
    settle(w)
    light = w.controller.scene.config.lights[0]
    assert light.position != light0.position
    assert w.controller.scene.config.camera == w.controller.home  # the camera stayed
    assert len(run) == 8 and all(r == ["shade"] for r in run)
    after = images(w)
    assert not np.array_equal(before[0], after[0]) and not np.array_equal(before[1], after[1])
    assert rr.stats["renders"] == renders + 1  # it caught up once, after the drag


def test_dragging_a_handle_moves_its_light_as_ctrl_drag_does(make_window):
    lights = {"lights": [{"position": [0.6, 0.6, 1.0]}, {"position": [-1.0, 0.0, 1.0]}]}
    w = make_window(lights)
    vp = w.page.viewports()[0]
    handles = {h.index: h for h in w.view_context.handles.handles()}
    h1 = handles[1]
    assert h1.front and not h1.crowded
    assert h1.x < handles[0].x  # the light from the left has its handle on the left
    start = point(vp, h1.x, h1.y)
    end = start + QPoint(40, -30)
    run, each = light_drag_checks(w)
    drag(vp, start, end, each=each)
    settle(w)
    assert w.controller.selected_light == 1
    assert run and all(r == ["shade"] for r in run)
    moved = {h.index: h for h in w.view_context.handles.handles()}
    assert (moved[0].x, moved[0].y) == pytest.approx((handles[0].x, handles[0].y))  # stayed
    assert w.controller.scene.config.lights[0].position == (0.6, 0.6, 1.0)
    # the same path with Ctrl held, light 2 selected, turns light 2 the same way
    w2 = make_window(lights)
    w2.controller.select_light(1)
    vp2 = w2.page.viewports()[0]
    drag(vp2, start, end, modifiers=Qt.ControlModifier)
    settle(w2)
    assert w.controller.scene.config.lights[1].position == pytest.approx(
        w2.controller.scene.config.lights[1].position
    )
    assert w.controller.scene.config.lights[1].position != (-1.0, 0.0, 1.0)
    # the Lights panel follows the selection and the new position
    panel = w.panel(LightsPanel)
    assert panel.list.currentRow() == 1
    assert panel.position.value() == pytest.approx(
        w.controller.scene.config.lights[1].position, abs=1e-3
    )


def test_point_light_moves_in_the_view_plane_and_ctrl_wheel_moves_it_in_depth(make_window):
    w = make_window({"lights": [{"kind": "point", "position": [0.5, 0.5, 3.0]}]})
    vp = w.page.viewports()[0]
    cfg = w.controller.scene.config
    s0, z0 = nav.project(cfg.camera, cfg.render.size, [cfg.lights[0].position])
    c = vp.rect().center()
    run, each = light_drag_checks(w)
    drag(vp, c, c + QPoint(30, 20), modifiers=Qt.ControlModifier, each=each)
    settle(w)
    cfg = w.controller.scene.config
    s1, z1 = nav.project(cfg.camera, cfg.render.size, [cfg.lights[0].position])
    assert s1[0] == pytest.approx(s0[0] + [30, 20], abs=1.0)
    assert z1[0] == pytest.approx(z0[0])
    assert all(r == ["shade"] for r in run)
    pos = QPointF(c)
    ev = QWheelEvent(pos, vp.mapToGlobal(pos), QPoint(), QPoint(0, 120), Qt.NoButton,
                     Qt.ControlModifier, Qt.NoScrollPhase, False)  # fmt: skip
    QApplication.sendEvent(vp, ev)
    settle(w)
    cfg2 = w.controller.scene.config
    _, z2 = nav.project(cfg2.camera, cfg2.render.size, [cfg2.lights[0].position])
    assert z2[0] == pytest.approx(z1[0] + 0.1 * nav.distance(cfg2.camera))
    assert w.controller.renderer.stats["stages_run"] == ["shade"]


def test_a_light_outside_the_view_has_its_handle_in_it_and_can_be_grabbed(make_window):
    w = make_window({"lights": [{"kind": "point", "position": [-9.0, 0.0, 0.0]}]})
    vp = w.page.viewports()[0]
    (h,) = w.view_context.handles.handles()
    w_img, h_img = w.controller.scene.config.render.size
    assert 0 < h.x < 0.5 * w_img and 0 < h.y < h_img and not h.crowded  # on the left, in view
    cfg = w.controller.scene.config
    s0, z0 = nav.project(cfg.camera, cfg.render.size, [cfg.lights[0].position])
    start = point(vp, h.x, h.y)
    drag(vp, start, start + QPoint(30, -20))
    settle(w)
    cfg = w.controller.scene.config
    s1, z1 = nav.project(cfg.camera, cfg.render.size, [cfg.lights[0].position])
    # a point light's handle slides it in the view plane, as Ctrl+drag does
    scale = vp.image_px_per_widget_px()
    assert s1[0] == pytest.approx(s0[0] + scale * np.array([30, -20]), abs=1.0)
    assert z1[0] == pytest.approx(z0[0])
