"""A scripted drag in the real window: frames per second of both panels, and their lag.

``python -m viewer.qt.bench [SCENE] [--kind light|orbit|both] [--seconds S] [--size WxH]``

The script presses the mouse in the primary viewport and feeds it move
events along a circle faster than any mouse does (``--event-hz``, default
240), through the normal event loop, so everything a user's drag costs is
measured: the navigation maths, ``Scene.update``, the coalescing scheduler,
the software render, the VTK reference (its reduced-resolution preview
while the drag lasts) and the paints. The scheduler caps frames at one per
displayed frame (60 Hz), so the fps reported is what the user sees; the
per-stage milliseconds show the headroom, and ``--capacity`` adds a run
with the cap lifted: the frame rate the app could sustain.

The default view is side by side, each panel ``--size``. Besides each
panel's frames per second it reports the *lag* between them: each time a
software frame is painted, how much older (in ms, from when each state
was applied to the scene) the scene state the reference panel shows is
than the one the software panel shows; 0 when both show the same camera
and lights. The median and the maximum over the drag are printed.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

from PySide6.QtCore import QElapsedTimer, QEvent, QEventLoop, QObject, QPointF, Qt, QTimer
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication


def _mouse(vp, kind, pos: QPointF, button, buttons, mods) -> None:
    ev = QMouseEvent(kind, pos, vp.mapToGlobal(pos), button, buttons, mods)
    QApplication.sendEvent(vp, ev)


class PanelLag(QObject):
    """When each scene state was applied, which state each panel shows, and their lag.

    A *state* is the controller's ``reference_version`` (bumped by every change
    either renderer can see). The software panel shows the state of its last
    frame; the reference panel the state of its last preview or full render.
    At every paint of the software viewport after a new frame, the lag is
    ``t(software state) - t(reference state)``, in ms.
    """

    def __init__(self, window):
        super().__init__()
        self.window = window
        c = window.controller
        self.applied = {c.reference_version: time.perf_counter()}
        self.software_state = self.reference_state = c.reference_version
        self.software_at: list[float] = []  # when each software frame was rendered
        self.reference_at: list[float] = []  # when each reference image (preview or full) was
        self.lag_ms: list[float] = []
        self._new_frame = False
        self._sw = next((v for v in window.page.viewports() if v.role == "software"), None)

    def __enter__(self):
        s = self.window.scheduler
        self.window.controller.changed.connect(self._on_changed)
        s.frame_done.connect(self._on_frame)
        for signal in self._reference_signals():
            signal.connect(self._on_reference)
        if self._sw is not None:
            self._sw.installEventFilter(self)
        return self

    def __exit__(self, *_exc):
        s = self.window.scheduler
        self.window.controller.changed.disconnect(self._on_changed)
        s.frame_done.disconnect(self._on_frame)
        for signal in self._reference_signals():
            signal.disconnect(self._on_reference)
        if self._sw is not None:
            self._sw.removeEventFilter(self)

    def _reference_signals(self):
        s = self.window.scheduler
        return [s.deferred_done] + ([s.preview_done] if hasattr(s, "preview_done") else [])

    def _on_changed(self, _keys) -> None:
        self.applied.setdefault(self.window.controller.reference_version, time.perf_counter())

    def _on_frame(self) -> None:
        self.software_state = self.window.controller.reference_version
        self.software_at.append(time.perf_counter())
        self._new_frame = True

    def _on_reference(self) -> None:
        self.reference_state = self.window.controller.reference_version
        self.reference_at.append(time.perf_counter())

    def eventFilter(self, obj, event) -> bool:
        if event.type() == QEvent.Paint and self._new_frame:
            self._new_frame = False
            sw, ref = self.applied[self.software_state], self.applied[self.reference_state]
            self.lag_ms.append(1e3 * (sw - ref))
        return False


def _rate(times: list[float]) -> float:
    """Frames per second over the span the frames occupy (n frames, n - 1 intervals)."""
    return (len(times) - 1) / (times[-1] - times[0]) if len(times) > 1 else 0.0


def drag_benchmark(
    window, kind: str = "light", seconds: float = 2.0, event_hz: int = 240, uncapped: bool = False
) -> dict:
    """Drag in ``window``'s primary viewport for ``seconds``; the measured figures.

    ``uncapped`` lifts the scheduler's 60 Hz cadence for the run (and should come
    with a high ``event_hz``): the frame rate is then what the app could sustain,
    its capacity, rather than what a 60 Hz display shows.

    Returns ``fps`` (software frames per second shown), ``frames``,
    ``events``, ``paints``, ``stages`` (which stages ran, over all frames),
    ``ms`` (median milliseconds per stage per frame), ``frame_ms`` (the
    median whole frame: render, status bar, panels), ``paint_ms`` (the
    mean paint of the viewport, overlays included), and for the reference:
    ``reference_fps`` (its images per second during the drag, previews
    included), ``reference_frames``, ``previews``, ``preview_size`` (the
    size VTK drew the last preview at, None without one) and ``lag_ms``
    (median, max) of the lag between the panels (see :class:`PanelLag`;
    None on a page without a reference).
    """
    vp = window.page.primary()
    c = QPointF(vp.width() / 2.0, vp.height() / 2.0)
    radius = 0.25 * min(vp.width(), vp.height())
    mods = Qt.ControlModifier if kind == "light" else Qt.NoModifier
    stats: list[dict] = []
    clock = QElapsedTimer()

    def on_frame() -> None:
        stats.append(dict(window.controller.renderer.stats))

    window.scheduler.frame_done.connect(on_frame)
    frames0, paints0 = window.scheduler.frames, vp.paints
    previews0 = getattr(window.scheduler, "previews", 0)
    # time the whole frame (render, status bar, panels); the viewport times its paints
    tick_ms: list[float] = []
    render_frame = window.scheduler.render_frame
    paint_ms0 = vp.paint_ms

    def timed_frame():
        t0 = time.perf_counter()
        try:
            return render_frame()
        finally:
            tick_ms.append(1e3 * (time.perf_counter() - t0))

    window.scheduler.render_frame = timed_frame
    cadence = window.scheduler.frame_ms
    if uncapped:
        window.scheduler.frame_ms = 0.0
    start = c + QPointF(radius, 0.0)
    events = 0
    loop = QEventLoop()
    timer = QTimer(interval=max(1, round(1000 / event_hz)))

    def step() -> None:
        nonlocal events
        t = clock.elapsed() / 1000.0
        if t >= seconds:
            timer.stop()
            loop.quit()
            return
        a = 2.0 * math.pi * t / 1.5  # one turn every 1.5 s
        p = c + QPointF(radius * math.cos(a), radius * math.sin(a))
        _mouse(vp, QMouseEvent.MouseMove, p, Qt.NoButton, Qt.LeftButton, mods)
        events += 1

    timer.timeout.connect(step)
    with PanelLag(window) as lag:
        _mouse(vp, QMouseEvent.MouseButtonPress, start, Qt.LeftButton, Qt.LeftButton, mods)
        clock.start()
        timer.start()
        loop.exec()
        elapsed = clock.elapsed() / 1000.0
        # measured before the release: its full-resolution render is not part of the drag
        previews = getattr(window.scheduler, "previews", 0) - previews0
    _mouse(vp, QMouseEvent.MouseButtonRelease, start, Qt.LeftButton, Qt.NoButton, mods)
    window.scheduler.frame_done.disconnect(on_frame)
    window.scheduler.render_frame = render_frame
    window.scheduler.frame_ms = cadence
    frames = window.scheduler.frames - frames0
    ran = sorted({s for st in stats for s in st.get("stages_run", ())})
    per_stage = {}
    for st in stats:
        for k, v in st.get("ms", {}).items():
            per_stage.setdefault(k, []).append(v)
    has_reference = any(v.role == "reference" for v in window.page.viewports()) or hasattr(
        window.page, "heat"
    )
    return {
        "kind": kind,
        "uncapped": uncapped,
        "seconds": elapsed,
        # frames / elapsed would also count the wait for the first and after the last
        "fps": _rate(lag.software_at),
        "frames": frames,
        "events": events,
        "paints": vp.paints - paints0,
        "stages": ran,
        "ms": {k: statistics.median(v) for k, v in per_stage.items()},
        "frame_ms": statistics.median(tick_ms) if tick_ms else 0.0,
        "paint_ms": (vp.paint_ms - paint_ms0) / max(1, vp.paints - paints0),
        "triangles": stats[-1].get("triangles", 0) if stats else 0,
        "size": tuple(window.controller.scene.config.render.size),
        "reference_fps": _rate(lag.reference_at),
        "reference_frames": len(lag.reference_at),
        "previews": previews,
        "preview_size": getattr(window.page, "preview_size", None),
        "lag_ms": (
            (statistics.median(lag.lag_ms), max(lag.lag_ms))
            if has_reference and lag.lag_ms
            else None
        ),
    }


def report(result: dict) -> str:
    ms = " ".join(f"{k} {v:.1f}" for k, v in result["ms"].items())
    shown = "fps rendered uncapped (capacity)" if result.get("uncapped") else "fps shown"
    text = (
        f"{result['kind']:>5} drag: software {result['fps']:.1f} {shown}, {result['frames']} "
        f"frames from {result['events']} mouse events, {result['triangles']:,} triangles at "
        f"{result['size'][0]}x{result['size'][1]}; stages run {','.join(result['stages'])}; "
        f"median ms {ms}; whole frame {result['frame_ms']:.1f}, paint {result['paint_ms']:.1f}"
    )
    if result.get("lag_ms") is not None:
        med, worst = result["lag_ms"]
        size = result.get("preview_size")
        drawn = f"previews at {size[0]}x{size[1]}" if size else "no preview"
        text += (
            f"\n{'':>5}        reference {result['reference_fps']:.1f} fps "
            f"({result['reference_frames']} images, {drawn}); "
            f"lag behind the software panel: median {med:.0f} ms, max {worst:.0f} ms"
        )
    return text


def first_frame_seconds(arg: str | None = None) -> float:
    """Seconds from interpreter start to the first software frame painted in a window.

    Run it in a fresh process (``--first-frame``): it counts from the process's
    own start time, so imports, the numba cache load and window creation count.
    """
    import os
    from pathlib import Path

    from ..scene.opening import scene_from_argument
    from .app import create_application, leave_a_core_for_the_display, make_window
    from .settings import Settings

    ticks = os.sysconf("SC_CLK_TCK")
    start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
    boot = time.time() - float(Path("/proc/uptime").read_text().split()[0])
    started = boot + start_ticks / ticks
    app = create_application()
    leave_a_core_for_the_display()
    import tempfile

    tmp = tempfile.NamedTemporaryFile(suffix=".ini", delete=False)
    window = make_window(scene_from_argument(arg), arg, Settings(tmp.name))
    done: list[float] = []
    window.scheduler.frame_done.connect(lambda: done or done.append(time.time()))
    window.show()
    while not done:
        app.processEvents(QEventLoop.AllEvents, 10)
    window.close()
    return done[0] - started


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m viewer.qt.bench", description=__doc__.splitlines()[0]
    )
    p.add_argument("scene", nargs="?", help="the scene or mesh to drag in (default: a 20k sphere)")
    p.add_argument(
        "--kind", choices=("light", "orbit", "both"), default="both", help="which drags to time"
    )
    p.add_argument("--seconds", type=float, default=3.0, help="how long each drag lasts")
    p.add_argument(
        "--event-hz", type=int, default=240, help="mouse events per second during a drag"
    )
    p.add_argument("--size", default="800x600", help="the software viewport's size")
    p.add_argument(
        "--mode", default="side-by-side", help="the view mode to drag in (each panel --size)"
    )
    p.add_argument(
        "--capacity",
        action="store_true",
        help="also drag with the 60 Hz cadence lifted (1000 events/s): the frames/s it sustains",
    )
    p.add_argument(
        "--no-preview",
        action="store_true",
        help="draw no VTK preview during the drags (the reference waits, marked stale)",
    )
    p.add_argument("--first-frame", action="store_true", help="only time launch to the first frame")
    args = p.parse_args(argv)
    if args.first_frame:
        print(f"first frame {first_frame_seconds(args.scene):.2f} s after start", flush=True)
        return 0
    from ..scene.opening import scene_from_argument
    from .app import (
        create_application,
        freeze_startup_objects,
        leave_a_core_for_the_display,
        make_window,
    )
    from .settings import Settings

    app = create_application()
    threads = leave_a_core_for_the_display()  # as run_app does
    print(f"numba threads: {threads}", flush=True)
    scene = scene_from_argument(args.scene)
    if args.scene is None:
        scene.update({"mesh": {"resolution": 142}})  # ~20k triangles
    import tempfile

    tmp = tempfile.NamedTemporaryFile(suffix=".ini", delete=False)
    window = make_window(scene, args.scene, Settings(tmp.name))  # do not touch the user's
    window.set_view_mode(args.mode)
    window.scheduler.preview.enabled = not args.no_preview
    w, h = (int(v) for v in args.size.split("x"))
    freeze_startup_objects(window)  # as run_app does
    window.show()
    vp = window.page.primary()
    # grow the window until the viewport has the requested size (a splitter shares out
    # what the window gains between its panels, so this takes a few rounds)
    for _ in range(30):
        app.processEvents()
        if (vp.width(), vp.height()) == (w, h):
            break
        window.resize(window.width() + w - vp.width(), window.height() + h - vp.height())
    t = time.perf_counter()
    while time.perf_counter() - t < 1.0 or window.scheduler.pending:
        app.processEvents()
    for kind in ("light", "orbit") if args.kind == "both" else (args.kind,):
        runs = [(args.event_hz, False)] + ([(1000, True)] if args.capacity else [])
        for event_hz, uncapped in runs:
            result = drag_benchmark(window, kind, args.seconds, event_hz, uncapped)
            print(report(result), flush=True)
            t = time.perf_counter()
            while time.perf_counter() - t < 0.5 or window.scheduler.pending:
                app.processEvents()
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
