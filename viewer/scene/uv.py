r"""Texture coordinates: (u, v) at every triangle corner, numpy only.

A texture is looked up at (u, v); this module says where (u, v) comes from.
The result is always an array of shape (m, 3, 2), one pair per corner of
each of the mesh's m triangles (``uv[t, k]`` belongs to corner k of
triangle t), in the order of ``Mesh.triangles``, which is also the order of
``NormalMesh.triangles``: the mesh and its normals stay exactly as they
are. Per corner rather than per vertex because a closed parametrisation
has a seam: the vertex at longitude 0 of a sphere is u = 0 for the
triangles east of it and u = 1 for those west of it. A vertex array would
have to be split there (what OBJ files and VTK do); corners need nothing.

Conventions (all sources)
-------------------------
* u and v run over [0, 1] across one copy of the texture; v = 0 is the
  bottom row of the image, v = 1 the top (the OpenGL convention;
  ``docs/VTK_TEXTURES.md`` measures that VTK's is the same).
* A triangle that straddles a seam gets continuous coordinates: the
  corners past the seam carry u + 1 (u up to 1 + 1/n), so interpolation
  runs the short way across and repeat addressing (``u mod 1``) folds it
  back onto the texture.
* Orientation: the tangents :math:`P_u = \partial P/\partial u` and
  :math:`P_v = \partial P/\partial v` satisfy
  :math:`(P_u \times P_v) \cdot N > 0` with N the outward normal, so a
  texture reads the right way round (not mirrored) from outside, and
  :math:`(P_u, P_v, N)` is the right-handed frame bump mapping needs
  (:func:`tangents`).

The built-ins' own parametrisations (``mesh.uv = "auto"``)
-----------------------------------------------------------
Derived from the builders in :mod:`viewer.scene.sources`, from the vertex
indices (so u, v are exact: j / n, not an ``atan2`` of rounded positions).
The builders' vertex layout is read here; ``tests/scene/test_uv.py`` maps
every corner back through the parametrisation to its vertex position, so
a change to a builder that this module misses fails a test.

* ``sphere``: :math:`u = \phi / 2\pi` (azimuth from +z towards +x),
  :math:`v = 1 - \theta / \pi` (latitude: 0 at the south pole, 1 at the
  north). A pole corner takes the u of the middle of its fan triangle.
* ``cylinder``, ``prism``: the side :math:`u = \phi / 2\pi`,
  :math:`v = (y + 1) / 2`; the caps map the disc into the unit square,
  :math:`u = (1 + x) / 2` and :math:`v = (1 \mp z) / 2` (top, bottom).
* ``cone``: the side as the cylinder's (the apex corner at the middle of
  its face), the base as the cylinder's bottom cap.
* ``torus``: u the azimuth around the ring, v the angle around the tube
  (from the outer equator towards +y), both divided by :math:`2\pi`.
* ``plane``: :math:`u = (x + 1) / 2`, :math:`v = (y + 1) / 2`.
* ``corrugated``: seen from above, :math:`u = (x + 1) / 2`,
  :math:`v = (1 - z) / 2`.
* ``cube``: each face the whole square, upright on the sides (v along +y)
  (the per-triangle :func:`planar` rule of its face's axis).
* ``teapot``: each of Newell's 32 Bezier patches carries the whole
  square: its parameters (u_p, v_p) become :math:`s = v_p`,
  :math:`t = 1 - u_p` (with :math:`s = 1 - v_p` on a patch whose
  :math:`S_u \times S_v` points into the pot), so t runs up the body and
  s around it.
* ``floor`` (a plane y = 0 facing up, once :mod:`viewer.scene.sources`
  has it), and any other built-in without a parametrisation of its own
  (``icosphere``, the example meshes): ``icosphere`` gets
  :func:`spherical`, ``floor`` :func:`planar` along y; the examples have
  none (:func:`corner_uv` returns None).

Projections (``mesh.uv = "spherical" | "cylindrical" | "planar"``)
-----------------------------------------------------------------
Computed in object space from the positions, about the centre of the
mesh's bounding box (the origin for every built-in), so they work on any
mesh, including files without texture coordinates:

* spherical: :math:`u = \operatorname{atan2}(x, z) / 2\pi \bmod 1`,
  :math:`v = 1/2 + \operatorname{atan2}(y, \sqrt{x^2 + z^2}) / \pi`;
* cylindrical: that u, :math:`v = (y - y_{min}) / (y_{max} - y_{min})`;
* planar: along the axis in which the bounding box is thinnest (ties: z,
  then y, then x), the two other coordinates scaled to [0, 1] over the box.

Seams as above; a corner on the axis (x = z = 0), where the azimuth is
undefined, takes the mean u of its triangle's other corners.

A file's coordinates
--------------------
``Mesh.file_corner_uv``: an OBJ's ``vt`` (:mod:`viewer.scene.objfile`)
and the VTK texture coordinates of any other file pyvista reads (a PLY's
``u, v``, ``s, t`` or ``texture_u, texture_v``; a VTP's tcoords), per
corner, unchanged by welding.

How it plugs in
---------------
The schema's ``mesh.uv`` (``shared-REALISM.md``) names one of
:data:`MAPPINGS`; ``corner_uv(mesh, source, resolution, mapping)`` is the
whole stage, cheap and cacheable on the same key as the normals stage.
The renderer interpolates these per-corner values with the G-buffer's
barycentrics exactly as it interpolates the corner normals (perspective
correct or not, ``render.perspective_correct``); a vertex made by the
clipper is a weighted sum of its triangle's corners, so its (u, v) is the
same weighted sum. :func:`tangents` gives the per-triangle :math:`P_u,
P_v` for bump mapping (:mod:`viewer.render.bumpfield`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .mesh import Mesh, face_normals
from .schema import SceneError
from .sources import (
    _bernstein,
    _clamp,
    _grid_triangles,
    _patch_points,
    _teapot_control,
    _teapot_flips,
    cone,
    corrugated,
    cube,
    cylinder,
    icosphere,
    plane,
    prism,
    sphere,
    torus,
)

#: The values of ``mesh.uv``.
MAPPINGS: tuple[str, ...] = ("auto", "spherical", "cylindrical", "planar", "none")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.flags.writeable = False
    return a


# ------------------------------------------------------------------ seams
def _unwrap(u: np.ndarray) -> np.ndarray:
    """(m, 3) u per corner, continuous across the seam u = 0/1 of a closed parametrisation.

    A triangle whose corners span more than half the period straddles the
    seam: its corners below ``max - 1/2`` move up by one period. NaN
    corners (poles) are ignored and stay NaN.
    """
    hi = np.nanmax(np.where(np.isnan(u), -np.inf, u), axis=1, keepdims=True)
    lo = np.nanmin(np.where(np.isnan(u), np.inf, u), axis=1, keepdims=True)
    straddles = (hi - lo) > 0.5
    return np.where(straddles & (u < hi - 0.5), u + 1.0, u)


def _fill_poles(u: np.ndarray) -> np.ndarray:
    """NaN corners (on the axis, azimuth undefined) take the mean u of the others."""
    pole = np.isnan(u)
    if not pole.any():
        return u
    known = np.where(pole, 0.0, u)
    count = np.maximum((~pole).sum(axis=1, keepdims=True), 1)
    mean = known.sum(axis=1, keepdims=True) / count
    return np.where(pole, mean, u)


def _azimuth_u(u_vertex: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3) corner u from a per-vertex azimuth u (NaN on the axis): unwrapped, poles filled."""
    return _fill_poles(_unwrap(u_vertex[triangles]))


