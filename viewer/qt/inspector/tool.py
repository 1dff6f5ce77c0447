"""The Inspect tool on the scene views: pick a pixel, and draw the vectors of the equation there.

In the Inspect tool (:mod:`viewer.qt.tools`) a left click on a software or
reference view inspects the pixel under the cursor (the software image's
pixel, of the model that view shows; the reference's value is read at the
same pixel, both panels share one camera and one size); holding the
button and moving scrubs across pixels.

Drawn at the inspected pixel, on the software views: the interpolated
normal **N**, and for each light **L** (to the light) and **R** (the
mirror direction, Phong illumination) or **H** (the halfway vector,
Blinn-Phong), each a world-space arrow of :data:`ARROW_LENGTH` times the
mesh's bounding radius, projected with the scene camera. **V** points from
the surface to the eye, along the line of sight, so it projects onto the
pixel itself: it is drawn as ⊙, an arrow seen head-on. A dashed arrow is a
light behind the surface (N·L <= 0: no diffuse, no specular). Where the
current model evaluates the equation is marked too: flat at the centroid
(with the face normal, dashed), Gouraud at the three vertices (with their
weights). Every view marks the pixel itself.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QPainter, QPainterPath, QPen

from ...render.transform import camera_basis
from ...scene import navigation as nav
from ...scene.schema import Shading
from .. import theme

if TYPE_CHECKING:
    from ..tools import AnalysisTools

ARROW_LENGTH = 0.8  # times the mesh's bounding radius
N_COLOR = QColor(90, 215, 255)
L_COLOR = QColor(255, 225, 80)
R_COLOR = QColor(255, 120, 205)
V_COLOR = QColor(245, 245, 245)
HALO = QColor(0, 0, 0, 200)


def _cosmetic(color: QColor, width: float, style=Qt.SolidLine) -> QPen:
    pen = QPen(color, theme.line_width(width), style, Qt.RoundCap, Qt.RoundJoin)
    pen.setCosmetic(True)
    return pen


class InspectTool:
    """Mouse handler (Inspect tool) and painter of the inspected pixel, for any scene viewport."""

    def __init__(self, tools: AnalysisTools):
        self.tools = tools
        self._down = False

    # --------------------------------------------------------------- mouse
    def _on_handle(self, vp, event) -> bool:
        if (
            getattr(vp, "role", None) != "software"
            or not self.tools.controller.display.light_handles
        ):
            return False
        x, y = vp.to_image(event.position())
        return (
            self.tools.window.view_context.handles.hit(x, y, vp.image_px_per_widget_px())
            is not None
        )

    def press(self, vp, event) -> bool:
        if (
            self.tools.mode.tool != "inspect"
            or event.button() != Qt.LeftButton
            or event.modifiers() & Qt.ControlModifier
            or self._on_handle(vp, event)
        ):
            return False
        self._down = True
        self._pick(vp, event)
        return True

    def move(self, vp, event) -> bool:
        if not self._down:
            return False
        self._pick(vp, event)
        return True

    def release(self, _vp, _event) -> bool:
        was, self._down = self._down, False
        return was

    def hover(self, vp, event) -> bool:
        if self.tools.mode.tool != "inspect" or self._on_handle(vp, event):
            return False
        vp.setCursor(Qt.CrossCursor)
        return True

    def double_click(self, _vp, event) -> bool:
        return self.tools.mode.tool == "inspect" and event.button() == Qt.LeftButton

    def _pick(self, vp, event) -> None:
        if vp.image_size() != self.tools.size():
            return  # a frame of another size is on show (a resize in flight)
        pos = vp.pixel_at(event.position())
        if pos is None:
            return
        shading = getattr(vp, "shading", None) if vp.role == "software" else None
        self.tools.inspector.inspect(pos[0], pos[1], shading)

    # ---------------------------------------------------------------- paint
    def draw(self, p: QPainter, vp) -> None:
        insp = self.tools.inspector.inspection
        if insp is None or vp.image_size() != self.tools.size():
            return
        s = vp.image_px_per_widget_px()
        c = QPointF(insp.x + 0.5, insp.y + 0.5)
        for pen in (_cosmetic(HALO, 4.0), _cosmetic(theme.ACCENT, 1.8)):
            p.setPen(pen)
            p.setBrush(Qt.NoBrush)
            p.drawRect(QRectF(insp.x, insp.y, 1.0, 1.0))
            p.drawEllipse(c, 10.0 * s, 10.0 * s)
        if not insp.covered or getattr(vp, "role", None) != "software":
            return
        shown = getattr(vp, "shading", None) or insp.shading
        self._draw_where_evaluated(p, s, insp, shown)
        self._draw_vectors(p, s, insp)

    def _project(self, points_view: np.ndarray) -> np.ndarray:
        """View-space points (n, 3) -> screen pixels (n, 2); NaN behind the eye."""
        cam = self.tools.controller.scene.config.camera
        rot, eye = camera_basis(cam)
        world = np.asarray(points_view, dtype=np.float64) @ rot + eye  # R^T p + e, row-wise
        screen, _depth = nav.project(cam, self.tools.size(), world)
        return screen

    def _length(self) -> float:
        return ARROW_LENGTH * self.tools.window.overlays.bounding_radius()

    def _draw_vectors(self, p: QPainter, s: float, insp) -> None:
        ev = insp.pixel
        many = len(ev.lights) > 1
        arrows = [("N", insp.N, N_COLOR, True)]
        label = insp.R_or_H_label
        for lt in ev.lights:
            k = str(lt.index + 1) if many else ""
            lit = lt.NdotL > 0.0
            arrows.append((f"L{k}", lt.L, L_COLOR, lit))
            arrows.append((f"{label}{k}", lt.R_or_H, R_COLOR, lit))
        base = np.asarray(insp.P_view, dtype=np.float64)
        tips = np.array([base + self._length() * np.asarray(v) for _n, v, _c, _s in arrows])
        screen = self._project(np.vstack([base, tips]))
        b = screen[0]
        if not np.all(np.isfinite(b)):
            return
        for (name, _v, color, solid), t in zip(arrows, screen[1:], strict=True):
            if not np.all(np.isfinite(t)):
                continue
            self._arrow(p, s, b, t, color, solid)
            self._label(p, t, name, color, s)
        # V runs along the line of sight: seen head-on, as ⊙
        for pen in (_cosmetic(HALO, 4.0), _cosmetic(V_COLOR, 1.8)):
            p.setPen(pen)
            p.drawEllipse(QPointF(*b), 5.0 * s, 5.0 * s)
        p.setPen(Qt.NoPen)
        p.setBrush(V_COLOR)
        p.drawEllipse(QPointF(*b), 1.6 * s, 1.6 * s)
        self._label(p, b + np.array([-16.0, 14.0]) * s, "V", V_COLOR, s)

    def _draw_where_evaluated(self, p: QPainter, s: float, insp, shading: Shading) -> None:
        if shading is Shading.HYBRID and insp.hybrid is not None:  # as the method it chose
            shading = Shading.GOURAUD if insp.hybrid.interpolated else Shading.PHONG
        if shading is Shading.FLAT:
            cen = np.asarray(insp.flat.P)
            pts = self._project(np.vstack([cen, cen + self._length() * np.asarray(insp.flat.N)]))
            if np.all(np.isfinite(pts)):
                self._arrow(p, s, pts[0], pts[1], N_COLOR, False)
                self._dot(p, s, pts[0], N_COLOR)
                self._label(p, pts[0] + np.array([8.0, 14.0]) * s, "centroid", N_COLOR, s)
        elif shading is Shading.GOURAUD:
            pts = self._project(np.vstack([insp.P_view, insp.vertex_positions]))
            if not np.all(np.isfinite(pts)):
                return
            thin = _cosmetic(QColor(255, 255, 255, 110), 1.0, Qt.DashLine)
            p.setPen(thin)
            p.drawLines([QLineF(*pts[0], *v) for v in pts[1:]])
            centre = pts[1:].mean(axis=0)
            for i, v in enumerate(pts[1:]):
                col = QColor(*[int(x) for x in insp.gouraud.vertices[i].color_8bit])
                self._dot(p, s, v, col, 6.0)
                # the weight outside the triangle, away from the arrows at the pixel
                out = v - centre
                out = out / max(float(np.hypot(*out)), 1e-9) * 16.0 * s
                self._label(p, v + out - np.array([10.0, 0.0]) * s,
                            f"λ{i} {insp.weights[i]:.2f}", V_COLOR, s)  # fmt: skip

    @staticmethod
    def _dot(p, s, at, color, r=4.0) -> None:
        p.setPen(_cosmetic(HALO, 2.0))
        p.setBrush(color)
        p.drawEllipse(QPointF(*at), r * s, r * s)

    @staticmethod
    def _arrow(p: QPainter, s: float, a, b, color: QColor, solid: bool) -> None:
        ax, ay = float(a[0]), float(a[1])
        bx, by = float(b[0]), float(b[1])
        if math.hypot(bx - ax, by - ay) < 1e-6:
            return
        ang = math.atan2(by - ay, bx - ax)
        size = 10.0 * s
        head = QPainterPath(QPointF(bx, by))
        for da in (2.7, -2.7):
            head.lineTo(QPointF(bx + size * math.cos(ang + da), by + size * math.sin(ang + da)))
        head.closeSubpath()
        style = Qt.SolidLine if solid else Qt.DashLine
        for pen, fill in ((_cosmetic(HALO, 5.0), HALO), (_cosmetic(color, 2.4, style), color)):
            p.setPen(pen)
            p.setBrush(Qt.NoBrush)
            p.drawLine(QPointF(ax, ay), QPointF(bx, by))
            p.setPen(_cosmetic(fill, 1.0))
            p.setBrush(fill)
            p.drawPath(head)

    @staticmethod
    def _label(p: QPainter, at, text: str, color: QColor, s: float) -> None:
        """Text next to an image point, in widget pixels (the same size in a scaled view)."""
        pos = p.transform().map(QPointF(float(at[0]), float(at[1])))
        p.save()
        p.resetTransform()
        font = QFont(p.font())
        font.setPointSizeF(max(9.0, QFont().pointSizeF() * 1.05))
        font.setWeight(QFont.Bold)
        p.setFont(font)
        r = QRectF(pos.x() + 6, pos.y() - 10, 200, 20)
        p.setPen(HALO)
        for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1), (1, 1), (-1, -1)):
            p.drawText(r.translated(dx, dy), Qt.AlignLeft | Qt.AlignVCenter, text)
        p.setPen(color)
        p.drawText(r, Qt.AlignLeft | Qt.AlignVCenter, text)
        p.restore()
