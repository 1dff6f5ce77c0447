"""Issue 20's models in the analysis tools: the inspector, the exact images, the code trace."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis import codetrace
from viewer.analysis.fastmodels import hybrid_choice
from viewer.analysis.inspector import exact_image, inspect
from viewer.render.bounds import REASONS, THRESHOLD
from viewer.render.pipeline import Renderer
from viewer.scene.schema import Shading

SCENE = {
    "mesh": {"source": "torus", "resolution": 32},
    "render": {"size": [120, 90]},
    "material": {"specular": 0.6, "shininess": 24.0},
}


@pytest.fixture(scope="module")
def renderer():
    r = Renderer(make_scene(**SCENE))
    r.render("hybrid")
    return r


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_the_exact_image_is_the_rendered_one_within_a_level(renderer, model):
    """model_colors (float64 numpy) agrees with the kernels at every covered pixel."""
    image = renderer.shade_as(model).image.astype(int)
    exact = np.floor(255.0 * exact_image(renderer, model) + 0.5)
    covered = renderer.frame.raster.gbuffer.tri >= 0
    assert np.abs(exact - image)[covered].max() <= 1


def test_hybrid_choice_is_the_shade_stages_choice(renderer):
    levels, reasons = renderer.frame.bounds
    ids = np.flatnonzero(renderer.frame.raster.visible)
    got_levels, got_reasons, interpolated = hybrid_choice(renderer, ids)
    np.testing.assert_allclose(got_levels, levels[ids], rtol=1e-9)
    assert np.array_equal(got_reasons, reasons[ids])
    assert np.array_equal(interpolated, levels[ids] < THRESHOLD)
    assert 0 < interpolated.sum() < ids.size  # both methods on this torus


def pixel_of(renderer, interpolated: bool) -> tuple[int, int]:
    """A covered pixel (x, y) whose triangle hybrid interpolates (or lights per pixel)."""
    levels, _ = renderer.frame.bounds
    tri = renderer.frame.raster.gbuffer.tri
    want = (levels < THRESHOLD) == interpolated
    rows, cols = np.nonzero((tri >= 0) & want[np.maximum(tri, 0)])
    k = rows.size // 2
    return int(cols[k]), int(rows[k])


@pytest.mark.parametrize("interpolated", [True, False])
def test_the_inspector_says_which_method_drew_the_triangle_and_why(renderer, interpolated):
    x, y = pixel_of(renderer, interpolated)
    insp = inspect(renderer, x, y, "hybrid")
    h = insp.hybrid
    assert h.interpolated is interpolated and h.reason in REASONS
    assert ("Gouraud" in h.method) is interpolated
    if h.reason == "bounded":
        assert ("<" in h.why) is interpolated and "levels" in h.why
    else:
        assert h.why == f"no bound: {h.reason}"
    # the colour is the chosen method's, and it is the rendered pixel within a level
    chosen = insp.gouraud if interpolated else insp.pixel
    assert insp.evaluation() is chosen
    np.testing.assert_array_equal(insp.color_8bit, chosen.color_8bit)
    assert np.abs(insp.color_8bit.astype(int) - insp.rendered).max() <= 1
    rows = {(g, q): v for g, q, v in insp.as_rows()}
    assert rows[("hybrid", "method")] == h.method and rows[("hybrid", "why")] == h.why


def test_the_inspector_shows_fast_phongs_expansion(renderer):
    x, y = pixel_of(renderer, False)
    insp = inspect(renderer, x, y, "fast-phong")
    f = insp.fast
    assert insp.evaluation() is f
    assert np.abs(f.color_8bit.astype(int) - insp.rendered).max() <= 1
    # the second-order N.L is close to the exact one at the pixel, not equal to it
    exact = insp.pixel.lights[0].NdotL
    assert abs(f.d[0] - exact) < 0.05
    groups = {g for g, _q, _v in insp.as_rows()}
    assert "fast phong" in groups and "hybrid" not in groups


@pytest.mark.parametrize("interpolated", [True, False])
def test_the_code_trace_runs_the_textbook_function_hybrid_chose(renderer, interpolated):
    x, y = pixel_of(renderer, interpolated)
    insp = inspect(renderer, x, y, "hybrid")
    t = codetrace.trace(renderer.scene, x, y, insp.source, "hybrid")
    assert t.covered and t.shading is Shading.HYBRID
    assert t.method is (Shading.GOURAUD if interpolated else Shading.PHONG)
    assert t.calls.get(t.method.value, 0) == 1
    names = [lst.name for lst in codetrace.listings("hybrid", "phong")]
    assert names[:2] == ["phong", "gouraud"]
    fast = codetrace.trace(renderer.scene, x, y, insp.source, "fast-phong")
    assert fast.method is Shading.PHONG
