r"""Mesh sources: the built-in surfaces and mesh files, by ``mesh.source``.

Every built-in is generated in object space, centred at the origin, with y
up (unless noted) and counter-clockwise triangles facing outward. The
parametric ones follow ``mesh.resolution`` (clamped so that no source
exceeds about 4 million triangles); the others ignore it. Most carry the
exact normals of their ideal surface per triangle corner
(``Mesh.corner_normals``), for ``mesh.normals = "analytic"``.

Any other ``mesh.source`` is a path (relative to the scene file's folder
unless absolute) to a mesh file: OBJ (our own reader,
:mod:`viewer.scene.objfile`), or anything ``pyvista.read`` opens (PLY, with
its triangle strips read by :mod:`viewer.scene.plyfile`; STL, VTK, VTP,
glTF, ...). Its polygons are fan-triangulated, vertices at the same position
are welded into one (:mod:`viewer.scene.weld`: a UV seam must not crease
the surface) and it is *not* rescaled. pyvista is imported only when a
non-OBJ file, or one of pyvista's bundled example meshes (airplane, ant,
nut), is read, so ``import viewer.scene`` and the other built-ins stay free
of VTK.

``load_mesh`` caches by (source, resolution) for built-ins and by (resolved
path, modification time, size) for files, so an edited file is re-read.
"""

from __future__ import annotations

import collections
import contextlib
import functools
import logging
import math
import os
import re
import threading
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from . import plyfile
from .mesh import Mesh, is_solid
from .objfile import ObjError, fan, read_obj
from .schema import MeshConfig, NormalsMode, SceneError
from .weld import weld

TORUS_R = 1.0  # ring (major) radius: the y axis to the centre of the tube
TORUS_r = 0.4  # tube (minor) radius
CORRUGATION_ANGLE = 30.0  # degrees between each facet of "corrugated" and the x-z plane
TEAPOT_RADIUS = 1.25  # the teapot's farthest vertex from its bounding-box centre
FLOOR_HALF = 5.0  # the floor spans x, z in [-5, 5]: large beside the unit-sized built-ins

BUILTINS: tuple[str, ...] = (
    "sphere",
    "icosphere",
    "cylinder",
    "prism",
    "cone",
    "torus",
    "cube",
    "plane",
    "floor",
    "teapot",
    "corrugated",
    "airplane",
    "ant",
    "nut",
)
PARAMETRIC: tuple[str, ...] = (
    "sphere",
    "icosphere",
    "cylinder",
    "prism",
    "cone",
    "torus",
    "plane",
    "floor",
    "teapot",
    "corrugated",
)
ANALYTIC: tuple[str, ...] = (
    "sphere",
    "icosphere",
    "cylinder",
    "prism",
    "cone",
    "torus",
    "cube",
    "plane",
    "floor",
    "teapot",
    "corrugated",
)
EXAMPLES: tuple[str, ...] = ("airplane", "ant", "nut")  # pyvista's bundled files, rescaled

# the largest resolution each source honours (about 4M triangles at most)
MAX_RESOLUTION = {
    "sphere": 2048,
    "torus": 2048,
    "plane": 1024,
    "floor": 1024,
    "corrugated": 1024,
    "teapot": 128,
    "icosphere": 4096,  # its level is clamped to ICOSPHERE_MAX_LEVEL instead
    "cylinder": 4096,
    "prism": 4096,
    "cone": 4096,
}
ICOSPHERE_MAX_LEVEL = 8  # 20 * 4**8 = 1.3M triangles


# ================================================================ helpers
def _grid_triangles(rows: int, cols: int, wrap_rows: bool, wrap_cols: bool) -> np.ndarray:
    """Two triangles per quad of a rows x cols vertex grid, vertex (i, j) = i * cols + j.

    Quad (i, j) -> (i+1, j) -> (i+1, j+1) -> (i, j+1), split along its
    (i, j)-(i+1, j+1) diagonal, so a surface whose tangents d/di x d/dj point
    outward gets counter-clockwise = outward triangles. Wrapped directions
    join the last row (column) to the first.
    """
    ni = rows if wrap_rows else rows - 1
    nj = cols if wrap_cols else cols - 1
    i, j = np.meshgrid(np.arange(ni), np.arange(nj), indexing="ij")
    i1, j1 = (i + 1) % rows, (j + 1) % cols
    a, b, c, d = i * cols + j, i1 * cols + j, i1 * cols + j1, i * cols + j1
    tri = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2)
    return tri.reshape(-1, 3)


