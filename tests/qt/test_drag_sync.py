"""The VTK reference follows a drag: previews at reduced resolution, in step with the software.

* The scheduler draws a preview in the same tick as the software frame
  when it fits before the next frame's slot, else with every other frame,
  and the full reference only when the hand rests (time is faked: these
  check the arithmetic, never the machine's timing).
* (The preview policy itself, which factor and when stale, is tested in
  tests/analysis/test_preview.py.)
* In the window, during a drag both panels show the same scene state, the
  reference labelled as a preview; the difference page's figures say
  "preliminary"; after the drag everything is drawn in full.
"""

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtTest import QTest

from tests.qt.helpers import settle
from viewer.analysis import preview as pv
from viewer.qt import scheduler as sched

INTERVAL = sched.FRAME_MS / 1e3


# ------------------------------------------------------- the scheduler
class Recorder:
    """The two render functions of a page with a reference, and how long each takes."""

    def __init__(self, clock, frame_ms=5.0, deferred_ms=10.0):
        self.clock, self.frame_ms, self.deferred_ms = clock, frame_ms, deferred_ms
        self.calls: list[str] = []
        self.scheduler = None

    def frame(self) -> bool:
        self.calls.append("frame")
        self.clock[0] += self.frame_ms / 1e3
        return True

    def deferred(self) -> None:
        self.calls.append("preview" if self.scheduler.previewing else "full")
        self.clock[0] += self.deferred_ms / 1e3


@pytest.fixture
def pair(qtbot, clock):
    def make(frame_ms=5.0, deferred_ms=10.0, predicted_ms=8.0):
        r = Recorder(clock, frame_ms, deferred_ms)
        s = sched.FrameScheduler(r.frame, r.deferred)
        r.scheduler = s
        for k in pv.FACTORS:  # every factor costs the same: the finest, 1, is chosen
            s.preview.record(k, predicted_ms)
        made.append(s)
        return r, s

    made = []
    yield make
    for s in made:
        s.stop()


def drag_frames(r, s, clock, n):
    """n frames of a drag at 60 Hz: a change 2 ms after each slot, then its frame."""
    s.begin_interaction()
    start = clock[0]
    for k in range(n):
        clock[0] = max(clock[0], start + k * INTERVAL)
        s.request()
        s.flush_frame()
        clock[0] += 0.002


def test_a_preview_that_fits_goes_with_every_frame(pair, clock):
    r, s = pair(frame_ms=3.0, deferred_ms=8.0, predicted_ms=8.0)  # 3 + 8 + paints < 16.7
    drag_frames(r, s, clock, 6)
    assert r.calls == ["frame", "preview"] * 6  # in the same tick: painted together
    assert s.previews == 6 and s.deferred_runs == 0


def test_a_preview_within_two_intervals_goes_with_every_frame(pair, clock):
    """6 + 14 ms (+ paints) is over one 60 Hz interval but within two: both panels
    move in step, every frame with its preview, at 30 frames a second or more."""
    r, s = pair(frame_ms=6.0, deferred_ms=14.0, predicted_ms=14.0)
    drag_frames(r, s, clock, 8)
    assert r.calls == ["frame", "preview"] * 8


def test_a_preview_that_does_not_fit_goes_with_every_other_frame(pair, clock):
    r, s = pair(frame_ms=6.0, deferred_ms=28.0, predicted_ms=28.0)  # 6 + 28 > 2 x 16.7
    drag_frames(r, s, clock, 8)
    # a frame without a preview leaves the reference one interval behind: the next has one
    assert r.calls == ["frame", "frame", "preview"] * 4


def test_the_full_reference_waits_until_the_hand_rests(pair, clock):
    r, s = pair()
    drag_frames(r, s, clock, 3)
    assert s.deferred_runs == 0
    clock[0] += 0.5 * sched.SETTLE_MS / 1e3  # the hand rests, still down, not long enough
    s.tick_deferred()
    assert s.deferred_runs == 0
    clock[0] += sched.SETTLE_MS / 1e3
    s.tick_deferred()
    assert s.deferred_runs == 1 and r.calls[-1] == "full"
    r.calls.clear()
    s.request()
    s.flush_frame()
    s.end_interaction()  # let go: the full reference at once, no settling wait
    s.flush()
    assert r.calls[-1] == "full"


