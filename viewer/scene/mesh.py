r"""Meshes and the normals stage: face normals, vertex normals, crease splitting.

numpy only (no VTK, no Qt). Everything is vectorised: per-corner work is
summed per vertex with ``np.bincount`` and edges are matched by sorting, so
crease splitting stays quick on meshes of hundreds of thousands of triangles.

Face normal of triangle :math:`(p_0, p_1, p_2)`, counter-clockwise = front:

.. math:: c = (p_1 - p_0) \times (p_2 - p_0), \qquad
          n_f = c / \lVert c \rVert, \qquad A_f = \lVert c \rVert / 2

(zero, never NaN, when :math:`c = 0`). Vertex normal, summed over the faces
:math:`f` around the vertex:

.. math:: n_v = \frac{\sum_f w_f\, n_f}{\lVert \sum_f w_f\, n_f \rVert}

with :math:`w_f = 1` ("uniform", VTK's ``vtkPolyDataNormals``),
:math:`w_f = 2 A_f` ("area": the sum of unnormalised face normals) or
:math:`w_f = \theta_f`, the corner angle of face f at the vertex ("angle").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .schema import NormalsMode, NormalWeighting, SceneError

# |c| below this is a zero-area triangle: dividing by it could overflow
_TINY = 1e-300
# a vertex normal whose sum cancels to this fraction of its total weight is undefined
_CANCEL = 1e-12
# two face normals with cos >= cos(crease) - this are "within the crease angle":
# coplanar faces stay joined at crease 0 despite rounding in their cross products
_COS_SLACK = 1e-12
# analytic corner normals closer than this (per component) are welded into one vertex
_WELD = 2.0**-30


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _as_array(name: str, value, dtype, shape: tuple) -> np.ndarray:
    """A C-contiguous read-only copy of ``value``, checked against ``shape`` (-1 = any)."""
    a = np.array(value, dtype=dtype, order="C", copy=True)
    if a.size == 0 and len(shape) > 1:
        a = a.reshape((0, *shape[1:]))
    if a.ndim != len(shape) or any(s not in (-1, d) for s, d in zip(shape, a.shape, strict=True)):
        want = "(" + ", ".join("*" if s == -1 else str(s) for s in shape) + ")"
        raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    return _frozen(a)


@dataclass(frozen=True, eq=False, repr=False)
class Mesh:
    """A triangle mesh in object space, as loaded or generated.

    Attributes
    ----------
    positions : (n, 3) float64
        Vertex positions, read-only.
    triangles : (m, 3) int32
        Vertex indices, read-only. Counter-clockwise (seen from outside) is
        the front face wherever the surface is closed and orientable.
    file_normals : (n, 3) float64 or None
        Per-vertex normals stored in the file, if any.
    file_corner_normals : (m, 3, 3) float64 or None
        Normals stored in the file per triangle corner, where one vertex
        carries several (an OBJ's ``vn``, or copies of a position that
        welding merged; see :mod:`viewer.scene.weld`). At most one of the
        two ``file_*`` attributes is set.
    file_corner_uv : (m, 3, 2) float64 or None
        Texture coordinates stored in the file, per triangle corner (an
        OBJ's ``vt``, the VTK tcoords of a PLY, VTP or VTK file), so a UV
        seam needs no vertex of its own. None when the file has none (and
        for the built-ins, whose parametrisation is :mod:`viewer.scene.uv`).
    corner_normals : (m, 3, 3) float64 or None
        The exact normal of the ideal surface at each corner of each
        triangle, for built-in parametric surfaces; corners of one vertex
        may differ (a cylinder rim: cap and side).
    name : str
        What to call the mesh in messages.
    closed : bool
        A solid seen from outside: watertight and consistently oriented
        (every edge is used by exactly two triangles, once in each
        direction) with its triangles facing outward (:func:`is_solid`).
        The renderer then skips the faces turned away from an eye outside
        it, which lie behind the front ones.
    """

    positions: np.ndarray
    triangles: np.ndarray
    file_normals: np.ndarray | None = None
    corner_normals: np.ndarray | None = None
    name: str = ""
    closed: bool = False
    file_corner_normals: np.ndarray | None = None
    file_corner_uv: np.ndarray | None = None

    def __post_init__(self) -> None:
        p = _as_array("positions", self.positions, np.float64, (-1, 3))
        t = _as_array("triangles", self.triangles, np.int32, (-1, 3))
        if t.size and (t.min() < 0 or t.max() >= len(p)):
            raise ValueError(f"triangles: indices must be in [0, {len(p)})")
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "triangles", t)
        if self.file_normals is not None:
            fn = _as_array("file_normals", self.file_normals, np.float64, (len(p), 3))
            object.__setattr__(self, "file_normals", fn)
        if self.corner_normals is not None:
            cn = _as_array("corner_normals", self.corner_normals, np.float64, (len(t), 3, 3))
            object.__setattr__(self, "corner_normals", cn)
        if self.file_corner_normals is not None:
            if self.file_normals is not None:
                raise ValueError("file_normals and file_corner_normals: give one or neither")
            fc = _as_array("file_corner_normals", self.file_corner_normals, np.float64,
                           (len(t), 3, 3))  # fmt: skip
            object.__setattr__(self, "file_corner_normals", fc)
        if self.file_corner_uv is not None:
            uv = _as_array("file_corner_uv", self.file_corner_uv, np.float64, (len(t), 3, 2))
            object.__setattr__(self, "file_corner_uv", uv)
        object.__setattr__(self, "closed", bool(self.closed))

    @property
    def n_vertices(self) -> int:
        return len(self.positions)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    @property
    def has_file_normals(self) -> bool:
        """The file stored normals (per vertex or per corner): ``mesh.normals = "file"`` works."""
        return self.file_normals is not None or self.file_corner_normals is not None

    def __repr__(self) -> str:
        extra = "".join(
            [
                ", file normals" if self.has_file_normals else "",
                ", analytic normals" if self.corner_normals is not None else "",
                ", closed" if self.closed else "",
            ]
        )
        return (
            f"Mesh({self.name!r}, {self.n_vertices} vertices, {self.n_triangles} triangles{extra})"
        )


@dataclass(frozen=True, eq=False, repr=False)
class NormalMesh:
    """The output of the normals stage: what the renderer and the VTK reference draw.

    Attributes
    ----------
    positions : (k, 3) float64
        Object space; a vertex of the :class:`Mesh` is duplicated once per
        group of faces that gets its own normal (crease splitting).
    triangles : (m, 3) int32
        Indices into ``positions``, in the same order as ``Mesh.triangles``.
    normals : (k, 3) float64
        Unit vertex normals; the zero vector where undefined (never NaN).
    source_vertex : (k,) int32
        The :class:`Mesh` vertex each vertex was copied from.
    """

    positions: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray
    source_vertex: np.ndarray

    def __post_init__(self) -> None:
        p = _as_array("positions", self.positions, np.float64, (-1, 3))
        object.__setattr__(self, "positions", p)
        object.__setattr__(
            self, "triangles", _as_array("triangles", self.triangles, np.int32, (-1, 3))
        )
        object.__setattr__(
            self, "normals", _as_array("normals", self.normals, np.float64, (len(p), 3))
        )
        sv = _as_array("source_vertex", self.source_vertex, np.int32, (len(p),))
        object.__setattr__(self, "source_vertex", sv)

    @cached_property
    def face_normals(self) -> np.ndarray:
        """(m, 3) unit face normals of the triangles (zero for zero-area ones)."""
        return _frozen(face_normals(self.positions, self.triangles)[0])

    def __repr__(self) -> str:
        return f"NormalMesh({len(self.positions)} vertices, {len(self.triangles)} triangles)"


# ------------------------------------------------------------------ normals
def _normalize_rows(v: np.ndarray, weight: np.ndarray | None = None) -> np.ndarray:
    """Rows of ``v`` scaled to unit length; zero rows where the length is (about) zero.

    With ``weight`` (the total weight summed into each row), a row that
    cancelled to a tiny fraction of it (opposite faces) is undefined too.
    """
    length = np.sqrt(np.einsum("ij,ij->i", v, v))
    ok = np.isfinite(length) & (length > _TINY)
    if weight is not None:
        ok &= length > _CANCEL * weight
    out = np.zeros_like(v)
    out[ok] = v[ok] / length[ok, None]
    return out


def face_normals(positions, triangles) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals and areas.

    Parameters
    ----------
    positions : (n, 3) array
    triangles : (m, 3) int array, counter-clockwise = front

    Returns
    -------
    normals : (m, 3) float64
        :math:`(p_1 - p_0) \\times (p_2 - p_0)` normalised; zero for
        zero-area (or non-finite) triangles, never NaN.
    areas : (m,) float64
        Triangle areas, 0 where the normal is zero.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    p0 = p[t[:, 0]]
    c = np.cross(p[t[:, 1]] - p0, p[t[:, 2]] - p0)  # (m, 3), |c| = 2 * area
    length = np.sqrt(np.einsum("ij,ij->i", c, c))
    ok = np.isfinite(length) & (length > _TINY)
    n = np.zeros_like(c)
    n[ok] = c[ok] / length[ok, None]
    return n, np.where(ok, 0.5 * length, 0.0)


def _corner_angles(p: np.ndarray, t: np.ndarray, areas: np.ndarray) -> np.ndarray:
    """(m, 3) interior angle of each triangle at each of its corners, radians."""
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    ab, ac, bc = b - a, c - a, c - b
    dots = np.stack(
        [
            np.einsum("ij,ij->i", ab, ac),
            -np.einsum("ij,ij->i", ab, bc),
            np.einsum("ij,ij->i", ac, bc),
        ],
        axis=1,
    )
    # atan2(|u x v|, u.v) is accurate at all angles, unlike acos of the cosine;
    # |u x v| is the same 2 * area for all three corners
    return np.arctan2(2.0 * areas[:, None], dots)


def _corner_weights(p, t, normals, areas, weighting) -> np.ndarray:
    """(m, 3) weight of each face at each of its corners; 0 for zero-area faces."""
    ok = areas > 0.0
    if weighting is NormalWeighting.UNIFORM:
        w = ok.astype(np.float64)
    elif weighting is NormalWeighting.AREA:
        w = 2.0 * areas  # the length of the unnormalised normal (p1 - p0) x (p2 - p0)
    else:
        w = None
    if w is not None:
        return np.repeat(w[:, None], 3, axis=1)
    return np.where(ok[:, None], _corner_angles(p, t, areas), 0.0)


def _accumulate(index: np.ndarray, normals: np.ndarray, weights: np.ndarray, k: int) -> np.ndarray:
    """Unit sums of ``w * n`` per target vertex; ``index``, ``weights``: per corner (m, 3)."""
    idx = index.ravel()
    w = weights.ravel()
    total = np.bincount(idx, weights=w, minlength=k)
    s = np.empty((k, 3))
    for axis in range(3):
        s[:, axis] = np.bincount(
            idx, weights=(weights * normals[:, axis, None]).ravel(), minlength=k
        )
    return _normalize_rows(s, total)


def vertex_normals(positions, triangles, weighting="uniform") -> np.ndarray:
    """(n, 3) unit vertex normals, one per vertex, no splitting.

    The normalised weighted sum of the face normals around each vertex
    (module docstring); zero for a vertex that no non-degenerate face uses.
    """
    weighting = NormalWeighting.parse("mesh.normal_weighting", weighting)
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    fn, areas = face_normals(p, t)
    return _accumulate(t, fn, _corner_weights(p, t, fn, areas, weighting), len(p))


# ------------------------------------------------------------ crease split
def _components(n_nodes: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected components of an undirected graph: (n_nodes,) one root node per component.

    Vectorised union-find: hook the larger of two roots under the smaller
    for every edge whose ends still disagree, then flatten the forest by
    pointer jumping, only over the nodes that are still not pointing at a
    root; repeat. Roots only ever decrease, so no cycle can form; the root
    of a component is its smallest node.
    """
    parent = np.arange(n_nodes)
    while a.size:
        ra, rb = parent[a], parent[b]
        differ = ra != rb
        a, b, ra, rb = a[differ], b[differ], ra[differ], rb[differ]
        if not a.size:
            break
        hooked = np.maximum(ra, rb)
        parent[hooked] = np.minimum(ra, rb)
        # only nodes below a hooked root can now point at a non-root
        active = np.flatnonzero(parent != np.arange(n_nodes))
        while active.size:
            up = parent[active]
            grand = parent[up]
            moved = grand != up
            active, grand = active[moved], grand[moved]
            parent[active] = grand
    return parent


def _assemble(vertex: np.ndarray, group: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """New vertex ids for corners that share a group.

    Parameters
    ----------
    vertex : (c,) int, the mesh vertex of each corner (c = 3m)
    group : (c,) int64, the group of each corner: the index of one of its
        corners (all at the same vertex), or ``c + v`` for a group of
        vertex v that has no usable corner
    n : number of mesh vertices; a vertex no corner uses is kept once

    Returns
    -------
    corner_ids : (c,) int32, the new vertex of each corner
    source_vertex : (k,) int32, sorted: the copies of vertex 0 first, ...
        so a mesh that splits nowhere comes back in its own order
    """
    c = vertex.size
    used = np.zeros(c + n, dtype=bool)
    used[group] = True
    unused_vertex = np.ones(n, dtype=bool)
    unused_vertex[vertex] = False
    used[c + np.flatnonzero(unused_vertex)] = True
    labels = np.flatnonzero(used)  # (k,) one per new vertex
    owner = np.where(labels < c, vertex[np.minimum(labels, c - 1)] if c else 0, labels - c)
    order = np.argsort(owner, kind="stable")  # k elements, not 3m: the cheap sort
    new_id = np.empty(c + n, dtype=np.int32)
    new_id[labels[order]] = np.arange(len(labels), dtype=np.int32)
    return new_id[group], owner[order].astype(np.int32)


def _crease_groups(
    t: np.ndarray, n: int, fn: np.ndarray, ok: np.ndarray, cos_crease: float
) -> np.ndarray:
    """(3m,) group label per corner: corners of a vertex joined across smooth edges.

    Two faces that share an edge join their corners at both ends of it when
    the edge is manifold (exactly two faces use it), consistently oriented
    (they traverse it in opposite directions) and smooth (their normals meet
    at no more than the crease angle). Sharp, boundary, non-manifold and
    inconsistently wound edges cut the fan around a vertex: each piece
    becomes a vertex of its own, as in VTK's vtkPolyDataNormals.
    """
    m = len(t)
    tri = np.flatnonzero(ok)  # zero-area faces join nothing
    start = t[tri].ravel().astype(np.int64)  # half-edge i of a face: corner i -> corner i+1
    end = t[tri][:, [1, 2, 0]].ravel().astype(np.int64)
    c_start = (3 * tri[:, None] + np.arange(3)).ravel()
    c_end = (3 * tri[:, None] + np.array([1, 2, 0])).ravel()

    key = np.minimum(start, end) * n + np.maximum(start, end)
    order = np.argsort(key, kind="stable")
    key = key[order]
    first = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    count = np.diff(np.r_[first, key.size])
    pair = first[count == 2]
    h1, h2 = order[pair], order[pair + 1]
    f1, f2 = c_start[h1] // 3, c_start[h2] // 3
    consistent = start[h1] == end[h2]
    smooth = np.einsum("ij,ij->i", fn[f1], fn[f2]) >= cos_crease - _COS_SLACK
    join = consistent & smooth
    h1, h2 = h1[join], h2[join]
    # the corner at the start of h1 is the corner at the end of h2, and vice versa
    a = np.concatenate([c_start[h1], c_end[h1]])
    b = np.concatenate([c_end[h2], c_start[h2]])
    group = _components(3 * m, a, b)

    # a zero-area face has no say: its corners join some group of their vertex
    # (the lowest), or one shared group if no usable face touches the vertex
    bad = np.repeat(~ok, 3)
    if bad.any():
        v = t.ravel()
        lowest = 3 * m + np.arange(n, dtype=np.int64)
        np.minimum.at(lowest, v[~bad], group[~bad])
        group[bad] = lowest[v[bad]]
    return group


def _parse_crease(crease_angle) -> float:
    if isinstance(crease_angle, bool) or not isinstance(crease_angle, int | float | np.number):
        raise SceneError(f"mesh.crease_angle = {crease_angle!r}: must be a number")
    x = float(crease_angle)
    if not 0.0 <= x <= 180.0:  # also rejects NaN
        raise SceneError(f"mesh.crease_angle = {crease_angle!r}: must be in [0, 180] degrees")
    return x


def build_normals(
    mesh: Mesh, crease_angle=180.0, weighting="uniform", mode="computed"
) -> NormalMesh:
    """The normals stage: vertex normals, split where the mode or the creases say.

    Parameters
    ----------
    mesh : Mesh
    crease_angle : float, degrees in [0, 180]
        ``mode="computed"`` only. An edge whose two faces' normals meet at
        a larger angle is sharp; the faces around a vertex are cut into
        groups at sharp (and boundary, non-manifold, inconsistently wound)
        edges and each group gets its own copy of the vertex, with the
        weighted average over that group only. 180 = no splitting at all:
        positions and triangles are the mesh's own (k == n).
    weighting : "uniform" | "area" | "angle"
        ``mode="computed"`` only; see the module docstring.
    mode : "computed" | "file" | "analytic"
        "file": ``mesh.file_normals``, normalised, no splitting; or
        ``mesh.file_corner_normals``, split as for "analytic".
        "analytic": ``mesh.corner_normals``; the corners of one vertex with
        the same normal share one vertex, different normals split it
        (cylinder rim: cap and side; cone apex: one per side face).

    Raises
    ------
    SceneError
        Bad arguments, or a mode whose normals the mesh does not have.
    """
    mode = NormalsMode.parse("mesh.normals", mode)
    weighting = NormalWeighting.parse("mesh.normal_weighting", weighting)
    crease = _parse_crease(crease_angle)
    p, t, n = mesh.positions, mesh.triangles, mesh.n_vertices
    if mode is NormalsMode.FILE:
        return _file_normals(mesh)
    if mode is NormalsMode.ANALYTIC:
        return _analytic_normals(mesh)

    fn, areas = face_normals(p, t)
    w = _corner_weights(p, t, fn, areas, weighting)
    if crease >= 180.0:
        normals = _accumulate(t, fn, w, n)
        return NormalMesh(p, t, normals, np.arange(n, dtype=np.int32))
    group = _crease_groups(t, n, fn, areas > 0.0, math.cos(math.radians(crease)))
    corner_ids, source = _assemble(t.ravel(), group, n)
    tri = corner_ids.reshape(t.shape)
    normals = _accumulate(tri, fn, w, len(source))
    return NormalMesh(p[source], tri, normals, source)


def _file_normals(mesh: Mesh) -> NormalMesh:
    if not mesh.has_file_normals:
        raise SceneError(
            f"mesh.normals = 'file': {mesh.name or 'the mesh'} has no normals stored in the "
            "file; allowed: 'computed'"
            + (", 'analytic'" if mesh.corner_normals is not None else "")
        )
    if mesh.file_corner_normals is not None:
        return _split_by_corner_normals(mesh, mesh.file_corner_normals)
    stored = mesh.file_normals
    assert stored is not None  # has_file_normals, and not per corner
    fn = np.where(np.isfinite(stored), stored, 0.0)
    n = mesh.n_vertices
    return NormalMesh(mesh.positions, mesh.triangles, _normalize_rows(fn), np.arange(n))


def _analytic_normals(mesh: Mesh) -> NormalMesh:
    if mesh.corner_normals is None:
        raise SceneError(
            f"mesh.normals = 'analytic': {mesh.name or 'the mesh'} has no analytic normals "
            "(only built-in parametric surfaces do); allowed: 'computed'"
            + (", 'file'" if mesh.has_file_normals else "")
        )
    return _split_by_corner_normals(mesh, mesh.corner_normals)


def _split_by_corner_normals(mesh: Mesh, corner_normals: np.ndarray) -> NormalMesh:
    """One vertex per (mesh vertex, distinct corner normal): given normals, split where they differ.

    Non-finite normals count as zero (undefined), never NaN.
    """
    t = mesh.triangles
    cn = np.where(np.isfinite(corner_normals), corner_normals, 0.0)
    cn = _normalize_rows(cn.reshape(-1, 3))  # (3m, 3)
    v = t.ravel()
    # corners weld when vertex and (quantised) normal agree: sort on both
    q = np.round(cn / _WELD).astype(np.int64)
    order = np.lexsort((q[:, 2], q[:, 1], q[:, 0], v))
    vs, qs = v[order], q[order]
    new = np.r_[True, (vs[1:] != vs[:-1]) | np.any(qs[1:] != qs[:-1], axis=1)]
    group = np.empty(v.size, dtype=np.int64)
    group[order] = order[np.flatnonzero(new)][np.cumsum(new) - 1]  # a corner of the group
    corner_ids, source = _assemble(v, group, mesh.n_vertices)
    normals = np.zeros((len(source), 3))
    normals[corner_ids] = cn  # every corner of a group carries (about) the same normal
    return NormalMesh(mesh.positions[source], corner_ids.reshape(t.shape), normals, source)


# ---------------------------------------------------------------- topology
def is_closed(triangles) -> bool:
    """Watertight and consistently oriented: every edge used twice, once each way.

    Triangles with a repeated index (zero area by construction) are ignored.
    """
    t = np.asarray(triangles, dtype=np.int64)
    t = t[(t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0])]
    if not t.size:
        return False
    n = int(t.max()) + 1
    start, end = t.ravel(), t[:, [1, 2, 0]].ravel()
    directed = np.sort(start * n + end)
    if np.any(directed[1:] == directed[:-1]):
        return False  # an edge used twice in the same direction
    reverse = np.sort(end * n + start)
    return bool(np.array_equal(directed, reverse))


def is_solid(positions, triangles) -> bool:
    """:func:`is_closed` and wound outward (a positive :func:`signed_volume`).

    A file wound inward is closed too, but its "front" faces are the far
    ones: taking it for a solid would skip the faces the eye sees.
    """
    return is_closed(triangles) and signed_volume(positions, triangles) > 0.0


def signed_volume(positions, triangles) -> float:
    """Volume enclosed by a closed mesh, positive when its triangles face outward."""
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)
