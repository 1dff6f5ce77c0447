"""Framing a mesh file: the bounding sphere, the camera, and the command line's picture.

The camera at (0, 0, 5) sees nothing of a mesh of radius 50 centred at
(100, 0, 0); opening it must frame it. For a sphere framed by
:func:`viewer.scene.camera.frame_camera` the picture is exact: seen from
d = r / (sin(a/2) FILL) under the view angle a, its silhouette subtends
sin(b) = FILL sin(a/2), so it spans tan(b) / tan(a/2) of the view height
(0.790 for a = 30 degrees, FILL = 0.8), centred.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from tests.scene.meshfile_writers import uv_sphere, write_ply, write_sphere_obj
from viewer.__main__ import main
from viewer.scene.camera import FILL, bounding_sphere, frame_camera
from viewer.scene.opening import scene_from_argument
from viewer.scene.schema import CameraConfig

CENTRE = np.array([100.0, 0.0, 0.0])
RADIUS = 50.0


def far_sphere(path, ns=32, nb=16):
    """A UV-seamed sphere OBJ of RADIUS centred at CENTRE."""
    write_sphere_obj(path, uv=True, ns=ns, nb=nb)
    lines = []
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            p = np.array(line.split()[1:], float) * RADIUS + CENTRE
            line = "v {:.17g} {:.17g} {:.17g}".format(*p)
        lines.append(line)
    path.write_text("\n".join(lines) + "\n")
    return path


def spans(fraction_of_height: float, view_angle: float = 30.0) -> float:
    b = math.asin(FILL * math.sin(math.radians(view_angle) / 2))
    return math.tan(b) / math.tan(math.radians(view_angle) / 2) * fraction_of_height


# ------------------------------------------------------------ the sphere
def sphere_triangles(corners):
    return [t for f in corners for t in ([f] if len(f) == 3 else [f[:3], [f[0], *f[2:]]])]


def test_bounding_sphere_of_the_used_vertices():
    pos, corners, _, _ = uv_sphere()
    p = pos * RADIUS + CENTRE
    stray = np.vstack([p, [[0.0, 0.0, 0.0], [1e6, 0, 0]]])  # points no face uses
    centre, radius = bounding_sphere(stray, sphere_triangles(corners))
    np.testing.assert_allclose(centre, CENTRE, atol=1e-12)
    np.testing.assert_allclose(radius, RADIUS, rtol=1e-12)
    tris = np.array([[0, 1, 2], [3, 4, 5], [len(p) - 1, 5, 6]])
    centre, radius = bounding_sphere(stray, tris)  # only the vertices used: not the strays
    used = p[np.unique(tris)]
    assert radius < 2 * RADIUS
    assert np.all(np.linalg.norm(used - centre, axis=1) <= radius * (1 + 1e-12))


def test_a_single_point_still_has_a_positive_radius():
    centre, radius = bounding_sphere([[3.0, 4.0, 5.0]] * 3, [[0, 1, 2]])
    np.testing.assert_array_equal(centre, [3.0, 4.0, 5.0])
    assert 0 < radius < 1e-6


@pytest.mark.parametrize("view_angle", [30.0, 60.0])
def test_frame_camera_puts_the_sphere_at_the_distance_that_fills_the_view(view_angle):
    pos, _, _, _ = uv_sphere()
    cam = frame_camera(pos * RADIUS + CENTRE, CameraConfig(view_angle=view_angle))
    np.testing.assert_allclose(cam["focal_point"], CENTRE, atol=1e-12)
    d = RADIUS / math.sin(math.radians(view_angle) / 2) / FILL
    np.testing.assert_allclose(cam["position"], CENTRE + np.array([0, 0, d]), rtol=1e-12)
    near, far = cam["clipping_range"]
    assert 0 < near < d - RADIUS and far > d + RADIUS
    assert cam["parallel_scale"] == pytest.approx(RADIUS / FILL)


# ------------------------------------------------------- the command line
@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_scene_from_argument_frames_a_mesh_file(tmp_path, suffix):
    path = far_sphere(tmp_path / "far.obj")
    if suffix == ".ply":
        pos, corners, _, _ = uv_sphere(32, 16)
        path = write_ply(tmp_path / "far.ply", "binary_little_endian", pos * RADIUS + CENTRE,
                         faces=sphere_triangles(corners))  # fmt: skip
    cam = scene_from_argument(str(path)).config.camera
    np.testing.assert_allclose(cam.focal_point, CENTRE, atol=1e-4)
    d = RADIUS / math.sin(math.radians(15.0)) / FILL
    np.testing.assert_allclose(cam.position, CENTRE + np.array([0, 0, d]), atol=1e-3)


def test_the_headless_screenshot_of_a_far_mesh_is_framed(tmp_path):
    path = far_sphere(tmp_path / "far.obj")
    out = tmp_path / "far.png"
    assert main([str(path), "--screenshot", str(out), "--size", "160x120"]) == 0
    lit = np.asarray(Image.open(out)).sum(axis=2) > 0
    rows, cols = np.flatnonzero(lit.any(axis=1)), np.flatnonzero(lit.any(axis=0))
    height = rows[-1] - rows[0] + 1
    # a 32-segment polygon inscribed in the sphere: up to 0.5 % smaller; a pixel of rounding
    assert spans(120) * 0.99 - 1 <= height <= spans(120) + 1
    assert abs((rows[0] + rows[-1] + 1) / 2 - 60) <= 1
    assert abs((cols[0] + cols[-1] + 1) / 2 - 80) <= 1
