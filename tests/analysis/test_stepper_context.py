"""Which earlier steps a stepper step builds on: its scanline's P, Q and span."""

import numpy as np

from viewer.analysis.stepper import ScanConversion
from viewer.analysis.stepper_context import StepContext, step_context


def conversion() -> ScanConversion:
    screen = np.array([[1.3, 1.2], [9.7, 3.4], [4.1, 8.8]])
    return ScanConversion(screen, "gouraud", (12, 10), shades=np.eye(3))


def test_a_vertex_step_names_its_vertex_and_no_scanline():
    conv = conversion()
    for k in range(3):
        assert conv.steps[k].kind == "vertex"
        assert step_context(conv, k) == StepContext(k, -1, -1, -1, -1, -1, k)


def test_every_later_step_points_back_to_its_own_scanlines_p_q_and_span():
    conv = conversion()
    pixels = 0
    for k, s in enumerate(conv.steps[3:], start=3):
        ctx = step_context(conv, k)
        assert ctx.row == s.row and ctx.vertex == -1
        assert ctx.pixel == (k if s.kind == "pixel" else -1)
        for j, kind, side in ((ctx.p, "edge", "P"), (ctx.q, "edge", "Q"), (ctx.span, "span", "")):
            if j == -1:
                continue  # not reached yet on this scanline
            assert j <= k and conv.steps[j].row == s.row
            assert conv.steps[j].kind == kind and conv.steps[j].side == side
        if s.kind == "pixel":  # a pixel comes after all three were set up
            assert min(ctx.p, ctx.q, ctx.span) >= 0
            pixels += 1
    assert pixels == int(conv.mask.sum()) > 0
