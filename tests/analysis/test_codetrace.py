"""The code behind a pixel: the textbook lines it ran, the branch taken, the values recorded.

The trace re-runs the textbook for one pixel; its colour must be the
textbook picture's at that pixel (within one 8-bit level: the scanline's
incremental updates start at the pixel's row instead of the triangle's
top, which changes the last bits) and its values must be the inspector's
terms at that pixel.
"""

from collections import Counter

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis import codetrace as ct
from viewer.analysis.inspector import inspect
from viewer.render import textbook as tb
from viewer.render.pipeline import Renderer

SIZE = [64, 48]
#: two lights, one from the upper right front, one from the lower left: every pixel of
#: the sphere is lit by one and (mostly) not by the other
LIGHTS = [
    {"kind": "directional", "position": [1.0, 1.0, 1.0]},
    {"kind": "point", "position": [-3.0, -2.0, 0.5], "color": [0.6, 0.7, 1.0]},
]


def scene(shading="phong", illumination="phong", **render):
    return make_scene(
        mesh={"source": "sphere", "resolution": 14},
        render={"size": SIZE, "shading": shading, "illumination": illumination, **render},
        lights=LIGHTS,
    )


def line_with(name: str, text: str) -> int:
    """The line number in textbook.py of the line of function ``name`` holding ``text``."""
    lst = ct.listing(name, "")
    return lst.first_line + next(i for i, s in enumerate(lst.lines) if text in s)


def covered_pixels(sc, step=5):
    picture = tb.draw(sc)
    rows, cols = np.nonzero(picture.source >= 0)
    return picture, list(zip(cols[::step], rows[::step], strict=True))


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_the_traced_pixel_is_the_textbook_pixel(shading):
    sc = scene(shading)
    picture, pixels = covered_pixels(sc, step=7)
    assert len(pixels) > 20
    write = line_with(shading, "image[")
    for x, y in pixels:
        t = ct.trace(sc, x, y, int(picture.source[y, x]))
        assert t.covered and t.source == picture.source[y, x]
        want = picture.image[y, x].astype(int)
        assert np.abs(t.color.astype(int) - want).max() <= 1, (x, y)
        # the value recorded on the line that writes the pixel is that colour
        (hit,) = [h for h in t.hits if h.line == write]
        np.testing.assert_array_equal(hit.values["image[y, x]"], t.color)


def test_phongs_specular_line_runs_only_for_a_light_in_front():
    sc = scene("phong")
    _picture, pixels = covered_pixels(sc, step=3)
    r = Renderer(sc)
    specular_call = line_with("illuminate", "S = specular(")
    skip = line_with("illuminate", "continue")
    seen = {True: 0, False: 0}
    for x, y in pixels:
        insp = inspect(r, x, y)
        t = ct.trace(sc, x, y, insp.source)
        (lit,) = t.lights  # Phong: the model once, at the pixel
        nl = [n for _j, n in lit]
        assert len(nl) == len(LIGHTS)
        # N.L as the inspector has it, light by light
        want = [lt.NdotL for lt in insp.pixel.lights]
        np.testing.assert_allclose(nl, want, atol=1e-4)
        runs = [h for h in t.hits if h.line == specular_call]
        skips = [h for h in t.hits if h.line == skip]
        assert len(runs) == sum(n > 0 for n in nl)
        assert len(skips) == sum(n <= 0 for n in nl)
        for n in nl:
            seen[n > 0] += 1
        # the specular function itself ran once per lit light
        assert t.calls.get("specular", 0) == len(runs)
    assert seen[True] > 5 and seen[False] > 5  # both branches were met


def test_the_illumination_values_are_the_inspectors_terms():
    sc = scene("phong")
    r = Renderer(sc)
    _picture, pixels = covered_pixels(sc, step=11)
    ret = line_with("illuminate", "return np.clip(I")
    for x, y in pixels:
        insp = inspect(r, x, y)
        t = ct.trace(sc, x, y, insp.source)
        (hit,) = [h for h in t.hits if h.line == ret]
        assert np.abs(255 * (hit.values["return"] - insp.pixel.color)).max() <= 1.0
        np.testing.assert_allclose(t.hits_of("phong")[0].values["sign"], 1.0 if insp.front else -1)


