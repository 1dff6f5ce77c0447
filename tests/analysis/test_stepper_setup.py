"""The stepper's triangle: its sphere patch, its lighting, and where a rebuilt run resumes."""

import numpy as np

import viewer
from viewer.analysis.stepper import ScanConversion, SceneLighting
from viewer.analysis.stepper_setup import (
    GRID,
    START,
    highlight_normals,
    same_place,
    sphere_normals,
    stepper_lighting,
)
from viewer.render.illumination import DIRECTIONAL, POINT
from viewer.render.transform import to_view


def test_sphere_normals_are_unit_and_tilt_away_from_the_centre():
    centre = np.array([8.0, 8.0])
    pts = np.array([[8.0, 8.0], [12.0, 8.0], [8.0, 4.0]])
    n = sphere_normals(pts, centre, radius=10.0)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.allclose(n[0], (0.0, 0.0, 1.0))  # at the centre: towards the viewer
    assert n[1, 0] > 0.0 and abs(n[1, 1]) < 1e-12  # right of it: tilted right
    assert n[2, 1] > 0.0 and abs(n[2, 0]) < 1e-12  # above it (screen y down): tilted up
    assert np.isclose(n[1, 0], 0.4)  # d / R, with R = 10 and d = 4


def test_a_point_light_becomes_a_direction_from_the_focal_point():
    scene = viewer.Scene({"lights": [{"kind": "point", "position": [0.0, 0.0, 10.0]}]})
    before = SceneLighting.from_scene(scene).lights
    assert (before.kind == POINT).all()
    lights = stepper_lighting(scene).lights
    assert (lights.kind == DIRECTIONAL).all()
    cam = scene.config.camera
    focal = to_view(np.array([cam.focal_point], dtype=np.float64), cam)[0]
    d = before.vec[0] - focal  # view space: from the focal point to the light
    assert np.allclose(lights.vec[0], d / np.linalg.norm(d))


def test_the_highlight_normals_are_unit_and_differ_per_vertex():
    lighting = stepper_lighting(viewer.Scene())
    n = highlight_normals(START, lighting)
    assert n.shape == (3, 3)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert (n[:, 2] > 0.0).all()  # no vertex normal in the image plane or beyond
    assert np.ptp(n, axis=0).max() > 0.1


def test_same_place_keeps_the_pixel_and_the_last_step():
    lighting = stepper_lighting(viewer.Scene())
    normals = highlight_normals(START, lighting)
    old = ScanConversion(START, "gouraud", GRID, normals=normals, lighting=lighting)
    moved = START + np.array([[0.25, 0.0], [0.0, 0.0], [0.0, 0.0]])
    new = ScanConversion(moved, "gouraud", GRID, normals=normals, lighting=lighting)
    last = len(old.steps) - 1
    assert same_place(old, last, new) == len(new.steps) - 1
    assert same_place(old, 1, new) == 1  # a vertex step stays that vertex
    k = next(i for i, s in enumerate(old.steps) if s.kind == "pixel")
    j = same_place(old, k, new)
    s, t = old.steps[k], new.steps[j]
    assert (t.kind, t.row) == (s.kind, s.row)