# ------------------------------------------------------------ projections
def _centre(positions: np.ndarray) -> np.ndarray:
    return 0.5 * (positions.min(axis=0) + positions.max(axis=0))


def _azimuth(d: np.ndarray) -> np.ndarray:
    """u = atan2(x, z) / 2 pi mod 1 per vertex (from +z towards +x); NaN on the y axis."""
    u = np.mod(np.arctan2(d[:, 0], d[:, 2]) / (2.0 * math.pi), 1.0)
    return np.where(np.hypot(d[:, 0], d[:, 2]) == 0.0, np.nan, u)


def spherical(positions, triangles) -> np.ndarray:
    """(m, 3, 2) spherical projection about the bounding-box centre (module docstring)."""
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    d = p - _centre(p)
    v = 0.5 + np.arctan2(d[:, 1], np.hypot(d[:, 0], d[:, 2])) / math.pi
    return _frozen(np.stack([_azimuth_u(_azimuth(d), t), v[t]], axis=-1))


def cylindrical(positions, triangles) -> np.ndarray:
    """(m, 3, 2) cylindrical projection about the y axis through the box centre."""
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    d = p - _centre(p)
    lo, hi = p[:, 1].min(), p[:, 1].max()
    v = (p[:, 1] - lo) / (hi - lo) if hi > lo else np.zeros(len(p))
    return _frozen(np.stack([_azimuth_u(_azimuth(d), t), v[t]], axis=-1))


