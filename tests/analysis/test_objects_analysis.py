"""The analysis tools on a scene of several objects: each pixel evaluated as its object.

The inspector names the object and uses its material; the vectorised
evaluator behind the profile and the slope-break map reproduces every model
within one level over the whole image; the profile says which object each
sample shows; the code trace runs the textbook for the pixel's own object.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.render.test_objects import two_objects
from viewer.analysis.codetrace import trace
from viewer.analysis.inspector import MODELS, exact_image, inspect, render_models
from viewer.analysis.keys import geometry_key, scene_key
from viewer.analysis.profile import sample_line
from viewer.render import textbook as tb
from viewer.render.analytic import render_analytic
from viewer.render.geometry import scene_world_mesh
from viewer.render.pipeline import Renderer
from viewer.scene import SceneError
from viewer.scene.camera import frame_camera


def test_every_pixel_of_every_model_within_one_level_with_per_object_materials():
    r = Renderer(two_objects())
    for m, img in render_models(r, MODELS).items():
        ours = np.floor(np.clip(exact_image(r, m), 0, 1) * 255 + 0.5)
        assert np.abs(ours - img).max() <= 1, m


@pytest.mark.parametrize("model", MODELS)
def test_the_inspector_names_the_object_and_uses_its_material(model):
    s = two_objects()
    r = Renderer(s)
    img = r.render(model).copy()
    owner = r.frame.pixel_objects()
    for i, name in enumerate(("ball", "ring")):
        rows, cols = np.nonzero(owner == i)
        k = len(rows) // 2
        ins = inspect(r, cols[k], rows[k], model)
        assert (ins.object, ins.object_name) == (i, name)
        assert ins.material == s.config.objects[i].material
        assert np.abs(ins.color_8bit.astype(int) - img[rows[k], cols[k]]).max() <= 1
        table = dict(((g, q), v) for g, q, v in ins.as_rows())
        assert table[("pixel", "object")] == f"{name} (object {i})"
    assert inspect(r, 0, 0, model).object is None  # the background


def test_the_profile_says_which_object_each_sample_shows():
    r = Renderer(two_objects())
    r.render()
    owner = r.frame.pixel_objects()
    row = int(np.flatnonzero((owner == 0).any(axis=1) & (owner == 1).any(axis=1))[0])
    p = sample_line(r, (0.5, row + 0.5), (95.5, row + 0.5))
    assert set(np.unique(p.object)) >= {0, 1}
    assert np.array_equal(p.object, owner[p.row, p.col])
    curve = p.curves[p.shading]
    assert np.abs(curve.exact_rgb - curve.rgb).max() <= 1.0


@pytest.mark.parametrize("model", MODELS)
def test_the_code_trace_runs_the_textbook_for_the_pixels_object(model):
    s = two_objects(size=[48, 36], shading=model)
    pic = tb.draw(s)
    r = Renderer(s)
    r.render()
    for i in (0, 1):
        rows, cols = np.nonzero(pic.object == i)
        y, x = int(rows[len(rows) // 2]), int(cols[len(cols) // 2])
        for source in (int(pic.source[y, x]), None):  # given, or found by the z-buffer
            t = trace(s, x, y, source=source)
            assert t.covered and t.source == pic.source[y, x]
            assert np.array_equal(t.color, pic.image[y, x])


def test_the_cache_keys_see_each_objects_change():
    s = two_objects()
    before = s.config
    s.update({"objects": [{}, {"material": {"color": [0.0, 1.0, 0.0]}}]})
    assert scene_key(before) != scene_key(s.config)
    assert geometry_key(before) == geometry_key(s.config)  # a material: the same G-buffer
    s.update({"objects": [{}, {"visible": False}]})
    assert geometry_key(before) != geometry_key(s.config)


def test_framing_a_scene_of_objects_frames_them_all():
    s = two_objects()
    positions, triangles = scene_world_mesh(s)
    r = Renderer(s)
    r.render()
    assert (
        triangles.shape[0]
        == r.stats["triangles"]
        == sum(o["triangles"] for o in r.stats["objects"])
    )
    # the ring's centre is where its transform puts it
    ring = positions[triangles[r.stats["objects"][0]["triangles"] :].ravel()]
    np.testing.assert_allclose((ring.min(0) + ring.max(0)) / 2, [0.6, 0.0, 0.0], atol=1e-9)
    s.update({"camera": frame_camera(positions, s.config.camera, triangles)})
    r.render()
    m = r.frame.raster.gbuffer.mask
    assert {0, 1} <= set(np.unique(r.frame.pixel_objects()))
    assert not (m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())


def test_the_ideal_surface_refuses_a_scene_of_objects_clearly():
    with pytest.raises(SceneError, match=r"^objects: render_analytic"):
        render_analytic(two_objects())
