r"""Camera helpers that need only the scene model: framing a mesh.

A mesh file is modelled in its own units and wherever its author put it
(a scan in millimetres far from the origin, a model 0.01 across), so the
default camera at (0, 0, 5) may see nothing of it. Opening one *frames*
it: the camera looks along -z at the centre of the mesh's bounding sphere,
from the distance at which that sphere fills a fixed fraction of the view.

For a sphere of radius r seen under the vertical view angle
:math:`\alpha`, the cone from the eye touches the sphere when the distance
to its centre is :math:`d = r / \sin(\alpha / 2)`; dividing by
``FILL`` = 0.8 leaves a margin, so the sphere spans about 80% of the view
height. A parallel camera gets ``parallel_scale`` = r / FILL for the same
picture.
"""

from __future__ import annotations

import math

import numpy as np

from .schema import CameraConfig

#: Fraction of the view height the framed bounding sphere spans.
FILL = 0.8


def bounding_sphere(positions, triangles=None) -> tuple[np.ndarray, float]:
    """Centre (3,) and radius of a sphere around the vertices the triangles use.

    The centre is the middle of their bounding box, the radius the distance
    from it to the farthest of them: not the smallest enclosing sphere, but
    within a few percent of it for usual shapes, exact for a box's corners
    or a sphere's vertices, and cheap. Vertices no triangle uses (stray
    points in a file) are left out. The radius is at least 1e-9 of the size
    of the coordinates, never zero.
    """
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    if triangles is not None:
        t = np.asarray(triangles).ravel()
        if t.size:
            used = np.zeros(len(p), dtype=bool)
            used[t] = True
            p = p[used]
    if not len(p):
        return np.zeros(3), 1.0
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre = (lo + hi) / 2.0
    radius = float(np.sqrt(np.max(np.einsum("ij,ij->i", p - centre, p - centre))))
    scale = float(np.abs(p).max())
    return centre, max(radius, 1e-9 * scale, 1e-300)


def frame_camera(positions, camera: CameraConfig | None = None, triangles=None) -> dict:
    """A camera section that looks at the bounding sphere of the mesh from +z.

    Parameters
    ----------
    positions : (n, 3) array
        World-space vertex positions.
    camera : CameraConfig, optional
        The view angle and projection to keep (default: the default camera's).
    triangles : (m, 3) int array, optional
        Only the vertices these use are framed.

    Returns
    -------
    dict
        ``position``, ``focal_point``, ``view_up``, ``clipping_range`` and
        ``parallel_scale`` for :meth:`viewer.scene.Scene.update`: the sphere
        spans ``FILL`` of the view height (module docstring), the clipping
        range brackets it with room to dolly in.
    """
    camera = camera or CameraConfig()
    centre, radius = bounding_sphere(positions, triangles)
    half = math.radians(camera.view_angle) / 2.0
    dist = radius / math.sin(half) / FILL
    pos = centre + np.array([0.0, 0.0, dist])
    return {
        "position": pos.tolist(),
        "focal_point": centre.tolist(),
        "view_up": [0.0, 1.0, 0.0],
        "clipping_range": [max(dist - 4.0 * radius, dist * 1e-3), dist + 4.0 * radius],
        "parallel_scale": radius / FILL,
    }
