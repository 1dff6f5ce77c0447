"""Qt test fixtures: an off-screen platform, a window on a temporary settings file.

``QMessageBox.warning`` is replaced for every test by a recorder, so an
error dialog never blocks and the tests can assert on what it said.
"""

from __future__ import annotations

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import pytest

SIZE = (1180, 720)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item):
    """After each test's fixtures are torn down, delete the widgets it closed.

    pytest-qt and ``make_window`` close a test's windows and call
    ``deleteLater``, which only an event loop acts on; these tests run none,
    so every window of the run stayed alive (36,000 widgets in 1,850 windows
    by the end of one file). Qt then re-polishes all of them whenever a test
    sets the style sheet: ``apply_theme`` took 10-35 s a call late in the
    suite, against milliseconds at its start. Sending the deferred deletions
    explicitly frees them between tests.
    """
    yield
    from PySide6.QtCore import QCoreApplication, QEvent

    if QCoreApplication.instance() is not None:
        QCoreApplication.sendPostedEvents(None, QEvent.Type.DeferredDelete)


@pytest.fixture
def errors(monkeypatch):
    """Every QMessageBox.warning(parent, title, text) call, as (title, text)."""
    from PySide6.QtWidgets import QMessageBox

    seen: list[tuple[str, str]] = []

    def warning(_parent, title, text, *args, **kwargs):
        seen.append((title, text))
        return QMessageBox.Ok

    monkeypatch.setattr(QMessageBox, "warning", staticmethod(warning))
    return seen


@pytest.fixture
def settings_path(tmp_path):
    return tmp_path / "settings.ini"


@pytest.fixture
def user_folder(tmp_path):
    """The user's own folder (Save, Export) of the windows these tests make."""
    return tmp_path / "user"


@pytest.fixture
def make_window(qtbot, errors, settings_path, user_folder):
    """make_window(scene_dict=None, mode=...) -> a shown MainWindow with its first frames drawn."""
    from tests.qt.helpers import settle
    from viewer.qt.app import create_application
    from viewer.qt.controller import SceneController
    from viewer.qt.main_window import MainWindow
    from viewer.qt.settings import Settings
    from viewer.scene import Scene

    create_application()
    made = []

    def make(scene: dict | None = None, mode: str | None = None, settings=None):
        sc = Scene(scene or {"mesh": {"resolution": 24}})
        w = MainWindow(
            SceneController(sc), settings or Settings(settings_path, user_folder=user_folder)
        )
        qtbot.addWidget(w)
        if settings is None:  # a restart keeps the size its settings restored
            w.resize(*SIZE)
        if mode:
            w.set_view_mode(mode)
        w.show()
        qtbot.waitExposed(w)
        settle(w)
        made.append(w)
        return w

    yield make
    for w in made:
        w.scheduler.stop()
        w.close()
        w.deleteLater()
    made.clear()


@pytest.fixture
def clock(monkeypatch):
    """The scheduler's clock, stopped at t = 100 s: a test moves it (``clock[0] += dt``)."""
    from viewer.qt import scheduler as sched

    now = [100.0]
    monkeypatch.setattr(sched.time, "perf_counter", lambda: now[0])
    return now
