"""Edges from the G-buffer and the silhouette of a mesh: what the wireframe overlays draw.

The wireframe comes straight from the G-buffer (no second rasterization):
a pixel is on a *triangle edge* where its original triangle id differs
from its left or upper neighbour's (:func:`wire_mask`): a line one pixel
wide, on the right or lower side of each boundary.

The *silhouette* is a set of mesh edges (:class:`EdgeTopology`): every
edge shared by a front-facing and a back-facing triangle (the occluding
contour, the outer outline as well as the inner rim of a torus), and every
boundary edge of an open mesh (one triangle only: the surface ends there,
so the outline runs along it). Edges are found by position, so a seam of
duplicated vertices is no boundary. An edge is drawn where it is seen
(:func:`silhouette_segments`): it is cut into pieces of
:data:`SILHOUETTE_STEP_PX`, and a piece is kept when the pixel under its
midpoint, or one 0.75 px to either side, shows the background or a
triangle that has one of the edge's ends as a corner; a piece hidden
behind another part of the surface shows only that part. The seen pieces
of an edge are joined again into segments.

Plain numpy on a renderer's frame; :mod:`viewer.qt.overlays` paints them.
"""

from __future__ import annotations

import numpy as np

#: The length, in pixels, of the pieces a silhouette edge is tested for visibility in.
SILHOUETTE_STEP_PX = 2.0


def source_image(frame) -> np.ndarray:
    """(H, W) int: each pixel's original triangle (no clip seams), -1 for the background."""
    ras = frame.raster
    tri = ras.gbuffer.tri  # (H, W) int32 clipped-triangle id, -1 background
    if not (tri >= 0).any():  # every triangle culled or clipped: the arrays are empty
        return np.full(tri.shape, -1)
    return np.where(tri >= 0, ras.clipped.source[np.maximum(tri, 0)], -1)


def wire_mask(frame, src: np.ndarray | None = None) -> np.ndarray:
    """(H, W) bool: pixels whose original triangle differs from the one left of or above them."""
    src = source_image(frame) if src is None else src
    wire = np.zeros(src.shape, dtype=bool)
    wire[:, 1:] |= src[:, 1:] != src[:, :-1]
    wire[1:, :] |= src[1:, :] != src[:-1, :]
    return wire


class EdgeTopology:
    """The edges of a mesh and the triangles on each, by vertex position.

    Parameters
    ----------
    positions
        (n, 3) the vertex positions the triangles index (duplicates allowed:
        they are welded, so seams are not edges).
    triangles
        (m, 3) int vertex indices.

    Attributes
    ----------
    ends
        (e, 2) one vertex index (into ``positions``) for each end of each edge.
    count
        (e,) how many triangles share each edge (1: a boundary edge).
    tri
        (e, 2) two of the triangles on each edge (-1 when there is one).
    incident_edge, incident_tri
        (3m',) each (edge, triangle) incidence, degenerate triangles left out.
    corners
        (m, 3) each triangle's welded vertex ids; ``welded_ends`` (e, 2) each edge's.
    """

    def __init__(self, positions: np.ndarray, triangles: np.ndarray):
        pos = np.ascontiguousarray(positions, dtype=np.float64) + 0.0  # -0.0 welds to 0.0
        rows = pos.view(np.dtype((np.void, 3 * pos.itemsize))).reshape(-1)  # a row as one key
        _, weld = np.unique(rows, return_inverse=True)
        weld = weld.reshape(-1).astype(np.int64)
        tris = np.asarray(triangles, dtype=np.int64)
        w = weld[tris]  # (m, 3) welded ids
        keep = (w[:, 0] != w[:, 1]) & (w[:, 1] != w[:, 2]) & (w[:, 2] != w[:, 0])
        t_ids = np.flatnonzero(keep)
        corners = [(0, 1), (1, 2), (2, 0)]
        a = np.concatenate([tris[t_ids, i] for i, _ in corners])  # original vertex ids
        b = np.concatenate([tris[t_ids, j] for _, j in corners])
        wa, wb = weld[a], weld[b]
        key = np.minimum(wa, wb) * (int(weld.max()) + 1) + np.maximum(wa, wb)  # one int per edge
        _, first, inverse, count = np.unique(
            key, return_index=True, return_inverse=True, return_counts=True
        )
        inverse = inverse.reshape(-1)
        self.incident_edge = inverse
        self.incident_tri = np.tile(t_ids, 3)
        self.count = count
        self.ends = np.stack([a[first], b[first]], axis=1)
        self.corners = w
        self.welded_ends = weld[self.ends]
        # two triangles per edge: its first incidence and its last (the same if single)
        order = np.argsort(inverse, kind="stable")
        starts = np.cumsum(count) - count
        t0 = self.incident_tri[order[starts]]
        t1 = self.incident_tri[order[starts + count - 1]]
        self.tri = np.stack([t0, np.where(count > 1, t1, -1)], axis=1)

    def silhouette(self, front: np.ndarray) -> np.ndarray:
        """(e,) bool: edges between a front- and a back-facing triangle, and boundary edges."""
        n_front = np.bincount(
            self.incident_edge, weights=front[self.incident_tri], minlength=len(self.count)
        )
        return ((n_front > 0) & (n_front < self.count)) | (self.count == 1)


