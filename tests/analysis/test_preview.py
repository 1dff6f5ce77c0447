"""The preview policy and the resampling of a preview (no Qt, no VTK: the numbers only).

* The policy picks the finest factor within its budget, and marks the
  reference stale instead when even the cheapest preview is too dear.
* A preview scaled up repeats pixels, and any resampling takes the input
  pixel under each output pixel's centre, so both images show the same view.
"""

import numpy as np
import pytest

from viewer.analysis import preview as pv


# ------------------------------------------------------------- the policy
def test_the_first_drag_previews_at_half_resolution():
    policy = pv.PreviewPolicy()
    assert policy.choose() == pv.FIRST_FACTOR == 2 and not policy.stale
    assert pv.preview_note(2) == "preview at 1/2 resolution"


def test_the_finest_factor_within_the_budget_is_chosen():
    policy = pv.PreviewPolicy()
    policy.record(1, 0.5 * pv.PREVIEW_BUDGET_MS)  # a full frame is cheap (a small mesh)
    assert policy.choose() == 1 and policy.previews
    policy = pv.PreviewPolicy()
    policy.record(1, 20.0)  # 800x600, 20k triangles, software OpenGL
    # 20 / 4 = 5 ms estimated at 1/2 by the pixel count: within 12 ms
    assert policy.choose() == 2
    policy.record(2, 14.0)  # measured: dearer than estimated (the per-triangle part)
    assert policy.estimate(3) == pytest.approx(14.0 * 4 / 9)
    assert policy.choose() == 3


def test_over_budget_a_coarser_factor_must_pay_for_itself():
    policy = pv.PreviewPolicy()
    for k, ms in ((1, 30.0), (2, 18.0), (3, 14.0), (4, 13.0)):
        policy.record(k, ms)
    # none fits 12 ms; 1/4 is the cheapest, but 1/3 costs less than 1.25 times it
    assert policy.choose() == 3 and not policy.stale


def test_a_scene_too_dear_to_preview_is_marked_stale():
    policy = pv.PreviewPolicy()
    policy.record(1, 900.0)
    policy.record(4, 2.0 * pv.STALE_MS)
    policy.choose()
    assert policy.stale and not policy.previews
    cheap = pv.PreviewPolicy()
    cheap.enabled = False
    cheap.record(1, 1.0)
    assert cheap.choose() == 1 and not cheap.stale and not cheap.previews  # never previews


def test_one_slow_frame_does_not_change_the_factor():
    policy = pv.PreviewPolicy()
    for ms in (9.0, 9.5, 250.0, 9.2, 9.1):  # a shader compiled, or the machine was busy
        policy.record(2, ms)
    assert policy.estimate(2) == pytest.approx(9.2)
    assert policy.choose() == 2


def test_a_preview_far_over_budget_coarsens_at_once():
    policy = pv.PreviewPolicy()
    policy.choose()
    policy.record(2, 3.0 * pv.PREVIEW_BUDGET_MS)
    assert policy.factor > 2


# ------------------------------------------------------------ resampling
def test_resample_repeats_pixels_and_keeps_the_view():
    small = np.arange(3 * 4 * 3, dtype=np.uint8).reshape(3, 4, 3)
    big = pv.resample(small, (8, 6))
    assert big.shape == (6, 8, 3) and not big.flags.writeable
    assert np.array_equal(big, np.repeat(np.repeat(small, 2, axis=0), 2, axis=1))
    # down: each output pixel is the input pixel under its centre (1/3: the middle one)
    full = np.arange(9 * 12, dtype=np.int32).reshape(9, 12)
    assert np.array_equal(pv.resample(full, (4, 3)), full[1::3, 1::3])
    assert pv.preview_size((801, 600), 2) == (400, 300)
    assert pv.preview_size((3, 2), 4) == (1, 1)
