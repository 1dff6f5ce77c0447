"""Camera helpers that need only the scene model: framing a mesh."""

from __future__ import annotations

import math

import numpy as np

from .schema import CameraConfig


def frame_camera(positions: np.ndarray, camera: CameraConfig | None = None) -> dict:
    """A camera section that looks at the bounding sphere of ``positions`` from +z.

    The distance makes the sphere fill about 80% of the view height, and the
    clipping range brackets it with room to dolly in.
    """
    camera = camera or CameraConfig()
    p = np.asarray(positions, dtype=np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-9)
    half = math.radians(camera.view_angle) / 2.0
    dist = radius / math.sin(half) / 0.8
    pos = centre + np.array([0.0, 0.0, dist])
    return {
        "position": pos.tolist(),
        "focal_point": centre.tolist(),
        "view_up": [0.0, 1.0, 0.0],
        "clipping_range": [max(dist - 4.0 * radius, dist * 1e-3), dist + 4.0 * radius],
        "parallel_scale": radius / 0.8,
    }