def silhouette_segments(frame, topology: EdgeTopology) -> np.ndarray:
    """(n, 4) float screen segments (x0, y0, x1, y1) of the silhouette as seen (see the module)."""
    view, ras = frame.view, frame.raster
    tri = ras.gbuffer.tri
    h, w = tri.shape
    edges = np.flatnonzero(topology.silhouette(np.asarray(view.front)))
    clip = view.clip[topology.ends[edges]]  # (s, 2, 4)
    ok = np.all(clip[:, :, 3] > 0.0, axis=1)  # an end at or behind the eye: not drawn
    edges, clip = edges[ok], clip[ok]
    if not len(edges):
        return np.zeros((0, 4))
    ndc = clip[:, :, :2] / clip[:, :, 3:4]
    xy = np.stack([(ndc[..., 0] + 1.0) * 0.5 * w, (1.0 - ndc[..., 1]) * 0.5 * h], axis=-1)
    p0, d = xy[:, 0], xy[:, 1] - xy[:, 0]
    length = np.hypot(d[:, 0], d[:, 1])
    n = np.ceil(length / SILHOUETTE_STEP_PX).astype(np.int64)
    n = np.clip(n, 1, 4 * (w + h))  # an edge across the whole view at most
    piece = np.repeat(np.arange(len(edges)), n)  # the edge of each piece
    k = np.arange(len(piece)) - np.repeat(np.cumsum(n) - n, n)  # its place along it
    t0, t1 = k / n[piece], (k + 1) / n[piece]
    mid = p0[piece] + (0.5 * (t0 + t1))[:, None] * d[piece]
    # the unit normal of each edge on screen: a pixel 0.75 px to either side too
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.maximum(length, 1e-12)[:, None]
    ends = topology.welded_ends[edges][piece]  # (q, 2) the piece's edge's end vertices
    seen = np.zeros(len(piece), dtype=bool)
    for off in (0.0, 0.75, -0.75):
        q = mid + off * normal[piece]
        c, r = np.floor(q[:, 0]).astype(np.int64), np.floor(q[:, 1]).astype(np.int64)
        inside = (c >= 0) & (c < w) & (r >= 0) & (r < h)
        shown = np.full(len(q), -1)
        shown[inside] = tri[r[inside], c[inside]]
        drawn = shown >= 0
        shown[drawn] = ras.clipped.source[shown[drawn]]  # the original triangle
        # the background beside it, or a triangle at one of its ends (not an occluder)
        corners = topology.corners[np.maximum(shown, 0)]  # (q, 3)
        near = np.any((corners == ends[:, :1]) | (corners == ends[:, 1:]), axis=1)
        seen |= inside & ((shown < 0) | near)
    # runs of seen pieces along one edge become one segment (fewer lines to paint)
    same = np.zeros(len(piece) + 1, dtype=bool)
    same[1:-1] = (piece[1:] == piece[:-1]) & seen[1:] & seen[:-1]
    first = np.flatnonzero(seen & ~same[:-1])
    last = np.flatnonzero(seen & ~same[1:])
    a = p0[piece[first]] + t0[first, None] * d[piece[first]]
    b = p0[piece[last]] + t1[last, None] * d[piece[last]]
    return np.concatenate([a, b], axis=1)


def thicken(mask: np.ndarray, width: int) -> np.ndarray:
    """``mask`` with each line grown to ``width`` pixels (right and down; 1: itself)."""
    out = mask.copy()
    for k in range(1, max(1, int(width))):
        out[:, k:] |= mask[:, :-k]
        out[k:, :] |= mask[:-k, :]
    return out


def mask_rgba(mask: np.ndarray, rgba: tuple[int, int, int, int]) -> np.ndarray:
    """(H, W, 4) uint8: ``rgba`` where ``mask``, transparent elsewhere."""
    out = np.zeros((*mask.shape, 4), dtype=np.uint8)
    out[mask] = rgba
    return out
