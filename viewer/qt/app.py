"""The desktop app's entry point: ``run_app(scene, arg)`` from ``python -m viewer``."""

from __future__ import annotations

import sys
from pathlib import Path

from PySide6.QtWidgets import QApplication

from . import theme


def create_application(argv: list[str] | None = None) -> QApplication:
    """The QApplication (made once), themed once.

    Theming again would re-polish every live widget (a stylesheet change
    walks them all), so it happens only the first time.
    """
    app = QApplication.instance()
    if app is None:
        app = QApplication(argv if argv is not None else sys.argv[:1])
    if not app.property("shading_viewer_themed"):
        app.setApplicationName("Shading Viewer")
        app.setOrganizationName("shading-viewer")
        theme.apply_theme(app)
        app.setProperty("shading_viewer_themed", True)
    return app


def make_window(scene=None, arg: str | None = None, settings=None):
    """A MainWindow on ``scene``; ``arg`` is the scene file or mesh it came from, if any."""
    from .controller import SCENE_SUFFIXES, SceneController
    from .main_window import MainWindow

    path = Path(arg) if arg and Path(arg).suffix.lower() in SCENE_SUFFIXES else None
    controller = SceneController(scene, path)
    window = MainWindow(controller, settings)
    if arg:
        window.settings.add_recent(arg)
        window._rebuild_recent()
    return window


def run_app(scene, arg: str | None = None) -> int:
    """Open the app on ``scene`` and run until the window closes; the exit status.

    Without ``arg`` (no file on the command line) the last session's scene
    is reopened, as it was left.
    """
    app = create_application()
    window = make_window(scene, arg)
    if arg is None:
        window.restore_last_scene()
    window.show()
    return int(app.exec())
