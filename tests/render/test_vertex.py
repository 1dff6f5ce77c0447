"""The vertex stage: facing from the object-space planes agrees with view space, and the
per-vertex outcodes are the clip stage's."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scene
from viewer.render.clip import guard_factor, outcodes
from viewer.render.pipeline import Renderer
from viewer.render.vertex import object_face_planes, transform_vertices


def view_space_facing(P, triangles, parallel):
    """The definition: the eye (the view-space origin, or +z at infinity) on the
    positive side of the triangle's plane, from the view positions."""
    a, b, c = (P[triangles[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    side = n[:, 2] if parallel else -np.einsum("ij,ij->i", n, a)
    # how far from a tie: the side relative to the size of its terms
    scale = np.abs(n).sum(axis=1) * (1.0 if parallel else np.abs(a).sum(axis=1))
    return side >= 0.0, np.abs(side) > 1e-9 * scale


axis = st.floats(0.2, 4.0) | st.floats(-4.0, -0.2)


@settings(max_examples=60, deadline=None)
@given(
    source=st.sampled_from(["sphere", "torus", "cube", "teapot"]),
    scale=st.tuples(axis, axis, axis),
    rotate=st.tuples(*[st.floats(-180.0, 180.0)] * 3),
    translate=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    eye=st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), st.floats(3.0, 9.0)),
    parallel=st.booleans(),
)
def test_facing_from_object_planes_is_the_view_space_facing(
    source, scale, rotate, translate, eye, parallel
):
    s = make_scene(
        mesh={"source": source, "resolution": 12},
        transform={"scale": list(scale), "rotate": list(rotate), "translate": list(translate)},
        camera={"position": list(eye), "projection": "parallel" if parallel else "perspective"},
        render={"size": [32, 24]},
    )
    r = Renderer(s)
    r.render()
    v = r.frame.view
    want, clear = view_space_facing(v.P, v.triangles, parallel)
    # (a cube seen along an axis has two thirds of its triangles exactly edge-on)
    assert clear.any()
    assert np.array_equal(v.front[clear], want[clear])


def test_an_underflowing_model_determinant_falls_back_to_view_space():
    # the determinant, 1e-330, is 0 in float64: no inverse to take the eye back with
    s = make_scene(mesh={"resolution": 12}, transform={"scale": [1e-110, 1e-110, 1e-110]})
    r = Renderer(s)
    r.render()
    v = r.frame.view
    want, clear = view_space_facing(v.P, v.triangles, False)
    assert np.array_equal(v.front[clear], want[clear])


def test_planes_given_or_computed_give_the_same_view():
    s = make_scene(mesh={"source": "torus", "resolution": 12}, transform={"scale": [-1, 2, 1]})
    r = Renderer(s)
    r.render()
    mesh = r.frame.normal_mesh
    c = s.config
    args = (mesh.positions, mesh.normals, mesh.triangles, c.transform, c.camera, 4 / 3)
    given_planes = transform_vertices(
        *args, planes=object_face_planes(mesh.positions, mesh.triangles)
    )
    computed = transform_vertices(*args)
    assert np.array_equal(given_planes.front, computed.front)
    assert np.array_equal(given_planes.P, computed.P)


@pytest.mark.parametrize("size", [(64, 48), (300, 40)])
def test_the_vertex_outcodes_are_the_clip_stages(size):
    # the camera inside the torus's ring: vertices behind, beside and in front of it
    s = make_scene(
        mesh={"source": "torus", "resolution": 16},
        camera={"position": [0.0, 0.1, 0.9], "clipping_range": [0.05, 50.0]},
        render={"size": list(size)},
    )
    r = Renderer(s)
    r.render()
    v = r.frame.view
    codes = outcodes(v.clip, guard_factor(*size))
    assert np.array_equal(v.codes, codes)
    assert len(np.unique(codes)) > 3  # not one trivial code for every vertex
