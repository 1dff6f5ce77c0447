"""Bugs the GUI monkey test (tests/qt/test_monkey.py) found, one regression test each."""

from __future__ import annotations

from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QWheelEvent
from PySide6.QtWidgets import QApplication

from tests.qt.helpers import drag, settle
from viewer.qt.panels import LightsPanel

TWO_LIGHTS = {
    "mesh": {"source": "sphere", "resolution": 12},
    "lights": [{"position": [1.0, 1.0, 1.0]}, {"kind": "point", "position": [-2.0, 1.0, 2.0]}],
}


def test_a_scene_with_fewer_lights_clamps_the_selected_light(make_window, tmp_path, errors):
    """Light 2 selected, then a preset with one light: Ctrl+drag indexed past the light list."""
    w = make_window(TWO_LIGHTS)
    w.controller.select_light(1)
    one = tmp_path / "one_light.toml"
    one.write_text('[mesh]\nsource = "cylinder"\n[[lights]]\nposition = [0.0, 1.0, 1.0]\n')
    assert w.open_path(one)
    settle(w)
    assert w.controller.selected_light == 0
    assert w.panel(LightsPanel).list.currentRow() == 0
    vp = w.page.viewports()[0]
    c = vp.rect().center()
    drag(vp, c, c + QPoint(30, -20), modifiers=Qt.ControlModifier)  # raised IndexError
    pos = QPointF(c)
    wheel = QWheelEvent(pos, vp.mapToGlobal(pos), QPoint(), QPoint(0, 120), Qt.NoButton,
                        Qt.ControlModifier, Qt.NoScrollPhase, False)  # fmt: skip
    QApplication.sendEvent(vp, wheel)
    settle(w)
    assert not errors


def test_overlays_of_a_frame_with_nothing_in_view(make_window, errors, qtbot):
    """Every triangle culled (the camera looks away): the edge overlay indexed an empty array."""
    import sys

    seen = []
    w = make_window({"mesh": {"source": "torus", "resolution": 12}})
    w.controller.set_display(wireframe=True, silhouette=True)
    settle(w)
    hook = sys.excepthook
    sys.excepthook = lambda *exc: seen.append(exc)  # a paint event's exception lands here
    try:
        w.controller.apply(
            {"camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 9.0]}}
        )
        settle(w)
        for vp in w.page.viewports():
            vp.repaint()
        settle(w)
    finally:
        sys.excepthook = hook
    assert not seen, seen
    assert not errors
    assert not w.page.viewports()[0].image_array().any()  # black: nothing in view


def test_a_profile_across_a_frame_with_nothing_in_view():
    """The Profile dock samples every frame: with nothing in view it indexed an empty array."""
    from viewer.analysis.profile import sample_line
    from viewer.render.pipeline import Renderer
    from viewer.scene import Scene

    scene = Scene({
        "mesh": {"source": "torus", "resolution": 12},
        "render": {"size": [40, 30]},
        "camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 9.0]},  # looking away
    })  # fmt: skip
    profile = sample_line(Renderer(scene), (0, 15), (39, 15), overlays=("flat", "gouraud"))
    assert len(profile.curves) == 3
