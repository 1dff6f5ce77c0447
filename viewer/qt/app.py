"""The desktop app's entry point: ``run_app(scene, arg)`` from ``python -m viewer``."""

from __future__ import annotations

import os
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


def leave_a_core_for_the_display() -> int:
    """Run the numba kernels on all cores but one; the number of threads they now use.

    The renderer's parallel kernels wait for their slowest thread. In the
    app, the display server and the GUI thread need a core at the same
    moments, so a kernel spread over every core keeps losing one thread to
    them: on this project's 2-core machine a light drag's shade stage went
    from 1.8 ms to 20+ ms in bursts, and the drag from 60 to 35-50 fps. On
    all cores but one it is steady (3.6 ms, 60 fps). ``NUMBA_NUM_THREADS``
    set by the user wins.
    """
    import numba

    if "NUMBA_NUM_THREADS" not in os.environ:
        numba.set_num_threads(max(1, numba.config.NUMBA_NUM_THREADS - 1))
    return numba.get_num_threads()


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
    leave_a_core_for_the_display()
    window = make_window(scene, arg)
    if arg is None:
        window.restore_last_scene()
    window.show()
    return int(app.exec())
