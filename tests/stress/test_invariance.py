"""Scale and translation invariance: the same scene in other units, or elsewhere, looks the same.

Scaling every length of a scene (the mesh through ``transform.scale``, the
camera position and focal point, the clipping range, the parallel scale,
the lights) changes nothing a camera can see, and neither does moving the
mesh, the camera and the world-space lights by one offset. The renderer
must agree within one 8-bit level on at least 99.9% of the pixels, for
all three shading models (``assert_same_image``).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from tests.stress._support import (
    assert_same_image,
    coverage,
    light_ties,
    lights,
    look_at,
    materials,
    render_checked,
    render_options,
    scaled_scene,
    stress,
    translated_scene,
    unit_vectors,
)
from viewer.render.pipeline import Renderer
from viewer.scene import Scene

RADIUS = {"sphere": 1.0, "torus": 1.4, "cube": math.sqrt(3.0), "teapot": 1.25, "cylinder": 1.5}


@st.composite
def scenes(draw) -> dict:
    """A fully spelled-out scene (every length explicit, so it can be scaled and moved)."""
    source = draw(st.sampled_from(sorted(RADIUS)))
    size = max(draw(st.tuples(*[st.floats(0.5, 2.0)] * 3)))
    radius = RADIUS[source] * size
    distance = radius * draw(st.floats(2.0, 6.0))
    centre = np.asarray(draw(st.tuples(*[st.floats(-0.3, 0.3)] * 3)))
    options = draw(render_options(min_size=40, max_size=64))
    return {
        "mesh": {"source": source, "resolution": draw(st.integers(6, 20))},
        "transform": {
            "scale": [size] * 3,
            "rotate": list(draw(st.tuples(*[st.floats(-180.0, 180.0)] * 3))),
            "translate": centre.tolist(),
        },
        "camera": look_at(
            centre + draw(unit_vectors()) * distance,
            centre,
            view_angle=draw(st.floats(15.0, 60.0)),
            clipping_range=[0.05 * distance, 4.0 * distance],
            projection=draw(st.sampled_from(["perspective", "parallel"])),
            parallel_scale=1.2 * radius,
        ),
        "lights": draw(lights(centre=tuple(centre), reach=3.0 * distance)),
        "material": draw(materials()),
        "render": options,
    }


def _same_images(a: dict, b: dict, what: str) -> None:
    for shading in a:
        assert_same_image(a[shading], b[shading], f"{shading}, {what}")


def _render_pair(scene: dict, other: dict, what: str) -> None:
    """Both scenes' images agree, and so do their coverages, which are not empty.

    Scenes on a knife edge of the equation (:func:`light_ties`) are set
    aside: there the rounding of another unit decides the colour of a
    whole face, and no renderer could agree with itself. Coverage is
    compared as well as colour, and must not be empty, so two blank images
    (a mesh out of view, every light off) cannot pass.
    """
    probe = Renderer(Scene(scene))
    probe.render()
    assume(not light_ties(probe))
    mask_a, mask_b = coverage(Scene(scene)), coverage(Scene(other))
    assert mask_a.any(), "the mesh covers no pixel: nothing would be compared"
    assert np.mean(mask_a == mask_b) >= 0.999, f"coverage differs, {what}"
    _same_images(render_checked(Scene(scene)), render_checked(Scene(other)), what)


@stress(200)
@given(scene=scenes(), exponent=st.one_of(st.sampled_from([-4.0, 4.0]), st.floats(-4.0, 4.0)))
def test_scaling_the_whole_scene_changes_nothing(scene, exponent):
    """Every length times 1e-4 .. 1e4."""
    s = 10.0**exponent
    _render_pair(scene, scaled_scene(scene, s), f"scale {s:.3g}")


@stress(200)
@given(
    scene=scenes(),
    offset=st.one_of(
        st.tuples(*[st.sampled_from([-1e6, 1e6])] * 3),
        st.tuples(*[st.floats(-1e6, 1e6)] * 3),
    ),
)
def test_moving_the_whole_scene_changes_nothing(scene, offset):
    """Mesh, camera and lights moved by up to 1e6 along each axis."""
    _render_pair(scene, translated_scene(scene, offset), f"moved by {offset}")


@stress(100)
@given(scene=scenes(), exponent=st.one_of(st.sampled_from([-100.0, 100.0]), st.floats(-100, 100)))
def test_scaling_far_beyond_any_sensible_unit_changes_nothing(scene, exponent):
    """1e-100 .. 1e100: no stage may rely on lengths near 1 (float32 buffers included).

    Beyond about 1e+-150 the float64 kernels square lengths out of range,
    and the schema rejects such cameras; that is left alone.
    """
    s = 10.0**exponent
    _render_pair(scene, scaled_scene(scene, s), f"scale {s:.3g}")


def test_a_face_lit_exactly_edge_on_is_set_aside():
    """The tie the invariance tests skip: a cube face whose N.L is exactly 0.

    The cube seen along +z under a light travelling along -x: the front
    face's N.L is 0 (its specular term, (-L.V)^n, hangs on the rounding);
    a light from (1, 1, 1) has no such face.
    """

    def ties(light_position) -> bool:
        scene = Scene(
            {
                "mesh": {"source": "cube"},
                "lights": [{"kind": "directional", "position": light_position}],
                "material": {"shininess": 0.0},
                "render": {"size": [32, 32]},
            }
        )
        r = Renderer(scene)
        r.render()
        return light_ties(r)

    assert ties([1.0, 0.0, 0.0])
    assert not ties([1.0, 1.0, 1.0])