def test_a_paused_hand_gets_its_preview_from_the_timer(pair, clock):
    r, s = pair(frame_ms=6.0, deferred_ms=28.0, predicted_ms=28.0)
    s.begin_interaction()
    s.request()
    s.flush_frame()  # the first frame: the preview does not fit, and it is not behind
    assert r.calls == ["frame"]
    assert s.deferred_wait_ms is not None and s.deferred_wait_ms <= round(sched.FRAME_MS)
    clock[0] += INTERVAL
    s.tick_deferred()  # no frame followed within an interval: the preview alone
    assert r.calls == ["frame", "preview"]


def test_the_full_reference_waits_for_the_frame_to_be_painted(pair, clock):
    """VTK never holds a software frame off the screen: the slow part waits until the
    frame is painted (the first one's window is exposed later), at most PAINT_WAIT_MS."""
    r, s = pair()
    painted = [False]
    s.painted = lambda: painted[0]
    s.request()
    s.flush_frame()
    s.tick_deferred()  # the frame is not on screen yet: the slow part waits
    assert r.calls == ["frame"] and s.deferred_wait_ms is not None
    painted[0] = True
    s.tick_deferred()
    assert r.calls == ["frame", "full"]
    painted[0] = False  # a frame that is never painted (a hidden page) waits a bounded time
    s.request()
    s.flush_frame()
    s.tick_deferred()
    assert r.calls[-1] == "frame"
    clock[0] += sched.PAINT_WAIT_MS / 1e3
    s.tick_deferred()
    assert r.calls[-1] == "full"


def test_without_previews_the_reference_waits_as_it_used_to(pair, clock):
    r, s = pair()
    s.preview.enabled = False
    drag_frames(r, s, clock, 4)
    assert r.calls == ["frame"] * 4
    s.end_interaction()
    s.flush()
    assert r.calls[-1] == "full" and s.previews == 0


# ------------------------------------------------------------ the window
def _force_factor(w, factor, monkeypatch):
    """Make the window's drags preview at ``factor``, whatever this machine's timings."""
    policy = w.scheduler.preview
    for k in range(1, factor):
        policy.record(k, 4.0 * pv.PREVIEW_BUDGET_MS)
    policy.record(factor, 0.5 * pv.PREVIEW_BUDGET_MS)
    monkeypatch.setattr(policy, "record", lambda *_: None)  # the drag's own costs: ignored
    _no_cadence(w, monkeypatch)


def _no_cadence(w, monkeypatch):
    """Every frame finds the reference a whole interval behind (so a preview goes with
    each), and the hand never rests mid-drag, however slow this machine's frames are."""
    w.scheduler.frame_ms = 0.0
    monkeypatch.setattr(sched, "SETTLE_MS", 60_000)


def _orbit(w, vp, steps, check):
    """An orbit drag in ``vp``; ``check()`` after each move has rendered its frame."""
    c = vp.rect().center()
    QTest.mousePress(vp, Qt.LeftButton, Qt.NoModifier, c)
    for k in range(1, steps + 1):
        QTest.mouseMove(vp, c + QPoint(6 * k, 2 * k))
        assert w.scheduler.flush_frame()
        check()
    QTest.mouseRelease(vp, Qt.LeftButton, Qt.NoModifier, c + QPoint(6 * steps, 2 * steps))


def test_both_panels_show_one_camera_during_a_drag(make_window, monkeypatch):
    from viewer.reference import reference_renderer

    w = make_window({"mesh": {"resolution": 40}})
    _force_factor(w, 2, monkeypatch)
    sw_vp, ref_vp = w.page.viewports()
    rr = reference_renderer(w.controller.scene)
    size = tuple(w.controller.scene.config.render.size)
    full = w.scheduler.deferred_runs

    def check():
        # drawn in the same tick as the software frame: the state both panels show
        assert w.page.shown_version == w.controller.reference_version
        assert w.page.preview_size == pv.preview_size(size, 2)
        assert rr.last_image.shape[:2] == pv.preview_size(size, 2)[::-1]  # VTK drew it small
        assert ref_vp.image_array().shape[:2] == size[::-1]  # and it fills the panel
        assert ref_vp.label.endswith("preview at 1/2 resolution")
        assert w.page.reference_stale()  # the tools wait for the full image

    camera0 = w.controller.scene.config.camera
    _orbit(w, sw_vp, 5, check)
    assert w.scheduler.deferred_runs == full  # no full frame during the drag
    assert w.controller.scene.config.camera != camera0
    settle(w)
    assert w.page.preview_size is None and not w.page.reference_stale()
    assert "preview" not in ref_vp.label
    assert np.array_equal(ref_vp.image_array(), rr.render(w.controller.reference_model()))
    # the preview is the same view: it matches the full image, up to its blocks
    small = rr.render(w.controller.reference_model(), size=pv.preview_size(size, 2))
    up = pv.resample(small, size).astype(int)
    assert np.mean(np.abs(up - ref_vp.image_array().astype(int))) < 3.0


