"""Exact figures on tiny synthetic images."""

import math

import numpy as np
import pytest

from viewer.analysis import metrics
from viewer.analysis.metrics import compare, heatmap, interior_mask, legend, object_mask


def _img(h, w, value=(0, 0, 0)):
    return np.broadcast_to(np.array(value, dtype=np.uint8), (h, w, 3)).copy()


def test_identical_images_have_zero_error_and_infinite_psnr():
    a = _img(4, 5, (10, 20, 30))
    c = compare(a, a.copy(), background=(0.0, 0.0, 0.0))
    assert c.overall.max == 0 and c.overall.mean == 0 and c.overall.rmse == 0
    assert math.isinf(c.overall.psnr)
    assert c.coverage_mismatch == 0
    assert not c.diff.flags.writeable and not c.interior.flags.writeable


def test_figures_over_every_sample():
    a = _img(2, 2, (100, 100, 100))
    b = a.copy()
    b[0, 0] = (103, 100, 99)  # d = (-3, 0, +1)
    c = compare(a, b, background=(0.0, 0.0, 0.0))
    samples = np.array([-3, 0, 1] + [0] * 9, dtype=float)
    assert c.overall.max == 3
    assert c.overall.mean == pytest.approx(np.abs(samples).mean())  # 4 / 12
    assert c.overall.rmse == pytest.approx(np.sqrt(np.mean(samples**2)))
    assert c.overall.psnr == pytest.approx(10 * np.log10(255**2 / np.mean(samples**2)))
    assert c.overall.pixels == 4
    # signed keeps the sign of the channel that differs most; absolute its size
    assert c.signed[0, 0] == -3 and c.absolute[0, 0] == 3
    assert c.signed[1, 1] == 0


def test_default_masks_are_pixels_unlike_the_background():
    bg = (0.2, 0.4, 0.6)  # 8-bit (51, 102, 153): round(255 c)
    img = _img(3, 3, (51, 102, 153))
    img[1, 1] = (51, 102, 154)  # one channel off by one level is object
    m = object_mask(img, bg)
    expect = np.zeros((3, 3), bool)
    expect[1, 1] = True
    np.testing.assert_array_equal(m, expect)
    # the background may be given as 8-bit levels too
    np.testing.assert_array_equal(object_mask(img, np.array([51, 102, 153], np.uint8)), expect)


def test_coverage_xor_count_and_fractions():
    a = _img(4, 5)
    b = _img(4, 5)
    a[1:3, 1:3] = 200  # 4 pixels
    b[1:3, 1:4] = 200  # 6 pixels, 2 of them not in a
    c = compare(a, b)
    assert c.coverage_mismatch == 2
    assert c.coverage_fraction == pytest.approx(2 / 20)
    assert c.coverage_fraction_of_object == pytest.approx(2 / 6)


def test_explicit_masks_override_the_background_rule():
    a = _img(3, 3)  # all black: the object is black on black
    m = np.ones((3, 3), bool)
    c = compare(a, a, mask_a=m, mask_b=m)
    assert c.coverage_mismatch == 0
    assert c.interior.all()  # the frame is not a silhouette


def test_interior_excludes_one_pixel_either_side_of_each_silhouette():
    h, w = 9, 9
    a = np.zeros((h, w), bool)
    a[2:7, 2:7] = True  # a 5x5 square
    b = a.copy()
    b[2:7, 6] = False  # b's square is one column narrower
    inner = interior_mask(a, b)
    expect = np.zeros((h, w), bool)
    expect[3:6, 3:5] = True  # a's rim and b's rim (column 5 touches b's edge) are out
    np.testing.assert_array_equal(inner, expect)
    # the 8-neighbourhood: a pixel touching the background only diagonally is excluded
    d = np.ones((3, 3), bool)
    d[0, 0] = False
    assert not interior_mask(d, d)[1, 1]


def test_silhouette_band_covers_both_sides():
    m = np.zeros((1, 6), bool)
    m[0, 3:] = True
    np.testing.assert_array_equal(metrics.silhouette_band(m)[0], [0, 0, 1, 1, 0, 0])


def test_interior_stats_ignore_the_rim():
    a = _img(5, 5)
    a[1:4, 1:4] = 100
    b = a.copy()
    b[1, 1] = 150  # on the rim: a large silhouette error
    b[2, 2] = 101  # the only interior pixel
    c = compare(a, b)
    assert c.interior.sum() == 1 and c.interior[2, 2]
    assert c.inside.max == 1 and c.inside.pixels == 1
    assert c.inside.mean == pytest.approx(1.0)  # 3 samples, each -1
    assert c.overall.max == 50


def test_shape_errors_name_the_argument():
    with pytest.raises(ValueError, match="differ in shape"):
        compare(_img(2, 2), _img(2, 3))
    with pytest.raises(ValueError, match="mask_a"):
        compare(_img(2, 2), _img(2, 2), mask_a=np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="background"):
        compare(_img(2, 2), _img(2, 2), background=(0, 0))


def test_heatmap_signed_is_diverging_around_a_neutral_zero():
    d = np.array([[-2.0, 0.0, 2.0]])
    img = heatmap(d, vmax=2.0)
    assert img.shape == (1, 3, 3) and img.dtype == np.uint8
    np.testing.assert_array_equal(img[0, 0], metrics.DIVERGING[0][1])
    np.testing.assert_array_equal(img[0, 1], metrics.DIVERGING[2][1])
    np.testing.assert_array_equal(img[0, 2], metrics.DIVERGING[-1][1])
    assert img[0, 0, 2] > img[0, 0, 0] and img[0, 2, 0] > img[0, 2, 2]  # blue below, red above


def test_heatmap_absolute_is_sequential_and_saturates():
    d = np.array([[0.0, 1.0, 2.0, 9.0]])
    img = heatmap(d, vmax=2.0)
    np.testing.assert_array_equal(img[0, 0], (0, 0, 0))
    np.testing.assert_array_equal(img[0, 2], metrics.SEQUENTIAL[-1][1])
    np.testing.assert_array_equal(img[0, 3], img[0, 2])
    brightness = img[0].astype(int).sum(axis=1)
    assert brightness[0] < brightness[1] < brightness[2]


def test_heatmap_auto_range_and_mask():
    d = np.zeros((2, 2))
    img = heatmap(d, mask=np.array([[True, False], [True, True]]), outside=(7, 8, 9))
    np.testing.assert_array_equal(img[0, 1], (7, 8, 9))
    np.testing.assert_array_equal(img[0, 0], (0, 0, 0))  # zeros: sequential, no NaN
    with pytest.raises(ValueError, match="vmax"):
        heatmap(d, vmax=0.0)


def test_legend_matches_the_heatmap_colours():
    lg = legend(4.0, signed=True, width=9, height=2, n_ticks=3)
    assert lg.strip.shape == (2, 9, 3) and lg.vmin == -4.0 and lg.vmax == 4.0
    assert [t for t, _ in lg.ticks] == [0.0, 0.5, 1.0]
    assert [s for _, s in lg.ticks] == ["-4", "0", "+4"]
    # the middle column of the strip is the heatmap's zero
    np.testing.assert_array_equal(lg.strip[0, 4], heatmap(np.zeros((1, 1)), 4.0, signed=True)[0, 0])
    seq = legend(2.0, signed=False, width=4)
    assert seq.vmin == 0.0 and seq.ticks[-1] == (1.0, "2")
