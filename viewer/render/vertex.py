"""The vertex stage: object space to view and clip space in one pass (numba).

With the model matrix M = [M3 | t], the camera rotation R (rows: right, up,
back) and the eye e, a vertex p and its normal n go to view space as

    P = R M3 p + R (t - e)          N = R G n,   G = M3^-T (or M3, lesson 10)

The translation t - e is formed in float64 *before* anything is rotated, so
a scene a million units from the origin keeps its digits near the camera.
Clip coordinates are ``proj @ [P, 1]``.

A triangle faces the viewer when the eye lies on the positive side of its
plane. The planes are taken once per mesh, in object space
(``object_face_planes``); per camera the eye (in parallel projection, the
direction towards it) is taken back to object space by the inverse of M3,
and the side is multiplied by the sign of M3's determinant (a mirror turns
the winding), so facing costs one dot product per triangle and no view
position. Where M3 is singular in floating point (its determinant rounds
to 0 or overflows) facing falls back to the planes of the view positions.
The view-space face normals and centroids that flat shading and the
overlays read come from the view positions (``face_data``), on first use.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..scene.schema import CameraConfig, NormalMatrix, Projection, TransformConfig
from .clip import outcode
from .jit import parallel
from .memo import by_value, readonly, readonly_view
from .transform import camera_basis, model_matrix, normal_matrix, projection_matrix

# object_face_planes, (m, 4) float64: each triangle's plane n . x = d in object space
#   column  0   1   2   3
#           nx  ny  nz  d
FACE_NX, FACE_NY, FACE_NZ, FACE_D = range(4)
FACE_COLUMNS = 4


@parallel()
def object_face_planes(positions, triangles):
    """(m, 4) float64: each triangle's plane in object space, n and n . p0.

    n is the triangle's (p1 - p0) x (p2 - p0) scaled to its largest component
    (``_scaled_normal``; zero for a zero-area triangle). Computed once per
    mesh: it tells, per camera, which side of each triangle the eye is on.

    Textbook: :func:`viewer.render.textbook.faces_viewer`. Differs for speed: the plane is built
    once per mesh, in object space, so that a camera move tells each triangle's facing with one
    dot product, not a cross product in view space.
    """
    m = triangles.shape[0]
    out = np.empty((m, 4))  # FACE_COLUMNS (a literal: see raster.py)
    for t in nb.prange(m):
        a = triangles[t, 0]
        nx, ny, nz = _scaled_normal(positions, a, triangles[t, 1], triangles[t, 2])
        out[t, FACE_NX], out[t, FACE_NY], out[t, FACE_NZ] = nx, ny, nz
        out[t, FACE_D] = nx * positions[a, 0] + ny * positions[a, 1] + nz * positions[a, 2]
    return out


@nb.njit(cache=True)
def _inverse3(m):
    """(inverse, determinant) of a 3 x 3 matrix by cofactors (inverse unset if det is 0).

    Textbook: :func:`viewer.render.textbook.model_view`. Differs for speed: the normal matrix's
    inverse by cofactors inside the kernel, instead of a numpy call per frame.
    """
    inv = np.empty((3, 3))
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    if det != 0.0:
        inv[0, 0] = c00 / det
        inv[1, 0] = c01 / det
        inv[2, 0] = c02 / det
        inv[0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) / det
        inv[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) / det
        inv[2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) / det
        inv[0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) / det
        inv[1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) / det
        inv[2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) / det
    return inv, det


@parallel()
def _view_space(positions, normals, triangles, planes, rot, eye, linear, translate, g, proj,
                renorm, parallel, guard):  # fmt: skip
    """P, N, clip (k, 3 / 3 / 4), outcodes (k,), front (m,) and two summaries of the
    view, in one call.

    The outcodes are ``clip.outcode`` with the guard band ``guard``; the summaries
    are the L-inf extent of P (NaN skipped) and the least distance z + w of a vertex
    inside the near plane (positive when the whole mesh lies beyond it; NaN counts
    as -inf). One kernel instead of numpy's 3 x 3 products and three kernel calls:
    right after another program's frame (VTK's, in the benchmark), each
    Python-level step of a frame costs several times what it costs back to back.

    The facing test needs only the object-space planes and the eye, not the view
    positions, so it runs as one more job beside the vertex runs of the same
    parallel loop, on the calling thread (numba's static schedule gives it job
    0): after an idle spell the other threads are slow to wake, and the test is
    done while they do.

    Textbook: :func:`viewer.render.textbook.vertex_stage`. Differs for speed: one parallel pass
    computes P, N, clip coordinates, outcodes and the facing (``faces_viewer``, from the
    object-space planes) together, with R M3 and R (t - e) formed once.
    """
    # A = R M3, b = R (t - e), G = R (normal matrix): the translation before the rotation
    A = np.empty((3, 3))
    G = np.empty((3, 3))
    b = np.empty(3)
    for r in range(3):
        b[r] = (
            rot[r, 0] * (translate[0] - eye[0])
            + rot[r, 1] * (translate[1] - eye[1])
            + rot[r, 2] * (translate[2] - eye[2])
        )
        for c in range(3):
            A[r, c] = rot[r, 0] * linear[0, c] + rot[r, 1] * linear[1, c] + rot[r, 2] * linear[2, c]
            G[r, c] = rot[r, 0] * g[0, c] + rot[r, 1] * g[1, c] + rot[r, 2] * g[2, c]
    k = positions.shape[0]
    P = np.empty((k, 3))
    N = np.empty((k, 3))
    clip = np.empty((k, 4))
    codes = np.empty(k, np.int32)
    m = triangles.shape[0]
    front = np.empty(m, np.bool_)
    # Facing: the eye on the positive side of the triangle's plane. Under the model's
    # affine map the side is the same in object space, times the sign of its determinant
    # (a mirror turns the winding), so it is one dot product with the plane of
    # ``object_face_planes`` and the eye taken back to object space; in parallel
    # projection the eye is at infinity along view +z, so with that direction instead.
    inv, det = _inverse3(linear)
    by_planes = det != 0.0 and math.isfinite(det) and planes.shape[0] == m
    sign = 1.0 if det > 0.0 else -1.0
    w = np.empty(3)  # the eye (or its direction) in world space, relative to the model
    for c in range(3):
        w[c] = rot[2, c] if parallel else eye[c] - translate[c]
    ox = inv[0, 0] * w[0] + inv[0, 1] * w[1] + inv[0, 2] * w[2]
    oy = inv[1, 0] * w[0] + inv[1, 1] * w[1] + inv[1, 2] * w[2]
    oz = inv[2, 0] * w[0] + inv[2, 1] * w[1] + inv[2, 2] * w[2]
    # job 0 tests facing, jobs 1..runs transform runs of vertices, each run keeping its own
    # extent and near distance (how many runs changes nothing but the sharing)
    runs = 16
    size = (k + runs - 1) // runs
    tops = np.zeros(runs + 1)
    nears = np.full(runs + 1, np.inf)
    for job in nb.prange(runs + 1):
        if job == 0:
            if by_planes:
                for t in range(m):
                    side = (
                        planes[t, FACE_NX] * ox + planes[t, FACE_NY] * oy + planes[t, FACE_NZ] * oz
                    )
                    if not parallel:  # a point, not a direction: measured from the plane
                        side -= planes[t, FACE_D]
                    front[t] = sign * side >= 0.0
            continue
        top, near = 0.0, np.inf
        for i in range((job - 1) * size, min(k, job * size)):
            for r in range(3):
                P[i, r] = (
                    A[r, 0] * positions[i, 0]
                    + A[r, 1] * positions[i, 1]
                    + A[r, 2] * positions[i, 2]
                ) + b[r]
                N[i, r] = (
                    G[r, 0] * normals[i, 0] + G[r, 1] * normals[i, 1] + G[r, 2] * normals[i, 2]
                )
                a = abs(P[i, r])
                if a > top:
                    top = a
            if renorm:
                d = math.sqrt(N[i, 0] ** 2 + N[i, 1] ** 2 + N[i, 2] ** 2)
                if d > 0.0:
                    N[i, 0] /= d
                    N[i, 1] /= d
                    N[i, 2] /= d
            for r in range(4):
                clip[i, r] = (
                    proj[r, 0] * P[i, 0] + proj[r, 1] * P[i, 1] + proj[r, 2] * P[i, 2]
                    + proj[r, 3]
                )  # fmt: skip
            codes[i] = outcode(clip[i, 0], clip[i, 1], clip[i, 2], clip[i, 3], guard)
            d = clip[i, 2] + clip[i, 3]
            if not (d >= near):
                near = d if d == d else -np.inf  # NaN counts as -inf
        tops[job], nears[job] = top, near
    if not by_planes:  # a singular model matrix: from the view positions themselves
        for t in nb.prange(m):
            a0 = triangles[t, 0]
            nx, ny, nz = _scaled_normal(P, a0, triangles[t, 1], triangles[t, 2])
            if parallel:
                facing = nz  # the eye is at +infinity along view z
            else:  # the eye (the origin) on the positive side of the triangle's plane
                facing = -(nx * P[a0, 0] + ny * P[a0, 1] + nz * P[a0, 2])
            front[t] = facing >= 0.0
    # the runs' largest extent and least near distance (neither is ever NaN), in plain
    # loops: tops.max() and nears.min() would be two more functions to compile
    top, near = 0.0, np.inf
    for j in range(runs + 1):
        if tops[j] > top:
            top = tops[j]
        if nears[j] < near:
            near = nears[j]
    return P, N, clip, codes, front, top, near


@parallel()
def face_data(P, tris):
    """Unit face normals (m, 3) and centroids (m, 3) of triangles over view positions P.

    Textbook: :func:`viewer.render.textbook.flat`. Differs for speed: the centroids and face
    normals of all triangles in one parallel call, instead of one triangle at a time.
    """
    m = tris.shape[0]
    fn = np.empty((m, 3))
    centroid = np.empty((m, 3))
    for t in nb.prange(m):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        nx, ny, nz = _scaled_normal(P, a, b, c)
        d = math.sqrt(nx * nx + ny * ny + nz * nz)
        if d > 0.0:
            nx, ny, nz = nx / d, ny / d, nz / d
        else:
            nx, ny, nz = 0.0, 0.0, 0.0  # zero-area triangle: no normal, never NaN
        fn[t, 0], fn[t, 1], fn[t, 2] = nx, ny, nz
        for r in range(3):
            centroid[t, r] = (P[a, r] + P[b, r] + P[c, r]) / 3.0
    return fn, centroid


@nb.njit(cache=True, inline="always")
def _scaled_normal(P, a, b, c):
    """The triangle's (b - a) x (c - a), divided by its largest component (or zero).

    |n| is the square of the triangle's size and a length squares it again: brought
    near 1 first, a scene 1e-80 (1e80) across gets no zero (infinite) normals.

    Textbook: :func:`viewer.render.textbook.faces_viewer`. Differs for range, not speed: the
    scaling above, where the textbook takes the cross product as it is.
    """
    ux, uy, uz = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], P[b, 2] - P[a, 2]
    vx, vy, vz = P[c, 0] - P[a, 0], P[c, 1] - P[a, 1], P[c, 2] - P[a, 2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    big = max(abs(nx), abs(ny), abs(nz))
    if big > 0.0:
        return nx / big, ny / big, nz / big
    return 0.0, 0.0, 0.0


@by_value()
def _object_matrices(transform: TransformConfig, mode: NormalMatrix):
    """The model's linear part, its translation and the normal matrix (cached: an orbit
    changes the camera only, and the inverse is not free)."""
    m = model_matrix(transform)
    # C order, whichever way the normal matrix came out (an inverse transpose is a
    # Fortran-ordered view): the kernel is compiled for one memory layout
    g = np.ascontiguousarray(normal_matrix(m[:3, :3], mode))
    out = (m[:3, :3].copy(), m[:3, 3].copy(), g)
    readonly(*out)
    return out


def transform_vertices(
    positions: np.ndarray,
    normals: np.ndarray,
    triangles: np.ndarray,
    transform: TransformConfig,
    camera: CameraConfig,
    aspect: float,
    mode: NormalMatrix = NormalMatrix.INVERSE_TRANSPOSE,
    renormalize: bool = True,
    planes: np.ndarray | None = None,
    guard: float = 1.0,
) -> ViewGeometry:
    """View positions, normals, clip coordinates (per vertex) and facing (per triangle).

    ``planes``: the mesh's ``object_face_planes``, which a renderer computes
    once per mesh (computed here when not given). ``guard``: the guard band of
    the vertices' outcodes (``clip.guard_factor``; 1 clips at the frustum).
    Face normals and centroids, which only flat shading and the overlays read,
    are computed on first use (``ViewGeometry.face_normals``).
    """
    linear, translate, g = _object_matrices(transform, mode)
    rot, eye = camera_basis(camera)
    proj = projection_matrix(camera, aspect)
    parallel = camera.projection is Projection.PARALLEL
    # read-only inputs: one compiled type whether the mesh comes cached or freshly made
    tris = readonly_view(np.ascontiguousarray(triangles, dtype=np.int32))
    positions = readonly_view(np.ascontiguousarray(positions, dtype=np.float64))
    normals = readonly_view(np.ascontiguousarray(normals, dtype=np.float64))
    if planes is None:
        planes = object_face_planes(positions, tris)
    P, N, clip, codes, front, extent, near = _view_space(
        positions, normals, tris, planes, rot, eye,
        linear, translate, g, proj, bool(renormalize), parallel, float(guard),
    )  # fmt: skip
    readonly(P, N, clip, codes, front)
    return ViewGeometry(P, N, clip, codes, front, parallel, tris, proj, float(extent), float(near))


@dataclass
class ViewGeometry:
    """Output of the transform stage, per original vertex / triangle."""

    P: np.ndarray  # (k, 3) float64 view-space positions
    N: np.ndarray  # (k, 3) float64 view-space vertex normals
    clip: np.ndarray  # (k, 4) float64 clip coordinates
    codes: np.ndarray  # (k,) int32 their clip.outcode (the guard band of the transform)
    front: np.ndarray  # (m,) bool: faces the viewer
    parallel: bool
    triangles: np.ndarray  # (m, 3) int32, the normal mesh's
    proj: np.ndarray  # (4, 4) float64 the projection matrix (view -> clip)
    extent: float  # max |P| over the vertices (L-inf, view space; NaN skipped)
    near: float  # min over the vertices of z + w, the distance inside the near plane

    @functools.cached_property
    def _face_data(self) -> tuple[np.ndarray, np.ndarray]:
        fn, centroids = face_data(self.P, self.triangles)
        readonly(fn, centroids)
        return fn, centroids

    @property
    def face_normals(self) -> np.ndarray:
        """(m, 3) float64 unit view-space face normals (computed on first use)."""
        return self._face_data[0]

    @property
    def centroids(self) -> np.ndarray:
        """(m, 3) float64 view-space centroids (computed on first use)."""
        return self._face_data[1]
