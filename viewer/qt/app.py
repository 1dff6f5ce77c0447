"""The desktop app's entry point: ``run_app(scene, arg, render)`` from ``python -m viewer``."""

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
    them: on a 2-core machine a light drag's shade stage then takes many times
    as long in bursts, and the drag drops frames. On all cores but one it is
    steady (``python -m viewer --bench-drag`` measures it). ``NUMBA_NUM_THREADS``
    set by the user wins.
    """
    from ..threads import release_cores_after_frames

    release_cores_after_frames()  # before numba starts its threads; the reference renders next
    import numba

    if "NUMBA_NUM_THREADS" not in os.environ:
        numba.set_num_threads(max(1, numba.config.NUMBA_NUM_THREADS - 1))
    return numba.get_num_threads()


def freeze_startup_objects(window) -> None:
    """After the first frame, and again after the first reference render, collect
    the garbage and exempt every object then alive from the collector's full
    passes (``gc.freeze``).

    Python's collector walks every container object it tracks in a full
    (generation 2) pass, and the app holds hundreds of thousands after start
    (Qt, VTK, numba). One such pass in the middle of a light drag loses
    several frames at once. Frozen, they are
    skipped, and what the app creates later is still collected as before.
    The collection just before each freeze (run from the event loop, once
    the frame is on screen) leaves no garbage among the frozen objects; a
    start-up object that later becomes cyclic garbage is never freed, which
    bounds the cost to what existed at start (the first scene).
    """
    import gc

    from PySide6.QtCore import QTimer

    def settle() -> None:
        gc.collect()  # cheap the second time: the first freeze exempts nearly everything
        gc.freeze()

    for signal in (window.scheduler.frame_done, window.scheduler.deferred_done):
        _once(signal, lambda: QTimer.singleShot(0, settle))


def _once(signal, slot) -> None:
    """Connect ``slot`` to ``signal`` for its next emission only."""

    def run() -> None:
        signal.disconnect(run)
        slot()

    signal.connect(run)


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


def open_argument(window, arg: str, render: dict | None = None) -> str | None:
    """Open the command line's file in ``window`` as File > Open does; the error, or None.

    A large mesh is offered decimation, a bad file is reported in a dialog
    and the window's scene stays. Returns the one-line message of a file
    that could not be opened (None when it opened or the user cancelled).
    ``render`` (``--shading``, ``--size``) is applied afterwards.
    """
    said: list[str] = []

    def on_error(_title: str, text: str) -> None:
        said.append(text)

    window.controller.error.connect(on_error)
    try:
        opened = window.open_path(arg)
    finally:
        window.controller.error.disconnect(on_error)
    if render:
        window.controller.apply({"render": render})
    return None if opened or not said else said[0]


def run_app(scene=None, arg: str | None = None, render: dict | None = None) -> int:
    """Open the app and run until the window closes; the exit status.

    With a ``scene``, the window shows it (``arg`` names the file it came
    from). Without one, the last session's scene is reopened, as it was
    left, and then ``arg``, if given, is opened over it like File > Open
    (:func:`open_argument`): a bad file shows a dialog, is reported on
    stderr in one line and makes the exit status 2, and the last scene
    stays on screen.
    """
    app = create_application()
    leave_a_core_for_the_display()
    window = make_window(scene, arg if scene is not None else None)
    if scene is None or arg is None:
        window.restore_last_scene()
    freeze_startup_objects(window)
    window.show()
    status = 0
    if scene is None and arg:
        app.processEvents()  # the window on screen before a dialog over it
        message = open_argument(window, arg, render)
        if message:
            print(f"python -m viewer: error: {message}", file=sys.stderr)
            status = 2
    elif render:
        window.controller.apply({"render": render})
    return max(status, int(app.exec()))