def _corners(per_vertex: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3, 3): a per-vertex normal looked up at every triangle corner."""
    return per_vertex[triangles]


def _clamp(name: str, resolution: int) -> int:
    return max(1, min(int(resolution), MAX_RESOLUTION[name]))


# ============================================================== built-ins
def sphere(resolution: int = 16) -> Mesh:
    """UV sphere of radius 1 centred at the origin, poles on the y axis.

    ``resolution`` segments around (longitude, clamped to 2048) and
    ``max(2, resolution // 2)`` bands from pole to pole (latitude), equal
    angle steps. Vertex (ring i, segment j) sits at polar angle
    :math:`\\theta = \\pi i / n_{bands}` from +y and azimuth
    :math:`\\phi = 2\\pi j / n_{seg}` from +z towards +x:
    :math:`(\\sin\\theta \\sin\\phi, \\cos\\theta, \\sin\\theta\\cos\\phi)`.
    The poles are single vertices with triangle fans. Every vertex lies on
    the unit sphere; the analytic normal is the position.
    """
    ns = max(3, _clamp("sphere", resolution))
    nb = max(2, ns // 2)
    theta = np.pi * np.arange(1, nb) / nb  # interior rings, from +y down
    phi = 2.0 * np.pi * np.arange(ns) / ns
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack(
        [st * np.sin(phi), np.broadcast_to(ct, (nb - 1, ns)), st * np.cos(phi)], axis=-1
    ).reshape(-1, 3)
    north, south = len(ring), len(ring) + 1
    positions = np.vstack([ring, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    j = np.arange(ns)
    j1 = (j + 1) % ns
    last = (nb - 2) * ns  # first vertex of the southernmost ring
    triangles = np.vstack(
        [
            np.stack([np.full(ns, north), j, j1], -1),  # north fan
            _grid_triangles(nb - 1, ns, False, True),
            np.stack([last + j, np.full(ns, south), last + j1], -1),  # south fan
        ]
    )
    return Mesh(
        positions,
        triangles,
        corner_normals=_corners(positions, triangles),
        name="sphere",
        closed=True,
    )


def icosphere_level(resolution: int) -> int:
    """Subdivision level of the icosphere: max(0, round(log2(resolution / 4))), capped."""
    return int(np.clip(round(math.log2(max(resolution, 1) / 4.0)), 0, ICOSPHERE_MAX_LEVEL))


def icosphere(resolution: int = 16) -> Mesh:
    """Unit sphere from a subdivided icosahedron (all vertices on the sphere).

    Subdivision level ``max(0, round(log2(resolution / 4)))``, at most
    ICOSPHERE_MAX_LEVEL: resolution 4 is the icosahedron (20 triangles), 8
    one level (80), 16 two (320), 32 three (1280), ... Each level splits a
    triangle into four at its edge midpoints, pushed out to the sphere.
    """
    level = icosphere_level(resolution)
    g = (1.0 + math.sqrt(5.0)) / 2.0
    # the 12 vertices: cyclic permutations of (0, +-1, +-g); the 20 faces are
    # the triples of vertices at mutual distance 2 (the edge length)
    base = []
    for s1 in (-1.0, 1.0):
        for s2 in (-g, g):
            base += [(0.0, s1, s2), (s1, s2, 0.0), (s2, 0.0, s1)]
    v = np.array(base)
    d2 = ((v[:, None, :] - v[None, :, :]) ** 2).sum(-1)
    adj = np.isclose(d2, 4.0)
    faces = [
        (a, b, c)
        for a in range(12)
        for b in range(a + 1, 12)
        for c in range(b + 1, 12)
        if adj[a, b] and adj[b, c] and adj[a, c]
    ]
    t = np.array(faces)
    # orient every face outward: its normal along its centroid
    n = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    flip = np.einsum("ij,ij->i", n, v[t].sum(1)) < 0
    t[flip] = t[flip][:, ::-1]
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(level):
        v, t = _subdivide(v, t)
    return Mesh(v, t, corner_normals=_corners(v, t), name="icosphere", closed=True)


def _subdivide(v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One 1-to-4 split of every triangle; new vertices projected to the unit sphere."""
    edges = np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1).reshape(-1, 2)
    edges.sort(axis=1)
    unique, inverse = np.unique(edges, axis=0, return_inverse=True)
    mid = v[unique[:, 0]] + v[unique[:, 1]]
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    e = (len(v) + inverse.reshape(-1, 3)).T  # (3, m): the midpoints of edges ab, bc, ca
    a, b, c = t.T
    ab, bc, ca = e
    t2 = np.stack(
        [
            np.stack([a, ab, ca], -1),
            np.stack([b, bc, ab], -1),
            np.stack([c, ca, bc], -1),
            np.stack([ab, bc, ca], -1),
        ],
        axis=1,
    ).reshape(-1, 3)
    return np.vstack([v, mid]), t2


def _ring(n: int, y: float, offset: float = 0.0) -> np.ndarray:
    """n points on the unit circle at height y, azimuth 2 pi (j + offset) / n from +z to +x."""
    phi = 2.0 * np.pi * (np.arange(n) + offset) / n
    return np.stack([np.sin(phi), np.full(n, y), np.cos(phi)], -1)


