"""The VTK reference during a drag: a preview at reduced resolution, in step with the software.

VTK draws on the GUI thread (its OpenGL context belongs to it), and with
software OpenGL a full reference frame of a few thousand triangles at
800x600 costs more than the rest of a 60 Hz interval after the software
frame, so drawing it on every frame of a drag would halve the software
panel's frame rate (``python -m viewer --bench-drag`` measures both).
Holding the reference back until the hand rests keeps the software panel
fluid but shows two different cameras side by side for as long as the
drag lasts, which is what a student must not see.

So while a drag lasts (a mouse button or a slider held, a burst of wheel
notches) the scheduler has the reference drawn as a *preview*: VTK draws
the same view at 1/k of the width and height, the image is scaled back up
by repeating pixels (the blocks show it is a preview; the panel's label
says so), and it is drawn with every software frame when there is time
left before the next one, else with every other frame. When the hand
rests, the reference is drawn once more at full resolution.

:class:`PreviewPolicy` chooses k, the *preview factor*, at the start of
each drag: the finest factor (1, a full-resolution image, first) whose
measured cost is within :data:`PREVIEW_BUDGET_MS`. A factor not measured
yet is estimated from the nearest measured one by its pixel count. That
is pessimistic for a finer factor and optimistic for a coarser one: a
frame costs partly per pixel and partly per triangle (with software
OpenGL the per-triangle part does not shrink with the image), so a
coarser factor is tried, measured, and kept only if it pays. When even the cheapest preview costs
more than :data:`STALE_MS` (a mesh of a million triangles), no preview is
drawn: the panel is marked stale until the drag ends instead.
"""

from __future__ import annotations

import statistics
from collections import deque

import numpy as np

#: The preview factors tried, finest first: VTK draws 1/k of the width and height.
FACTORS = (1, 2, 3, 4)
#: What a preview may cost, in ms: with two software frames of up to 10 ms it
#: leaves two 60 Hz intervals (33 ms) for the paints and the mouse.
PREVIEW_BUDGET_MS = 12.0
#: Over this, even at the coarsest factor, previews would stall the drag: mark stale.
STALE_MS = 60.0
#: Over budget, a coarser factor is worth it only if it costs less than this many
#: times the cheapest one.
NEARLY = 1.25
#: A factor's cost is the median of its last this many measurements (one slow frame,
#: a shader compiled or the machine busy for a moment, must not change the factor).
KEEP = 5
#: The factor of the first drag, before anything was measured.
FIRST_FACTOR = 2


def preview_size(size: tuple[int, int], factor: int) -> tuple[int, int]:
    """The size VTK draws at for ``factor``: 1/factor of ``size`` (W, H), rounded, at least 1."""
    w, h = size
    return max(1, round(w / factor)), max(1, round(h / factor))


def resample(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``image`` at ``size`` (W, H), each output pixel the input pixel under its centre.

    Output pixel (c, r) has its centre at ((c + 0.5) w / W, (r + 0.5) h / H)
    in the input, which is the pixel it takes: both images cover the same
    view, so a preview scaled up (or the software image scaled down to a
    preview, for the difference) lines up with the full-size image.
    """
    h, w = image.shape[:2]
    W, H = size
    rows = np.minimum(((np.arange(H) + 0.5) * (h / H)).astype(np.intp), h - 1)
    cols = np.minimum(((np.arange(W) + 0.5) * (w / W)).astype(np.intp), w - 1)
    out = image.take(rows, axis=0).take(cols, axis=1)  # two gathers, no index grid
    out.flags.writeable = False
    return out


def preview_note(factor: int) -> str:
    """What the panel's label adds while it shows a preview."""
    return f"preview at 1/{factor} resolution"


#: What the panel's label adds while a drag leaves it showing an older view.
STALE_NOTE = "stale: catches up when the drag ends"


class PreviewPolicy:
    """Which preview factor the drags use, from what previews have cost so far.

    Attributes
    ----------
    enabled
        False: never preview (the reference waits for the drag to end, marked
        stale), as the app did before previews; the benchmark compares both.
    factor
        The factor of the current drag (see :func:`preview_size`).
    stale
        Previews cost too much even at the coarsest factor: the reference
        waits, marked stale.
    """

    def __init__(self) -> None:
        self.enabled = True
        self.factor = FIRST_FACTOR
        self.stale = False
        self._ms: dict[int, deque[float]] = {}
        self._key: object = None  # what the costs were measured for

    @property
    def previews(self) -> bool:
        """Whether drags draw previews at all."""
        return self.enabled and not self.stale

    def record(self, factor: int, ms: float, key: object = None) -> None:
        """A reference was drawn at ``factor`` (1: full size) in ``ms``.

        ``key`` names what the cost depends on (the render size, the mesh,
        the model): costs measured for another key are forgotten. The caller
        leaves out draws that built the mesh (a new mesh, the first frame):
        those cost what a drag's frames do not.
        """
        if key != self._key:
            self._ms.clear()
            self._key = key
        costs = self._ms.setdefault(factor, deque(maxlen=KEEP))
        costs.append(float(ms))
        if factor == self.factor and statistics.median(costs) > 2.0 * PREVIEW_BUDGET_MS:
            # far over (a heavier scene mid-drag): coarser at once, but not stale: that
            # is decided when a drag starts, not in the middle of one
            stale = self.stale
            self.choose()
            self.stale = stale

    def estimate(self, factor: int) -> float | None:
        """The expected cost at ``factor`` in ms; None before anything was measured."""
        return self._estimate(factor) if self._ms else None

    def _estimate(self, factor: int) -> float:
        """:meth:`estimate` once something was measured."""
        if factor in self._ms:
            return statistics.median(self._ms[factor])
        near = min(self._ms, key=lambda k: (abs(k - factor), k))
        # the cost is mostly per pixel, (W / k)(H / k): pessimistic for a finer factor
        return statistics.median(self._ms[near]) * (near / factor) ** 2

    def choose(self) -> int:
        """Pick the factor for a drag that starts now; returns it.

        The finest factor within the budget; when none is, the finest whose
        cost is within :data:`NEARLY` of the cheapest: a frame's cost is
        partly per triangle, so beyond some factor a coarser preview only
        looks worse without being faster.
        """
        if not self._ms:  # nothing measured yet
            self.factor, self.stale = FIRST_FACTOR, False
            return self.factor
        est = {k: self._estimate(k) for k in FACTORS}
        fits = [k for k in FACTORS if est[k] <= PREVIEW_BUDGET_MS]
        cheapest = min(est.values())
        if fits:
            self.factor = fits[0]
        else:
            self.factor = next(k for k in FACTORS if est[k] <= NEARLY * cheapest)
        self.stale = not fits and cheapest > STALE_MS
        return self.factor

    def predicted_ms(self) -> float:
        """What a preview at the current factor is expected to cost (the budget if unknown)."""
        est = self.estimate(self.factor)
        return PREVIEW_BUDGET_MS if est is None else est
