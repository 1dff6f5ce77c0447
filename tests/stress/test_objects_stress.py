"""Property tests for scenes of several objects: any mix is drawn cleanly and consistently.

Random lists of one to four objects (any built-in, placed, scaled, mirrored,
hidden or not, each in a random material) under random lights, cameras and
render options: every stage's arrays stay finite, the image is the same from
a fresh renderer, the per-object counts add up to the totals, a hidden object
owns no pixel, and each object's pixels are ones it covers when drawn alone.
A classic scene and its one-element ``[[objects]]`` twin draw the same bytes.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tests.stress._support import (
    lights,
    look_at,
    materials,
    render_checked,
    render_options,
    stress,
    unit_vectors,
)
from viewer.render.pipeline import Renderer
from viewer.scene import Scene

SOURCES = ["sphere", "cube", "torus", "plane", "floor", "cone", "prism", "teapot"]


@st.composite
def objects(draw) -> list[dict]:
    out = []
    for _ in range(draw(st.integers(1, 4))):
        scale = [draw(st.sampled_from([-1.0, 1.0])) * draw(st.floats(0.2, 1.5)) for _ in range(3)]
        out.append(
            {
                "visible": draw(st.booleans()) or not out,
                "mesh": {"source": draw(st.sampled_from(SOURCES)),
                         "resolution": draw(st.integers(2, 10))},
                "transform": {"scale": scale,
                              "rotate": [draw(st.floats(-180, 180)) for _ in range(3)],
                              "translate": [draw(st.floats(-2, 2)) for _ in range(3)]},
                "material": draw(materials()),
            }
        )  # fmt: skip
    return out


@st.composite
def scenes(draw) -> dict:
    eye = draw(unit_vectors()) * draw(st.floats(3.0, 9.0))
    return {
        "camera": look_at(eye),
        "lights": draw(lights()),
        "render": draw(render_options(min_size=1, max_size=40)),
        "objects": draw(objects()),
    }


@stress(40)
@given(scenes())
def test_any_scene_of_objects_renders_cleanly_and_consistently(data):
    scene = Scene(data)
    render_checked(scene)
    r = Renderer(scene)
    r.render()
    objs = r.stats["objects"]
    assert len(objs) == len(data["objects"])
    for key in ("covered_pixels", "triangles_visible", "triangles_culled_hidden"):
        assert sum(o[key] for o in objs) == r.stats[key], key
    owner = r.frame.pixel_objects()
    assert np.array_equal(owner >= 0, r.frame.raster.gbuffer.tri >= 0)
    for i, obj in enumerate(data["objects"]):
        mine = owner == i
        if not obj["visible"]:
            assert not mine.any() and not objs[i]["drawn"]
            continue
        assert objs[i]["covered_pixels"] == int(mine.sum())
        solo = Scene(data)
        solo.update({"objects": [{"visible": j == i} for j in range(len(data["objects"]))]})
        alone = Renderer(solo)
        alone.render()
        assert not (mine & (alone.frame.raster.gbuffer.tri < 0)).any()


@stress(25)
@given(scenes())
def test_a_classic_scene_and_its_one_object_twin_draw_the_same_bytes(data):
    obj = data.pop("objects")[0]
    classic = Scene({**data, "mesh": obj["mesh"], "transform": obj["transform"],
                     "material": obj["material"]})  # fmt: skip
    twin = Scene({**data, "objects": [{**obj, "visible": True}]})
    a, b = Renderer(classic), Renderer(twin)
    for model in ("flat", "gouraud", "phong"):
        assert np.array_equal(a.render(model), b.render(model)), model
