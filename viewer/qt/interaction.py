"""Mouse gestures -> :mod:`viewer.scene.navigation` -> ``controller.apply``.

One shared camera: every viewport that shows the scene carries the same
:class:`NavigationHandler`, so dragging in any panel moves all of them.

=====================================  ==========================================
gesture                                effect
=====================================  ==========================================
left drag                              orbit about the focal point
right drag, middle drag, Shift+left    pan
wheel                                  dolly
double-click, R                        reset the camera to the scene's own
Ctrl+left drag (anywhere)              move the selected light (directional:
                                       turn it on a sphere; point: view plane)
Ctrl+wheel                             selected point light nearer / farther
left drag on a light handle            grab that light (software views)
=====================================  ==========================================

Deltas are measured in *image* pixels (the renderer's screen space), so a
scaled panel navigates at the same rate as the primary one. Every drag
tells the scheduler it is in progress, which holds the reference back
until the hand rests.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen

from ..scene import navigation as nav
from ..scene.schema import LightKind
from . import theme

HANDLE_RADIUS_PX = 11.0
#: The directional handles sit on a sphere this much larger than the mesh's bounds.
HANDLE_SPHERE = 1.25


class NavigationHandler:
    """Camera orbit / pan / dolly / reset and Ctrl+drag lights, for any scene viewport."""

    def __init__(self, controller, scheduler):
        self.controller = controller
        self.scheduler = scheduler
        self._mode: str | None = None
        self._last = (0.0, 0.0)

    def press(self, vp, event) -> bool:
        button, mods = event.button(), event.modifiers()
        if button == Qt.LeftButton and mods & Qt.ControlModifier:
            mode = "light"
        elif button == Qt.LeftButton and mods & Qt.ShiftModifier:
            mode = "pan"
        elif button in (Qt.RightButton, Qt.MiddleButton):
            mode = "pan"
        elif button == Qt.LeftButton:
            mode = "orbit"
        else:
            return False
        self._mode = mode
        self._last = vp.to_image(event.position())
        self.scheduler.begin_interaction()
        vp.setCursor(Qt.ClosedHandCursor if mode != "light" else Qt.CrossCursor)
        return True

    def move(self, vp, event) -> bool:
        if self._mode is None:
            return False
        x, y = vp.to_image(event.position())
        dx, dy = x - self._last[0], y - self._last[1]
        self._last = (x, y)
        if dx == 0.0 and dy == 0.0:
            return True
        cfg = self.controller.scene.config
        size = tuple(cfg.render.size)
        if self._mode == "orbit":
            partial = nav.orbit_pixels(cfg.camera, dx, dy, size)
        elif self._mode == "pan":
            partial = nav.pan(cfg.camera, dx, dy, size)
        else:
            i = self.controller.selected_light
            partial = nav.rotate_light(i, cfg.lights[i], cfg.camera, dx, dy, size)
        self.controller.apply(partial)
        return True

    def release(self, vp, _event) -> bool:
        if self._mode is None:
            return False
        self._mode = None
        vp.unsetCursor()
        self.scheduler.end_interaction()
        return True

    def wheel(self, _vp, event) -> bool:
        steps = event.angleDelta().y() / 120.0
        if steps == 0.0:
            return False
        cfg = self.controller.scene.config
        self.scheduler.touch()
        if event.modifiers() & Qt.ControlModifier:
            i = self.controller.selected_light
            self.controller.apply(nav.light_depth(i, cfg.lights[i], cfg.camera, steps))
        else:
            self.controller.apply(nav.dolly_steps(cfg.camera, steps))
        return True

    def double_click(self, _vp, event) -> bool:
        if event.button() != Qt.LeftButton:
            return False
        self.controller.reset_camera()
        return True


class Handle(NamedTuple):
    index: int
    x: float
    y: float
    front: bool  # on the near side of the light's focal point
    fx: float  # the light's focal point, projected
    fy: float
    clamped: bool  # outside the image: drawn at its edge


class LightHandles:
    """The lights drawn as handles over a software view, and grabbed with the mouse.

    A directional light's handle sits where its direction meets a sphere
    about its focal point (:data:`HANDLE_SPHERE` times the mesh's bounding
    radius), with a line showing the direction the light travels; filled
    when the handle is on the near side, hollow behind the focal point.
    A point light is drawn as a small sun at its position.
    """

    def __init__(self, controller, scheduler, overlays):
        self.controller = controller
        self.scheduler = scheduler
        self.overlays = overlays  # FrameOverlays: for the mesh's bounding radius
        self._grab: tuple[int, bool] | None = None

    def sphere_radius(self) -> float:
        """The handle sphere: just outside the mesh, but inside the view so it can be grabbed."""
        f = self.controller.renderer.frame
        if f.view is None:
            return 1.0
        cfg = self.controller.scene.config
        w, h = cfg.render.size
        half = 0.5 * min(w, h) * nav.world_per_pixel(cfg.camera, h)  # at the focal point's depth
        return min(HANDLE_SPHERE * self.overlays.bounding_radius(), 0.85 * half)

    def handles(self) -> list[Handle]:
        """Where each light's handle is drawn, in image pixels.

        A handle outside the image is pulled to its edge (``clamped``) and
        drawn as a hollow marker, so an off-screen point light can still be
        seen and grabbed; one behind the eye is not drawn.
        """
        cfg = self.controller.scene.config
        cam, size = cfg.camera, tuple(cfg.render.size)
        radius = self.sphere_radius()
        margin = HANDLE_RADIUS_PX * 1.7
        out = []
        for i, light in enumerate(cfg.lights):
            h = nav.handle_position(light, cam, radius)
            foc = nav.light_world(light, cam)[1]
            (sh, sf), depth = nav.project(cam, size, [h, foc])
            if not np.all(np.isfinite(sh)) or depth[0] <= 0.0:
                continue
            front = depth[0] <= depth[1] if light.kind is LightKind.DIRECTIONAL else True
            fx, fy = (sf if np.all(np.isfinite(sf)) else sh).tolist()
            x = min(max(float(sh[0]), margin), size[0] - margin)
            y = min(max(float(sh[1]), margin), size[1] - margin)
            clamped = (x, y) != (float(sh[0]), float(sh[1]))
            out.append(Handle(i, x, y, bool(front), fx, fy, clamped))
        return out

    def hit(self, x: float, y: float, scale: float = 1.0) -> tuple[int, bool] | None:
        best = None
        for i, hx, hy, front, _fx, _fy, _clamped in self.handles():
            d = math.hypot(hx - x, hy - y)
            if d <= HANDLE_RADIUS_PX * 1.4 * scale and (best is None or d < best[0]):
                best = (d, i, front)
        return None if best is None else (best[1], best[2])

    # ----------------------------------------------------------- mouse
    def press(self, vp, event) -> bool:
        if event.button() != Qt.LeftButton or event.modifiers() & Qt.ControlModifier:
            return False
        if not self.controller.display.light_handles:
            return False
        x, y = vp.to_image(event.position())
        hit = self.hit(x, y, self._scale(vp))
        if hit is None:
            return False
        self._grab = hit
        self.controller.select_light(hit[0])
        self.scheduler.begin_interaction()
        vp.setCursor(Qt.ClosedHandCursor)
        return True

    def move(self, vp, event) -> bool:
        if self._grab is None:
            return False
        i, front = self._grab
        x, y = vp.to_image(event.position())
        cfg = self.controller.scene.config
        light, size = cfg.lights[i], tuple(cfg.render.size)
        partial = nav.aim_light(i, light, cfg.camera, size, x, y, self.sphere_radius(), front)
        self.controller.apply(partial)
        return True

    def release(self, vp, _event) -> bool:
        if self._grab is None:
            return False
        self._grab = None
        vp.unsetCursor()
        self.scheduler.end_interaction()
        return True

    def hover(self, vp, event) -> bool:
        if not self.controller.display.light_handles:
            return False
        x, y = vp.to_image(event.position())
        if self.hit(x, y, self._scale(vp)) is not None:
            vp.setCursor(Qt.OpenHandCursor)
        else:
            vp.unsetCursor()
        return False

    @staticmethod
    def _scale(vp) -> float:
        """Image pixels per widget pixel (handles keep their on-screen size)."""
        t = vp.image_transform()
        return 1.0 / max(t.m11(), 1e-9)

    # ------------------------------------------------------------ draw
    def draw(self, p: QPainter, vp) -> None:
        if not self.controller.display.light_handles:
            return
        if self.controller.renderer.frame.view is None:
            return
        cfg = self.controller.scene.config
        s = self._scale(vp)
        r = HANDLE_RADIUS_PX * s
        font = QFont(vp.font())
        font.setPointSizeF(font.pointSizeF() * 0.95)
        font.setWeight(QFont.Bold)
        p.setFont(font)
        for i, x, y, front, fx, fy, clamped in self.handles():
            light = cfg.lights[i]
            if clamped:
                self._draw_offscreen(p, x, y, r, i, light, vp)
                continue
            c = QColor.fromRgbF(*[min(1.0, max(0.0, v)) for v in light.color])
            selected = i == self.controller.selected_light
            width = theme.line_width(2.5 if selected else 1.5)  # thicker on a projector
            ring = QPen(theme.ACCENT if selected else QColor(20, 20, 20), width)
            ring.setCosmetic(True)
            if light.kind is LightKind.DIRECTIONAL:
                grey = QColor(255, 255, 255, 200 if front else 110)
                ray = QPen(grey, theme.line_width(1.6), Qt.DashLine)
                ray.setCosmetic(True)
                p.setPen(ray)
                # the light travels from the handle towards its focal point
                ex, ey = x + 0.55 * (fx - x), y + 0.55 * (fy - y)
                p.drawLine(QPointF(x, y), QPointF(ex, ey))
                self._arrow_head(p, x, y, ex, ey, 9.0 * s, front)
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
                        QPointF(x + 1.15 * r * math.cos(a), y + 1.15 * r * math.sin(a)),
                        QPointF(x + 1.6 * r * math.cos(a), y + 1.6 * r * math.sin(a)),
                    )
                p.setPen(ring)
                p.setBrush(QBrush(c))
                p.drawEllipse(QPointF(x, y), 0.8 * r, 0.8 * r)
            p.setPen(QColor(15, 15, 15) if front else QColor(235, 235, 235))
            p.drawText(QRectF(x - r, y - r, 2 * r, 2 * r), Qt.AlignCenter, str(i + 1))

    @staticmethod
    def _draw_offscreen(p, x, y, r, i, light, vp) -> None:
        """A light outside the image: a dashed ring at the edge, pointing outwards."""
        c = QColor.fromRgbF(*[min(1.0, max(0.0, v)) for v in light.color])
        pen = QPen(c, theme.line_width(2.0), Qt.DashLine)
        pen.setCosmetic(True)
        p.setPen(pen)
        p.setBrush(QColor(0, 0, 0, 150))
        p.drawEllipse(QPointF(x, y), r, r)
        size = vp.image_size() or (1, 1)
        # outwards: away from the image centre
        a = math.atan2(y - size[1] / 2.0, x - size[0] / 2.0)
        tip = QPointF(x + 1.9 * r * math.cos(a), y + 1.9 * r * math.sin(a))
        for da in (2.5, -2.5):
            p.drawLine(tip, QPointF(tip.x() + 0.8 * r * math.cos(a + da),
                                    tip.y() + 0.8 * r * math.sin(a + da)))  # fmt: skip
        p.setPen(QColor(235, 235, 235))
        p.drawText(QRectF(x - r, y - r, 2 * r, 2 * r), Qt.AlignCenter, str(i + 1))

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
