"""The normals stage: face and vertex normals, weighting, crease splitting, modes."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from viewer.scene import sources
from viewer.scene.mesh import (
    Mesh,
    NormalMesh,
    build_normals,
    face_normals,
    is_closed,
    signed_volume,
    vertex_normals,
)
from viewer.scene.schema import SceneError


def random_mesh(seed=0, n=40, m=120):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    t = np.array([rng.choice(n, 3, replace=False) for _ in range(m)])
    return p, t


def unit(v):
    return v / np.linalg.norm(v)


def reference_normals(p, t, weighting):
    """The definition, one triangle at a time in plain Python."""
    acc = np.zeros((len(p), 3))
    for tri in t:
        a, b, c = (p[i] for i in tri)
        cross = np.cross(b - a, c - a)
        for k, i in enumerate(tri):
            if weighting == "uniform":
                w = unit(cross)
            elif weighting == "area":
                w = cross  # the unnormalised normal: |cross| = 2 * area
            else:
                q, r = p[tri[(k + 1) % 3]] - p[i], p[tri[(k + 2) % 3]] - p[i]
                angle = math.acos(np.clip(np.dot(unit(q), unit(r)), -1.0, 1.0))
                w = angle * unit(cross)
            acc[i] += w
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.divide(acc, length, out=np.zeros_like(acc), where=length > 0)


# ------------------------------------------------------------ face normals
def test_face_normals_and_areas():
    p = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [1, 1, 1]], float)
    t = np.array([[0, 1, 2], [0, 2, 1], [0, 0, 3], [0, 1, 1]])
    n, area = face_normals(p, t)
    np.testing.assert_allclose(n[0], [0, 0, 1])
    np.testing.assert_allclose(n[1], [0, 0, -1])
    np.testing.assert_array_equal(n[2:], 0.0)  # zero area: zero normal, not NaN
    np.testing.assert_allclose(area, [3.0, 3.0, 0.0, 0.0])


def test_face_normals_of_collinear_and_nonfinite_points_are_zero():
    p = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [np.nan, 0, 0], [np.inf, 1, 0]])
    n, area = face_normals(p, np.array([[0, 1, 2], [0, 3, 1], [0, 4, 1]]))
    assert np.all(np.isfinite(n)) and np.all(np.isfinite(area))
    np.testing.assert_array_equal(n, 0.0)


# ---------------------------------------------------------------- weighting
@pytest.mark.parametrize("weighting", ["uniform", "area", "angle"])
def test_vertex_normals_match_the_definition(weighting):
    p, t = random_mesh(seed=1)
    got = vertex_normals(p, t, weighting)
    np.testing.assert_allclose(got, reference_normals(p, t, weighting), atol=1e-12)


def test_uniform_is_the_normalised_sum_of_unit_face_normals():
    p, t = random_mesh(seed=2)
    fn, _ = face_normals(p, t)
    s = np.zeros_like(p)
    np.add.at(s, t.ravel(), np.repeat(fn, 3, axis=0))
    expected = s / np.linalg.norm(s, axis=1, keepdims=True)
    np.testing.assert_allclose(vertex_normals(p, t), expected, atol=1e-13)


def test_weightings_differ_on_an_irregular_fan():
    # at vertex 0: a right triangle facing +z (area 1/2, angle 90 degrees) and a
    # sliver facing +y (area 1/10, angle 0.05 rad): each weighting leans its own way
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 2], [0.1, 0, 2]], float)
    t = np.array([[0, 1, 2], [0, 3, 4]])
    n = {w: vertex_normals(p, t, w)[0] for w in ("uniform", "area", "angle")}
    np.testing.assert_allclose(n["uniform"], unit(np.array([0, 1, 1.0])))
    np.testing.assert_allclose(n["area"], unit(np.array([0, 0.2, 1.0])))
    np.testing.assert_allclose(n["angle"], unit(np.array([0, math.atan(0.05), math.pi / 2])))


def test_bad_weighting_and_crease_are_scene_errors():
    mesh = sources.cube()
    with pytest.raises(SceneError, match=r"mesh\.normal_weighting"):
        build_normals(mesh, 180.0, "median")
    with pytest.raises(SceneError, match=r"mesh\.crease_angle"):
        build_normals(mesh, 200.0)
    with pytest.raises(SceneError, match=r"mesh\.crease_angle"):
        build_normals(mesh, float("nan"))
    with pytest.raises(SceneError, match=r"mesh\.normals"):
        build_normals(mesh, 180.0, "uniform", "guessed")


# ------------------------------------------------------------------ creases
def test_crease_180_changes_nothing():
    mesh = sources.cylinder(12)
    nm = build_normals(mesh, 180.0)
    assert isinstance(nm, NormalMesh)
    assert nm.positions.shape == mesh.positions.shape
    np.testing.assert_array_equal(nm.positions, mesh.positions)
    np.testing.assert_array_equal(nm.triangles, mesh.triangles)
    np.testing.assert_array_equal(nm.source_vertex, np.arange(mesh.n_vertices))
    np.testing.assert_allclose(nm.normals, vertex_normals(mesh.positions, mesh.triangles))


def folded_pair(angle_deg):
    """Two triangles sharing the edge 0-1 along x, the second tilted by angle_deg."""
    a = math.radians(angle_deg)
    p = np.array([[0, 0, 0], [1, 0, 0], [0.5, -1, 0], [0.5, math.cos(a), math.sin(a)]])
    return Mesh(p, [[0, 1, 3], [1, 0, 2]])


@pytest.mark.parametrize(("fold", "crease", "split"), [(90, 60, True), (90, 120, False)])
def test_a_fold_splits_only_beyond_the_crease_angle(fold, crease, split):
    # the faces' normals meet at 180 - fold degrees
    mesh = folded_pair(180 - fold)
    nm = build_normals(mesh, crease)
    assert len(nm.positions) == (6 if split else 4)
    np.testing.assert_array_equal(nm.positions, mesh.positions[nm.source_vertex])
    if split:
        fn, _ = face_normals(nm.positions, nm.triangles)
        np.testing.assert_allclose(nm.normals[nm.triangles[0]], np.repeat(fn[:1], 3, 0), atol=1e-12)
        np.testing.assert_allclose(nm.normals[nm.triangles[1]], np.repeat(fn[1:], 3, 0), atol=1e-12)


def test_splitting_is_edge_based_not_face_to_face():
    # a coarse sphere's pole: neighbouring fan faces meet at 18 degrees, faces
    # across the pole at 48; the fan is connected by smooth edges, so at a
    # 40 degree crease the pole stays one vertex (as in VTK)
    mesh = sources.sphere(8)
    pole = int(np.argmax(mesh.positions[:, 1]))
    fan = np.flatnonzero(np.any(mesh.triangles == pole, axis=1))
    fn, _ = face_normals(mesh.positions, mesh.triangles)
    cos = fn[fan] @ fn[fan].T
    assert cos.min() < math.cos(math.radians(40))
    nm = build_normals(mesh, 40.0)
    assert np.count_nonzero(nm.source_vertex == pole) == 1
    np.testing.assert_allclose(nm.normals[nm.source_vertex == pole][0], [0, 1, 0], atol=1e-12)


def test_cylinder_rim_splits_at_60_and_is_shared_at_180():
    mesh = sources.cylinder(16)
    rim = [v for v in range(mesh.n_vertices) if abs(abs(mesh.positions[v, 1]) - 1) < 1e-12]
    rim = [v for v in rim if np.hypot(mesh.positions[v, 0], mesh.positions[v, 2]) > 0.5]
    assert len(rim) == 32
    for weighting in ("uniform", "area", "angle"):
        nm = build_normals(mesh, 60.0, weighting)
        for v in rim:
            copies = np.flatnonzero(nm.source_vertex == v)
            assert len(copies) == 2
            normals = nm.normals[copies]
            cap = np.abs(normals[:, 1]) > 0.5
            assert cap.sum() == 1
            y = np.sign(mesh.positions[v, 1])
            np.testing.assert_allclose(normals[cap][0], [0, y, 0], atol=1e-12)
            side = normals[~cap][0]
            radial = mesh.positions[v] * [1, 0, 1]
            # azimuth exactly radial, a hair off horizontal (facets of a polygon)
            assert abs(side[0] * radial[2] - side[2] * radial[0]) < 1e-12
            assert abs(side[1]) < 0.01 and side @ radial > 0.99
    nm = build_normals(mesh, 180.0)
    for v in rim:
        (copy,) = np.flatnonzero(nm.source_vertex == v)
        n = nm.normals[copy]
        assert 0.3 < abs(n[1]) < 0.9 and np.hypot(n[0], n[2]) > 0.3  # mixed cap and side


def test_crease_zero_is_flat_but_keeps_coplanar_faces_together():
    mesh = sources.plane(4)
    nm = build_normals(mesh, 0.0)
    assert len(nm.positions) == mesh.n_vertices  # coplanar: nothing to split
    cube = build_normals(sources.cube(), 0.0)
    assert len(cube.positions) == 24
    fn, _ = face_normals(cube.positions, cube.triangles)
    np.testing.assert_allclose(cube.normals[cube.triangles], np.repeat(fn[:, None], 3, 1))


def test_cube_corners_average_to_the_diagonal():
    nm = build_normals(sources.cube(), 180.0)
    np.testing.assert_allclose(nm.normals, nm.positions / math.sqrt(3), atol=1e-15)


# ------------------------------------------------------- degenerate input
def degenerate_mesh():
    p = np.array(
        [
            [0, 0, 0],
            [1, 0, 0],
            [0, 1, 0],
            [1, 1, 0],
            [2, 2, 0],  # collinear with 0 and 3
            [0, 0, 0],  # coincides with 0
            [5, 5, 5],  # isolated
            [3, 0, 0],  # only in a zero-area face
        ],
        float,
    )
    t = np.array(
        [
            [0, 1, 2],
            [1, 3, 2],
            [0, 0, 1],  # repeated index
            [0, 3, 4],  # collinear
            [5, 1, 0],  # coincident corner: zero area
            [7, 7, 7],
            [1, 2, 3],  # duplicate face, opposite winding of [1, 3, 2]
        ]
    )
    return Mesh(p, t)


@pytest.mark.parametrize("crease", [180.0, 60.0, 0.0])
@pytest.mark.parametrize("weighting", ["uniform", "area", "angle"])
def test_degenerate_triangles_never_make_nan(crease, weighting, strict_numpy):
    mesh = degenerate_mesh()
    nm = build_normals(mesh, crease, weighting)
    assert np.all(np.isfinite(nm.normals))
    length = np.linalg.norm(nm.normals, axis=1)
    assert np.all((np.abs(length - 1) < 1e-12) | (length == 0))
    for v in (6, 7):  # isolated, and used only by a zero-area face: zero normal
        assert np.all(nm.normals[nm.source_vertex == v] == 0)
    np.testing.assert_array_equal(nm.positions, mesh.positions[nm.source_vertex])
    assert set(nm.source_vertex) == set(range(mesh.n_vertices))  # nothing is lost


def test_non_manifold_edges_and_inconsistent_winding_do_not_crash():
    # three faces on edge 0-1 (a "book"), and a face wound against its neighbour
    p = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1], [1.5, 1, 0]])
    t = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 2, 5]])
    mesh = Mesh(p, t)
    for crease in (180.0, 90.0, 30.0):
        nm = build_normals(mesh, crease)
        assert np.all(np.isfinite(nm.normals))
    # at a crease below 180 the non-manifold edge cuts every fan it touches
    nm = build_normals(mesh, 179.0)
    assert np.count_nonzero(nm.source_vertex == 0) == 3


def test_opposite_faces_cancel_to_zero_not_noise():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    nm = build_normals(Mesh(p, [[0, 1, 2], [0, 2, 1]]), 180.0)
    np.testing.assert_array_equal(nm.normals, 0.0)


@st.composite
def small_meshes(draw):
    n = draw(st.integers(3, 12))
    coord = st.sampled_from([0.0, 1.0, -1.0, 0.5, 2.0, 1e-9])
    p = np.array(draw(st.lists(st.tuples(coord, coord, coord), min_size=n, max_size=n)))
    idx = st.integers(0, n - 1)
    t = draw(st.lists(st.tuples(idx, idx, idx), min_size=1, max_size=20))
    return Mesh(p, np.array(t))


@settings(max_examples=60, deadline=None)
@given(
    small_meshes(),
    st.sampled_from([0.0, 30.0, 89.0, 179.0, 180.0]),
    st.sampled_from(["uniform", "area", "angle"]),
)
def test_any_mesh_gives_unit_or_zero_normals(mesh, crease, weighting):
    old = np.seterr(all="raise", under="ignore")
    try:
        nm = build_normals(mesh, crease, weighting)
    finally:
        np.seterr(**old)
    length = np.linalg.norm(nm.normals, axis=1)
    assert np.all((np.abs(length - 1) < 1e-9) | (length == 0))
    np.testing.assert_array_equal(nm.positions, mesh.positions[nm.source_vertex])
    assert nm.triangles.shape == mesh.triangles.shape
    np.testing.assert_array_equal(nm.source_vertex[nm.triangles], mesh.triangles)


# ------------------------------------------------------------------ output
def test_outputs_are_read_only_and_typed():
    nm = build_normals(sources.sphere(8), 30.0)
    for a in (nm.positions, nm.triangles, nm.normals, nm.source_vertex, nm.face_normals):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 0
    assert nm.triangles.dtype == np.int32 and nm.source_vertex.dtype == np.int32
    assert nm.positions.dtype == np.float64 and nm.normals.dtype == np.float64


def test_mesh_copies_and_freezes_its_input():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    mesh = Mesh(p, [[0, 1, 2]])
    p[0, 0] = 9.0
    assert mesh.positions[0, 0] == 0.0 and p.flags.writeable
    assert not mesh.positions.flags.writeable and mesh.triangles.dtype == np.int32
    with pytest.raises(ValueError, match=r"triangles"):
        Mesh(p, [[0, 1, 3]])
    with pytest.raises(ValueError, match=r"positions"):
        Mesh(np.zeros((3, 2)), [[0, 1, 2]])


# -------------------------------------------------------------------- modes
def test_file_mode_normalises_and_needs_normals():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    stored = np.array([[0, 0, 2.0], [0, 3.0, 0], [0, 0, 0]])
    nm = build_normals(Mesh(p, [[0, 1, 2]], file_normals=stored, name="tri.obj"), mode="file")
    np.testing.assert_allclose(nm.normals, [[0, 0, 1], [0, 1, 0], [0, 0, 0]])
    with pytest.raises(SceneError, match=r"mesh.normals = 'file': tri.obj has no normals"):
        build_normals(Mesh(p, [[0, 1, 2]], name="tri.obj"), mode="file")


def test_analytic_sphere_normals_are_the_positions():
    mesh = sources.sphere(24)
    nm = build_normals(mesh, mode="analytic")
    assert len(nm.positions) == mesh.n_vertices  # one normal per vertex: nothing splits
    np.testing.assert_allclose(nm.normals, nm.positions, atol=1e-12)


def test_analytic_mode_splits_where_the_surface_does():
    cyl = build_normals(sources.cylinder(16), mode="analytic")
    assert len(cyl.positions) == 2 * 16 * 2 + 2  # each rim vertex: cap and side
    cone = build_normals(sources.cone(16), mode="analytic")
    apex = int(np.argmax(sources.cone(16).positions[:, 1]))
    assert np.count_nonzero(cone.source_vertex == apex) == 16  # one per side face
    with pytest.raises(SceneError, match=r"mesh.normals = 'analytic'"):
        build_normals(Mesh(np.eye(3), [[0, 1, 2]]), mode="analytic")


# ---------------------------------------------------------------- topology
def test_is_closed_and_signed_volume():
    cube = sources.cube()
    assert is_closed(cube.triangles)
    assert signed_volume(cube.positions, cube.triangles) == pytest.approx(8.0)
    assert signed_volume(cube.positions, cube.triangles[:, ::-1]) == pytest.approx(-8.0)
    assert not is_closed(cube.triangles[1:])  # a hole
    flipped = cube.triangles.copy()
    flipped[0] = flipped[0, ::-1]
    assert not is_closed(flipped)  # inconsistent winding
    assert not sources.plane(3).closed


# ---------------------------------------------------------------------- speed
def test_crease_splitting_200k_triangles_is_fast():
    mesh = sources.sphere(448)
    assert 195_000 < mesh.n_triangles < 205_000
    build_normals(sources.sphere(16), 60.0)  # warm up
    start = time.perf_counter()
    nm = build_normals(mesh, 60.0)
    elapsed = time.perf_counter() - start
    assert len(nm.positions) == mesh.n_vertices
    assert elapsed < 2.0, f"{elapsed:.2f} s"  # about 0.2 s here; generous for CI
