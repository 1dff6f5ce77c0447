"""The light handles: each light drawn over a software view, hit-tested and dragged.

=====================================  ==========================================
gesture                                effect
=====================================  ==========================================
left drag on a light handle            move that light as Ctrl+drag does
                                       (:class:`viewer.qt.interaction.NavigationHandler`)
hover over a handle                    an open hand: it can be grabbed
=====================================  ==========================================

Where a handle sits (off the object, towards the light) is pure geometry in
:mod:`viewer.analysis.handle_layout`; this module turns it into widget
drawing and mouse handling.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen

from ...analysis import handle_layout as layout
from ...scene import navigation as nav
from ...scene.schema import LightKind
from .. import theme
from ..interaction import ImageDrag, move_light

HANDLE_RADIUS_PX = 11.0


class Handle(NamedTuple):
    index: int
    x: float
    y: float
    front: bool  # the light is on the eye's side of the object (less than 90 degrees off)
    ax: float  # where its arrow ends: just short of the object, towards its centre
    ay: float
    crowded: bool  # the object leaves no room along its ray: at the border, drawn faint


class LightHandles:
    """The lights drawn as handles over a software view, and grabbed with the mouse.

    A handle never covers the object: it sits just outside the object's
    outline on screen, in the direction the light comes from as seen, with
    an arrow pointing at the object as long as the light's direction looks
    (see :mod:`viewer.analysis.handle_layout`): filled when the light is on the eye's
    side, hollow behind the object. A point light is drawn as a small sun,
    placed by its direction from the object's centre. Dragging a handle
    moves its light as Ctrl+drag does (a directional light turns with the
    mouse, a point light slides in the view plane); the handle follows,
    staying off the object.
    """

    def __init__(self, controller, scheduler, overlays):
        self.controller = controller
        self.scheduler = scheduler
        self.overlays = overlays  # FrameOverlays (kept for the tools that reach the handles)
        self._grab: int | None = None  # the light being dragged
        self._drag = ImageDrag(scheduler)
        self._centre_key: tuple | None = None
        self._centre = (0.0, 0.0)

    def _coverage(self) -> tuple[np.ndarray | None, tuple[int, int]]:
        """The G-buffer's covered pixels and the image size they are in."""
        ras = self.controller.renderer.frame.raster
        if ras is None:
            return None, tuple(self.controller.scene.config.render.size)
        mask = ras.gbuffer.mask
        return mask, (mask.shape[1], mask.shape[0])

    def _object_centre(self, mask, size) -> tuple[float, float]:
        key = (self.controller.renderer.frame.geometry_serial, size)
        if key != self._centre_key:
            self._centre = layout.object_centre(mask, size)
            self._centre_key = key
        return self._centre

    def _anchor(self, light, cam) -> np.ndarray:
        """The world point a light's direction is taken from.

        A directional light's focal point; for a point light, the object's centre.
        """
        foc = nav.light_world(light, cam)[1]
        view = self.controller.renderer.frame.view
        if light.kind is LightKind.DIRECTIONAL or view is None or not len(view.P):
            return foc
        rot, eye = nav.basis(cam)
        centre = 0.5 * (np.nanmin(view.P, axis=0) + np.nanmax(view.P, axis=0))
        return eye + rot.T @ centre

    def handles(self, scale: float = 1.0) -> list[Handle]:
        """Where each light's handle is drawn, in image pixels.

        ``scale``: image pixels per widget pixel of the viewport drawn in (a
        handle keeps its size on screen, so a scaled-down panel needs more
        room in image pixels).
        """
        cfg = self.controller.scene.config
        cam = cfg.camera
        mask, size = self._coverage()
        centre = self._object_centre(mask, size)
        rot, _ = nav.basis(cam)
        radius = HANDLE_RADIUS_PX * scale
        out = []
        for i, light in enumerate(cfg.lights):
            pos = nav.light_world(light, cam)[0]
            d = pos - self._anchor(light, cam)
            n = float(np.linalg.norm(d))
            d_view = rot @ (d / n) if n > 1e-12 else np.array([0.0, 0.0, 1.0])
            theta = math.acos(min(1.0, max(-1.0, float(d_view[2]))))
            r = layout.ray(mask, size, centre, layout.screen_direction(d_view), radius)
            x, y = layout.place(r, theta, layout.REACH_PX * scale)
            ax, ay = layout.arrow_end(r, radius)
            out.append(Handle(i, x, y, theta < 0.5 * math.pi, ax, ay, r.crowded))
        return out

    def hit(self, x: float, y: float, scale: float = 1.0) -> int | None:
        """The light whose handle is under image point (x, y), if any."""
        best = None
        for h in self.handles(scale):
            d = math.hypot(h.x - x, h.y - y)
            if d <= HANDLE_RADIUS_PX * 1.4 * scale and (best is None or d < best[0]):
                best = (d, h.index)
        return None if best is None else best[1]

    # ----------------------------------------------------------- mouse
    def press(self, vp, event) -> bool:
        if event.button() != Qt.LeftButton or event.modifiers() & Qt.ControlModifier:
            return False
        if not self.controller.display.light_handles:
            return False
        x, y = vp.to_image(event.position())
        hit = self.hit(x, y, vp.image_px_per_widget_px())
        if hit is None:
            return False
        self._grab = hit
        self.controller.select_light(hit)
        self._drag.begin(vp, event, Qt.ClosedHandCursor)
        return True

    def move(self, vp, event) -> bool:
        if self._grab is None:
            return False
        dx, dy = self._drag.step(vp, event)
        if dx != 0.0 or dy != 0.0:
            move_light(self.controller, self._grab, dx, dy)
        return True

    def release(self, vp, _event) -> bool:
        if self._grab is None:
            return False
        self._grab = None
        self._drag.end(vp)
        return True

    def hover(self, vp, event) -> bool:
        if not self.controller.display.light_handles:
            return False
        x, y = vp.to_image(event.position())
        if self.hit(x, y, vp.image_px_per_widget_px()) is not None:
            vp.setCursor(Qt.OpenHandCursor)
        else:
            vp.unsetCursor()
        return False

    # ------------------------------------------------------------ draw
    def draw(self, p: QPainter, vp) -> None:
        if not self.controller.display.light_handles:
            return
        if self.controller.renderer.frame.view is None:
            return
        cfg = self.controller.scene.config
        s = vp.image_px_per_widget_px()
        r = HANDLE_RADIUS_PX * s
        font = QFont(vp.font())
        font.setPointSizeF(font.pointSizeF() * 0.95)
        font.setWeight(QFont.Bold)
        p.setFont(font)
        for i, x, y, front, ax, ay, crowded in self.handles(s):
            light = cfg.lights[i]
            # crowded (the object fills the view along its ray): faint, so it hides little
            p.setOpacity(0.45 if crowded else 1.0)
            c = QColor.fromRgbF(*[min(1.0, max(0.0, v)) for v in light.color])
            selected = i == self.controller.selected_light
            width = theme.line_width(2.5 if selected else 1.5)  # thicker on a projector
            ring = QPen(theme.ACCENT if selected else QColor(20, 20, 20), width)
            ring.setCosmetic(True)
            if not crowded and math.hypot(ax - x, ay - y) > 1.6 * r:
                # the light travels from the handle towards the object
                grey = QColor(255, 255, 255, 200 if front else 110)
                ray = QPen(grey, theme.line_width(1.6), Qt.DashLine)
                ray.setCosmetic(True)
                p.setPen(ray)
                a = math.atan2(ay - y, ax - x)
                p.drawLine(QPointF(x + r * math.cos(a), y + r * math.sin(a)), QPointF(ax, ay))
                self._arrow_head(p, x, y, ax, ay, 7.0 * s, front)
            if light.kind is LightKind.DIRECTIONAL:
                p.setPen(ring)
                p.setBrush(QBrush(c) if front else Qt.NoBrush)
                if not front:
                    hollow = QPen(c, theme.line_width(2.5), Qt.DotLine)
                    hollow.setCosmetic(True)
                    p.setPen(hollow)
                p.drawEllipse(QPointF(x, y), r, r)
            else:
                rays = QPen(c, theme.line_width(2.0))
                rays.setCosmetic(True)
                p.setPen(rays)
                for k in range(8):
                    a = k * math.pi / 4.0
                    p.drawLine(
                        QPointF(x + 0.85 * r * math.cos(a), y + 0.85 * r * math.sin(a)),
                        QPointF(x + 1.0 * r * math.cos(a), y + 1.0 * r * math.sin(a)),
                    )
                p.setPen(ring)
                p.setBrush(QBrush(c))
                p.drawEllipse(QPointF(x, y), 0.7 * r, 0.7 * r)
            dark = front or light.kind is LightKind.POINT
            p.setPen(QColor(15, 15, 15) if dark else QColor(235, 235, 235))
            p.drawText(QRectF(x - r, y - r, 2 * r, 2 * r), Qt.AlignCenter, str(i + 1))
        p.setOpacity(1.0)

    @staticmethod
    def _arrow_head(p, x0, y0, x1, y1, size, front) -> None:
        a = math.atan2(y1 - y0, x1 - x0)
        pen = QPen(QColor(255, 255, 255, 200 if front else 110), theme.line_width(1.6))
        pen.setCosmetic(True)
        p.setPen(pen)
        for da in (2.6, -2.6):
            p.drawLine(
                QPointF(x1, y1), QPointF(x1 + size * math.cos(a + da), y1 + size * math.sin(a + da))
            )