def cylinder(resolution: int = 16) -> Mesh:
    r"""Capped cylinder: radius 1, axis y, y from -1 to 1.

    ``resolution`` segments around. One ring of vertices at each rim, at
    azimuth :math:`2\pi j / n` (bottom) and :math:`2\pi (j + 1/2) / n` (top,
    half a segment on), all on the ideal surface; the side is the band of
    triangles between them (an antiprism: alternately a bottom edge with a
    top apex and a top edge with a bottom apex). That makes every rim
    vertex's side fan mirror-symmetric, so its averaged side normal is
    radial in azimuth with any weighting (a quad grid cut along one diagonal
    would lean it by a sixth of a segment), tilted from horizontal by a
    hair (0.2 degrees at 16 segments, falling as 1/n^2).

    The rims are *shared* by side and caps (plus a centre vertex per cap),
    so the crease angle decides: below 90 degrees the rim normals split into
    a cap normal (+-y) and a side normal, at 180 they average. Analytic
    normals: radial at each corner's azimuth on the side, +-y on the caps.
    """
    ns = max(3, _clamp("cylinder", resolution))
    bottom, top = _ring(ns, -1.0), _ring(ns, 1.0, 0.5)
    positions = np.vstack([bottom, top, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    ct, cb = 2 * ns, 2 * ns + 1
    j = np.arange(ns)
    j1, j0 = (j + 1) % ns, (j - 1) % ns
    b, t = j, ns + j  # bottom vertex j; top vertex j sits between bottom j and j + 1
    side = np.vstack(
        [
            np.stack([b, b[j1], t], -1),  # bottom edge, apex on top
            np.stack([b, t, t[j0]], -1),  # top edge, apex at the bottom
        ]
    )
    top_cap = np.stack([np.full(ns, ct), t, t[j1]], -1)
    bottom_cap = np.stack([b, np.full(ns, cb), b[j1]], -1)
    triangles = np.vstack([side, top_cap, bottom_cap])
    radial = positions * np.array([1.0, 0.0, 1.0])
    up = np.broadcast_to([0.0, 1.0, 0.0], (ns, 3, 3))
    corner = np.concatenate([radial[side], up, -up])
    return Mesh(positions, triangles, corner_normals=corner, name="cylinder", closed=True)


def prism(resolution: int = 16) -> Mesh:
    r"""Faceted cylinder: a capped prism of radius 1, axis y, y from -1 to 1.

    The lecture's Mach-band demonstration (lesson 04): ``resolution`` flat
    side facets (rounded up to an even number), each a quad between bottom
    and top vertices at the same azimuth :math:`2\pi j / n`, so every
    facet edge is vertical and is a triangle edge. The quads are split
    along alternating diagonals: every rim vertex then touches the same
    number of side triangles on either side, its averaged side normal is
    radial with any weighting, and the top and bottom vertex of a column
    carry the same normal, so Gouraud's colours vary across the facets
    only, and the diagonals leave no trace (a quad split along one diagonal
    everywhere would lean the top and bottom normals opposite ways, by a
    sixth of a segment). The rims are shared with the caps (a centre vertex
    each); the crease angle decides as for :func:`cylinder`. Analytic
    normals are the ideal cylinder's: radial at each corner's azimuth on
    the side, +-y on the caps.
    """
    ns = max(4, _clamp("prism", resolution))
    ns += ns % 2
    bottom, top = _ring(ns, -1.0), _ring(ns, 1.0)
    positions = np.vstack([bottom, top, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    ct, cb = 2 * ns, 2 * ns + 1
    j = np.arange(ns)
    j1 = (j + 1) % ns
    b, t = j, ns + j  # bottom and top vertex of column j
    even = j % 2 == 0
    side = np.vstack(  # quad j: b[j], b[j1], t[j1], t[j], diagonal b[j]-t[j1] or b[j1]-t[j]
        [
            np.where(even[:, None], np.stack([b, b[j1], t[j1]], -1), np.stack([b, b[j1], t], -1)),
            np.where(even[:, None], np.stack([b, t[j1], t], -1), np.stack([b[j1], t[j1], t], -1)),
        ]
    )
    top_cap = np.stack([np.full(ns, ct), t, t[j1]], -1)
    bottom_cap = np.stack([b, np.full(ns, cb), b[j1]], -1)
    triangles = np.vstack([side, top_cap, bottom_cap])
    radial = positions * np.array([1.0, 0.0, 1.0])
    up = np.broadcast_to([0.0, 1.0, 0.0], (ns, 3, 3))
    corner = np.concatenate([radial[side], up, -up])
    return Mesh(positions, triangles, corner_normals=corner, name="prism", closed=True)


def cone(resolution: int = 16) -> Mesh:
    """Capped cone: apex (0, 1, 0), base circle of radius 1 at y = -1, axis y.

    ``resolution`` segments around; the base rim is shared by side and cap
    (crease splitting as for the cylinder), the apex is one vertex. Analytic
    normals: :math:`(2\\sin\\phi, 1, 2\\cos\\phi)/\\sqrt 5` on the side, where
    :math:`\\phi` is the corner's azimuth (the middle of its face at the
    apex, where the true normal is undefined, so the apex splits into one
    vertex per side face), -y on the base.
    """
    ns = max(3, _clamp("cone", resolution))
    base = _ring(ns, -1.0)
    apex, centre = ns, ns + 1
    positions = np.vstack([base, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    j = np.arange(ns)
    j1 = (j + 1) % ns
    side = np.stack([np.full(ns, apex), j, j1], -1)
    cap = np.stack([j, np.full(ns, centre), j1], -1)

    def slant(phi):
        return np.stack([2.0 * np.sin(phi), np.ones_like(phi), 2.0 * np.cos(phi)], -1) / np.sqrt(5)

    phi = 2.0 * np.pi * j / ns
    side_n = np.stack([slant(phi + np.pi / ns), slant(phi), slant(phi + 2.0 * np.pi / ns)], 1)
    down = np.broadcast_to([0.0, -1.0, 0.0], (ns, 3, 3))
    return Mesh(
        positions,
        np.vstack([side, cap]),
        corner_normals=np.concatenate([side_n, down]),
        name="cone",
        closed=True,
    )


def torus(resolution: int = 16) -> Mesh:
    """Torus with axis y: ring radius TORUS_R = 1, tube radius TORUS_r = 0.4.

    ``resolution`` segments around the ring (azimuth u, from +z towards +x;
    clamped to 2048) and ``max(3, resolution // 2)`` around the tube (angle
    v from the outer equator towards +y):

    .. math:: p = ((R + r\\cos v)\\sin u,\\; r \\sin v,\\; (R + r\\cos v)\\cos u)

    so :math:`(\\sqrt{x^2 + z^2} - R)^2 + y^2 = r^2`; the analytic normal
    is :math:`(\\cos v \\sin u, \\sin v, \\cos v \\cos u)`.
    """
    nu = max(3, _clamp("torus", resolution))
    nv = max(3, nu // 2)
    u = 2.0 * np.pi * np.arange(nu) / nu
    v = 2.0 * np.pi * np.arange(nv) / nv
    su, cu = np.sin(u)[:, None], np.cos(u)[:, None]
    sv, cv = np.sin(v)[None, :], np.cos(v)[None, :]
    normal = np.stack([cv * su, np.broadcast_to(sv, (nu, nv)), cv * cu], axis=-1).reshape(-1, 3)
    centre = np.stack([TORUS_R * su, np.zeros((nu, 1)), TORUS_R * cu], -1)
    positions = (np.broadcast_to(centre, (nu, nv, 3)).reshape(-1, 3)) + TORUS_r * normal
    triangles = _grid_triangles(nu, nv, True, True)
    return Mesh(
        positions,
        triangles,
        corner_normals=_corners(normal, triangles),
        name="torus",
        closed=True,
    )


def cube() -> Mesh:
    """Cube of side 2 centred at the origin: 8 shared corners, 12 triangles.

    The corners are shared by the three faces that meet there, so averaged
    normals round the cube off and a crease angle below 90 splits it back
    into flat faces. Each face is cut along the diagonal joining its two
    corners with an even number of minus signs, so every corner has the
    same number of triangles from each of its faces (one or two) and its
    averaged normal is exactly along the diagonal. Analytic normals: the
    face normals.
    """
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    index = {tuple(s): i for i, s in enumerate(signs.astype(int))}
    triangles, normals = [], []
    for axis in range(3):
        b, c = (axis + 1) % 3, (axis + 2) % 3  # e_axis = e_b x e_c
        for s in (-1, 1):
            quad = []
            for ub, uc in ((-1, -1), (1, -1), (1, 1), (-1, 1)):  # counter-clockwise from +axis
                corner = [0, 0, 0]
                corner[axis], corner[b], corner[c] = s, ub, uc
                quad.append(index[tuple(corner)])
            if s < 0:
                quad.reverse()
            if np.prod(signs[quad[0]]) < 0:  # split along the "even" diagonal
                quad = quad[1:] + quad[:1]
            triangles += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
            n = [0.0, 0.0, 0.0]
            n[axis] = float(s)
            normals += [[n, n, n]] * 2
    corner_normals = np.array(normals)
    return Mesh(signs, np.array(triangles), corner_normals=corner_normals, name="cube", closed=True)


def plane(resolution: int = 16) -> Mesh:
    """Square of side 2 in the x-y plane at z = 0, facing +z.

    ``resolution`` x ``resolution`` quads (clamped to 1024), two triangles each.
    """
    n = _clamp("plane", resolution)
    s = np.linspace(-1.0, 1.0, n + 1)
    y, x = np.meshgrid(s, s, indexing="ij")  # vertex (i, j) at x = s[j], y = s[i]
    positions = np.stack([x, y, np.zeros_like(x)], -1).reshape(-1, 3)
    # (i, j) -> (i+1, j) is +y and (i, j) -> (i, j+1) is +x: swap to face +z
    triangles = _grid_triangles(n + 1, n + 1, False, False)[:, ::-1]
    return Mesh(
        positions,
        triangles,
        corner_normals=np.broadcast_to([0.0, 0.0, 1.0], (len(triangles), 3, 3)),
        name="plane",
    )


def floor(resolution: int = 16) -> Mesh:
    """A large square floor in the x-z plane at y = 0, facing up (+y), of side 10.

    ``resolution`` x ``resolution`` quads (clamped to 1024), two triangles
    each: a point light near it needs them (Gouraud lights the vertices
    only), and so do textures and shadows seen in perspective. Not a
    solid: both of its sides can be seen.
    """
    n = _clamp("floor", resolution)
    s = np.linspace(-FLOOR_HALF, FLOOR_HALF, n + 1)
    z, x = np.meshgrid(s, s, indexing="ij")  # vertex (i, j) at x = s[j], z = s[i]
    positions = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3)
    # (i, j) -> (i+1, j) is +z and (i, j) -> (i, j+1) is +x: z x x = +y, outward as it is
    triangles = _grid_triangles(n + 1, n + 1, False, False)
    return Mesh(
        positions,
        triangles,
        corner_normals=np.broadcast_to([0.0, 1.0, 0.0], (len(triangles), 3, 3)),
        name="floor",
    )


def corrugated(resolution: int = 16) -> Mesh:
    """A ridged strip that averaged vertex normals cannot see.

    ``resolution`` ridges (clamped to 1024) across x in [-1, 1], ridges
    parallel to z, z in [-1, 1] in ``max(2, resolution // 2)`` rows, facing
    +y. The height is a triangle wave: vertex columns alternate between
    valley floor (y = -h/2) and crest (y = +h/2), facets at
    CORRUGATION_ANGLE to the x-z plane. Every vertex is a crest or a valley
    and the quads' diagonals alternate, so the two facets meeting at a
    column are mirror images with the same triangles, angles and areas at
    each vertex: with any weighting the averaged vertex normal is exactly
    +y (to rounding) on every column except the two boundary columns
    x = +-1, which have a facet on one side only. Gouraud and Phong then
    shade the strip like a flat plane: "interpolation may mask regular
    changes". Analytic normals: the true facet normals (flat shading's).
    """
    ridges = _clamp("corrugated", resolution)
    rows = max(2, ridges // 2)
    cols = 2 * ridges + 1
    slope = math.radians(CORRUGATION_ANGLE)
    h = math.tan(slope) / ridges  # each facet spans 1 / ridges in x
    i = np.arange(cols)
    x = -1.0 + i / ridges
    y = np.where(i % 2 == 0, -0.5 * h, 0.5 * h)
    z = np.linspace(-1.0, 1.0, rows + 1)
    positions = np.stack(
        [
            np.broadcast_to(x[:, None], (cols, rows + 1)),
            np.broadcast_to(y[:, None], (cols, rows + 1)),
            np.broadcast_to(z[None, :], (cols, rows + 1)),
        ],
        -1,
    ).reshape(-1, 3)  # vertex (column i, row k) = i * (rows + 1) + k

    ii, kk = np.meshgrid(np.arange(cols - 1), np.arange(rows), indexing="ij")
    r = rows + 1
    a, b, c, d = ii * r + kk, ii * r + kk + 1, (ii + 1) * r + kk + 1, (ii + 1) * r + kk
    even = (ii % 2 == 0)[..., None]  # rising facet: diagonal a-c; falling: diagonal b-d
    t1 = np.where(even, np.stack([a, b, c], -1), np.stack([a, b, d], -1))
    t2 = np.where(even, np.stack([a, c, d], -1), np.stack([b, c, d], -1))
    triangles = np.stack([t1, t2], axis=2).reshape(-1, 3)
    facet = np.where(
        np.repeat(even.ravel(), 2)[:, None],
        [-math.sin(slope), math.cos(slope), 0.0],  # rising in +x leans towards -x
        [math.sin(slope), math.cos(slope), 0.0],
    )
    corner = np.repeat(facet[:, None, :], 3, axis=1)
    return Mesh(positions, triangles, corner_normals=corner, name="corrugated")


# ================================================================= teapot
def _bernstein(t: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(len(t), 4) cubic Bernstein basis at t, with s = 1 - t passed in.

    Written so that B_j(t) and B_{3-j}(s) are the same float operations:
    with s computed exactly (as (n - k) / n), a patch edge evaluated from
    either end gives bit-identical points.
    """
    return np.stack([s * s * s, 3.0 * t * (s * s), 3.0 * s * (t * t), t * t * t], -1)


def _bernstein_d(t: np.ndarray) -> np.ndarray:
    """(len(t), 4) derivatives of the cubic Bernstein basis."""
    s = 1.0 - t
    return np.stack(
        [-3.0 * s * s, 3.0 * s * (s - 2.0 * t), 3.0 * t * (2.0 * s - t), 3.0 * t * t], -1
    )


def _pairsum(b: Sequence[np.ndarray], q: Sequence[np.ndarray]) -> np.ndarray:
    """sum_j b_j q_j as (b0 q0 + b3 q3) + (b1 q1 + b2 q2): symmetric under j -> 3 - j."""
    return (b[0] * q[0] + b[3] * q[3]) + (b[1] * q[1] + b[2] * q[2])


def _patch_points(control: np.ndarray, bu: np.ndarray, bv: np.ndarray) -> np.ndarray:
    """(p, nu, nv, 3) points of bicubic patches (p, 4, 4, 3) at basis rows bu, bv."""
    c = control[:, :, :, None, :]  # (p, i, j, 1, 3)
    bvj = bv.T[None, None, :, :, None]  # (1, 1, j, nv, 1)
    row = _pairsum(
        [bvj[:, :, j] for j in range(4)], [c[:, :, j] for j in range(4)]
    )  # (p, i, nv, 3)
    bui = bu.T[:, None, :, None, None]  # (i, 1, nu, 1, 1)
    r = row[:, :, None, :, :]  # (p, i, 1, nv, 3)
    return _pairsum([bui[i] for i in range(4)], [r[:, i] for i in range(4)])


def _patch_normals(control: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(p, nu, nv, 3) unnormalised normals dS/du x dS/dv on the grid u x v."""
    bu, bv = _bernstein(u, 1.0 - u), _bernstein(v, 1.0 - v)
    du, dv = _bernstein_d(u), _bernstein_d(v)
    su = np.einsum("ai,bj,pijk->pabk", du, bv, control)
    sv = np.einsum("ai,bj,pijk->pabk", bu, dv, control)
    return np.cross(su, sv)


@functools.cache
def _teapot_control() -> np.ndarray:
    """(32, 4, 4, 3) control points of Newell's teapot, z up, as in the file."""
    from ..assets import MESHES

    path = MESHES / "teapot.bpt"
    try:
        tokens = path.read_text(encoding="ascii").split()
        count = int(tokens[0])
        patches, k = [], 1
        for _ in range(count):
            if tokens[k : k + 2] != ["3", "3"]:
                raise ValueError("only bicubic (3 3) patches are supported")
            k += 2
            patches.append(np.array(tokens[k : k + 48], dtype=float).reshape(4, 4, 3))
            k += 48
    except (OSError, ValueError, IndexError) as e:
        raise SceneError(f"mesh.source = 'teapot': cannot read {path} ({e})") from None
    return np.array(patches)


def _ray_hits(origins, dirs, tris) -> np.ndarray:
    """(r,) number of triangles (t, 3, 3) each ray crosses at positive distance."""
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    hits = np.zeros(len(origins), dtype=int)
    for start in range(0, len(origins), 64):  # Moller-Trumbore, 64 rays at a time
        o = origins[start : start + 64, None, :]
        d = dirs[start : start + 64, None, :]
        pv = np.cross(d, e2)
        det = np.einsum("rtk,tk->rt", pv, e1)
        ok = np.abs(det) > 1e-14
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = o - v0
        a = np.einsum("rtk,rtk->rt", tv, pv) * inv
        qv = np.cross(tv, e1)
        b = np.einsum("rtk,rtk->rt", d, qv) * inv
        dist = np.einsum("rtk,tk->rt", qv, e2) * inv
        hit = ok & (a >= 0) & (b >= 0) & (a + b <= 1) & (dist > 0)
        hits[start : start + 64] = hit.sum(1)
    return hits


@functools.cache
def _teapot_flips() -> np.ndarray:
    """(32,) bool: patches whose dS/du x dS/dv points into the teapot.

    Copies of Newell's data differ in how each patch is wound (the lid is
    the usual odd one out), so nothing is assumed: for each patch, rays
    leave nine interior points along that normal, and a ray that crosses
    the (coarsely tessellated) teapot an odd number of times started out
    inside, so the normal points in. The majority decides. (In the shipped
    assets/meshes/teapot.bpt all 32 patches come out inward, i.e. wound
    clockwise seen from outside, and all are flipped.)
    """
    control = _teapot_control()
    n = 12
    t = np.arange(n + 1) / n
    b = _bernstein(t, (n - np.arange(n + 1)) / n)
    points = _patch_points(control, b, b)  # (32, 13, 13, 3)
    grid = _grid_triangles(n + 1, n + 1, False, False)
    tris = points.reshape(32, -1, 3)[:, grid].reshape(-1, 3, 3)
    samples = np.array([0.3, 0.5, 0.7])
    bs = _bernstein(samples, 1.0 - samples)
    origin = _patch_points(control, bs, bs).reshape(-1, 3)
    normal = _patch_normals(control, samples, samples).reshape(-1, 3)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    # a slight fixed tilt keeps rays off the mirror plane y = 0 and the patch seams
    d = normal + np.array([0.013, 0.029, 0.007])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    inside = _ray_hits(origin + 0.02 * normal, d, tris) % 2 == 1
    return inside.reshape(32, 9).sum(1) > 4


def teapot(resolution: int = 16) -> Mesh:
    """Newell's teapot: 32 bicubic Bezier patches, y up, lid towards +y.

    Each patch is tessellated into ``resolution`` x ``resolution`` quads
    (clamped to 128) by evaluating its Bernstein form on a uniform (u, v)
    grid; coincident vertices (within 1e-9 of the size) are merged so the
    patches join; triangles that collapse at the poles (the knob, the
    bottom) are dropped. Patches that face into the pot are flipped (see
    ``_teapot_flips``). The file's z-up frame is turned to y up
    ((x, y, z) -> (x, z, -y): the spout points +x), then the bounding box is
    centred at the origin and scaled so the farthest vertex is at
    TEAPOT_RADIUS. Not closed: the spout and the handle are open tubes
    pushed into the body. Analytic normals: dS/du x dS/dv of the patches
    (the limit at the poles, where it vanishes).
    """
    n = _clamp("teapot", resolution)
    control = _teapot_control()
    flips = _teapot_flips()
    k = np.arange(n + 1)
    u = k / n
    b = _bernstein(u, (n - k) / n)
    points = _patch_points(control, b, b).reshape(-1, 3)  # (32 * (n+1)^2, 3)

    normal = _patch_normals(control, u, u)
    size = float(np.abs(control).max())
    length = np.linalg.norm(normal, axis=-1)
    pole = length < 1e-9 * size * size
    if pole.any():  # the normal vanishes where a patch edge collapses: take its limit
        nudged = np.clip(u, 1e-6, 1.0 - 1e-6)
        normal = np.where(pole[..., None], _patch_normals(control, nudged, nudged), normal)
    normal = np.where(flips[:, None, None, None], -normal, normal).reshape(-1, 3)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    on_axis = np.hypot(points[:, 0], points[:, 1]) < 1e-9 * size
    normal[on_axis] = np.array([0.0, 0.0, 1.0]) * np.sign(normal[on_axis, 2:3])

    grid = _grid_triangles(n + 1, n + 1, False, False)  # (2 n^2, 3) within a patch
    per_patch = (n + 1) ** 2
    tri = grid[None] + per_patch * np.arange(32)[:, None, None]
    tri = np.where(flips[:, None, None], tri[:, :, ::-1], tri).reshape(-1, 3)
    corner = normal[tri]

    # weld: quantise to a grid 1e-9 of the size; patch seams are bit-identical anyway
    key = np.round(points / (1e-9 * size)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    positions = points[first]
    tri = inverse.reshape(-1)[tri]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 2] != tri[:, 0])
    tri, corner = tri[keep], corner[keep]

    def y_up(a):
        return np.stack([a[..., 0], a[..., 2], -a[..., 1]], -1)

    positions, corner = y_up(positions), y_up(corner)
    centre = 0.5 * (positions.min(0) + positions.max(0))
    positions = positions - centre
    positions *= TEAPOT_RADIUS / np.linalg.norm(positions, axis=1).max()
    return Mesh(
        positions, tri, corner_normals=corner, name="teapot", closed=is_solid(positions, tri)
    )


# ============================================================ mesh files
_MESH_KEY = "mesh.source"
_ALLOWED_FILES = "a mesh file (OBJ, PLY, STL, VTK, VTP, or another format pyvista.read opens)"
_ALLOWED_SURFACE = "a surface mesh with triangles or polygons"


def _fail(label: str, problem: str, allowed: str = _ALLOWED_FILES) -> SceneError:
    problem = " ".join(str(problem).split())  # one line
    return SceneError(f"{_MESH_KEY} = {label!r}: {problem}; allowed: {allowed}")


@contextlib.contextmanager
def _quiet_vtk():
    """Silence VTK's console output and pyvista's logging of it; yield the error catcher."""
    import pyvista as pv

    log_disabled = logging.root.manager.disable
    logging.disable(logging.ERROR)  # pyvista logs VTK errors to the root logger
    try:
        with warnings.catch_warnings(), pv.vtk_verbosity("off"):
            warnings.simplefilter("ignore")
            with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as caught:
                yield caught
    finally:
        logging.disable(log_disabled)


def _vtk_message(event) -> str:
    """One line from a VTK error event, without its 'In file.cxx, line N' prefix or addresses."""
    text = " ".join(str(getattr(event, "alert", "") or event).split())
    text = re.sub(r"^[\w ]*: In \S+, line \d+ ", "", text)
    text = re.sub(r" ?\(0x[0-9a-fA-F]+\)", "", text)
    return text if len(text) <= 160 else text[:157] + "..."


def _vtk_error(caught) -> str | None:
    """The first error VTK reported inside ``_quiet_vtk``, as one line."""
    if caught is None:
        return None
    for event in caught.events:
        kind = str(getattr(event, "kind", "") or "")
        text = _vtk_message(event)
        if "error" in kind.lower() or "error" in text.lower():
            return text
    return None


def _check_stl(path: Path) -> str | None:
    """Why a binary STL file is truncated, or None (ASCII files are left to VTK).

    VTK's STL reader keeps the triangles it managed to read from a truncated
    binary file and reports nothing: a damaged file would show as a partial mesh.
    A binary STL is an 80-byte header, a uint32 triangle count n, then n
    records of 50 bytes.
    """
    size = path.stat().st_size
    with path.open("rb") as f:
        head = f.read(1024)
    if head[:5].lower() == b"solid" and all(32 <= b < 127 or b in b"\t\r\n" for b in head):
        return None  # ASCII (a binary header may start with "solid" too: then it is not text)
    if size == 0:
        return "the file is empty"
    if size < 84:
        return f"truncated: a binary STL has an 84-byte header, the file has {size} bytes"
    n = int.from_bytes(head[80:84], "little")
    need = 84 + 50 * n
    if size < need:
        return f"truncated: the header announces {n} triangles ({need} bytes), the file has {size}"
    return None


def _read_dataset(path: Path, label: str):
    """pyvista.read with VTK's console output silenced and its errors turned into SceneError."""
    import pyvista as pv

    check = {".ply": plyfile.check, ".stl": _check_stl}.get(path.suffix.lower())
    if check is not None:
        try:
            problem = check(path)
        except OSError as e:
            raise _fail(label, f"cannot read {path} ({e.strerror or e})") from None
        if problem:
            raise _fail(label, f"{path.name}: {problem}")
    caught = None
    try:
        with _quiet_vtk() as caught:
            try:
                reader = pv.get_reader(str(path))
            except ValueError:
                suffix = path.suffix or "extension-less"
                raise _fail(label, f"pyvista cannot read {suffix} files") from None
            data = reader.read()
    except SceneError:
        raise
    except Exception as e:
        lines = str(e).strip().splitlines()
        reason = _vtk_error(caught) or _vtk_message(lines[-1] if lines else e)
        raise _fail(label, f"{path.name} cannot be read (VTK: {reason})") from None
    late = _vtk_error(caught)  # an error VTK only logged
    if late:
        raise _fail(label, f"{path.name} cannot be read (VTK: {late})")
    return data


def _cell_index_range(ds) -> tuple[int, int] | None:
    """(min, max) of the point indices the cells of ``ds`` use, or None without cells."""
    import pyvista as pv
    from vtkmodules.util.numpy_support import vtk_to_numpy

    arrays = []
    if isinstance(ds, pv.PolyData):
        for cells in (ds.GetPolys(), ds.GetStrips(), ds.GetLines(), ds.GetVerts()):
            if cells is not None and cells.GetNumberOfCells():
                arrays.append(vtk_to_numpy(cells.GetConnectivityArray()))
    elif isinstance(ds, pv.UnstructuredGrid):
        if ds.n_cells:
            arrays.append(np.asarray(ds.cell_connectivity))
    else:
        return None  # structured grids: implicit, always valid
    arrays = [a for a in arrays if a.size]
    if not arrays:
        return None
    return min(int(a.min()) for a in arrays), max(int(a.max()) for a in arrays)


def _dataset_to_mesh(data, label: str, name: str, strips: np.ndarray | None = None) -> Mesh:
    """Check a pyvista dataset and turn its surface polygons into a (welded) Mesh.

    ``strips``: more triangles, indexing the dataset's points (a PLY's
    ``tristrips``, which VTK does not read).
    """
    import pyvista as pv
    from vtkmodules.util.numpy_support import vtk_to_numpy

    if isinstance(data, pv.MultiBlock):
        blocks = [b for b in data.recursive_iterator() if b is not None] if data.n_blocks else []
        for block in blocks:
            _check_dataset(block, label)
        data = pv.merge(blocks) if blocks else pv.PolyData()
    if not isinstance(data, pv.DataSet):
        raise _fail(label, f"{name} holds no mesh ({type(data).__name__})")
    _check_dataset(data, label)

    if isinstance(data, pv.PolyData):
        surface = data
    else:
        with _quiet_vtk():
            surface = data.extract_surface(pass_pointid=False, pass_cellid=False)
    if surface.GetNumberOfStrips():
        surface = surface.triangulate()
    polys = surface.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    triangles = fan(np.diff(offsets), conn)
    if strips is not None and len(strips):
        _check_indices(strips, surface.n_points, label)
        triangles = np.vstack([triangles, strips])
    if not len(triangles):
        lines = surface.n_lines
        raise _fail(
            label,
            f"{name} has no faces ({surface.n_points} points, {lines} lines, no polygons)",
            _ALLOWED_SURFACE,
        )

    points = np.asarray(surface.points, dtype=np.float64)
    normals = surface.point_data.get("Normals")
    if normals is None:
        normals = surface.point_data.active_normals
    file_normals = None
    if normals is not None and np.shape(normals) == (len(points), 3):
        file_normals = np.asarray(normals, dtype=np.float64)
    return _welded_mesh(
        points, triangles, name, normals=file_normals, corner_uv=_tcoords(surface, triangles)
    )


def _tcoords(surface, triangles: np.ndarray) -> np.ndarray | None:
    """(m, 3, 2) the dataset's texture coordinates at each triangle corner, or None.

    VTK's readers put a file's texture coordinates in the active tcoords of
    the point data (a PLY's u, v / s, t / texture_u, texture_v; a VTP's or
    legacy VTK file's TCoords). Taken per corner before welding, so the
    copies of a position that a UV seam made keep their own coordinates.
    """
    tc = surface.point_data.active_texture_coordinates
    if tc is None or np.shape(tc) != (surface.n_points, 2):
        return None
    tc = np.asarray(tc, dtype=np.float64)
    if not np.isfinite(tc).all():
        return None
    return tc[triangles]


def _welded_mesh(
    points, triangles, name: str, normals=None, corner_normals=None, corner_uv=None
) -> Mesh:
    """A Mesh of a file's arrays, coincident vertices welded (:mod:`viewer.scene.weld`).

    ``corner_uv`` (m, 3, 2): per corner, so welding (which keeps the
    triangles' order) leaves it as it is.
    """
    w = weld(points, triangles, normals, corner_normals)
    return Mesh(
        w.positions,
        w.triangles,
        w.normals,
        name=name,
        closed=is_solid(w.positions, w.triangles),
        file_corner_normals=w.corner_normals,
        file_corner_uv=corner_uv,
    )


def _check_indices(triangles: np.ndarray, n_points: int, label: str) -> None:
    lo, hi = int(triangles.min()), int(triangles.max())
    if lo < 0 or hi >= n_points:
        raise _fail(
            label,
            f"a face uses point index {lo if lo < 0 else hi}, but the file has {n_points} points",
            f"indices 0 .. {n_points - 1}",
        )


def _check_points(points: np.ndarray, label: str) -> None:
    if len(points) == 0:
        raise _fail(label, "the file holds no points (empty, or not a mesh)")
    bad = ~np.isfinite(points)
    if bad.any():
        raise _fail(
            label,
            f"{int(bad.any(axis=1).sum())} of {len(points)} points have NaN or infinite "
            "coordinates",
            "finite coordinates",
        )


def _load_obj(path: Path, label: str) -> Mesh:
    """An OBJ file by its own position indices (:mod:`viewer.scene.objfile`), welded."""
    try:
        obj = read_obj(path)
    except ObjError as e:
        raise _fail(label, f"{path.name}, {e}", e.allowed) from None
    _check_points(obj.positions, label)
    if not len(obj.triangles):
        raise _fail(
            label,
            f"{path.name} has no faces ({len(obj.positions)} points, {obj.n_lines} lines, "
            "no polygons)",
            _ALLOWED_SURFACE,
        )
    return _welded_mesh(
        obj.positions,
        obj.triangles,
        path.name,
        corner_normals=obj.corner_normals,
        corner_uv=obj.corner_uv,
    )


def _check_dataset(ds, label: str) -> None:
    _check_points(np.asarray(ds.points) if ds.n_points else np.zeros((0, 3)), label)
    span = _cell_index_range(ds)
    if span is not None and (span[0] < 0 or span[1] >= ds.n_points):
        bad_index = span[0] if span[0] < 0 else span[1]
        raise _fail(
            label,
            f"a face uses point index {bad_index}, but the file has {ds.n_points} points",
            f"indices 0 .. {ds.n_points - 1}",
        )


def load_file(path, label: str | None = None) -> Mesh:
    """Read a mesh file: polygons fan-triangulated, coincident vertices welded, not rescaled.

    Parameters
    ----------
    path : str or Path
        An OBJ file (read by :mod:`viewer.scene.objfile`, by its own vertex
        indices), or any file ``pyvista.read`` opens (PLY, STL, VTK, VTP,
        glTF, ...); a PLY's ``tristrips`` are read by
        :mod:`viewer.scene.plyfile`. Volumes are reduced to their outer
        surface; triangle strips are triangulated; lines and vertices are
        ignored.
    label : str, optional
        The ``mesh.source`` value to quote in errors (default: the path).

    Returns
    -------
    Mesh
        One vertex per distinct position (:mod:`viewer.scene.weld`), so
        computed normals are smooth across UV and normal seams. The file's
        normals, if any: ``file_normals`` (per vertex: the point data
        "Normals", or the active normals) or ``file_corner_normals`` (an
        OBJ's ``vn``, or per-vertex normals that differ between welded copies).
        Its texture coordinates, if any, per corner: ``file_corner_uv`` (an
        OBJ's ``vt``, VTK's tcoords: a PLY's u v, s t or texture_u texture_v).

    Raises
    ------
    SceneError
        A missing, unreadable, truncated or empty file; no faces; a face
        index out of range; NaN or infinite coordinates.
    """
    path = Path(path)
    label = str(path) if label is None else label
    if not path.exists():
        raise _fail(label, f"no such file ({path})")
    if path.is_dir():
        raise _fail(label, f"{path} is a directory")
    if path.suffix.lower() == ".obj":
        try:
            return _load_obj(path, label)
        except OSError as e:
            raise _fail(label, f"cannot read {path} ({e.strerror or e})") from None
    data = _read_dataset(path, label)
    strips = None
    if path.suffix.lower() == ".ply" and plyfile.has_strips(path):
        try:
            strips = plyfile.strip_triangles(plyfile.read_strips(path))
        except plyfile.PlyError as e:
            raise _fail(label, f"{path.name}: {e}") from None
    return _dataset_to_mesh(data, label, path.name, strips)


def _example(name: str) -> Mesh:
    """One of pyvista's bundled example meshes (no download), centred and scaled.

    The bounding-box centre goes to the origin and the mesh is scaled
    uniformly so its farthest vertex is at distance 1; the file's axes are
    kept (the airplane lies in the x-y plane, seen from above along +z).
    """
    from pyvista import examples

    loader: Callable = {
        "airplane": examples.load_airplane,
        "ant": examples.load_ant,
        "nut": examples.load_nut,
    }[name]
    mesh = _dataset_to_mesh(loader(), name, name)
    p = mesh.positions - 0.5 * (mesh.positions.min(0) + mesh.positions.max(0))
    p /= np.linalg.norm(p, axis=1).max()
    return Mesh(
        p,
        mesh.triangles,
        mesh.file_normals,
        name=name,
        closed=mesh.closed,
        file_corner_normals=mesh.file_corner_normals,
        file_corner_uv=mesh.file_corner_uv,
    )


# ================================================================ load_mesh
_GENERATORS: dict[str, Callable[..., Mesh]] = {
    "sphere": sphere,
    "icosphere": icosphere,
    "cylinder": cylinder,
    "prism": prism,
    "cone": cone,
    "torus": torus,
    "plane": plane,
    "floor": floor,
    "teapot": teapot,
    "corrugated": corrugated,
}


@functools.lru_cache(maxsize=16)
def _builtin(name: str, resolution: int) -> Mesh:
    if name in _GENERATORS:
        return _GENERATORS[name](resolution)
    if name == "cube":
        return cube()
    return _example(name)


_FILE_CACHE: collections.OrderedDict[tuple[str, int, int], Mesh] = collections.OrderedDict()
_FILE_CACHE_SIZE = 8
_FILE_LOCK = threading.Lock()


def _file(path: str, label: str, mtime_ns: int, size: int) -> Mesh:
    """load_file, cached by (resolved path, mtime, size): the label only words errors."""
    key = (path, mtime_ns, size)
    with _FILE_LOCK:
        mesh = _FILE_CACHE.get(key)
    if mesh is None:
        mesh = load_file(path, label)  # errors are not cached: a fixed file loads next time
    with _FILE_LOCK:
        _FILE_CACHE[key] = mesh
        _FILE_CACHE.move_to_end(key)
        while len(_FILE_CACHE) > _FILE_CACHE_SIZE:
            _FILE_CACHE.popitem(last=False)
    return mesh


def load_mesh(config: MeshConfig, base_dir: Path | str = ".") -> Mesh:
    """The object-space mesh of ``config.source`` (cached; raises SceneError).

    A built-in name (BUILTINS) wins over a file of the same name; anything
    else is a path, relative to ``base_dir`` unless absolute. Checks too
    that ``config.normals`` is available for this source.
    """
    source = config.source
    if source in BUILTINS:
        mesh = _builtin(source, int(config.resolution) if source in PARAMETRIC else 0)
    else:
        path = Path(os.path.expanduser(source))
        if not path.is_absolute():
            path = Path(base_dir) / path
        try:
            path = path.resolve()
            stat = path.stat()
        except (OSError, RuntimeError):
            raise SceneError(
                f"{_MESH_KEY} = {source!r}: not a built-in ({', '.join(BUILTINS)}) "
                f"and no such file ({path})"
            ) from None
        mesh = _file(str(path), source, stat.st_mtime_ns, stat.st_size)
    _check_normals_mode(config, mesh)
    return mesh


def _check_normals_mode(config: MeshConfig, mesh: Mesh) -> None:
    mode = NormalsMode.parse("mesh.normals", config.normals)
    allowed = ["'computed'"]
    if mesh.has_file_normals:
        allowed.append("'file'")
    if mesh.corner_normals is not None:
        allowed.append("'analytic'")
    if mode is NormalsMode.FILE and not mesh.has_file_normals:
        raise SceneError(
            f"mesh.normals = 'file': {mesh.name} has no normals stored in the file; "
            f"allowed: {', '.join(allowed)}"
        )
    if mode is NormalsMode.ANALYTIC and mesh.corner_normals is None:
        where = ", ".join(ANALYTIC)
        raise SceneError(
            f"mesh.normals = 'analytic': {mesh.name} has no analytic normals (only {where} "
            f"do); allowed: {', '.join(allowed)}"
        )


def clear_cache() -> None:
    """Forget every cached mesh (tests; a file changed within one mtime tick)."""
    _builtin.cache_clear()
    _FILE_CACHE.clear()
