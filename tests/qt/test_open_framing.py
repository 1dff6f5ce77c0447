"""Every way the app opens a mesh file frames it, and R goes back to that framing.

The mesh is a UV-seamed sphere of radius 50 centred at (100, 0, 0): from
the default camera at (0, 0, 5) it is off screen. Each path (File > Open,
drag and drop, a recent file, the command line over the last session's
scene, a large mesh decimated or opened as it is) must leave the camera
looking at (100, 0, 0) from the framing distance, with the sphere centred
in the software image; R (reset camera) after an orbit must come back to
it, also after a restart that reopens the scene as it was left.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QFileDialog

import viewer.qt.large_mesh as lm
from tests.qt.helpers import drop_file, settle, software
from tests.scene.test_framing import CENTRE, RADIUS, far_sphere
from viewer.qt.app import open_argument
from viewer.qt.settings import Settings
from viewer.scene.camera import FILL
from viewer.scene.navigation import orbit

DISTANCE = RADIUS / math.sin(math.radians(15.0)) / FILL  # the default 30-degree view angle


@pytest.fixture
def far(tmp_path):
    return far_sphere(tmp_path / "far.obj")


def assert_framed(w, centre=CENTRE, distance=DISTANCE):
    cam = w.controller.scene.config.camera
    np.testing.assert_allclose(cam.focal_point, centre, atol=1e-6 * distance)
    np.testing.assert_allclose(np.subtract(cam.position, centre), [0, 0, distance], rtol=1e-6)
    settle(w)
    lit = software(w).sum(axis=2) > 0
    h, wd = lit.shape
    rows, cols = np.flatnonzero(lit.any(axis=1)), np.flatnonzero(lit.any(axis=0))
    assert rows.size and cols.size, "nothing of the mesh on screen"
    assert abs((rows[0] + rows[-1] + 1) / 2 - h / 2) <= 2
    assert abs((cols[0] + cols[-1] + 1) / 2 - wd / 2) <= 2
    assert 0.7 * h <= rows[-1] - rows[0] + 1 <= 0.8 * h  # 0.79 of the height for a sphere


def test_file_open_frames_the_mesh(make_window, far, monkeypatch):
    w = make_window()
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (str(far), ""))
    w.open_dialog()
    assert w.controller.scene.config.mesh.source == str(far.resolve())
    assert_framed(w)


def test_dropping_a_mesh_file_frames_it(make_window, far):
    w = make_window()
    drop_file(w, far)
    assert_framed(w)


def test_a_recent_file_is_framed_again(make_window, far):
    w = make_window()
    assert w.open_path(far)
    assert w.controller.open_source("torus")
    assert w.controller.scene.config.mesh.source == "torus"
    (action,) = [a for a in w.recent_menu.actions() if a.toolTip() == str(far.resolve())]
    action.trigger()
    assert_framed(w)


def test_the_command_line_frames_the_mesh_over_the_last_session(make_window, far, settings_path):
    # the last session left a torus, orbited: the app reopens it, then opens the argument
    first = make_window({"mesh": {"source": "torus", "resolution": 12}})
    first.controller.apply(orbit(first.controller.scene.config.camera, 40.0, 20.0))
    first.save_settings()
    first.close()
    w = make_window(settings=Settings(settings_path))
    assert w.restore_last_scene()
    assert w.controller.scene.config.mesh.source == "torus"
    assert open_argument(w, str(far)) is None
    assert_framed(w)


@pytest.mark.parametrize("choice", [lm.Choice.DECIMATE, lm.Choice.AS_IS])
def test_a_large_mesh_is_framed_decimated_or_as_it_is(make_window, far, tmp_path, monkeypatch,
                                                      choice):  # fmt: skip
    w = make_window()
    w.settings.set(lm.THRESHOLD_KEY, 500)  # the 32 x 16 sphere (992 triangles) is "large"
    w.opener.folder = tmp_path / "cache"
    monkeypatch.setattr(lm.LargeMeshDialog, "ask", staticmethod(lambda *a: (choice, 600, 500)))
    assert w.open_path(far)
    source = w.controller.scene.config.mesh.source
    assert (source != str(far.resolve())) == (choice is lm.Choice.DECIMATE)
    assert w.controller.renderer.frame.normal_mesh.triangles.shape[0] <= (
        600 if choice is lm.Choice.DECIMATE else 992
    )
    # the decimated copy has (about) the same bounding sphere: framed within 1 %
    cam = w.controller.scene.config.camera
    np.testing.assert_allclose(cam.focal_point, CENTRE, atol=0.01 * RADIUS)
    np.testing.assert_allclose(cam.position[2] - cam.focal_point[2], DISTANCE, rtol=0.01)
    if choice is lm.Choice.AS_IS:
        assert_framed(w)


def test_r_goes_back_to_the_framed_camera(make_window, far):
    w = make_window()
    assert w.open_path(far)
    framed = w.controller.scene.config.camera
    w.controller.apply(orbit(framed, 50.0, -30.0))
    settle(w)
    assert w.controller.scene.config.camera != framed
    QTest.keyClick(w, Qt.Key_R)
    assert w.controller.scene.config.camera == framed
    assert_framed(w)


def test_after_a_restart_r_still_goes_back_to_the_framed_camera(make_window, far, settings_path):
    first = make_window()
    assert first.open_path(far)
    framed = first.controller.scene.config.camera
    first.controller.apply(orbit(framed, 50.0, -30.0))
    left = first.controller.scene.config.camera
    first.save_settings()
    first.close()
    w = make_window(settings=Settings(settings_path))
    assert w.restore_last_scene()
    assert w.controller.scene.config.camera == left  # reopened as it was left
    QTest.keyClick(w, Qt.Key_R)
    np.testing.assert_allclose(w.controller.scene.config.camera.position, framed.position)
    assert_framed(w)


def test_a_saved_scene_keeps_its_own_camera_and_r_returns_to_it(make_window, far, tmp_path):
    w = make_window()
    assert w.open_path(far)
    w.controller.apply(orbit(w.controller.scene.config.camera, 30.0, 10.0))
    saved = w.controller.scene.config.camera
    assert w.save_scene(tmp_path / "far.toml")
    assert w.open_path(tmp_path / "far.toml")
    assert w.controller.scene.config.camera == saved  # a scene's camera is not reframed
    w.controller.apply(orbit(saved, -60.0, 0.0))
    QTest.keyClick(w, Qt.Key_R)
    assert w.controller.scene.config.camera == saved


def test_leaving_a_mesh_file_for_a_built_in_frames_the_built_in(make_window, far):
    w = make_window()
    assert w.open_path(far)
    assert w.controller.open_source("sphere")
    # the unit sphere at the origin, framed: radius 1
    assert_framed(w, centre=np.zeros(3), distance=1 / math.sin(math.radians(15.0)) / FILL)
    w.controller.apply(orbit(w.controller.scene.config.camera, 30.0, 0.0))
    QTest.keyClick(w, Qt.Key_R)
    assert_framed(w, centre=np.zeros(3), distance=1 / math.sin(math.radians(15.0)) / FILL)
    # between built-ins the camera stays where the user put it
    w.controller.apply(orbit(w.controller.scene.config.camera, 30.0, 0.0))
    kept = w.controller.scene.config.camera
    assert w.controller.open_source("torus")
    assert w.controller.scene.config.camera == kept