def test_the_difference_follows_a_drag_marked_preliminary(make_window, monkeypatch):
    w = make_window({"mesh": {"resolution": 40}}, mode="diff")
    _force_factor(w, 2, monkeypatch)
    page = w.page
    seen = []

    def check():
        seen.append(page.preliminary)
        assert page.shown_version == w.controller.reference_version
        assert "Preliminary" in page.figures.text()
        assert page.heat.label.endswith("preview at 1/2 resolution")

    _orbit(w, page.primary(), 4, check)
    assert seen == [True] * 4
    settle(w)
    assert not page.preliminary and "Preliminary" not in page.figures.text()
    assert page.comparison.inside.max <= 2  # the full comparison, as before


def test_a_reference_too_dear_to_preview_is_marked_stale(make_window, monkeypatch):
    from viewer.reference import reference_renderer

    w = make_window({"mesh": {"resolution": 40}})
    policy = w.scheduler.preview
    policy.record(1, 1000.0)
    policy.record(4, 2.0 * pv.STALE_MS)
    _no_cadence(w, monkeypatch)
    sw_vp, ref_vp = w.page.viewports()
    rr = reference_renderer(w.controller.scene)
    renders = rr.stats["renders"]
    marks = []

    def check():
        marks.append((w.page.marked_stale, pv.STALE_NOTE in ref_vp.label))

    _orbit(w, sw_vp, 3, check)
    assert marks == [(True, True)] * 3 and rr.stats["renders"] == renders
    settle(w)
    assert not w.page.marked_stale and pv.STALE_NOTE not in ref_vp.label
    assert rr.stats["renders"] == renders + 1 and not w.page.reference_stale()


def test_the_reference_size_is_the_view_at_another_resolution():
    # the renderer's own contract: same view, another size, cached by size
    from viewer.reference import reference_renderer
    from viewer.scene import Scene

    scene = Scene({"mesh": {"resolution": 24}, "render": {"size": [160, 120]}})
    rr = reference_renderer(scene)
    full = rr.render()
    half = rr.render(size=(80, 60))
    assert full.shape == (120, 160, 3) and half.shape == (60, 80, 3)
    n = rr.stats["renders"]
    assert rr.render(size=(80, 60)) is half and rr.stats["renders"] == n
    assert rr.render() is not full and rr.stats["renders"] == n + 1  # the size is in the key
    covered = np.any(full > 0, axis=-1)
    assert np.mean(covered[::2, ::2] == np.any(half > 0, axis=-1)) > 0.97
    with pytest.raises(ValueError):
        rr.render(size=(0, 10))


def test_costs_measured_for_another_size_or_mesh_are_forgotten():
    policy = pv.PreviewPolicy()
    policy.record(1, 3.0, key=((400, 300), 962))  # a full frame while the window was small
    assert policy.choose() == 1
    policy.record(1, 30.0, key=((800, 600), 962))
    assert policy.estimate(1) == 30.0 and policy.choose() == 2


def test_the_drag_benchmark_reports_both_panels_and_their_lag(make_window):
    # what python -m viewer --bench-drag prints for the reference; never its timings
    from viewer.qt.bench import drag_benchmark, report

    w = make_window()
    assert w.mode == "side-by-side"
    drag_benchmark(w, "orbit", seconds=0.3, event_hz=240)  # the first orbit frames compile
    settle(w)
    result = drag_benchmark(w, "orbit", seconds=0.6, event_hz=240)
    assert result["frames"] >= 2 and result["reference_frames"] >= 1
    median, worst = result["lag_ms"]
    assert 0.0 <= median <= worst
    assert "reference" in report(result) and "lag behind the software panel" in report(result)
    w.set_view_mode("software")  # no reference on the page: no lag to report
    settle(w)
    alone = drag_benchmark(w, "light", seconds=0.3, event_hz=240)
    assert alone["lag_ms"] is None and "lag" not in report(alone)
