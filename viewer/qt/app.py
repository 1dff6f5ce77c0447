"""The desktop app's entry point: ``run_app(scene, arg, render)`` from ``python -m viewer``.

On the first start on a computer the renderer's kernels are not yet
compiled: a splash (:class:`FirstStartSplash`) says so, within a second of
the start, and shows what is ready while what the first frame needs is
compiled on both cores, in a thread and in a helper process
(:mod:`viewer.render.warmup`); the window opens when they are done. The rest
is compiled by a low-priority helper after the first frame, for the next
start.
"""

from __future__ import annotations

import os
import sys
import time
import tomllib
from pathlib import Path

from PySide6.QtCore import QEvent, QEventLoop, QObject, Qt, QTimer
from PySide6.QtGui import QFont
from PySide6.QtWidgets import QApplication, QLabel, QProgressBar, QVBoxLayout, QWidget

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
    from ..scene.opening import SCENE_SUFFIXES
    from .controller import SceneController
    from .main_window import MainWindow

    path = Path(arg) if arg and Path(arg).suffix.lower() in SCENE_SUFFIXES else None
    controller = SceneController(scene, path)
    window = MainWindow(controller, settings)
    if arg:
        window.settings.add_recent(arg)
        window.rebuild_recent()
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


class FirstStartSplash(QWidget):
    """The first start's progress indicator: what is being prepared, that it happens once,
    and what is ready so far, repainted while the kernels are compiled.

    Shown before the compile starts (:meth:`follow` then names its job).
    Closing it quits the start (the helper process is stopped).
    """

    def __init__(self, announcement: str):
        super().__init__(None, Qt.Window)
        self.job = None
        self.setWindowTitle("Shading Viewer: first start")
        self.first_paint_s: float | None = None  # seconds after process start (benchmark)
        self.closed = False
        title = QLabel("Preparing Shading Viewer")
        font = QFont(title.font())
        font.setPointSizeF(font.pointSizeF() * 1.5)
        font.setBold(True)
        title.setFont(font)
        text = QLabel(announcement[0].upper() + announcement[1:])
        text.setWordWrap(True)
        self.bar = QProgressBar()
        self.bar.setRange(0, 0)  # busy: it moves while the compile runs
        self.bar.setTextVisible(False)
        self.status = QLabel("starting")
        self.status.setStyleSheet(f"color: {theme.MUTED.name()}")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(28, 24, 28, 24)
        layout.setSpacing(12)
        for w in (title, text, self.bar, self.status):
            layout.addWidget(w)
        self.setFixedWidth(560)
        self.adjustSize()
        screen = QApplication.primaryScreen()
        if screen is not None:  # in the middle of the screen, where the window will open
            self.move(screen.availableGeometry().center() - self.rect().center())

    def follow(self, job) -> None:
        """Show the progress of ``job`` (a :class:`viewer.render.warmup.Warmup`)."""
        self.job = job
        self.refresh()

    def refresh(self) -> None:
        """Show the steps done so far and the seconds since the compile began."""
        if self.job is None:
            return
        ready = [label for label, _ in self.job.done]
        seconds = time.perf_counter() - self.job.started
        done = f"{len(ready)} of {self.job.total} parts ready"
        self.status.setText(f"{done}, {seconds:.0f} s" + (f": {', '.join(ready)}" if ready else ""))

    def paintEvent(self, event) -> None:
        if self.first_paint_s is None:
            from ..startup import seconds_since_process_start

            self.first_paint_s = seconds_since_process_start()
        super().paintEvent(event)

    def closeEvent(self, event) -> None:
        self.closed = True
        super().closeEvent(event)


def early_splash(app) -> FirstStartSplash | None:
    """On a first start for certain (``startup.surely_cold``, before numba is imported),
    the splash, shown and painted; else None."""
    from ..startup import ANNOUNCEMENT, surely_cold

    if not surely_cold():
        return None
    splash = FirstStartSplash(ANNOUNCEMENT)
    splash.show()
    app.processEvents()
    return splash


def first_frame_models(scene=None, arg: str | None = None, render: dict | None = None):
    """The shading models the window's first frame draws: those of ``scene``, of the
    scene file ``arg``, or of the last session's scene (all three in the triptych)."""
    from ..scene import Scene, SceneError
    from ..scene.schema import ViewMode

    config = scene.config if scene is not None else None
    try:
        if config is None and arg and Path(arg).suffix.lower() == ".toml":
            from ..scene import load_scene

            config = load_scene(arg).config
        if config is None:
            from .settings import Settings

            last = Settings().last_scene()
            config = Scene(tomllib.loads(last[0])).config if last else Scene().config
    except (OSError, SceneError, tomllib.TOMLDecodeError):
        config = Scene().config
    if config.view.mode is ViewMode.TRIPTYCH:
        return ["flat", "gouraud", "phong"]
    return [(render or {}).get("shading") or config.render.shading.value]


