"""What is drawn over the software image: edges from the G-buffer, silhouettes, normals.

The wireframe comes straight from the G-buffer (no second rasterization):
a pixel is on a *triangle edge* where its original triangle id differs
from its right or lower neighbour's. It is cached per raster output, so a
light drag with the wireframe on costs nothing extra.

The *silhouette* is a set of mesh edges, drawn as lines: every edge shared
by a front-facing and a back-facing triangle (the occluding contour, the
outer outline as well as the inner rim of a torus), and every boundary
edge of an open mesh (one triangle only: the surface ends there, so the
outline runs along it). Edges are found by position, so a seam of
duplicated vertices is no boundary. An edge is drawn where it is seen:
it is cut into pieces of :data:`SILHOUETTE_STEP_PX`, and a piece is kept
when the pixel under its midpoint, or one 0.75 px to either side, shows
the background or a triangle that has one of the edge's ends as a corner;
a piece hidden behind another part of the surface shows only that part.
The seen pieces of an edge are joined again into segments.

Normals are segments from each visible vertex (or triangle centroid)
along its view-space normal, ``length`` times the mesh's bounding radius,
projected with the renderer's own projection matrix.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QPainter, QPen

from ..render.transform import clip_to_screen, projection_matrix
from . import theme
from .viewport import ImageViewport, qimage

#: The length, in pixels, of the pieces a silhouette edge is tested for visibility in.
SILHOUETTE_STEP_PX = 2.0
#: Segments drawn at most per normals overlay (every k-th beyond that).
MAX_SEGMENTS = 20000

WIRE_RGBA = (235, 240, 245, 120)
SILHOUETTE_RGBA = (255, 176, 59, 255)
SILHOUETTE_WIDTH_PX = 2.0
VERTEX_NORMAL = QColor(90, 215, 255)
FACE_NORMAL = QColor(255, 120, 205)


def source_image(frame) -> np.ndarray:
    """(H, W) int: each pixel's original triangle (no clip seams), -1 for the background."""
    ras = frame.raster
    tri = ras.gbuffer.tri  # (H, W) int32 clipped-triangle id, -1 background
    if not (tri >= 0).any():  # every triangle culled or clipped: the arrays are empty
        return np.full(tri.shape, -1)
    return np.where(tri >= 0, ras.clipped.source[np.maximum(tri, 0)], -1)


def wire_mask(frame, src: np.ndarray | None = None) -> np.ndarray:
    """(H, W) bool: pixels where the original triangle changes to the right or below."""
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


