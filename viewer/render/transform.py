"""Transforms with VTK's (= OpenGL's) conventions.

Coordinate systems, in pipeline order::

    object --model--> world --view--> view (eye at 0, looking down -z, y up)
           --projection--> clip (x, y, z, w) --divide--> ndc in [-1, 1]^3
           --viewport--> screen (x right, y *down*, pixel (c, r) centred at (c + .5, r + .5))

The view transform (``camera_basis``: a rotation and the eye) is the
look-at of ``camera.position``, ``focal_point`` and ``view_up`` (VTK's
``GetModelViewTransformMatrix``); the projection is
``glFrustum`` built from the vertical view angle, or ``glOrtho`` with half
height ``parallel_scale`` (VTK's ``GetProjectionTransformMatrix(aspect, -1, 1)``).
Screen y points down so that image row 0 is the top, as in ``screenshot()``.
"""

from __future__ import annotations

import numpy as np

from ..scene.schema import CameraConfig, NormalMatrix, Projection, TransformConfig
from .memo import by_value, readonly


def _rotation(axis: int, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def model_matrix(t: TransformConfig) -> np.ndarray:
    """(4, 4) float64: scale, then rotate about x, y, z (degrees), then translate."""
    linear = _rotation(2, t.rotate[2]) @ _rotation(1, t.rotate[1]) @ _rotation(0, t.rotate[0])
    linear = linear @ np.diag(t.scale)
    m = np.eye(4)
    m[:3, :3] = linear
    m[:3, 3] = t.translate
    return m


@by_value()
def camera_basis(cam: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
    """(3, 3) rotation whose rows are the view axes (right, up, back) in world, and the eye.

    ``view_up`` is re-orthogonalised against the direction of projection, as
    VTK's ``vtkCamera`` does. Cached per camera (the transform and shade stages
    and the analysis tools all ask for it), so both arrays are read-only.
    """
    eye = np.asarray(cam.position, dtype=np.float64)
    forward = np.asarray(cam.focal_point, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    right = _cross(forward, np.asarray(cam.view_up, dtype=np.float64))
    right /= np.linalg.norm(right)
    up = _cross(right, forward)
    rot = np.stack([right, up, -forward])
    readonly(rot, eye)
    return rot, eye


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # np.cross of two 3-vectors, without its axis handling (which costs far more than
    # the six products on a 3-vector)
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def projection_matrix(cam: CameraConfig, aspect: float) -> np.ndarray:
    """(4, 4) float64 view -> clip, OpenGL depth range [-1, 1]; aspect = width / height.

    Read-only: cached on the lens alone, which an orbit does not change.
    """
    return _projection(
        cam.projection, cam.view_angle, cam.parallel_scale, tuple(cam.clipping_range), aspect
    )


@by_value()
def _projection(
    projection: Projection,
    view_angle: float,
    parallel_scale: float,
    clipping_range: tuple[float, float],
    aspect: float,
) -> np.ndarray:
    near, far = clipping_range
    p = np.zeros((4, 4))
    if projection is Projection.PARALLEL:
        h = parallel_scale
        w = h * aspect
        p[0, 0], p[1, 1] = 1.0 / w, 1.0 / h
        p[2, 2], p[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
        p[3, 3] = 1.0
    else:
        h = near * np.tan(np.radians(view_angle) / 2.0)
        w = h * aspect
        p[0, 0], p[1, 1] = near / w, near / h
        p[2, 2], p[2, 3] = -(far + near) / (far - near), -2.0 * far * near / (far - near)
        p[3, 2] = -1.0
    readonly(p)
    return p


def to_view(points_world: np.ndarray, cam: CameraConfig) -> np.ndarray:
    """(n, 3) world -> view in float64, subtracting the eye *before* rotating.

    Subtracting first keeps the significant digits near the camera, so a
    scene translated by 1e6 renders like the same scene at the origin.
    """
    rot, eye = camera_basis(cam)
    return (np.asarray(points_world, dtype=np.float64) - eye) @ rot.T


def normal_matrix(
    linear: np.ndarray, mode: NormalMatrix = NormalMatrix.INVERSE_TRANSPOSE
) -> np.ndarray:
    """(3, 3) matrix that maps normals under the linear map ``linear``.

    The inverse transpose keeps normals perpendicular to transformed
    tangents: if t.n = 0 then (M t).(M^-T n) = t.(M^T M^-T n) = t.n = 0.
    ``mode = "model"`` uses M itself, which is wrong under non-uniform
    scale (lesson 10) and kept only to show the error.
    """
    if NormalMatrix(mode) is NormalMatrix.MODEL:
        return np.array(linear, dtype=np.float64)
    return np.linalg.inv(linear).T


def clip_to_screen(clip: np.ndarray, width: int, height: int) -> np.ndarray:
    """(n, 4) clip -> (n, 3) screen x, y (pixels, y down) and ndc z."""
    ndc = clip[:, :3] / clip[:, 3:4]
    x = (ndc[:, 0] + 1.0) * (0.5 * width)
    y = (1.0 - ndc[:, 1]) * (0.5 * height)
    return np.stack([x, y, ndc[:, 2]], axis=1)


def normalize(v: np.ndarray, axis: int = -1) -> np.ndarray:
    """Unit vectors along ``axis``; a zero vector stays zero instead of becoming NaN."""
    n = np.linalg.norm(v, axis=axis, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v, dtype=np.result_type(v, np.float32)), where=n > 0)
