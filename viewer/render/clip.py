"""Homogeneous clipping before the perspective divide.

A triangle is tested against the planes of the view volume in clip space
(x, y, z, w), where a plane is "inside" when its distance d >= 0:

    near  z + w >= 0        far   w - z >= 0
    guard g w - x >= 0, g w + x >= 0, g w - y >= 0, g w + y >= 0

Triangles entirely outside any *frustum* plane (|x| <= w, |y| <= w, near,
far) are culled: they never reach the rasterizer. Triangles that cross the
near or far plane, or the much wider guard band (which only keeps the
rasterizer's fixed-point coordinates in range), are clipped with
Sutherland-Hodgman. Every new vertex is stored as barycentric weights over
its *original* triangle's three vertices: clip space is a linear image of
view space, so the same weights give its view-space position, and its
normal is the weighted normal, renormalised unless ``render.renormalize``
is off (the raster stage does it). The lecture's "recalculate
after clipping": attributes are recomputed from the weights, never copied
from a neighbour, and Gouraud lights the new vertex itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .jit import parallel
from .memo import readonly_view

# Screen coordinates stay within +-GUARD_PIXELS so 8-bit sub-pixel edge
# functions fit in int64 with room to spare: (2^21 * 256)^2 = 2^58.
GUARD_PIXELS = float(2**20)


@dataclass(frozen=True)
class Clipped:
    """The triangle list after culling and clipping."""

    triangles: np.ndarray  # (t, 3) int32 into the extended vertex list (original + new)
    source: np.ndarray  # (t,) int32 original triangle of each output triangle
    new_source: np.ndarray  # (v,) int32 original triangle of each new vertex
    new_weights: np.ndarray  # (v, 3) float64 weights over that triangle's vertices
    new_clip: np.ndarray  # (v, 4) float64 clip coordinates of the new vertices, as clipped
    front: np.ndarray  # (t,) bool: the output triangle's original faces the viewer
    n_kept: int  # original triangles the facing test let through
    n_culled_frustum: int
    n_clipped: int  # original triangles that were split by a plane


def guard_factor(width: int, height: int) -> float:
    """NDC half-extent of the guard band, so that |screen| < GUARD_PIXELS."""
    return GUARD_PIXELS / max(width, height)


@nb.njit(cache=True)
def _plane_distance(p: int, x: float, y: float, z: float, w: float, g: float) -> float:
    """Textbook: :func:`viewer.render.textbook.clip_polygon`. Differs for speed: besides the near
    and far planes (``NEAR``, ``FAR``), four guard-band planes keep the fixed-point edge
    functions in int64; the textbook refuses such corners instead (``viewport``).
    """
    if p == 0:
        return z + w  # near
    if p == 1:
        return w - z  # far
    if p == 2:
        return g * w - x
    if p == 3:
        return g * w + x
    if p == 4:
        return g * w - y
    return g * w + y


@nb.njit(cache=True, inline="always")
def outcode(x, y, z, w, g):
    """Which planes the clip-space point (x, y, z, w) is outside: bits 0-5 for culling
    (x <= w, -x <= w, y <= w, -y <= w, near, far; NaN counts as outside), bits 8-13 for
    clipping (the near, far and guard planes of ``_plane_distance``, strictly outside).
    The vertex stage computes it for every vertex (``ViewGeometry.codes``).

    Textbook: :func:`viewer.render.textbook.clip_triangle`. Differs for speed: Cohen-Sutherland
    codes, computed once per vertex, let a triangle wholly inside skip clipping and one wholly
    outside a frustum plane be culled; the textbook clips every triangle.
    """
    code = 0
    for p in range(6):
        if p == 0:
            d = w - x
        elif p == 1:
            d = w + x
        elif p == 2:
            d = w - y
        elif p == 3:
            d = w + y
        elif p == 4:
            d = z + w
        else:
            d = w - z
        if not (d >= 0.0):
            code |= 1 << p
        if _plane_distance(p, x, y, z, w, g) < 0.0:
            code |= 1 << (8 + p)
    return code


@parallel()
def outcodes(clip, g):
    """(k,) int32 ``outcode`` of each row of clip coordinates (k, 4).

    Textbook: :func:`viewer.render.textbook.clip_triangle`. Differs for speed: the outcodes of
    all vertices in one parallel call (see ``outcode``).
    """
    k = clip.shape[0]
    out = np.empty(k, np.int32)
    for i in nb.prange(k):
        out[i] = outcode(clip[i, 0], clip[i, 1], clip[i, 2], clip[i, 3], g)
    return out


@parallel()
def _sort(codes, triangles, front, facing):
    """Cull by facing and frustum, and sort the rest into inside and to-be-clipped.

    ``facing``: 1 keeps the triangles that face the viewer, -1 those that face
    away, 0 all. A kept triangle is culled when its three vertices are outside
    one frustum plane (the AND of their Cohen-Sutherland outcodes) and must be
    clipped when any is outside a clipping plane (the OR); the others are
    inside. Returns the inside triangles' ids, corners and facing, the ids to
    clip, and how many were kept and then culled. Classified in parallel,
    placed in order in one serial pass (placing in parallel runs measured
    slower at 20k triangles).

    Textbook: :func:`viewer.render.textbook.assemble`. Differs for speed: facing culling and the
    outcode test in parallel; only the triangles that cross a plane go on to Sutherland-Hodgman,
    and the rest keep their corners without copies.
    """
    m = triangles.shape[0]
    cls = np.empty(m, np.int8)  # 0: dropped, 1: inside, 2: to clip, 3: kept then culled
    for t in nb.prange(m):
        c = 0
        if facing == 0 or front[t] == (facing > 0):
            a, b, d = codes[triangles[t, 0]], codes[triangles[t, 1]], codes[triangles[t, 2]]
            c = 3 if a & b & d & 0x3F else (2 if (a | b | d) >> 8 else 1)
        cls[t] = c
    n_in = n_todo = n_kept = 0
    for t in range(m):
        c = cls[t]
        n_in += c == 1
        n_todo += c == 2
        n_kept += c != 0
    inside = np.empty(n_in, np.int32)
    inside_tris = np.empty((n_in, 3), np.int32)
    inside_front = np.empty(n_in, np.bool_)
    todo = np.empty(n_todo, np.int64)
    i = k = 0
    for t in range(m):
        if cls[t] == 1:
            inside[i] = t
            inside_tris[i, 0] = triangles[t, 0]
            inside_tris[i, 1] = triangles[t, 1]
            inside_tris[i, 2] = triangles[t, 2]
            inside_front[i] = front[t]
            i += 1
        elif cls[t] == 2:
            todo[k] = t
            k += 1
    return inside, inside_tris, inside_front, todo, n_kept, n_kept - n_in - n_todo


@nb.njit(cache=True)
def _clip_polygons(clip, triangles, todo, g, n_vertices):
    """Sutherland-Hodgman on each triangle in ``todo``; fan-triangulate what is left.

    Textbook: :func:`viewer.render.textbook.clip_triangle`. Differs for speed:
    Sutherland-Hodgman in fixed-size scratch arrays, not Python lists; each new vertex is stored
    once, as weights, and its attributes are recalculated (``recalculate``) by ``extend`` in one
    numpy call.
    """
    n = todo.shape[0]
    max_poly = 9  # a triangle clipped by 6 planes has at most 3 + 6 corners
    out_tris = np.empty((n * (max_poly - 2), 3), np.int32)
    out_src = np.empty(n * (max_poly - 2), np.int32)
    new_src = np.empty(n * max_poly, np.int32)
    new_w = np.empty((n * max_poly, 3), np.float64)
    new_c = np.empty((n * max_poly, 4), np.float64)
    nt = 0
    nv = 0
    poly_w = np.empty((max_poly + 1, 3))
    next_w = np.empty((max_poly + 1, 3))
    poly_c = np.empty((max_poly + 1, 4))
    next_c = np.empty((max_poly + 1, 4))
    poly_id = np.empty(max_poly + 1, np.int64)  # original vertex id, or -1 for a new one
    next_id = np.empty(max_poly + 1, np.int64)
    for k in range(n):
        t = todo[k]
        cnt = 3
        for c in range(3):
            v = triangles[t, c]
            poly_w[c, :] = 0.0
            poly_w[c, c] = 1.0
            poly_c[c, :] = clip[v, :]
            poly_id[c] = v
        for p in range(6):
            if cnt == 0:
                break
            m = 0
            for i in range(cnt):
                j = (i + 1) % cnt
                ci, cj = poly_c[i], poly_c[j]
                di = _plane_distance(p, ci[0], ci[1], ci[2], ci[3], g)
                dj = _plane_distance(p, cj[0], cj[1], cj[2], cj[3], g)
                if di >= 0.0:
                    next_c[m, :] = ci
                    next_w[m, :] = poly_w[i]
                    next_id[m] = poly_id[i]
                    m += 1
                if (di >= 0.0) != (dj >= 0.0):
                    # The crossing point, always interpolated from the inside end: the
                    # neighbour sharing this edge walks it the other way and must get
                    # the very same point, or a crack opens along the clipped edge.
                    if di >= 0.0:
                        s = di / (di - dj)
                        next_c[m, :] = ci + s * (cj - ci)
                        next_w[m, :] = poly_w[i] + s * (poly_w[j] - poly_w[i])
                    else:
                        s = dj / (dj - di)
                        next_c[m, :] = cj + s * (ci - cj)
                        next_w[m, :] = poly_w[j] + s * (poly_w[i] - poly_w[j])
                    next_id[m] = -1
                    m += 1
            cnt = m
            poly_c[:cnt] = next_c[:cnt]
            poly_w[:cnt] = next_w[:cnt]
            poly_id[:cnt] = next_id[:cnt]
        if cnt < 3:
            continue
        ids = np.empty(cnt, np.int64)
        for i in range(cnt):
            if poly_id[i] >= 0:
                ids[i] = poly_id[i]
            else:
                new_src[nv] = t
                new_w[nv, :] = poly_w[i]
                new_c[nv, :] = poly_c[i]
                ids[i] = n_vertices + nv
                nv += 1
        for i in range(1, cnt - 1):
            out_tris[nt, 0] = ids[0]
            out_tris[nt, 1] = ids[i]
            out_tris[nt, 2] = ids[i + 1]
            out_src[nt] = t
            nt += 1
    return out_tris[:nt], out_src[:nt], new_src[:nv], new_w[:nv], new_c[:nv]


def clip_triangles(
    clip: np.ndarray,
    codes: np.ndarray,
    triangles: np.ndarray,
    front: np.ndarray,
    facing: int,
    width: int,
    height: int,
) -> Clipped:
    """Cull and clip triangles in clip space.

    Parameters
    ----------
    clip : (n, 4) float64 clip coordinates of the vertices
    codes : (n,) int32 their ``outcode`` with this viewport's guard band
        (``outcodes(clip, guard_factor(width, height))``)
    triangles : (m, 3) int32
    front : (m,) bool, the triangle faces the viewer
    facing : 1 draws only the triangles facing the viewer, -1 only those facing
        away (the ones ``front`` calls hidden), 0 all of them
    """
    g = guard_factor(width, height)
    # read-only, whoever made them: the kernels are compiled for one type (readonly_view)
    clip, codes, triangles, front = map(readonly_view, (clip, codes, triangles, front))
    inside, inside_tris, inside_front, todo, n_kept, n_culled = _sort(
        codes, triangles, front, int(facing)
    )
    if todo.size == 0:
        return Clipped(
            triangles if inside.size == triangles.shape[0] else inside_tris,
            inside,
            np.empty(0, np.int32),
            np.empty((0, 3)),
            np.empty((0, 4)),
            inside_front,
            int(n_kept),
            int(n_culled),
            0,
        )
    tris, src, new_src, new_w, new_c = _clip_polygons(clip, triangles, todo, g, clip.shape[0])
    return Clipped(
        np.concatenate([inside_tris, tris]).astype(np.int32),
        np.concatenate([inside, src]).astype(np.int32),
        new_src,
        new_w,
        new_c,
        np.concatenate([inside_front, front[src]]),
        int(n_kept),
        int(n_culled),
        int(todo.size),
    )


def extend(values: np.ndarray, triangles: np.ndarray, c: Clipped) -> np.ndarray:
    """Per-vertex ``values`` (n, d) followed by the new vertices' weighted values (v, d)."""
    if c.new_source.size == 0:
        return values
    corners = values[triangles[c.new_source]]  # (v, 3, d)
    new = np.einsum("vc,vcd->vd", c.new_weights, corners)
    return np.concatenate([values, new.astype(values.dtype)])
