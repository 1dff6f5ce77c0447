"""Where a step of the scan conversion is in the algorithm: the steps it builds on.

A pixel step of :class:`~viewer.analysis.stepper.ScanConversion` uses the
span set up on its scanline, and that span the scanline's P and Q edge
steps; the stepper's board highlights all of them. :func:`step_context`
finds them by walking back along the scanline (steps are ordered vertices
first, then per scanline P, Q, the span, its pixels left to right).
"""

from __future__ import annotations

from dataclasses import dataclass

from .stepper import ScanConversion


@dataclass(frozen=True)
class StepContext:
    """Where step k is in the algorithm: the steps it builds on (indices, -1: none)."""

    k: int
    row: int  # the current scanline, -1 during the vertex steps
    p: int  # this scanline's P step
    q: int
    span: int
    pixel: int  # the pixel being written (this step), or -1
    vertex: int  # the vertex shown (vertex steps), or -1


def step_context(conv: ScanConversion, k: int) -> StepContext:
    """The context of step ``k`` of ``conv``."""
    s = conv.steps[k]
    if s.kind == "vertex":
        return StepContext(k, -1, -1, -1, -1, -1, s.col)
    p = q = span = -1
    j = k
    while j >= 0 and conv.steps[j].row == s.row:
        t = conv.steps[j]
        if t.kind == "edge" and t.side == "P":
            p = j
        elif t.kind == "edge" and t.side == "Q":
            q = j
        elif t.kind == "span":
            span = j
        j -= 1
    return StepContext(k, s.row, p, q, span, k if s.kind == "pixel" else -1, -1)
