"""What the shade stage keeps between frames never shows.

A light, material or model change re-runs the shade stage only, and the
stage reuses what it worked out for the G-buffer before: Flat's and
Gouraud's points, the Phong table, the pixel rays, and, from the second
Phong shade on, every pixel's P and N (``Renderer.stats["phong_geometry"]``).
Here one renderer follows a random sequence of such changes, with camera
moves among them, and after every frame its image must be bit for bit the
image of a fresh renderer given the same scene.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tests.stress._support import (
    SHADINGS,
    lights,
    look_at,
    materials,
    render_options,
    stress,
    unit_vectors,
)
from viewer.render.pipeline import Renderer
from viewer.scene import Scene


@st.composite
def changes(draw) -> dict:
    """One change to the scene: mostly the shade stage's inputs, sometimes the camera."""
    kind = draw(st.sampled_from(["lights", "material", "model", "camera"]))
    if kind == "lights":
        return {"lights": draw(lights(reach=6.0))}
    if kind == "material":
        return {"material": draw(materials())}
    if kind == "model":
        return {
            "render": {
                "shading": draw(st.sampled_from(SHADINGS)),
                "illumination": draw(st.sampled_from(["phong", "blinn-phong"])),
                "perspective_correct": draw(st.booleans()),
            }
        }
    eye = draw(unit_vectors()) * draw(st.floats(2.0, 8.0))
    return {"camera": look_at(eye.tolist())}


@stress(20)
@given(
    source=st.sampled_from(["sphere", "torus", "cube", "teapot"]),
    eye=unit_vectors(),
    options=render_options(min_size=8, max_size=40),
    steps=st.lists(changes(), min_size=2, max_size=7),
)
def test_frames_after_shade_changes_are_fresh_frames(source, eye, options, steps):
    options["shading"] = "phong"  # start where the most is kept
    config = {
        "mesh": {"source": source, "resolution": 10},
        "camera": look_at((4.0 * eye).tolist()),
        "render": options,
    }
    scene = Scene(config)
    r = Renderer(scene)
    r.render()
    for change in steps:
        scene.update(change)
        img = r.render()
        fresh = Renderer(Scene(scene.to_dict())).render()
        assert np.array_equal(img, fresh), (change, r.stats["phong_geometry"])
