"""The stepper's triangle: where it is lit from, its vertex normals, where a rebuilt run resumes.

The scan-conversion stepper (:mod:`viewer.qt.stepper.page`) steps one
triangle on a :data:`GRID` of large pixels with
:class:`viewer.analysis.stepper.ScanConversion`. This module chooses what
that triangle looks like, in plain numpy: the scene's lights as seen
from a triangle at the camera's focal point (:func:`stepper_lighting`),
vertex normals of a sphere patch that puts a gradient and a highlight in
it (:func:`highlight_normals`), and, when a vertex is dragged and the
steps are rebuilt, the step at the same place of the algorithm
(:func:`same_place`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..render.illumination import DIRECTIONAL, POINT, ViewLights
from ..render.transform import to_view
from .stepper import SceneLighting, view_positions

GRID = (16, 16)
#: The triangle the view opens with (grid coordinates), and its sphere patch.
START = np.array([[2.6, 1.7], [14.2, 6.1], [5.4, 14.6]])
SPHERE_RADIUS = 14.0  # grid cells: the sphere of a triangle lit from behind
HIGHLIGHT_INSET = 1.5  # grid cells from the highlight to the triangle's edges, at least
HIGHLIGHT_CLEAR = 3.0  # ... and to its vertices
NEARLY_BEST = 0.9  # a vertex-shade span this close to the best will do, on a flatter sphere


def stepper_lighting(scene) -> SceneLighting:
    """The scene's lights and material, for a triangle at the scene camera's focal point.

    Directional lights are taken as the scene's camera sees them (view
    space). A point light becomes a directional one, from the focal point
    towards the light: the stepper's board is 16 units wide (one per pixel),
    so a point light placed for a scene a few units across would sit in
    the middle of the board, a few units above it, and light it at grazing
    angles. A light at the focal point itself shines along the view axis.
    """
    base = SceneLighting.from_scene(scene)
    cam = getattr(scene, "config", scene).camera
    lights = base.lights
    vec = np.array(lights.vec, dtype=np.float64)
    focal = to_view(np.array([cam.focal_point], dtype=np.float64), cam)[0]
    for i in np.flatnonzero(lights.kind == POINT):
        d = vec[i] - focal
        n = float(np.linalg.norm(d))
        vec[i] = d / n if n > 0.0 else (0.0, 0.0, 1.0)
    directional = np.full_like(lights.kind, DIRECTIONAL)
    return replace(base, lights=ViewLights(directional, vec, np.array(lights.color)))


def sphere_normals(screen, centre, radius: float = SPHERE_RADIUS) -> np.ndarray:
    """(n, 3) unit normals at ``screen`` of a sphere facing the viewer, centred at ``centre``.

    In grid units: the normal at offset d = p - centre is (d_x, -d_y,
    sqrt(R^2 - |d|^2)) / R (view y is up, screen y down), so a point right of
    and above the centre has a normal tilted right and up.
    """
    d = np.asarray(screen, dtype=np.float64) - np.asarray(centre, dtype=np.float64)
    nz = np.sqrt(np.maximum(radius * radius - np.sum(d * d, axis=1), 1.0))
    n = np.column_stack([d[:, 0], -d[:, 1], nz])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def highlight_normals(screen, lighting: SceneLighting, grid=GRID) -> np.ndarray:
    """Vertex normals of a sphere patch that puts a gradient and a highlight in the triangle.

    The patch is a sphere facing the viewer (:func:`sphere_normals`) whose
    centre and radius are searched on a grid (centres every grid cell,
    the vertices at 60-95% of the radius from the centre) for two things:

    - the **highlight**, where the normal is the halfway vector H = (L + V)
      / |L + V| of the brightest light (R = V: the peak of the specular
      term), lies inside the triangle, at least :data:`HIGHLIGHT_INSET`
      cells from its edges and :data:`HIGHLIGHT_CLEAR` from its vertices:
      Gouraud, lighting only the vertices, misses it; Phong finds it
      (lesson 2);
    - among those, the **vertex shades** differ the most (the largest
      range of one colour channel over the three vertices): one vertex
      turned towards the light, one away from it, so the interpolation
      the stepper teaches has a gradient to show. The shades can span at
      most what the diffuse term allows, kd times the material's colour.
      Of the placements within :data:`NEARLY_BEST` of the largest span,
      the flattest sphere is taken: its highlight is wider than a pixel.

    Every vertex stays within 95% of the radius from the centre, so no
    vertex normal lies in the image plane. When no placement has the
    highlight inside (a light behind the triangle), the sphere is centred
    on the grid.
    """
    screen = np.asarray(screen, dtype=np.float64)
    centroid = screen.mean(axis=0)
    p = view_positions(centroid[None], grid)[0]
    v = -p / np.linalg.norm(p)
    lights = lighting.lights
    i = int(np.argmax(lights.color.sum(axis=1)))
    to_light = lights.vec[i] if lights.kind[i] == DIRECTIONAL else lights.vec[i] - p
    h = to_light / max(np.linalg.norm(to_light), 1e-12) + v
    h = h / max(np.linalg.norm(h), 1e-12)
    w, ht = grid
    cx, cy = np.meshgrid(np.arange(-w, 2 * w + 1.0), np.arange(-ht, 2 * ht + 1.0))
    centres = np.column_stack([cx.ravel(), cy.ravel()])  # (c, 2)
    reach = np.linalg.norm(screen[None] - centres[:, None], axis=2).max(axis=1)  # (c,)
    fits = np.array([0.95, 0.9, 0.85, 0.75, 0.6])
    centres = np.repeat(centres, len(fits), axis=0)
    radius = (reach[:, None] / fits[None]).ravel()  # (n,): the farthest vertex at that fraction
    highlight = centres + radius[:, None] * np.array([h[0], -h[1]])  # where N = H, screen
    ok = (h[2] > 0.3) & (_inset(highlight, screen) >= HIGHLIGHT_INSET)
    ok &= np.linalg.norm(highlight[:, None] - screen[None], axis=2).min(axis=1) >= HIGHLIGHT_CLEAR
    if not ok.any():
        return sphere_normals(screen, np.array(grid, dtype=np.float64) / 2.0, SPHERE_RADIUS)
    centres, radius = centres[ok], radius[ok]
    d = screen[None] - centres[:, None]  # (n, 3, 2)
    nz = np.sqrt(np.maximum(radius[:, None] ** 2 - np.sum(d * d, axis=2), 1.0))
    normals = np.stack([d[..., 0], -d[..., 1], nz], axis=2)
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    P = np.broadcast_to(view_positions(screen, grid), normals.shape)
    shades = lighting(P.reshape(-1, 3), normals.reshape(-1, 3)).reshape(normals.shape)
    span = np.ptp(shades, axis=1).max(axis=1)
    # of the placements nearly as contrasted as the best, the flattest sphere: its
    # highlight covers more than one pixel
    near = np.flatnonzero(span >= NEARLY_BEST * span.max())
    return normals[near[np.argmax(radius[near])]]


def _inset(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """(n,) how far inside triangle ``tri`` each point is: its distance to the nearest edge
    line, negative outside."""
    out = np.full(len(points), np.inf)
    for k in range(3):
        a, b, c = tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]
        e = b - a
        n = np.array([-e[1], e[0]]) / max(float(np.linalg.norm(e)), 1e-12)
        if (c - a) @ n < 0.0:
            n = -n  # point the edge's normal into the triangle
        out = np.minimum(out, (points - a) @ n)
    return out


def same_place(old, k: int, new) -> int:
    """The step of ``new`` at the place of the algorithm where step ``k`` of ``old`` is.

    The last step stays the last; a vertex step stays that vertex; else the
    step of the same kind, scanline, column and side; else the nearest step
    of that scanline of the same kind; else the first step of the next
    scanline that still has pixels; else the last step.
    """
    n = len(new.steps)
    if k >= len(old.steps) - 1:
        return n - 1
    s = old.steps[k]
    if s.kind == "vertex":
        return min(k, n - 1)
    row = [j for j, t in enumerate(new.steps) if t.row == s.row]
    for j in row:
        t = new.steps[j]
        if (t.kind, t.col, t.side) == (s.kind, s.col, s.side):
            return j
    alike = [j for j in row if new.steps[j].kind == s.kind]
    if alike:
        return min(alike, key=lambda j: abs(new.steps[j].col - s.col))
    if row:
        return row[0]
    later = [j for j, t in enumerate(new.steps) if t.row > s.row]
    return later[0] if later else n - 1
