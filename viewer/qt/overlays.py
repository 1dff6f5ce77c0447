"""What is drawn over the software image: edges from the G-buffer, normals, light handles.

Wireframe and silhouette come straight from the G-buffer (no second
rasterization): a pixel is on a *triangle edge* where its original
triangle id differs from its right or lower neighbour's, and on a
*silhouette* where coverage changes (object against background), where a
front-facing triangle meets a back-facing one, or where the depth jumps
by more than :data:`DEPTH_JUMP` of the object's depth range (one surface
passing in front of another: the inner rim of a torus). Both are cached
per raster output, so a light drag with the wireframe on costs nothing
extra.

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

#: A depth step larger than this fraction of the object's depth range is a silhouette.
DEPTH_JUMP = 0.04
#: Segments drawn at most per normals overlay (every k-th beyond that).
MAX_SEGMENTS = 20000

WIRE_RGBA = (235, 240, 245, 120)
SILHOUETTE_RGBA = (255, 176, 59, 255)
VERTEX_NORMAL = QColor(90, 215, 255)
FACE_NORMAL = QColor(255, 120, 205)


def _neighbour_change(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where a (H, W) array differs from its right neighbour, and from the one below."""
    return a[:, 1:] != a[:, :-1], a[1:, :] != a[:-1, :]


def edge_masks(frame) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) bool wireframe and silhouette masks of a rendered frame."""
    ras = frame.raster
    tri = ras.gbuffer.tri  # (H, W) int32 clipped-triangle id, -1 background
    cov = tri >= 0
    if not cov.any():  # nothing drawn: every triangle culled or clipped, the arrays are empty
        return np.zeros(tri.shape, dtype=bool), np.zeros(tri.shape, dtype=bool)
    safe = np.maximum(tri, 0)
    src = np.where(cov, ras.clipped.source[safe], -1)  # original triangle: no clip seams
    wire = np.zeros(tri.shape, dtype=bool)
    dh, dv = _neighbour_change(src)
    wire[:, 1:] |= dh
    wire[1:, :] |= dv

    front = np.where(cov, ras.front[safe], False)
    depth = np.where(cov, ras.gbuffer.depth, 0.0).astype(np.float64)  # background is -inf
    if cov.any():
        lo, hi = depth[cov].min(), depth[cov].max()
        jump = DEPTH_JUMP * max(hi - lo, 1e-12)
    else:
        jump = np.inf
    sil = np.zeros(tri.shape, dtype=bool)
    for sl_a, sl_b in (
        ((slice(None), slice(1, None)), (slice(None), slice(None, -1))),
        ((slice(1, None), slice(None)), (slice(None, -1), slice(None))),
    ):
        ca, cb = cov[sl_a], cov[sl_b]
        both = ca & cb
        edge = (ca != cb) | (both & (front[sl_a] != front[sl_b]))
        edge |= both & (np.abs(depth[sl_a] - depth[sl_b]) > jump)
        sil[sl_a] |= edge & ca
        sil[sl_b] |= edge & cb
    return wire, sil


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
        thick = round(theme.line_scale())  # presentation mode: lines of 2 pixels
        key = (id(self.frame.raster), self.frame.raster.gbuffer.tri.shape, thick)
        if key != self._edges_key:
            wire, sil = (thicken(m, thick) for m in edge_masks(self.frame))
            self._edges = {}
            for name, mask, rgba in (("wire", wire, WIRE_RGBA), ("sil", sil, SILHOUETTE_RGBA)):
                arr = mask_rgba(mask, rgba)
                self._edges[name] = (arr, qimage(arr))
            self._edges_key = key
        return self._edges

    def draw_edges(self, p: QPainter, vp: ImageViewport) -> None:
        d = self.controller.display
        if not (d.wireframe or d.silhouette) or not self._ready():
            return
        images = self.edge_images()
        size = vp.image_size()
        if size is None or images["wire"][0].shape[:2] != (size[1], size[0]):
            return  # the frame and the image on show differ (a resize in flight)
        target = QRectF(0, 0, size[0], size[1])
        if d.wireframe:
            p.drawImage(target, images["wire"][1])
        if d.silhouette:
            p.drawImage(target, images["sil"][1])

    # ------------------------------------------------------------- normals
    def bounding_radius(self) -> float:
        view = self.frame.view
        if id(view) != self._radius_key:
            P = view.P
            centre = 0.5 * (P.min(axis=0) + P.max(axis=0))
            self._radius = float(np.linalg.norm(P - centre, axis=1).max()) or 1.0
            self._radius_key = id(view)
        return self._radius

    def segments(self, kind: str) -> np.ndarray:
        """(n, 4) float screen segments (x0, y0, x1, y1) of ``kind`` = "vertex" | "face"."""
        d = self.controller.display
        f = self.frame
        key = (id(f.raster), id(f.view), d.normal_length)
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
