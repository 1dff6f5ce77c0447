"""Issue 20's models on a scene of several objects: each triangle with its own material.

Hybrid bounds each triangle with its object's material and hands the Phong
kernel the material table; fast Phong makes one pass per material. Both are
held to what they promise on one object: hybrid within half a level RMSE of
Phong (never two levels off), fast Phong within a level of its textbook.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.render.test_objects import alone, two_objects
from viewer.render.bounds import frame_bounds
from viewer.render.fastphong import draw_fast_phong
from viewer.render.pipeline import Renderer


def _rmse(a, b, mask) -> float:
    d = a[mask].astype(float) - b[mask].astype(float)
    return float(np.sqrt(np.mean(d * d)))


def test_hybrid_on_objects_is_phong_within_half_a_level():
    s = two_objects()
    # finer meshes, so that some triangles of each object are under the threshold
    s.update({"render": {"size": [192, 144]},
              "objects": [{"mesh": {"resolution": 64}}, {"mesh": {"resolution": 64}}]})  # fmt: skip
    r = Renderer(s)
    phong = r.render("phong")
    hybrid = r.shade_as("hybrid")
    covered = r.frame.raster.gbuffer.tri >= 0
    assert _rmse(hybrid.image, phong, covered) <= 0.5
    assert np.abs(hybrid.image.astype(int) - phong.astype(int))[covered].max() <= 1
    # some triangles of each object were interpolated, so both materials were used there
    levels, _ = hybrid.bounds
    owner = r.frame.raster.triangle_objects()
    interpolated = levels < 0.5
    assert interpolated[owner == 0].any() and interpolated[owner == 1].any()


def test_hybrids_bounds_use_each_objects_material():
    """The shade stage's bound of each triangle is the numpy bound with its own material."""
    s = two_objects()
    r = Renderer(s)
    r.render("hybrid")
    levels, reasons = r.frame.bounds
    vis = r.frame.raster.visible
    want, why = frame_bounds(r.frame, s.config)
    np.testing.assert_allclose(levels[vis], want[vis], rtol=1e-9, atol=1e-12)
    assert np.array_equal(reasons[vis], why[vis])


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_each_objects_pixels_are_as_drawn_alone(model):
    s = two_objects()
    r = Renderer(s)
    img = r.render(model)
    owner = r.frame.pixel_objects()
    for i in (0, 1):
        solo = Renderer(alone(s, i))
        solo_img = solo.render(model)
        mine = owner == i
        assert mine.any()
        assert np.abs(img[mine].astype(int) - solo_img[mine]).max() <= 1


def test_fast_phong_on_objects_is_its_textbook():
    s = two_objects()
    want = draw_fast_phong(s)
    r = Renderer(s)
    got = r.render("fast-phong")
    tri = r.frame.raster.gbuffer.tri
    src = r.frame.raster.clipped.source
    # the same triangle at the pixel (both number them across the drawn objects)
    same = (tri >= 0) & (want.source >= 0)
    same &= src[np.maximum(tri, 0)] == want.source
    assert same.mean() > 0.2
    assert np.abs(got.astype(int) - want.image.astype(int))[same].max() <= 1