def _axis_uv(p: np.ndarray, axis: int, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """The two coordinates a plane facing ``sign`` * e_axis is drawn with, unscaled.

    Chosen so that (P_u x P_v) is along the facing direction and, on a
    vertical plane, v runs up (+y): facing +-y, u = x and v = -+z; facing
    +-z, u = +-x and v = y; facing +-x, u = -+z and v = y.
    """
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    if axis == 1:
        return x, -sign * z
    if axis == 2:
        return sign * x, y
    return -sign * z, y


def _to_unit(a: np.ndarray) -> np.ndarray:
    lo, hi = a.min(), a.max()
    return (a - lo) / (hi - lo) if hi > lo else np.zeros_like(a)


def planar(positions, triangles, axis: int | None = None) -> np.ndarray:
    """(m, 3, 2) planar projection along ``axis`` (0, 1, 2; None: the box's thinnest axis).

    The two remaining coordinates (see :func:`_axis_uv` for which and
    which way) are scaled to [0, 1] over the mesh's bounding box.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    if axis is None:
        extent = p.max(axis=0) - p.min(axis=0)
        axis = min((2, 1, 0), key=lambda a: extent[a])  # ties: z, then y, then x
    u, v = _axis_uv(p, axis, 1.0)
    return _frozen(np.stack([_to_unit(u)[t], _to_unit(v)[t]], axis=-1))


# -------------------------------------------------------------- built-ins
def _sphere(resolution: int) -> np.ndarray:
    ns = max(3, _clamp("sphere", resolution))
    nb = max(2, ns // 2)
    n_ring = (nb - 1) * ns
    idx = np.arange(n_ring)
    u = np.r_[(idx % ns) / ns, np.nan, np.nan]  # the poles, last: azimuth undefined
    v = np.r_[1.0 - (idx // ns + 1) / nb, 1.0, 0.0]
    t = sphere(resolution).triangles
    return np.stack([_azimuth_u(u, t), v[t]], axis=-1)


def _capped(mesh: Mesh, ns: int, top_offset: float) -> np.ndarray:
    """Cylinder and prism: rings 0..n-1 (bottom), n..2n-1 (top); 2n side triangles, n + n caps.

    The top ring sits ``top_offset`` of a segment round from the bottom one.
    """
    t = mesh.triangles
    j = np.arange(ns)
    u = np.r_[j / ns, (j + top_offset) / ns, np.nan, np.nan]
    v = np.r_[np.zeros(ns), np.ones(ns), 1.0, 0.0]
    side = np.stack([_azimuth_u(u, t[: 2 * ns]), v[t[: 2 * ns]]], axis=-1)
    caps = _disc(mesh.positions, t[2 * ns : 3 * ns], top=True)
    bottom = _disc(mesh.positions, t[3 * ns :], top=False)
    return np.concatenate([side, caps, bottom])


def _disc(p: np.ndarray, t: np.ndarray, top: bool) -> np.ndarray:
    """A unit disc cap in the unit square: u = (1 + x) / 2, v = (1 -+ z) / 2."""
    u, v = _axis_uv(p, 1, 1.0 if top else -1.0)
    return np.stack([0.5 + 0.5 * u[t], 0.5 + 0.5 * v[t]], axis=-1)


def _cylinder(resolution: int) -> np.ndarray:
    return _capped(cylinder(resolution), max(3, _clamp("cylinder", resolution)), 0.5)


def _prism(resolution: int) -> np.ndarray:
    ns = max(4, _clamp("prism", resolution))
    return _capped(prism(resolution), ns + ns % 2, 0.0)


def _cone(resolution: int) -> np.ndarray:
    ns = max(3, _clamp("cone", resolution))
    mesh = cone(resolution)
    t = mesh.triangles
    u = np.r_[np.arange(ns) / ns, np.nan, np.nan]  # apex and base centre: no azimuth
    v = np.r_[np.zeros(ns), 1.0, 0.0]
    side = np.stack([_azimuth_u(u, t[:ns]), v[t[:ns]]], axis=-1)
    return np.concatenate([side, _disc(mesh.positions, t[ns:], top=False)])


def _torus(resolution: int) -> np.ndarray:
    nu = max(3, _clamp("torus", resolution))
    nv = max(3, nu // 2)
    t = torus(resolution).triangles
    k = np.arange(nu * nv)
    u, v = (k // nv) / nu, (k % nv) / nv
    return np.stack([_unwrap(u[t]), _unwrap(v[t])], axis=-1)


def _plane(resolution: int) -> np.ndarray:
    n = _clamp("plane", resolution)
    t = plane(resolution).triangles
    k = np.arange((n + 1) ** 2)
    return np.stack([((k % (n + 1)) / n)[t], ((k // (n + 1)) / n)[t]], axis=-1)


def _corrugated(resolution: int) -> np.ndarray:
    ridges = _clamp("corrugated", resolution)
    rows = max(2, ridges // 2)
    t = corrugated(resolution).triangles
    k = np.arange((2 * ridges + 1) * (rows + 1))
    u, v = (k // (rows + 1)) / (2 * ridges), 1.0 - (k % (rows + 1)) / rows
    return np.stack([u[t], v[t]], axis=-1)


def box(positions, triangles) -> np.ndarray:
    """(m, 3, 2) each triangle projected along the axis its face normal is closest to.

    The two coordinates (:func:`_axis_uv`, with the face's sign, so no face
    is mirrored) are scaled to [0, 1] over the bounding box. The cube's own
    parametrisation: every face the whole square, the sides upright.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    n, _ = face_normals(p, t)
    axis = np.argmax(np.abs(n), axis=1)
    sign = np.where(n[np.arange(len(t)), axis] < 0.0, -1.0, 1.0)
    corners = p[t]  # (m, 3, 3)
    box_ends = np.stack([p.min(axis=0), p.max(axis=0)])
    out = np.zeros((len(t), 3, 2))
    for a in range(3):
        for s in (-1.0, 1.0):
            pick = (axis == a) & (sign == s)
            u, v = _axis_uv(corners[pick], a, s)
            u_ends, v_ends = _axis_uv(box_ends, a, s)  # linear: the box's range is its ends'
            for k, (w, ends) in enumerate(((u, u_ends), (v, v_ends))):
                if np.ptp(ends) > 0.0:
                    out[pick, :, k] = (w - ends.min()) / np.ptp(ends)
    return _frozen(out)


def _cube(resolution: int) -> np.ndarray:
    mesh = cube()
    return box(mesh.positions, mesh.triangles)


def teapot_patches(resolution: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where each corner of ``teapot(resolution)`` lies on Newell's patches.

    Repeats the builder's tessellation (:func:`viewer.scene.sources.teapot`):
    the (n+1) x (n+1) grid of each patch, flipped where the patch faces in,
    and the triangles that welding collapses at the poles dropped, so the
    rows match ``teapot(resolution).triangles`` one for one.

    Returns
    -------
    patch : (m, 3) int, the patch of each corner (0 .. 31)
    a, b : (m, 3) int, its grid position: patch parameters u_p = a / n, v_p = b / n
    """
    n = _clamp("teapot", resolution)
    control = _teapot_control()
    flips = _teapot_flips()
    k = np.arange(n + 1)
    basis = _bernstein(k / n, (n - k) / n)
    points = _patch_points(control, basis, basis).reshape(-1, 3)
    per_patch = (n + 1) ** 2
    grid = _grid_triangles(n + 1, n + 1, False, False)
    tri = grid[None] + per_patch * np.arange(len(control))[:, None, None]
    tri = np.where(flips[:, None, None], tri[:, :, ::-1], tri).reshape(-1, 3)
    size = float(np.abs(control).max())
    key = np.round(points / (1e-9 * size)).astype(np.int64)
    _, inverse = np.unique(key, axis=0, return_inverse=True)
    w = inverse.reshape(-1)[tri]
    keep = (w[:, 0] != w[:, 1]) & (w[:, 1] != w[:, 2]) & (w[:, 2] != w[:, 0])
    tri = tri[keep]
    local = tri % per_patch
    return tri // per_patch, local // (n + 1), local % (n + 1)


def _teapot(resolution: int) -> np.ndarray:
    n = _clamp("teapot", resolution)
    patch, a, b = teapot_patches(resolution)
    flipped = _teapot_flips()[patch]
    s = np.where(flipped, 1.0 - b / n, b / n)
    return np.stack([s, 1.0 - a / n], axis=-1)


def _icosphere(resolution: int) -> np.ndarray:
    mesh = icosphere(resolution)
    return spherical(mesh.positions, mesh.triangles)


def _floor_like(mesh: Mesh) -> np.ndarray:
    return planar(mesh.positions, mesh.triangles, axis=1)


_BUILTIN = {
    "sphere": _sphere,
    "icosphere": _icosphere,
    "cylinder": _cylinder,
    "prism": _prism,
    "cone": _cone,
    "torus": _torus,
    "cube": _cube,
    "plane": _plane,
    "corrugated": _corrugated,
    "teapot": _teapot,
}
#: Built-ins whose "auto" coordinates are a projection of whatever mesh the source gives.
_PROJECTED = {"floor": _floor_like}


@functools.lru_cache(maxsize=16)
def builtin_uv(source: str, resolution: int = 16) -> np.ndarray | None:
    """(m, 3, 2) the built-in's own parametrisation (module docstring), read-only; cached.

    None for a source without one (the example meshes, a file).
    """
    make = _BUILTIN.get(source)
    return None if make is None else _frozen(make(int(resolution)))


def corner_uv(mesh: Mesh, source: str, resolution: int = 16, mapping: str = "auto"):
    """The texture coordinates of ``mesh`` per corner: (m, 3, 2) float64, or None.

    Parameters
    ----------
    mesh : Mesh
        What ``load_mesh`` gave for ``source``.
    source, resolution : the ``mesh.source`` and ``mesh.resolution`` it was built from.
    mapping : one of :data:`MAPPINGS`
        "auto": the file's coordinates (``Mesh.file_corner_uv``) or the
        built-in's parametrisation; "spherical", "cylindrical", "planar":
        projections of the positions; "none": no coordinates.

    Returns
    -------
    (m, 3, 2) read-only float64, or None: "none", or "auto" for a mesh
    with neither (a file without texture coordinates, an example mesh);
    the caller then tells the user to pick a projection.

    Raises
    ------
    SceneError
        An unknown ``mapping``.
    """
    if mapping not in MAPPINGS:
        raise SceneError(f"mesh.uv = {mapping!r}: allowed: {', '.join(map(repr, MAPPINGS))}")
    if mapping == "none":
        return None
    if mapping == "spherical":
        return spherical(mesh.positions, mesh.triangles)
    if mapping == "cylindrical":
        return cylindrical(mesh.positions, mesh.triangles)
    if mapping == "planar":
        return planar(mesh.positions, mesh.triangles)
    if mesh.file_corner_uv is not None:
        return mesh.file_corner_uv
    if source in _PROJECTED:
        return _frozen(_PROJECTED[source](mesh))
    return builtin_uv(source, resolution)


def tangents(positions, triangles, uv) -> tuple[np.ndarray, np.ndarray]:
    r"""Per-triangle tangents :math:`P_u = \partial P / \partial u`, :math:`P_v`.

    On a triangle P is affine in (u, v): with edges :math:`e_1 = P_1 - P_0`,
    :math:`e_2 = P_2 - P_0` and their (u, v) steps :math:`(\Delta u_k,
    \Delta v_k)`,

    .. math:: [e_1\; e_2] = [P_u\; P_v]
              \begin{pmatrix} \Delta u_1 & \Delta u_2 \\ \Delta v_1 & \Delta v_2 \end{pmatrix}
              \;\Rightarrow\;
              P_u = \frac{\Delta v_2 e_1 - \Delta v_1 e_2}{d}, \quad
              P_v = \frac{\Delta u_1 e_2 - \Delta u_2 e_1}{d},

    :math:`d = \Delta u_1 \Delta v_2 - \Delta u_2 \Delta v_1`. Zero vectors
    where the triangle's (u, v) collapses (a pole's, or one a planar mapping
    sees edge-on): d = 0, or d below 1e-9 of the square of the longest (u, v)
    edge, where 1/d would make tangents of 1e16 that rounding alone decides
    (Blinn's perturbation is then n itself).

    Returns
    -------
    pu, pv : (m, 3) float64
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    uv = np.asarray(uv, dtype=np.float64)
    e1 = p[t[:, 1]] - p[t[:, 0]]
    e2 = p[t[:, 2]] - p[t[:, 0]]
    du1, dv1 = (uv[:, 1] - uv[:, 0]).T
    du2, dv2 = (uv[:, 2] - uv[:, 0]).T
    d = du1 * dv2 - du2 * dv1
    longest = np.maximum.reduce(
        [du1**2 + dv1**2, du2**2 + dv2**2, (du2 - du1) ** 2 + (dv2 - dv1) ** 2]
    )
    ok = np.abs(d) > 1e-9 * longest
    inv = np.where(ok, 1.0 / np.where(ok, d, 1.0), 0.0)[:, None]
    pu = (dv2[:, None] * e1 - dv1[:, None] * e2) * inv
    pv = (du1[:, None] * e2 - du2[:, None] * e1) * inv
    return pu, pv
