"""Large meshes: the warning, decimation with progress and Cancel, opening as it is.

The threshold comes from the settings (``mesh/large_triangles``), so these
tests make a few thousand triangles "large" instead of writing millions.
The dialog's answer is scripted by replacing ``LargeMeshDialog.ask``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication, QProgressDialog, QPushButton

import viewer.qt.large_mesh as lm
from tests.qt.helpers import settle, software
from viewer import decimate as dec
from viewer.decimate import save_mesh
from viewer.scene.sources import load_file, sphere

THRESHOLD = 1000


@pytest.fixture
def big_ply(tmp_path):
    """A 1,520-triangle sphere as a binary PLY: "large" under THRESHOLD."""
    return save_mesh(sphere(40), tmp_path / "big.ply")


@pytest.fixture
def window(make_window, tmp_path):
    w = make_window({"mesh": {"source": "torus", "resolution": 12}})
    w.settings.set(lm.THRESHOLD_KEY, THRESHOLD)
    w.opener.folder = tmp_path / "cache"
    return w


@pytest.fixture
def answer(monkeypatch):
    """answer(choice, target) scripts the dialog; returns the list of questions asked."""
    asked = []

    def script(choice, target=500, threshold=THRESHOLD):
        def ask(_parent, name, n, thr, default):
            asked.append({"name": name, "triangles": n, "threshold": thr, "target": default})
            return choice, target, threshold

        monkeypatch.setattr(lm.LargeMeshDialog, "ask", staticmethod(ask))
        return asked

    return script


@pytest.fixture
def progress_labels(monkeypatch):
    """The label of every progress dialog run_with_progress showed."""
    seen = []
    real = lm.run_with_progress

    def spy(parent, label, work, cancellable=False):
        seen.append((label, cancellable))
        return real(parent, label, work, cancellable)

    monkeypatch.setattr(lm, "run_with_progress", spy)
    return seen


def state(w):
    return w.controller.scene.config, software(w), w.controller.path


def test_a_small_mesh_opens_without_a_question(window, answer, tmp_path, big_ply):
    asked = answer(lm.Choice.CANCEL)
    window.settings.set(lm.THRESHOLD_KEY, 10_000)
    assert window.open_path(big_ply)
    assert not asked
    assert window.controller.scene.config.mesh.source == str(big_ply.resolve())


def test_the_default_threshold_is_the_decimate_modules(window, monkeypatch, answer, big_ply):
    window.settings.qs.remove(lm.THRESHOLD_KEY)
    assert window.opener.threshold() == dec.LARGE_MESH_TRIANGLES
    monkeypatch.setattr(dec, "LARGE_MESH_TRIANGLES", 100)  # read at call time
    asked = answer(lm.Choice.AS_IS)
    assert window.open_path(big_ply)
    assert asked and asked[0]["threshold"] == 100


def test_decimate_opens_the_decimated_copy(window, answer, progress_labels, big_ply, errors):
    asked = answer(lm.Choice.DECIMATE, target=600)
    assert window.open_path(big_ply)
    settle(window)
    assert not errors
    n = load_file(big_ply).n_triangles
    # the default target, capped below the mesh's size
    assert asked == [{"name": "big.ply", "triangles": n, "threshold": THRESHOLD, "target": n - 1}]
    src = window.controller.scene.config.mesh.source
    out = window.opener.folder / lm.decimated_name(big_ply, 600)
    assert src == str(out.resolve()) and out.is_file()
    assert 500 <= load_file(out).n_triangles <= 600
    assert progress_labels and progress_labels[-1][1]  # a cancellable progress dialog
    assert window.settings.get(lm.TARGET_KEY, 0, int) == 600  # offered next time
    assert str(big_ply.resolve()) in window.settings.recent_files()  # the original, not the copy
    nm = window.controller.renderer.frame.normal_mesh
    assert nm.triangles.shape[0] <= 600
    assert software(window).any()
    # the same file and target again: the cached copy, no decimation
    progress_labels.clear()
    assert window.open_path(big_ply)
    assert not progress_labels


def test_open_as_it_is_keeps_every_triangle(window, answer, big_ply):
    answer(lm.Choice.AS_IS)
    assert window.open_path(big_ply)
    settle(window)
    assert window.controller.scene.config.mesh.source == str(big_ply.resolve())
    n = window.controller.renderer.frame.normal_mesh.triangles.shape[0]
    assert n == load_file(big_ply).n_triangles
    assert not window.opener.folder.exists()  # nothing decimated, nothing cached


def test_cancel_in_the_question_keeps_the_scene(window, answer, big_ply, errors):
    settle(window)
    before = state(window)
    answer(lm.Choice.CANCEL)
    assert not window.open_path(big_ply)
    settle(window)
    after = state(window)
    assert after[0] == before[0] and after[2] == before[2]
    assert np.array_equal(after[1], before[1]) and not errors


def test_the_threshold_chosen_in_the_dialog_is_kept(window, answer, big_ply):
    answer(lm.Choice.CANCEL, threshold=5000)
    window.open_path(big_ply)
    assert window.opener.threshold() == 5000


def _click_cancel_when(condition):
    """Poll for the progress dialog; click its Cancel button once ``condition(dialog)``."""
    clicked = []

    def poll():
        for top in QApplication.topLevelWidgets():
            if isinstance(top, QProgressDialog) and top.isVisible() and condition(top):
                clicked.append(top.value())  # before the click: Cancel resets it to -1
                top.findChild(QPushButton).click()
                return
        QTimer.singleShot(5, poll)

    QTimer.singleShot(0, poll)
    return clicked


def test_cancel_during_a_real_decimation_leaves_the_scene(window, answer, tmp_path, errors):
    # 157k triangles: VTK takes over a second, reporting progress all along
    path = save_mesh(sphere(400), tmp_path / "bigger.ply")
    settle(window)
    before = state(window)
    answer(lm.Choice.DECIMATE, target=1000)
    clicked = _click_cancel_when(lambda dlg: dlg.value() >= 150)  # past loading, inside VTK
    assert not window.open_path(path)
    settle(window)
    assert clicked and 150 <= clicked[0] < 1000
    after = state(window)
    assert after[0] == before[0] and after[2] == before[2]
    assert np.array_equal(after[1], before[1]) and not errors
    assert not list(window.opener.folder.iterdir())  # nothing written, not even a temporary
    assert "cancelled" in window.statusBar().currentMessage()


def test_cancel_is_heard_while_decimating(window, answer, monkeypatch, big_ply):
    """A slow decimation (scripted): the bar moves, Cancel stops it within a step."""
    seen = []

    def slow(mesh, target, progress):
        for k in range(10_000):
            if progress(k / 10_000) is False:
                raise dec.DecimationCancelled
            seen.append(k)
            time.sleep(0.002)  # on the worker thread: the dialog keeps painting
        raise AssertionError("never cancelled")

    monkeypatch.setattr(dec, "decimate", slow)
    answer(lm.Choice.DECIMATE)
    clicked = _click_cancel_when(lambda dlg: dlg.value() >= 10)
    assert not window.open_path(big_ply)
    assert clicked and len(seen) < 10_000


def test_a_big_file_loads_behind_a_busy_dialog(window, answer, monkeypatch, big_ply):
    monkeypatch.setattr(lm, "BACKGROUND_BYTES", 0)
    labels = []
    real = lm.run_with_progress

    def spy(parent, label, work, cancellable=False):
        labels.append(label)
        return real(parent, label, work, cancellable)

    monkeypatch.setattr(lm, "run_with_progress", spy)
    window.settings.set(lm.THRESHOLD_KEY, 10_000)  # not large: opened without a question
    asked = answer(lm.Choice.CANCEL)
    assert window.open_path(big_ply)
    assert labels == ["Loading big.ply..."] and not asked


def test_a_scene_naming_a_large_mesh_gets_the_decimated_copy(window, answer, tmp_path, big_ply):
    scene = tmp_path / "lesson.toml"
    scene.write_text('title = "Big"\n[mesh]\nsource = "big.ply"\n[render]\nshading = "flat"\n')
    answer(lm.Choice.DECIMATE, target=700)
    assert window.open_path(scene)
    settle(window)
    cfg = window.controller.scene.config
    assert cfg.title == "Big" and cfg.render.shading.value == "flat"
    assert window.controller.path == scene.resolve()
    out = window.opener.folder / lm.decimated_name(big_ply, 700)
    assert cfg.mesh.source == str(out.resolve())


def test_a_scene_of_objects_naming_a_large_mesh_decimates_that_object(
    window, answer, tmp_path, big_ply
):
    # the large file is the second object's; the first is a built-in and stays as it is
    small_ply = save_mesh(sphere(8), tmp_path / "small.ply")
    scene = tmp_path / "objects.toml"
    scene.write_text(
        'title = "Objects"\n'
        '[[objects]]\nname = "ball"\n[objects.mesh]\nsource = "sphere"\n'
        '[[objects]]\nname = "big one"\n[objects.mesh]\nsource = "big.ply"\n'
        "[objects.material]\ncolor = [0.9, 0.1, 0.1]\n"
        '[[objects]]\nname = "small one"\n[objects.mesh]\nsource = "small.ply"\n'
    )
    asked = answer(lm.Choice.DECIMATE, target=700)
    assert window.open_path(scene)
    settle(window)
    assert [q["name"] for q in asked] == ["big.ply"]  # the small file is not announced
    objs = window.controller.scene.config.effective_objects
    out = window.opener.folder / lm.decimated_name(big_ply, 700)
    assert [o.name for o in objs] == ["ball", "big one", "small one"]
    assert objs[0].mesh.source == "sphere"
    assert objs[1].mesh.source == str(out.resolve())
    assert objs[1].mesh.normals.value == "computed"
    assert objs[1].material.color == (0.9, 0.1, 0.1)  # the rest of the object is kept
    assert Path(objs[2].mesh.source).name == small_ply.name
    assert window.controller.path == scene.resolve()


def test_cancel_for_an_objects_large_mesh_keeps_the_scene(window, answer, tmp_path, big_ply):
    settle(window)
    before = state(window)
    scene = tmp_path / "objects.toml"
    scene.write_text('[[objects]]\n[objects.mesh]\nsource = "big.ply"\n')
    asked = answer(lm.Choice.CANCEL)
    assert not window.open_path(scene)
    assert len(asked) == 1 and state(window)[0] == before[0]


def test_a_failed_decimation_says_so_and_keeps_the_scene(window, answer, tmp_path, big_ply, errors):
    settle(window)
    before = state(window)
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    window.opener.folder = blocker / "cache"  # cannot be made
    answer(lm.Choice.DECIMATE)
    assert not window.open_path(big_ply)
    settle(window)
    assert len(errors) == 1 and "big.ply" in errors[0][0] and "\n" not in errors[0][1]
    assert state(window)[0] == before[0]


def test_a_bad_file_is_still_reported_once(window, answer, tmp_path, errors):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    asked = answer(lm.Choice.DECIMATE)
    assert not window.open_path(bad)
    assert len(errors) == 1 and not asked
