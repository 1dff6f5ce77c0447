"""The lateral-inhibition model: Mach bands at a ramp-to-plateau knee, none where L is affine."""

import numpy as np
import pytest

from viewer.analysis.perception import (
    REC709,
    LateralInhibition,
    blur,
    gaussian_kernel,
    luminance,
    perceived,
)


def ramp_plateau(n=400, a=150, b=250, lo=50.0, hi=200.0):
    """Samples at x = 0..n-1: lo up to a, linear to hi at b, hi after (knees at a and b)."""
    x = np.arange(n, dtype=np.float64)
    return lo + (hi - lo) * np.clip((x - a) / (b - a), 0.0, 1.0)


def test_luminance_is_rec709_and_grey_maps_to_itself():
    assert REC709.sum() == pytest.approx(1.0)
    rgb = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 10, 10]], dtype=np.uint8)
    np.testing.assert_allclose(luminance(rgb), [0.2126 * 255, 0.7152 * 255, 0.0722 * 255, 10])


def test_kernel_sums_to_one_and_zero_width_is_the_identity():
    for sigma, spacing in ((1.0, 1.0), (6.0, 1.0), (2.5, 1.4142)):
        g = gaussian_kernel(sigma, spacing)
        assert g.size % 2 == 1
        assert g.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(g, g[::-1])  # symmetric: a ramp passes unchanged
    np.testing.assert_array_equal(gaussian_kernel(0.0), [1.0])
    x = np.random.default_rng(1).random(17)
    np.testing.assert_array_equal(blur(x, 0.0), x)


def test_flat_field_is_perceived_flat_up_to_its_ends():
    # reflection at the ends: a uniform field stays uniform everywhere, ends included
    p = perceived(np.full(100, 87.0))
    np.testing.assert_allclose(p, 87.0, atol=1e-12)


def test_linear_ramp_interior_has_no_bands():
    # a symmetric kernel that sums to 1 maps a + b x to itself exactly; only the reflected
    # ends (within 4 sigma_s = 24 samples) see a band
    x = np.arange(200, dtype=np.float64)
    L = 20.0 + 0.9 * x
    p = perceived(L)
    inner = slice(25, -25)
    np.testing.assert_allclose(p[inner], L[inner], atol=1e-9)


def test_ramp_to_plateau_overshoots_and_undershoots_at_the_knees():
    L = ramp_plateau()
    p = perceived(L)
    # bright band: above the bright plateau (200) near the upper knee at x = 250
    top = np.argmax(p)
    assert p[top] > 200.0 + 1.0
    assert 250 <= top <= 250 + 12  # on the plateau side, within two surround widths
    # dark band: below the dark plateau (50) near the lower knee at x = 150
    bottom = np.argmin(p)
    assert p[bottom] < 50.0 - 1.0
    assert 150 - 12 <= bottom <= 150
    # symmetric stimulus, symmetric bands
    assert p[top] - 200.0 == pytest.approx(50.0 - p[bottom], rel=1e-9)
    # and nothing in the middle of the ramp or far out on the plateaus (affine there)
    for i in (200, 20, 380):
        assert p[i] == pytest.approx(L[i], abs=1e-9)


def test_a_wider_or_stronger_inhibition_gives_larger_bands():
    L = ramp_plateau()
    over = [LateralInhibition(1.0, s, 0.5)(L).max() - 200.0 for s in (3.0, 6.0, 12.0)]
    assert over[0] < over[1] < over[2]
    over_k = [LateralInhibition(1.0, 6.0, k)(L).max() - 200.0 for k in (0.2, 0.5, 0.8)]
    assert over_k[0] < over_k[1] < over_k[2]
    # no inhibition: only the centre blur, which never overshoots
    assert LateralInhibition(1.0, 6.0, 0.0)(L).max() <= 200.0 + 1e-12


def test_spacing_keeps_the_widths_in_pixels():
    # the same ramp sampled every 2 px gives the same band height (widths are in pixels)
    fine = ramp_plateau(800, 300, 500)
    coarse = fine[::2]
    a = perceived(fine, spacing=1.0).max()
    b = perceived(coarse, spacing=2.0).max()
    assert a == pytest.approx(b, abs=0.3)


def test_works_along_an_axis_of_an_image():
    L = ramp_plateau()
    img = np.broadcast_to(L, (5, L.size))
    p2 = perceived(img, axis=1)
    np.testing.assert_allclose(p2, np.broadcast_to(perceived(L), p2.shape))


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"centre": -1.0}, "centre"),
        ({"surround": 0.5}, "surround"),
        ({"strength": 1.0}, "strength"),
        ({"strength": -0.1}, "strength"),
    ],
)
def test_bad_parameters_are_rejected_with_their_name(kwargs, word):
    with pytest.raises(ValueError, match=word):
        LateralInhibition(**kwargs)
