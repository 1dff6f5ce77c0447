"""The demonstration stimuli: exact grey levels, and the illusion the model predicts."""

import numpy as np
import pytest

from viewer.analysis.machband import ramp_plateau, stepped_strip
from viewer.analysis.perception import luminance, perceived


def test_stepped_strip_has_n_equal_uniform_steps():
    s = stepped_strip(n_steps=8, width=512, height=40, low=0.0, high=1.0)
    assert s.image.shape == (40, 512, 3) and s.image.dtype == np.uint8
    assert not s.image.flags.writeable
    # grey, uniform down each column, and the row's luminance is its grey level
    assert np.all(s.image == s.image[:1, :, :1])
    np.testing.assert_allclose(luminance(s.image[0]), s.luminance, atol=1e-9)
    levels = np.unique(s.luminance)
    np.testing.assert_array_equal(levels, np.floor(np.linspace(0, 255, 8) + 0.5))
    np.testing.assert_array_equal(s.features, np.arange(1, 8) * 64.0)
    assert np.all(np.bincount(np.searchsorted(levels, s.luminance)) == 64)


def test_each_step_looks_scalloped_although_it_is_flat():
    s = stepped_strip(n_steps=6, width=600)
    p = perceived(s.luminance)
    # inside step 2 (columns 200..299): lighter at its dark neighbour, darker at its light one
    # (the centre blur, 1 px, softens the edge pixels themselves: the band peaks ~2 px in)
    step = p[200:300]
    level = s.luminance[250]
    assert step[:10].max() > level + 1.0  # next to the darker step 1
    assert step[-10:].min() < level - 1.0  # next to the lighter step 3
    assert abs(step[50] - level) < 1e-6  # the middle, 50 px from either edge, is unaffected


def test_ramp_plateau_profile_and_bands():
    s = ramp_plateau(width=512, low=0.2, high=0.8, ramp=(0.375, 0.625))
    xa, xb = s.features
    assert (xa, xb) == (192.0, 320.0)
    lo, hi = 0.2 * 255, 0.8 * 255
    x = s.distance
    expect = np.floor(lo + (hi - lo) * np.clip((x - xa) / (xb - xa), 0, 1) + 0.5)
    np.testing.assert_array_equal(s.luminance, expect)
    p = perceived(s.luminance)
    # the bright band sits just past the upper knee, the dark one just before the lower
    assert p.max() > s.luminance.max() + 1.0
    assert xb - 1 <= x[np.argmax(p)] <= xb + 15
    assert p.min() < s.luminance.min() - 1.0
    assert xa - 15 <= x[np.argmin(p)] <= xa + 1


@pytest.mark.parametrize(
    "call",
    [
        lambda: stepped_strip(n_steps=1),
        lambda: stepped_strip(low=1.5),
        lambda: ramp_plateau(ramp=(0.7, 0.3)),
        lambda: ramp_plateau(width=1),
    ],
)
def test_bad_arguments_are_rejected(call):
    with pytest.raises(ValueError):
        call()
