"""The vertex stage: object space to view and clip space in one pass (numba).

With the model matrix M = [M3 | t], the camera rotation R (rows: right, up,
back) and the eye e, a vertex p and its normal n go to view space as

    P = R M3 p + R (t - e)          N = R G n,   G = M3^-T (or M3, lesson 10)

The translation t - e is formed in float64 *before* anything is rotated, so
a scene a million units from the origin keeps its digits near the camera.
Clip coordinates are ``proj @ [P, 1]``. Face normals come from the view
positions themselves (they are right under any transform), and a triangle
faces the viewer when the eye lies on the positive side of its plane.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..scene.schema import CameraConfig, NormalMatrix, Projection, TransformConfig
from .memo import by_value, readonly
from .transform import camera_basis, model_matrix, normal_matrix, projection_matrix


@nb.njit(cache=True, parallel=True)
def _vertices(positions, normals, A, b, G, proj, renorm):
    k = positions.shape[0]
    P = np.empty((k, 3))
    N = np.empty((k, 3))
    clip = np.empty((k, 4))
    for i in nb.prange(k):
        for r in range(3):
            P[i, r] = (
                A[r, 0] * positions[i, 0] + A[r, 1] * positions[i, 1] + A[r, 2] * positions[i, 2]
            ) + b[r]
            N[i, r] = G[r, 0] * normals[i, 0] + G[r, 1] * normals[i, 1] + G[r, 2] * normals[i, 2]
        if renorm:
            d = math.sqrt(N[i, 0] ** 2 + N[i, 1] ** 2 + N[i, 2] ** 2)
            if d > 0.0:
                N[i, 0] /= d
                N[i, 1] /= d
                N[i, 2] /= d
        for r in range(4):
            clip[i, r] = (
                proj[r, 0] * P[i, 0] + proj[r, 1] * P[i, 1] + proj[r, 2] * P[i, 2] + proj[r, 3]
            )
    return P, N, clip


@nb.njit(cache=True, parallel=True)
def face_data(P, tris):
    """Unit face normals (m, 3) and centroids (m, 3) of triangles over view positions P."""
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
    """
    ux, uy, uz = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], P[b, 2] - P[a, 2]
    vx, vy, vz = P[c, 0] - P[a, 0], P[c, 1] - P[a, 1], P[c, 2] - P[a, 2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    big = max(abs(nx), abs(ny), abs(nz))
    if big > 0.0:
        return nx / big, ny / big, nz / big
    return 0.0, 0.0, 0.0


@nb.njit(cache=True, parallel=True)
def _front(P, tris, parallel):
    """(m,) bool: the triangle faces the viewer (the eye on the positive side of its plane)."""
    m = tris.shape[0]
    front = np.empty(m, np.bool_)
    for t in nb.prange(m):
        a = tris[t, 0]
        nx, ny, nz = _scaled_normal(P, a, tris[t, 1], tris[t, 2])
        if parallel:
            facing = nz  # the eye is at +infinity along view z
        else:
            facing = -(nx * P[a, 0] + ny * P[a, 1] + nz * P[a, 2])
        front[t] = facing >= 0.0
    return front


@by_value()
def _object_matrices(transform: TransformConfig, mode: NormalMatrix):
    """The model's linear part, its translation and the normal matrix (cached: an orbit
    changes the camera only, and the inverse is not free)."""
    m = model_matrix(transform)
    out = (m[:3, :3].copy(), m[:3, 3].copy(), normal_matrix(m[:3, :3], mode))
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
):
    """View positions, normals, clip coordinates (per vertex) and facing (per triangle).

    Returns P (k, 3), N (k, 3), clip (k, 4) float64, front (m,) bool and the
    (4, 4) projection matrix. Face normals and centroids, which only flat
    shading and the overlays read, are ``face_data(P, triangles)``.
    """
    linear, translate, g = _object_matrices(transform, mode)
    rot, eye = camera_basis(camera)
    A = rot @ linear
    b = rot @ (translate - eye)
    G = rot @ g
    proj = projection_matrix(camera, aspect)
    P, N, clip = _vertices(
        np.ascontiguousarray(positions, dtype=np.float64),
        np.ascontiguousarray(normals, dtype=np.float64),
        A, b, G, proj, bool(renormalize),
    )  # fmt: skip
    parallel = camera.projection is Projection.PARALLEL
    front = _front(P, np.ascontiguousarray(triangles, dtype=np.int32), parallel)
    return P, N, clip, front, proj
