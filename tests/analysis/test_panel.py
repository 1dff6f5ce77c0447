"""The export composer: fixed difference scale, the figures it prints, captions that wrap."""

import numpy as np
import pytest

from viewer.analysis.metrics import compare
from viewer.analysis.panel import (
    DIFF_SCALE,
    Shots,
    compose,
    diff_heat,
    diff_lines,
    differing,
)
from viewer.imageio import caption, text_font, wrap_text


def pair(bump: int, extra: int = 0, width: int = 60):
    """Two 40 x ``width`` images of a grey square; ``b`` darker by ``bump`` levels inside, and
    by ``extra`` more on one pixel in the middle."""
    a = np.zeros((40, width, 3), np.uint8)
    a[5:35, 10:50] = 120
    b = a.copy()
    b[5:35, 10:50] -= bump
    b[20, 30] -= extra
    return a, b


def test_the_difference_scale_does_not_follow_the_image():
    # the same one-level difference, beside a 1-level and beside a 30-level maximum:
    # an autoscale would paint the first full red; a fixed scale paints both the same
    quiet = compare(*pair(1))
    loud = compare(*pair(1, extra=29))
    h1, h2 = diff_heat(quiet), diff_heat(loud)
    assert np.array_equal(h1[10, 20], h2[10, 20])
    # and it is faint: a sixteenth of the way from neutral grey to full red
    assert abs(int(h1[10, 20, 0]) - 225) <= 3 and int(h1[10, 20, 2]) > 200
    assert np.array_equal(h2[20, 30], diff_heat(compare(*pair(30)))[20, 30])  # saturated


def test_the_figures_name_the_max_and_the_differing_pixels():
    cmp = compare(*pair(1, extra=29))
    n, total = differing(cmp)
    assert total == 28 * 38  # the square's interior: 30x40 eroded by one pixel each side
    assert n == total  # every interior pixel differs by at least one level
    lines = diff_lines(cmp)
    assert lines[0].startswith(f"Colour scale fixed at ±{DIFF_SCALE:g} levels")
    assert f"max 30 levels (beyond ±{DIFF_SCALE:g}: saturated) · {n:,} px differ" in lines[1]
    assert "Coverage: 0 px" in lines[2]
    same = diff_lines(compare(*pair(0)))
    assert "max 0 levels · 0 px differ" in same[1]


def test_a_diff_picture_is_the_heat_map_over_its_legend():
    a, b = pair(2, width=240)  # wide enough for the caption on one line
    shots = Shots(software=a, reference=b)
    pic = compose("diff", shots)
    heat = diff_heat(compare(a, b))
    assert pic.shape[1] == 240 and pic.shape[0] > 40
    assert np.array_equal(pic[25:40], heat[25:40])  # below the caption: the heat map itself
    assert not np.array_equal(compose("diff", shots, diff_scale=4.0), pic)


def test_side_by_side_and_triptych_are_labelled_views_in_a_row():
    a, b = pair(2)
    shots = Shots(software=a, reference=b, triptych=(a, b, a), labels={"software": "S"})
    sbs = compose("side-by-side", shots)
    assert sbs.shape == (40, 2 * 60 + 4, 3)
    assert np.array_equal(sbs[30:, 64 + 4 :], b[30:, 4:])  # under the caption: the image
    trip = compose("triptych", shots)
    assert trip.shape == (40, 3 * 60 + 2 * 4, 3)
    assert np.array_equal(compose("software", shots), a)
    with pytest.raises(ValueError, match="needs the reference"):
        compose("diff", Shots(software=a))
    with pytest.raises(ValueError, match="must be one of"):
        compose("window", shots)


def test_wrapping_keeps_phrases_whole():
    font = text_font()
    label = "Software · Gouraud · perspective-correct · Blinn-Phong"
    width = font.getlength("Software · Gouraud") + 1
    lines = wrap_text(label, font, width)
    assert lines[0] == "Software · Gouraud" and len(lines) >= 2
    assert " · ".join(lines) == label  # nothing lost, no separator at a line's end or start
    assert all(not ln.startswith("·") and not ln.endswith("·") for ln in lines)
    # a caption on an image too narrow for one line: two lines, the band twice as tall
    img = np.full((60, 120, 3), 90, np.uint8)
    one = caption(img, "Flat")
    two = caption(img, label)
    rows = [int(np.count_nonzero((c[:, 2] < 60).all(axis=-1))) for c in (one, two)]
    assert rows[1] >= 2 * rows[0] - 4
