"""Welding: one vertex per position, so a seam in the file does not crease the surface.

Mesh files often store one surface point several times: once per texture
coordinate or normal it carries (an OBJ read by VTK, a PLY or glTF
exported with UVs), or once per face (files written triangle by
triangle). To the normals stage those copies are different vertices, so
the faces around them never share a vertex normal and the seam shades as
a crease, whatever ``mesh.crease_angle`` says. Welding merges the vertices
at *exactly* the same coordinates (copies of one position are bit-identical;
-0.0 counts as 0.0): the topology is then the surface's own, and only the
crease angle decides where normals split.

The file's own normals survive welding per triangle *corner*: when the
merged copies of a position carried different normals (a hard edge the
file meant), they come back as ``corner_normals``, which the "file"
normals mode honours corner by corner.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Welded:
    """The outcome of :func:`weld`.

    Attributes
    ----------
    positions : (k, 3) float64
        One row per distinct position, in the order of first appearance.
    triangles : (m, 3) int64
        The triangles, re-indexed (same order, same winding).
    vertex : (n,) int64
        The welded vertex each input vertex became.
    normals : (k, 3) float64 or None
        Per-vertex normals, when there were some and every group of merged
        copies agreed on theirs.
    corner_normals : (m, 3, 3) float64 or None
        Per-corner normals otherwise (when there were any).
    """

    positions: np.ndarray
    triangles: np.ndarray
    vertex: np.ndarray
    normals: np.ndarray | None
    corner_normals: np.ndarray | None

    @property
    def merged(self) -> int:
        """How many input vertices disappeared into another."""
        return len(self.vertex) - len(self.positions)


def weld(positions, triangles, normals=None, corner_normals=None) -> Welded:
    """Merge the vertices with identical coordinates (see the module docstring).

    Parameters
    ----------
    positions : (n, 3) float array
    triangles : (m, 3) int array of indices into ``positions``
    normals : (n, 3) float array, optional: per-vertex normals from the file
    corner_normals : (m, 3, 3) float array, optional: per-corner normals
        from the file (kept as they are; give one or neither)

    Returns
    -------
    Welded
        Nothing is copied or reordered when no two vertices coincide.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    group, first = _groups(p)
    if len(first) == len(p):
        return Welded(p, t, np.arange(len(p)), normals, corner_normals)
    # keep the file's order: welded vertex j is the j-th distinct position to appear
    order = np.argsort(first)
    rank = np.empty(len(first), dtype=np.int64)
    rank[order] = np.arange(len(first))
    vertex = rank[group]
    keep = first[order]
    welded_t = vertex[t]
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        if np.array_equal(n[keep][vertex], n, equal_nan=True):
            return Welded(p[keep], welded_t, vertex, n[keep], None)
        corner_normals = n[t]
    return Welded(p[keep], welded_t, vertex, None, corner_normals)


def _groups(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows with identical bits: (group of each row (n,), first row of each group (g,)).

    Sorting one 64-bit hash of each row is five times faster than sorting
    the rows themselves; the rows of each hash group are then compared
    exactly, and only a (never seen) hash collision falls back to sorting rows.
    """
    bits = np.ascontiguousarray(p + 0.0).view(np.int64)  # + 0.0 turns -0.0 into 0.0
    if not len(bits):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    with np.errstate(over="ignore"):
        key = bits[:, 0] * _MIX[0] + bits[:, 1] * _MIX[1] + bits[:, 2] * _MIX[2]
    order = np.argsort(key, kind="stable")  # stable: a group's first row comes first
    sorted_key = key[order]
    new = np.r_[True, sorted_key[1:] != sorted_key[:-1]]
    rows = bits[order]
    differ = np.any(rows[1:] != rows[:-1], axis=1)
    if np.any(differ & ~new[1:]):  # equal hashes, different rows: sort the rows themselves
        order = np.lexsort(bits.T[::-1])
        rows = bits[order]
        new = np.r_[True, np.any(rows[1:] != rows[:-1], axis=1)]
    group = np.empty(len(p), dtype=np.int64)
    group[order] = np.cumsum(new) - 1
    return group, order[np.flatnonzero(new)]


# odd 64-bit multipliers (from the golden ratio and two large primes) mixing x, y, z
_MIX = np.array([-7046029254386353131, 0x9E3779B97F4A7C15 - 2**64, 0x100000001B3], np.int64)