def test_gouraud_lights_three_corners_and_flat_one_centroid():
    x, y = SIZE[0] // 2, SIZE[1] // 2
    g = ct.trace(scene("gouraud"), x, y)
    f = ct.trace(scene("flat"), x, y)
    assert g.calls["illuminate"] == 3 and len(g.lights) == 3
    assert f.calls["illuminate"] == 1 and len(f.lights) == 1
    assert "scanline" in g.calls and "scanline" not in f.calls
    # the rasterizer ran for the pixel's triangle, and its pixel is inside all three edges
    inside = line_with("fragments", "inside = inside &")
    assert [h.values["inside[pixel]"] for h in g.hits if h.line == inside] == [True] * 3


def test_blinn_phong_takes_the_halfway_branch():
    x, y = SIZE[0] // 2, SIZE[1] // 2
    blinn = line_with("specular", "unit(L + V)")
    mirror = line_with("specular", "(2.0 * NL * N - L)")
    b = ct.trace(scene("phong", "blinn-phong"), x, y)
    p = ct.trace(scene("phong", "phong"), x, y)
    assert blinn in b.lines("specular") and mirror not in b.lines("specular")
    assert mirror in p.lines("specular") and blinn not in p.lines("specular")


def test_the_triangle_hint_changes_nothing_and_the_background_runs_nothing():
    sc = scene("phong")
    picture, pixels = covered_pixels(sc, step=37)
    for x, y in pixels:
        hinted = ct.trace(sc, x, y, int(picture.source[y, x]))
        found = ct.trace(sc, x, y)
        assert found.source == hinted.source
        assert [h.line for h in found.hits] == [h.line for h in hinted.hits]
    empty = ct.trace(sc, 0, 0)
    assert not empty.covered and empty.hits == [] and empty.color is None
    with pytest.raises(ValueError, match="outside"):
        ct.trace(sc, SIZE[0], 0)


def test_a_clipped_triangle_is_traced_on_the_piece_that_covers_the_pixel():
    # lesson 14's camera: the near plane cuts the sphere open
    sc = make_scene(
        mesh={"source": "sphere", "resolution": 12},
        render={"size": [48, 36], "shading": "gouraud"},
        camera={"position": [0.0, 0.5, 2.0], "view_angle": 60.0, "clipping_range": [1.2, 100.0]},
    )
    picture = tb.draw(sc)
    pieces = Counter(t.source for t in picture.triangles)
    cut = np.isin(picture.source, [s for s, n in pieces.items() if n > 1])
    rows, cols = np.nonzero(cut)
    assert rows.size > 10
    for x, y in list(zip(cols, rows, strict=True))[::5]:
        t = ct.trace(sc, x, y, int(picture.source[y, x]))
        assert t.pieces == pieces[t.source] > 1
        assert picture.triangles[picture.ids[y, x]].source == t.source
        assert np.abs(t.color.astype(int) - picture.image[y, x].astype(int)).max() <= 1


def test_the_listings_follow_the_shading_and_illumination_model():
    names = {m: [lst.name for lst in ct.listings(m, "phong")] for m in ("flat", "gouraud", "phong")}
    assert names["flat"][0] == "flat" and "scanline" not in names["flat"]
    assert names["gouraud"][0] == "gouraud" and "scanline" in names["gouraud"]
    assert names["phong"][0] == "phong"
    for got in names.values():
        assert {"fragments", "illuminate", "specular"} <= set(got)
    blinn = ct.listings("phong", "blinn-phong")[-1]
    assert blinn.name == "specular" and "Blinn" in blinn.title
    # the source text is the function's, numbered as in textbook.py
    phong = ct.listings("phong", "phong")[0]
    assert phong.lines[0].startswith("def phong(")
    source = open(tb.__file__, encoding="utf-8").read().splitlines()
    assert source[phong.first_line - 1] == phong.lines[0]


def test_values_are_written_briefly():
    assert ct.format_value(0.123456) == "0.1235"
    assert ct.format_value(np.array([1.0, 0.5, 0.25])) == "(1, 0.5, 0.25)"
    assert ct.format_value(True) == "True"
    t = ct.trace(scene("phong"), SIZE[0] // 2, SIZE[1] // 2)
    notes = ct.line_values(t, "illuminate")
    assert notes[line_with("illuminate", "NL = N @ L")].count("NL = ") == len(LIGHTS)