def prepare_kernels(app, models, splash: FirstStartSplash | None = None):
    """Load the first frame's kernels; on a cold cache show the splash (``splash``, if the
    start already showed it) while they are compiled, and return it (None on a warm
    start). Raises SystemExit if the splash is closed before they are done."""
    from ..render import warmup
    from ..startup import ANNOUNCEMENT

    if not warmup.choose_kernels(models, app=True):
        if splash is not None:  # numba's own look found them compiled after all
            splash.close()
        return None
    if splash is None:
        splash = FirstStartSplash(ANNOUNCEMENT)
        splash.show()
        app.processEvents()  # painted before the compile competes for the interpreter
    job = warmup.Warmup(models, app=True)
    splash.follow(job)
    loop = QEventLoop()
    timer = QTimer(interval=100)

    def tick() -> None:
        job.poll()
        splash.refresh()
        if job.finished or splash.closed:
            timer.stop()
            loop.quit()

    timer.timeout.connect(tick)
    timer.start()
    loop.exec()
    if splash.closed:
        job.stop()
        raise SystemExit(1)
    job.poll()
    if job.failed or not job.load():  # the first frame then compiles what is missing
        print(f"python -m viewer: compiling ahead failed: {job.failed}", file=sys.stderr)
    splash.status.setText("ready: opening the window")
    return splash


class _FirstPaint(QObject):
    """Event filter: the seconds after process start of the first paint of a widget after
    :meth:`arm`."""

    def __init__(self, widget):
        super().__init__(widget)
        self.armed = False
        self.seconds: float | None = None
        widget.installEventFilter(self)

    def arm(self) -> None:
        self.armed = True

    def eventFilter(self, obj, event) -> bool:
        if self.armed and self.seconds is None and event.type() == QEvent.Paint:
            from ..startup import seconds_since_process_start

            self.seconds = seconds_since_process_start()
        return False


def report_launch(window, splash: FirstStartSplash | None) -> None:
    """For ``--bench-launch``: print when the splash and the first frame were painted
    (seconds after the process started), then close the window."""
    if splash is not None:
        print(f"progress indicator painted {splash.first_paint_s:.2f} s after start", flush=True)
    painted = _FirstPaint(window.page.primary())

    def check() -> None:
        if painted.seconds is not None:
            wait.stop()
            print(f"first frame painted {painted.seconds:.2f} s after start", flush=True)
            window.close()

    wait = QTimer(interval=5)
    wait.timeout.connect(check)
    _once(window.scheduler.frame_done, lambda: (painted.arm(), wait.start()))


def run_app(
    scene=None, arg: str | None = None, render: dict | None = None, bench_launch: bool = False
) -> int:
    """Open the app and run until the window closes; the exit status.

    With a ``scene``, the window shows it (``arg`` names the file it came
    from). Without one, the last session's scene is reopened, as it was
    left, and then ``arg``, if given, is opened over it like File > Open
    (:func:`open_argument`): a bad file shows a dialog, is reported on
    stderr in one line and makes the exit status 2, and the last scene
    stays on screen. On a cold numba cache the first frame's kernels are
    compiled first, behind a splash (:func:`prepare_kernels`); with
    ``bench_launch`` the app reports when things were painted and quits
    (:func:`report_launch`).
    """
    app = create_application()
    splash = early_splash(app)  # a first start is told before numba is even imported
    leave_a_core_for_the_display()
    from ..render import jit, warmup

    kernels_before = jit.serial_twins_in_use()
    splash = prepare_kernels(app, first_frame_models(scene, arg, render), splash)
    window = make_window(scene, arg if scene is not None else None)
    if scene is None or arg is None:
        window.restore_last_scene()
    freeze_startup_objects(window)
    helpers: list[warmup.Background] = []

    def compile_the_rest() -> None:
        helper = warmup.Background()
        helpers.append(helper)
        window.background_compile = helper  # the live error waits for its kernel

    if jit.serial_twins_in_use():  # drawn by the twins: the rest compiles for the next start
        _once(window.scheduler.frame_done, compile_the_rest)
    if bench_launch:
        report_launch(window, splash)
    window.show()
    if splash is not None:
        splash.close()
    status = 0
    if scene is None and arg:
        app.processEvents()  # the window on screen before a dialog over it
        message = open_argument(window, arg, render)
        if message:
            print(f"python -m viewer: error: {message}", file=sys.stderr)
            status = 2
    elif render:
        window.controller.apply({"render": render})
    try:
        return max(status, int(app.exec()))
    finally:
        for helper in helpers:
            helper.stop()
        jit.use_serial_twins(kernels_before)  # (a caller in this process, a test, keeps its own)