class FrameOverlays:
    """Wireframe, silhouette and normals over the images of one Renderer.

    Register :meth:`draw_edges` and :meth:`draw_normals` on a viewport (the
    software views get both; the reference gets the normals, which share
    its camera exactly).
    """

    def __init__(self, controller):
        self.controller = controller
        self._edges_key: tuple | None = None
        self._edges: dict[str, tuple[np.ndarray, object]] = {}
        self._silhouette_key: tuple | None = None
        self._silhouette: np.ndarray | None = None
        self._topology_key: tuple | None = None
        self._topology: EdgeTopology | None = None
        self._normals_key: tuple | None = None
        self._segments: dict[str, np.ndarray] = {}
        self._radius_key: int | None = None
        self._radius = 1.0

    @property
    def frame(self):
        return self.controller.renderer.frame

    def _ready(self) -> bool:
        f = self.frame
        return f.raster is not None and f.view is not None and f.image is not None

    # --------------------------------------------------------------- edges
    def edge_images(self) -> dict[str, tuple[np.ndarray, object]]:
        """The wireframe as an RGBA image (and its QImage), per raster output."""
        thick = round(theme.line_scale())  # presentation mode: lines of 2 pixels
        key = (self.frame.geometry_serial, thick)  # a new G-buffer, a new serial
        if key != self._edges_key:
            arr = mask_rgba(thicken(wire_mask(self.frame), thick), WIRE_RGBA)
            self._edges = {"wire": (arr, qimage(arr))}
            self._edges_key = key
        return self._edges

    def topology(self) -> EdgeTopology:
        """The mesh's edges, by position (made once per mesh)."""
        f = self.frame
        made_for = self._topology_key
        if made_for is None or made_for[0] is not f.mesh or made_for[1] is not f.normal_mesh:
            positions = f.mesh.positions[f.normal_mesh.source_vertex]
            self._topology = EdgeTopology(positions, f.view.triangles)
            self._topology_key = (f.mesh, f.normal_mesh)  # held: an id could be reused
        return self._topology

    def silhouette(self) -> np.ndarray:
        """(n, 4) the silhouette segments of the frame on show, in image pixels."""
        f, made_for = self.frame, self._silhouette_key
        if made_for is None or made_for[0] is not f.raster or made_for[1] is not f.view:
            self._silhouette = silhouette_segments(f, self.topology())
            self._silhouette_key = (f.raster, f.view)  # held: an id could be reused
        return self._silhouette

    def draw_edges(self, p: QPainter, vp: ImageViewport) -> None:
        d = self.controller.display
        if not (d.wireframe or d.silhouette) or not self._ready():
            return
        size = vp.image_size()
        if size is None or self.frame.raster.gbuffer.tri.shape != (size[1], size[0]):
            return  # the frame and the image on show differ (a resize in flight)
        if d.wireframe:
            p.drawImage(QRectF(0, 0, size[0], size[1]), self.edge_images()["wire"][1])
        if d.silhouette:
            width = theme.line_width(SILHOUETTE_WIDTH_PX)  # thicker on a projector
            pen = QPen(QColor(*SILHOUETTE_RGBA), width, Qt.SolidLine, Qt.RoundCap)
            pen.setCosmetic(True)
            p.setPen(pen)
            p.drawLines([QLineF(*seg) for seg in self.silhouette().tolist()])

    # ------------------------------------------------------------- normals
    def bounding_radius(self) -> float:
        view = self.frame.view
        if self.frame.geometry_serial != self._radius_key:
            P = view.P
            centre = 0.5 * (P.min(axis=0) + P.max(axis=0))
            self._radius = float(np.linalg.norm(P - centre, axis=1).max()) or 1.0
            self._radius_key = self.frame.geometry_serial
        return self._radius

    def segments(self, kind: str) -> np.ndarray:
        """(n, 4) float screen segments (x0, y0, x1, y1) of ``kind`` = "vertex" | "face"."""
        d = self.controller.display
        f = self.frame
        key = (f.geometry_serial, d.normal_length)
        if key != self._normals_key:
            self._segments = {}
            self._normals_key = key
        if kind in self._segments:
            return self._segments[kind]
        ras, view = f.raster, f.view
        src = np.unique(ras.clipped.source[ras.visible & ras.front])  # visible front triangles
        if kind == "vertex":
            ids = np.unique(f.normal_mesh.triangles[src])
            base, direction = view.P[ids], view.N[ids]
        else:
            base, direction = view.centroids[src], view.face_normals[src]
        if len(base) > MAX_SEGMENTS:
            step = int(np.ceil(len(base) / MAX_SEGMENTS))
            base, direction = base[::step], direction[::step]
        tip = base + (d.normal_length * self.bounding_radius()) * direction
        cfg = self.controller.scene.config
        w, h = cfg.render.size
        proj = projection_matrix(cfg.camera, w / h)
        ends = []
        for pts in (base, tip):
            hom = np.concatenate([pts, np.ones((len(pts), 1))], axis=1) @ proj.T
            ends.append(hom)
        near = cfg.camera.clipping_range[0]
        in_front = (ends[0][:, 3] >= near * 0.999) & (ends[1][:, 3] >= near * 0.999)
        if cfg.camera.projection.value == "parallel":
            in_front = np.ones(len(base), dtype=bool)
        a = clip_to_screen(ends[0][in_front], w, h)[:, :2]
        b = clip_to_screen(ends[1][in_front], w, h)[:, :2]
        seg = np.concatenate([a, b], axis=1)
        self._segments[kind] = seg
        return seg

    def draw_normals(self, p: QPainter, vp: ImageViewport) -> None:
        d = self.controller.display
        if not (d.vertex_normals or d.face_normals) or not self._ready():
            return
        if vp.image_size() != tuple(self.controller.scene.config.render.size):
            return
        for on, kind, color in (
            (d.face_normals, "face", FACE_NORMAL),
            (d.vertex_normals, "vertex", VERTEX_NORMAL),
        ):
            if not on:
                continue
            pen = QPen(color, theme.line_width(1.4))
            pen.setCosmetic(True)
            p.setPen(pen)
            p.drawLines([QLineF(*s) for s in self.segments(kind).tolist()])
            # a dot at each foot shows where the normal is evaluated
            if kind == "face":
                dot = QPen(color, theme.line_width(3.0), Qt.SolidLine, Qt.RoundCap)
                dot.setCosmetic(True)
                p.setPen(dot)
                p.drawPoints([QPointF(s[0], s[1]) for s in self.segments(kind).tolist()])
