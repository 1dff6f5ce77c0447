"""A scripted drag in the real window: frames per second of a light drag and an orbit.

``python -m viewer.qt.bench [SCENE] [--kind light|orbit|both] [--seconds S] [--size WxH]``

The script presses the mouse in the primary viewport and feeds it move
events along a circle faster than any mouse does (``--event-hz``, default
240), through the normal event loop, so everything a user's drag costs is
measured: the navigation maths, ``Scene.update``, the coalescing scheduler,
the software render and the paint. The scheduler caps frames at one per
displayed frame (60 Hz), so the fps reported is what the user sees; the
per-stage milliseconds show the headroom, and ``--capacity`` adds a run
with the cap lifted: the frame rate the app could sustain. The VTK
reference is held back during the drag, as in use, and catches up when it
ends.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

from PySide6.QtCore import QElapsedTimer, QEventLoop, QPointF, Qt, QTimer
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication


def _mouse(vp, kind, pos: QPointF, button, buttons, mods) -> None:
    ev = QMouseEvent(kind, pos, vp.mapToGlobal(pos), button, buttons, mods)
    QApplication.sendEvent(vp, ev)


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
    median whole frame: render, status bar, panels) and ``paint_ms`` (the
    mean paint of the viewport, overlays included).
    """
    vp = window.page.primary()
    c = QPointF(vp.width() / 2.0, vp.height() / 2.0)
    radius = 0.25 * min(vp.width(), vp.height())
    mods = Qt.ControlModifier if kind == "light" else Qt.NoModifier
    stats: list[dict] = []
    clock = QElapsedTimer()

    frame_at: list[float] = []

    def on_frame() -> None:
        frame_at.append(time.perf_counter())
        stats.append(dict(window.controller.renderer.stats))

    window.scheduler.frame_done.connect(on_frame)
    frames0, paints0 = window.scheduler.frames, vp.paints
    # time the whole frame (render, status bar, panels); the viewport times its paints
    tick_ms: list[float] = []
    render_frame = window.scheduler._render_frame
    paint_ms0 = vp.paint_ms

    def timed_frame():
        t0 = time.perf_counter()
        try:
            return render_frame()
        finally:
            tick_ms.append(1e3 * (time.perf_counter() - t0))

    window.scheduler._render_frame = timed_frame
    cadence = window.scheduler.frame_ms
    if uncapped:
        window.scheduler.frame_ms = 0.0
    start = c + QPointF(radius, 0.0)
    _mouse(vp, QMouseEvent.MouseButtonPress, start, Qt.LeftButton, Qt.LeftButton, mods)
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
    clock.start()
    timer.start()
    loop.exec()
    elapsed = clock.elapsed() / 1000.0
    _mouse(vp, QMouseEvent.MouseButtonRelease, start, Qt.LeftButton, Qt.NoButton, mods)
    window.scheduler.frame_done.disconnect(on_frame)
    window.scheduler._render_frame = render_frame
    window.scheduler.frame_ms = cadence
    frames = window.scheduler.frames - frames0
    ran = sorted({s for st in stats for s in st.get("stages_run", ())})
    per_stage = {}
    for st in stats:
        for k, v in st.get("ms", {}).items():
            per_stage.setdefault(k, []).append(v)
    return {
        "kind": kind,
        "uncapped": uncapped,
        "seconds": elapsed,
        # frames per second over the span the frames occupy (n frames, n - 1 intervals);
        # frames / elapsed would also count the wait for the first and after the last
        "fps": (len(frame_at) - 1) / (frame_at[-1] - frame_at[0]) if len(frame_at) > 1 else 0.0,
        "frames": frames,
        "events": events,
        "paints": vp.paints - paints0,
        "stages": ran,
        "ms": {k: statistics.median(v) for k, v in per_stage.items()},
        "frame_ms": statistics.median(tick_ms) if tick_ms else 0.0,
        "paint_ms": (vp.paint_ms - paint_ms0) / max(1, vp.paints - paints0),
        "triangles": stats[-1].get("triangles", 0) if stats else 0,
        "size": tuple(window.controller.scene.config.render.size),
    }


def report(result: dict) -> str:
    ms = " ".join(f"{k} {v:.1f}" for k, v in result["ms"].items())
    shown = "fps rendered uncapped (capacity)" if result.get("uncapped") else "fps shown"
    return (
        f"{result['kind']:>5} drag: {result['fps']:.1f} {shown}, {result['frames']} frames from "
        f"{result['events']} mouse events, {result['triangles']:,} triangles at "
        f"{result['size'][0]}x{result['size'][1]}; stages run {','.join(result['stages'])}; "
        f"median ms {ms}; whole frame {result['frame_ms']:.1f}, paint {result['paint_ms']:.1f}"
    )


def first_frame_seconds(arg: str | None = None) -> float:
    """Seconds from interpreter start to the first software frame painted in a window.

    Run it in a fresh process (``--first-frame``): it counts from the process's
    own start time, so imports, the numba cache load and window creation count.
    """
    import os
    from pathlib import Path

    from ..__main__ import scene_from_argument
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
    p.add_argument("scene", nargs="?")
    p.add_argument("--kind", choices=("light", "orbit", "both"), default="both")
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--event-hz", type=int, default=240)
    p.add_argument("--size", default="800x600", help="the software viewport's size")
    p.add_argument("--mode", default="software", help="the view mode to drag in")
    p.add_argument(
        "--capacity",
        action="store_true",
        help="also drag with the 60 Hz cadence lifted (1000 events/s): the frames/s it sustains",
    )
    p.add_argument("--first-frame", action="store_true", help="only time launch to the first frame")
    args = p.parse_args(argv)
    if args.first_frame:
        print(f"first frame {first_frame_seconds(args.scene):.2f} s after start", flush=True)
        return 0
    from ..__main__ import scene_from_argument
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
    w, h = (int(v) for v in args.size.split("x"))
    freeze_startup_objects(window)  # as run_app does
    window.show()
    vp = window.page.primary()
    # grow the window until the viewport has the requested size
    for _ in range(5):
        app.processEvents()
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
