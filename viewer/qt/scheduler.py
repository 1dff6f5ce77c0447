"""Render on demand: at most one software frame per displayed frame, the reference deferred.

Nothing renders while idle. A change calls :meth:`FrameScheduler.request`,
which arms one single-shot timer; more changes before it fires (a burst of
slider or mouse events) only set the flag again, so they render once.
The first change after idle renders at once; a burst renders on a fixed
60 Hz cadence counted from that first frame. Each frame is due one
interval after the slot of the frame before, not after the moment that
frame's timer happened to fire: timer wake-ups are late by a fraction of a
millisecond, and counting from them would lose those fractions every frame
(58 frames a second instead of 60). A frame late by less than an interval
keeps the cadence; a later one (after idle, or a slow frame) starts a new
one.

The slow part of a frame (the VTK reference, the difference heat map) is
*deferred*: it runs after the fast frame. While the user interacts (a
mouse drag, a slider held down, a burst of wheel events) it is drawn as a
*preview* (:mod:`viewer.analysis.preview`: VTK at reduced resolution) in the same tick
as the software frame, before either is painted, so both panels show the
same camera and lights on screen together. A preview goes with every
software frame when frame, preview and paints fit in two frame intervals
(:data:`LOCKSTEP_SLOTS`): the two panels then move in step, at 30 frames
a second or more, the software panel giving up what the preview costs.
A preview that does not fit goes with every other frame (when the
reference is a whole interval behind), so the reference keeps at least
half the software panel's rate. The full-resolution work waits until :data:`SETTLE_MS` after the
last change (the hand rests, or lets go); without an interaction it runs
right after the software frame.

Both render functions run on the GUI thread: VTK's OpenGL context belongs
to the thread that made it. The deferred function learns whether it is
drawing a preview from :attr:`FrameScheduler.previewing`.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable

from PySide6.QtCore import QObject, Qt, QTimer, Signal

from ..analysis.preview import PreviewPolicy

FRAME_MS = 1000.0 / 60.0
#: The slow part waits at most this long for the fast frame to reach the screen.
PAINT_WAIT_MS = 250.0
#: The slow work (the full-resolution reference, the tools' settled work) waits this
#: long after the last change of an interaction: the hand rests.
SETTLE_MS = 100
#: Time kept free for painting both panels when deciding whether a preview fits a frame.
PAINT_MS = 4.0
#: A preview goes with a frame when both fit in this many frame intervals (2: both
#: panels in step at 30 frames a second or more; beyond, with every other frame).
LOCKSTEP_SLOTS = 2


class FrameScheduler(QObject):
    """Coalesces render requests.

    Parameters
    ----------
    render_frame
        Renders and shows the fast part; returns True when slow (deferred)
        work is now due.
    render_deferred
        Renders the slow part: a preview of it while :attr:`previewing`.

    Signals
    -------
    frame_done
        A software frame was rendered.
    preview_done
        A preview of the slow part was drawn (during an interaction).
    deferred_done
        The slow part was drawn in full.
    interaction_started
        A drag began (a slider, the camera, a light): undo counts it as a new step.
    """

    frame_done = Signal()
    interaction_started = Signal()
    preview_done = Signal()
    deferred_done = Signal()

    def __init__(
        self,
        render_frame: Callable[[], bool],
        render_deferred: Callable[[], None],
        parent: QObject | None = None,
    ):
        super().__init__(parent)
        #: the page's fast part (the drag benchmark wraps it to time whole frames)
        self.render_frame = render_frame
        self._render_deferred = render_deferred
        self._timer = QTimer(self, singleShot=True, timerType=Qt.PreciseTimer)
        self._timer.timeout.connect(self.tick)
        self._deferred = QTimer(self, singleShot=True)
        self._deferred.timeout.connect(self.tick_deferred)
        self._in_tick = False
        self._slot = -1e9  # when the last frame was due, in perf_counter seconds
        self.frame_ms = FRAME_MS  # the cadence (the drag benchmark's capacity run sets 0)
        self._last_change = 0.0
        self._drags = 0
        self._deferred_due = False
        self._touched = False
        self._behind_since: float | None = None  # first change the reference has not drawn
        self._shown_without_preview = 0  # software frames of a drag shown with no preview
        self.preview = PreviewPolicy()
        self.previewing = False  # True while render_deferred draws a preview
        #: () -> bool: has the last software frame been painted? The slow part waits
        #: for it (at most PAINT_WAIT_MS), so a frame is never held off the screen by
        #: VTK: the first one, whose window is exposed only later, least of all.
        self.painted: Callable[[], bool] | None = None
        self._frame_end = 0.0
        self._tick_start = 0.0  # when the frame being rendered began
        self.frames = 0  # software frames rendered
        self.deferred_runs = 0  # deferred renders in full
        self.previews = 0  # previews drawn
        self.frame_times: deque[float] = deque(maxlen=120)

    # ---------------------------------------------------------------- API
    def request(self) -> None:
        """Something changed: render the next frame (once, however many calls)."""
        self._last_change = time.perf_counter()
        if self._behind_since is None:
            self._behind_since = self._last_change
        if self._in_tick:
            return  # the frame being rendered already sees this change
        if not self._timer.isActive():
            wait = self.frame_ms - 1e3 * (time.perf_counter() - self._slot)
            self._timer.start(max(0, int(wait)))  # whole ms, rounded down: never a frame late

    def begin_interaction(self) -> None:
        """A drag started: the deferred work is previewed until it settles."""
        if not self.interacting:
            self.preview.choose()  # once per drag: the factor stays while it lasts
            self.interaction_started.emit()
        self._drags += 1

    def end_interaction(self) -> None:
        self._drags = max(0, self._drags - 1)
        self._last_change = time.perf_counter()
        if self._deferred_due and not self._timer.isActive():
            self._deferred.start(int(self.settle_left_ms()))

    def touch(self) -> None:
        """A discrete interaction event (a wheel notch): defer the slow work like a drag."""
        if not self.interacting:
            self.preview.choose()
        self._last_change = time.perf_counter()
        self._touched = True

    @property
    def dragging(self) -> bool:
        """A drag is held: a mouse button or a slider is down."""
        return self._drags > 0

    @property
    def interacting(self) -> bool:
        """A drag is held, or a wheel burst is recent."""
        return self._drags > 0 or self._touched

    def settle_left_ms(self) -> float:
        """How long the slow work must still wait (0: it may run now): :data:`SETTLE_MS`
        after the last change of an interaction, 0 without one."""
        if not self.interacting:
            return 0.0
        return max(0.0, SETTLE_MS - 1e3 * (time.perf_counter() - self._last_change))

    @property
    def frame_due(self) -> bool:
        """A software frame is on its way (requested, its timer running)."""
        return self._timer.isActive()

    @property
    def pending(self) -> bool:
        return self._timer.isActive() or self._deferred.isActive()

    def flush_frame(self) -> bool:
        """Render the pending software frame now (not the deferred work); False if none."""
        if not self._timer.isActive():
            return False
        self._timer.stop()
        self.tick()
        return True

    def flush(self) -> None:
        """Run whatever is pending now, the deferred work included (tests, exports)."""
        self.flush_frame()
        if self._deferred.isActive() or self._deferred_due:
            self._deferred.stop()
            self._run_deferred()

    def stop(self) -> None:
        """Stop both timers: no frame and no deferred work runs until the next request."""
        self._timer.stop()
        self._deferred.stop()

    @property
    def frame_wait_ms(self) -> int | None:
        """The wait the pending software frame was scheduled with, in ms; None if none is."""
        return self._timer.interval() if self._timer.isActive() else None

    @property
    def deferred_wait_ms(self) -> int | None:
        """The wait the deferred work was armed with, in ms; None if it is not armed."""
        return self._deferred.interval() if self._deferred.isActive() else None

    @property
    def slot(self) -> float:
        """When the last software frame was due (``time.perf_counter`` seconds): the
        cadence counts the next interval from here."""
        return self._slot

    def fps(self, window_s: float = 1.0) -> float | None:
        """Frames per second over the last ``window_s``; None when idle."""
        now = time.perf_counter()
        recent = [t for t in self.frame_times if now - t <= window_s]
        if len(recent) < 2 or now - recent[-1] > 0.5:
            return None
        return (len(recent) - 1) / max(recent[-1] - recent[0], 1e-9)

    # ------------------------------------------------------------ the timers
    def tick(self) -> None:
        """Render one software frame now: what the frame timer does when it fires
        (:meth:`flush_frame` does it only for a frame that is pending)."""
        # the interval is counted from the *slot* a frame was due in, not from when
        # it rendered or finished: a frame that takes 8 ms still allows 60 frames per
        # second, not 1000 / (16 + 8), and timer latency does not add up
        now = time.perf_counter()
        self._tick_start = now
        slot = self._slot + self.frame_ms / 1e3
        self._slot = slot if abs(now - slot) < self.frame_ms / 1e3 else now
        self._in_tick = True
        try:
            due = self.render_frame()
        finally:
            self._in_tick = False
        now = time.perf_counter()
        self.frames += 1
        self.frame_times.append(now)
        self._frame_end = now
        self.frame_done.emit()
        if due or self._deferred_due:
            self._deferred_due = True
            if self.settle_left_ms() > 0.0 and self._preview_now():
                self._run_preview()  # before either panel is painted: they show one state
            elif self.preview.previews and self._behind_since is not None:
                self._shown_without_preview += 1
            self._arm_deferred()

    def _preview_now(self) -> bool:
        """Whether the preview should be drawn with the frame just rendered."""
        if not self.preview.previews or self._behind_since is None:
            return False
        now = time.perf_counter()
        if self._shown_without_preview >= 1 or 1e3 * (now - self._behind_since) >= self.frame_ms:
            return True  # the reference is a frame (an interval) behind: it goes with this one
        # frame, preview and paints within two intervals of the tick's start: a preview may
        # delay the next frame by one interval, so both panels move in step at >= 30 fps
        slack_ms = LOCKSTEP_SLOTS * self.frame_ms - 1e3 * (now - self._tick_start)
        return slack_ms >= self.preview.predicted_ms() + PAINT_MS

    def _arm_deferred(self) -> None:
        wait = self.settle_left_ms()
        if wait > 0.0 and self.preview.previews and self._behind_since is not None:
            # no preview went with this frame: if no frame follows within an interval
            # (the hand paused, still down), the timer draws it alone
            wait = min(wait, self.frame_ms)
        self._deferred.start(int(wait + 0.5))

    def tick_deferred(self) -> None:
        """What the deferred timer does when it fires: a preview while the hand moves,
        the full slow part once it rests and the frame is painted, else wait again."""
        if self._timer.isActive():  # a newer frame is coming; it re-arms the slow work
            return
        wait = self.settle_left_ms()
        if wait > 0.0:
            if self.preview.previews and self._behind_since is not None:
                self._run_preview()
            self._deferred.start(max(1, int(wait + 0.5)))
            return
        waited_ms = 1e3 * (time.perf_counter() - self._frame_end)
        if self.painted is not None and not self.painted() and waited_ms < PAINT_WAIT_MS:
            self._deferred.start(5)  # the frame first: its paint is queued, or its expose
            return
        self._run_deferred()

    def _run_preview(self) -> None:
        self._behind_since = None
        self._shown_without_preview = 0
        self.previewing = True
        try:
            self._render_deferred()
        finally:
            self.previewing = False
        self.previews += 1
        self.preview_done.emit()

    def _run_deferred(self) -> None:
        self._shown_without_preview = 0
        self._deferred_due = False
        self._touched = False
        self._behind_since = None
        self._render_deferred()
        self.deferred_runs += 1
        self.deferred_done.emit()
