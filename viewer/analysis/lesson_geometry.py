r"""What the lesson overlays draw, computed from a rendered frame (numpy only, no Qt).

Two lessons point at geometry the picture alone does not show:

**halfway** (preset 09, interpolation ignores perspective). Take the most
*receding* edge on screen, from a near vertex A to a far vertex B (the
largest ratio of their clip :math:`w`, the view depth under perspective).
Screen-space interpolation puts the mean of the two vertex values on the
*halfway scanline*

.. math:: y_s = \tfrac12 (y_A + y_B),

but the point halfway between them in view space, :math:`M = \tfrac12
(P_A + P_B)` (halfway in depth :math:`z` too), projects to

.. math:: y_M = \mathrm{screen}\big(\tfrac12 (c_A + c_B)\big),

with :math:`c` the clip coordinates (the projection is linear, so the clip
coordinates of M are the mean of A's and B's; only the divide by
:math:`w` is not). Perspective-correct interpolation puts the mean value at
:math:`y_M`, nearer the far vertex; the two lines coincide only when
:math:`w_A = w_B` (a plane parallel to the screen, or a parallel camera).

**clip-vertices** (preset 14, near-plane clipping). The vertices the clipper
made on the near plane, :math:`z_{clip} + w = 0`: ``Raster.P[k0:]`` in view
space (k0 original vertices) with their clip coordinates
``Clipped.new_clip``, projected like any vertex. The two new vertices of one
clipped triangle bound the cut along that triangle, so joining them per
source triangle draws the outline of the opening.

Screen coordinates are the renderer's: pixels, x right, y down.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..render.transform import clip_to_screen

#: Two clip w closer than this ratio are "the same depth": nothing recedes.
SAME_DEPTH = 1.0 + 1e-9


@dataclass(frozen=True)
class Halfway:
    """The halfway-scanline and halfway-z construction on one receding edge.

    Attributes
    ----------
    near, far : (2,) float64
        Screen positions of the edge's near vertex A and far vertex B.
    screen_mid : (2,) float64
        Halfway between them on screen (where the scanline algorithm puts
        the mean of their values).
    depth_mid : (2,) float64
        Where the view-space midpoint projects (where the mean belongs).
    depth_near, depth_far : float
        View depths :math:`-z` of A and B.
    span_scanline, span_depth : (2,) float64
        x from and to of the object's coverage on each line's pixel row
        (the whole image width where the row is empty).
    ids : (2,) int
        The near and the far vertex (original vertex indices).
    """

    near: np.ndarray
    far: np.ndarray
    screen_mid: np.ndarray
    depth_mid: np.ndarray
    depth_near: float
    depth_far: float
    span_scanline: np.ndarray
    span_depth: np.ndarray
    ids: tuple[int, int] = (-1, -1)

    @property
    def recedes(self) -> bool:
        """Whether the two lines differ (the far vertex is deeper than the near one)."""
        return self.depth_far > self.depth_near * SAME_DEPTH


@dataclass(frozen=True)
class ClipVertices:
    """The near-plane vertices of a frame and the cut outline through them.

    Attributes
    ----------
    screen : (n, 2) float64
        The new vertices on the near plane that some drawn triangle uses.
    ids : (n,) int64
        Their indices into the extended vertex list (``Raster.P``), all >= k0.
    segments : (m, 4) float64
        (x0, y0, x1, y1): the two near-plane vertices of each clipped triangle.
    n_original : int
        k0, the number of original vertices.
    """

    screen: np.ndarray
    ids: np.ndarray
    segments: np.ndarray
    n_original: int


def _ready(frame) -> bool:
    return frame is not None and frame.view is not None and frame.raster is not None


def _row_span(mask: np.ndarray, y: float) -> np.ndarray:
    """x extent of the coverage on the pixel row under screen height ``y``."""
    h, w = mask.shape
    r = int(np.floor(y))
    if 0 <= r < h:
        cols = np.flatnonzero(mask[r])
        if cols.size:
            return np.array([cols[0], cols[-1] + 1.0])
    return np.array([0.0, float(w)])


def halfway(frame, size: tuple[int, int]) -> Halfway | None:
    """The halfway construction on the most receding drawn edge; None if nothing is drawn.

    Edges of original triangles that are drawn (some clipped piece covers a
    pixel) and wholly in front of the eye (every corner at w > 0) compete;
    the largest ratio w_far / w_near wins, ties going to the edge that is
    longer on screen, so a floor's diagonal and its sides (same depths)
    give the same two lines and a stable choice.
    """
    if not _ready(frame):
        return None
    w, h = size
    view, ras = frame.view, frame.raster
    tris = frame.normal_mesh.triangles  # (m, 3) int32 original triangles
    drawn = np.unique(ras.clipped.source[ras.visible])
    if drawn.size == 0:
        return None
    clip = view.clip  # (k, 4)
    drawn = drawn[np.all(clip[tris[drawn], 3] > 0.0, axis=1)]
    if drawn.size == 0:
        return None
    edges = np.concatenate([tris[drawn][:, [a, b]] for a, b in ((0, 1), (1, 2), (2, 0))])
    edges = np.unique(np.sort(edges, axis=1), axis=0)  # (e, 2), shared edges once
    wa, wb = clip[edges[:, 0], 3], clip[edges[:, 1], 3]
    ratio = np.maximum(wa, wb) / np.minimum(wa, wb)
    screen = clip_to_screen(clip, w, h)[:, :2]  # (k, 2)
    length = np.linalg.norm(screen[edges[:, 0]] - screen[edges[:, 1]], axis=1)
    best = ratio >= ratio.max() / SAME_DEPTH
    i = int(np.flatnonzero(best)[np.argmax(length[best])])
    a, b = edges[i]
    if clip[a, 3] > clip[b, 3]:
        a, b = b, a  # a is the near vertex
    mid_clip = 0.5 * (clip[a] + clip[b])
    depth_mid = clip_to_screen(mid_clip[None], w, h)[0, :2]
    screen_mid = 0.5 * (screen[a] + screen[b])
    mask = ras.gbuffer.mask
    return Halfway(
        near=screen[a].copy(),
        far=screen[b].copy(),
        screen_mid=screen_mid,
        depth_mid=depth_mid,
        depth_near=float(-view.P[a, 2]),
        depth_far=float(-view.P[b, 2]),
        span_scanline=_row_span(mask, screen_mid[1]),
        span_depth=_row_span(mask, depth_mid[1]),
        ids=(int(a), int(b)),
    )


def clip_vertices(frame, size: tuple[int, int]) -> ClipVertices | None:
    """The vertices near-plane clipping made in ``frame``; None before the first frame."""
    if not _ready(frame):
        return None
    w, h = size
    ras = frame.raster
    cl = ras.clipped
    k0 = frame.view.P.shape[0]
    new_clip = cl.new_clip  # (v, 4)
    empty = ClipVertices(np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros((0, 4)), k0)
    if new_clip.shape[0] == 0:
        return empty
    # guard-band clipping makes vertices too (far off screen); only the near plane's count
    z, cw = new_clip[:, 2], new_clip[:, 3]
    on_near = np.abs(z + cw) <= 1e-9 * np.maximum(np.abs(cw), 1e-300)
    used = np.zeros(new_clip.shape[0], dtype=bool)
    ids = cl.triangles.ravel()
    used[ids[ids >= k0] - k0] = True
    keep = np.flatnonzero(on_near & used)
    if keep.size == 0:
        return empty
    screen = clip_to_screen(new_clip[keep], w, h)[:, :2]
    # per source triangle, its two new near-plane vertices are the ends of the cut
    src = cl.new_source[keep]
    order = np.argsort(src, kind="stable")
    src_sorted, pts = src[order], screen[order]
    starts = np.flatnonzero(np.r_[True, src_sorted[1:] != src_sorted[:-1]])
    counts = np.diff(np.r_[starts, src_sorted.size])
    pairs = starts[counts == 2]
    segments = (
        np.concatenate([pts[pairs], pts[pairs + 1]], axis=1) if pairs.size else empty.segments
    )
    return ClipVertices(screen, keep.astype(np.int64) + k0, segments, k0)


__all__ = ["SAME_DEPTH", "ClipVertices", "Halfway", "clip_vertices", "halfway"]
