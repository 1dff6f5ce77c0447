"""What is drawn over the software image: edges from the G-buffer, silhouettes, normals.

The wireframe comes straight from the G-buffer (no second rasterization),
and the silhouette is the mesh's edges between front and back faces where
they are seen: both are computed in :mod:`viewer.analysis.edges` and
painted here. The wireframe is cached per raster output, so a light drag
with the wireframe on costs nothing extra.

Normals are segments from each visible vertex (or triangle centroid)
along its view-space normal, ``length`` times the mesh's bounding radius,
projected with the renderer's own projection matrix.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QPainter, QPen

from ..analysis.edges import EdgeTopology, mask_rgba, silhouette_segments, thicken, wire_mask
from ..render.transform import clip_to_screen, projection_matrix
from . import theme
from .viewport import ImageViewport, qimage

#: Segments drawn at most per normals overlay (every k-th beyond that).
MAX_SEGMENTS = 20000

WIRE_RGBA = (235, 240, 245, 120)
SILHOUETTE_RGBA = (255, 176, 59, 255)
SILHOUETTE_WIDTH_PX = 2.0
VERTEX_NORMAL = QColor(90, 215, 255)
FACE_NORMAL = QColor(255, 120, 205)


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
