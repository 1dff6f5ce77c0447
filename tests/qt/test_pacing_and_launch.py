"""What keeps a drag at 60 frames a second and the launch short.

* The frame scheduler keeps a fixed 60 Hz cadence: late timer wake-ups do
  not add up. Time is faked (``time.perf_counter`` in the scheduler
  module), so these check the arithmetic of the cadence, never the
  machine's timing.
* The app freezes its start-up objects out of the garbage collector's full
  passes, once, after the first frame and the first reference render.
* The window opens without importing pyqtgraph.
"""

import pytest

from viewer.qt import scheduler as sched

INTERVAL = sched.FRAME_MS / 1e3


@pytest.fixture
def scheduler(qtbot, clock):
    s = sched.FrameScheduler(lambda: False, lambda: None)
    yield s
    s.stop()


def test_the_first_change_after_idle_renders_at_once(scheduler, clock):
    scheduler.request()
    assert scheduler.frame_wait_ms == 0


def test_late_wake_ups_keep_the_cadence(scheduler, clock):
    scheduler.request()
    scheduler.flush_frame()  # frame 0 at t = 100 s: the cadence starts here
    start = clock[0]
    for k in range(1, 200):
        # every timer fires 0.9 ms late; the next change comes 2 ms after the frame
        clock[0] = start + k * INTERVAL + 0.0009
        scheduler.flush_frame() or scheduler.tick()
        clock[0] += 0.002
        scheduler.request()
        wait_ms = scheduler.frame_wait_ms
        # the next frame is due at start + (k + 1) intervals, whole ms rounded down
        due_ms = 1e3 * (start + (k + 1) * INTERVAL - clock[0])
        assert wait_ms == int(due_ms)
    # 200 frames in 199 intervals: 60 per second, not 1000 / (16.67 + 0.9) = 56.9
    assert scheduler.slot == pytest.approx(start + 199 * INTERVAL)


def test_a_frame_more_than_an_interval_late_starts_a_new_cadence(scheduler, clock):
    scheduler.request()
    scheduler.flush_frame()
    clock[0] += 0.5  # idle for half a second
    scheduler.request()
    assert scheduler.frame_wait_ms == 0
    scheduler.flush_frame()
    assert scheduler.slot == clock[0]
    clock[0] += 0.004
    scheduler.request()
    assert scheduler.frame_wait_ms == int(sched.FRAME_MS - 4.0)


def test_startup_objects_are_frozen_after_the_first_frame(make_window, monkeypatch, qtbot):
    # a full garbage collection in the middle of a drag cost 50-100 ms (four frames)
    import gc

    from viewer.qt.app import freeze_startup_objects

    calls = []
    monkeypatch.setattr(gc, "collect", lambda *a: calls.append("collect") or 0)
    monkeypatch.setattr(gc, "freeze", lambda: calls.append("freeze"))
    w = make_window()
    freeze_startup_objects(w)
    w.controller.apply({"material": {"specular": 0.3}})
    w.scheduler.flush()
    # from the event loop, once the frame is shown: after the first frame and after
    # the first reference render, each time collected first
    qtbot.waitUntil(lambda: len(calls) == 4, timeout=5000)
    assert calls == ["collect", "freeze"] * 2
    w.controller.apply({"material": {"specular": 0.4}})
    w.scheduler.flush()
    qtbot.wait(50)
    assert len(calls) == 4  # once each, not on every frame


def test_the_window_opens_without_importing_pyqtgraph(tmp_path):
    # pyqtgraph takes 0.2-0.3 s to import: the first frame must not wait for it
    import os
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from viewer.qt.app import create_application, make_window\n"
        "from viewer.qt.settings import Settings\n"
        "from viewer.qt.profile.panel import ProfilePanel\n"
        "app = create_application()\n"
        f"w = make_window(None, None, Settings({str(tmp_path / 's.ini')!r}))\n"
        "w.show()\n"
        "for _ in range(10): app.processEvents()\n"
        "w.scheduler.flush()\n"
        "print('before', 'pyqtgraph' in sys.modules)\n"
        "w.findChildren(ProfilePanel)[0].show()\n"
        "for _ in range(10): app.processEvents()\n"
        "print('after', 'pyqtgraph' in sys.modules)\n"
    )
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert "before False" in out.stdout and "after True" in out.stdout


@pytest.mark.parametrize("uncapped", [False, True])
def test_the_drag_benchmark_drags_the_light_and_the_camera(make_window, uncapped):
    # what the in-app benchmark (python -m viewer --bench-drag) measures; never its timings
    from viewer.qt.bench import drag_benchmark, report

    w = make_window()
    cadence = w.scheduler.frame_ms
    light = drag_benchmark(w, "light", seconds=0.3, event_hz=240, uncapped=uncapped)
    assert light["frames"] >= 2 and light["events"] >= light["frames"] - 1
    assert light["stages"] == ["shade"]  # a light drag never re-rasterizes
    assert light["fps"] > 0.0 and light["uncapped"] is uncapped
    orbit = drag_benchmark(w, "orbit", seconds=0.3, event_hz=240, uncapped=uncapped)
    assert {"transform", "raster", "shade"} <= set(orbit["stages"])
    assert "normals" not in orbit["stages"]  # a camera move never recomputes normals
    assert w.scheduler.frame_ms == cadence  # the cadence is put back
    assert ("capacity" in report(light)) is uncapped
