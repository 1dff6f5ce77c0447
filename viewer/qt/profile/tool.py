"""The profile line on the scene views: drawn with the mouse in the Profile tool, painted on top.

In the Profile tool (:mod:`viewer.qt.tools`) a left drag on a software or
reference view draws a new line from the press to the cursor; a press near
an end moves that end, a press on the line moves the whole line, and a
click (a press and release within :data:`CLICK_PX`) places the scanline
through that pixel row. Shift snaps the direction to a multiple of 45°. The
line is stored in the scene (``view.profile``, fractions of the image) on
every move, and the profile dock resamples it once per displayed frame.

The painted line has a dark halo so it reads on any shade; a ring marks its
start (distance 0 on the plot) and an arrowhead its end; short amber ticks
mark where it crosses a triangle edge (the vertical lines of the plot), and
a ring follows the plot's hover cursor.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from PySide6.QtCore import QLineF, QPointF, Qt
from PySide6.QtGui import QColor, QPainter, QPen

from ...analysis.profile import distance_to_segment, snap_45
from .. import theme

if TYPE_CHECKING:
    from ..tools import AnalysisTools

CLICK_PX = 4.0  # widget pixels: a press and release closer than this is a click
GRAB_END_PX = 11.0  # widget pixels from an end that grab it
GRAB_LINE_PX = 6.0  # from the line that grab the whole line
LINE = QColor(255, 255, 255)
HALO = QColor(0, 0, 0, 190)
TICK = theme.ACCENT


class ProfileLineTool:
    """Mouse handler (Profile tool) and painter of the profile line, for any scene viewport."""

    def __init__(self, tools: AnalysisTools):
        self.tools = tools
        self._grab: str | None = None  # "new", "p0", "p1" or "move"
        self._press = (0.0, 0.0)  # image pixels
        self._press_widget = QPointF()
        self._line0: tuple[float, float, float, float] | None = None
        self._moved = False

    def _active(self, event) -> bool:
        return (
            self.tools.mode.tool == "profile"
            and event.button() == Qt.LeftButton
            and not event.modifiers() & Qt.ControlModifier
        )

    def _on_handle(self, vp, x, y) -> bool:
        handles = self.tools.window.view_context.handles
        if (
            getattr(vp, "role", None) != "software"
            or not self.tools.controller.display.light_handles
        ):
            return False
        return handles.hit(x, y, vp.image_px_per_widget_px()) is not None

    def _what(self, vp, x, y) -> str:
        """What a press at image point (x, y) grabs."""
        line = self.tools.line.pixels()
        if line is None:
            return "new"
        s = vp.image_px_per_widget_px()
        x0, y0, x1, y1 = line
        d0, d1 = math.hypot(x - x0, y - y0), math.hypot(x - x1, y - y1)
        if min(d0, d1) <= GRAB_END_PX * s:
            return "p0" if d0 <= d1 else "p1"
        if distance_to_segment(x, y, *line) <= GRAB_LINE_PX * s:
            return "move"
        return "new"

    # --------------------------------------------------------------- mouse
    def press(self, vp, event) -> bool:
        if not self._active(event) or vp.image_size() != self.tools.size():
            return False
        x, y = vp.to_image(event.position())
        if self._on_handle(vp, x, y):
            return False  # the light handle takes it
        self._grab = self._what(vp, x, y)
        self._press = (x, y)
        self._press_widget = QPointF(event.position())
        self._line0 = self.tools.line.pixels()
        self._moved = False
        self.tools.scheduler.begin_interaction()
        vp.setCursor(Qt.ClosedHandCursor if self._grab == "move" else Qt.CrossCursor)
        return True

    def move(self, vp, event) -> bool:
        if self._grab is None:
            return False
        d = event.position() - self._press_widget
        if not self._moved and math.hypot(d.x(), d.y()) < CLICK_PX:
            return True
        self._moved = True
        x, y = vp.to_image(event.position())
        w, h = self.tools.size()
        x, y = min(max(x, 0.0), w), min(max(y, 0.0), h)
        shift = bool(event.modifiers() & Qt.ShiftModifier)
        px, py = self._press
        if self._grab == "new":
            if shift:
                x, y = snap_45(px, py, x, y)
            line = (px, py, x, y)
        elif self._grab == "move":
            x0, y0, x1, y1 = self._line0
            dx = min(max(x - px, -min(x0, x1)), w - max(x0, x1))  # the whole line stays inside
            dy = min(max(y - py, -min(y0, y1)), h - max(y0, y1))
            line = (x0 + dx, y0 + dy, x1 + dx, y1 + dy)
        else:
            x0, y0, x1, y1 = self._line0
            if self._grab == "p0":
                if shift:
                    x, y = snap_45(x1, y1, x, y)
                line = (x, y, x1, y1)
            else:
                if shift:
                    x, y = snap_45(x0, y0, x, y)
                line = (x0, y0, x, y)
        self.tools.line.place(*line)
        return True

    def release(self, vp, _event) -> bool:
        if self._grab is None:
            return False
        grab, self._grab = self._grab, None
        if not self._moved and grab == "new":
            self.tools.line.scanline(math.floor(self._press[1]))
        vp.setCursor(Qt.CrossCursor)
        self.tools.scheduler.end_interaction()
        return True

    def hover(self, vp, event) -> bool:
        if self.tools.mode.tool != "profile":
            return False
        x, y = vp.to_image(event.position())
        if self._on_handle(vp, x, y):
            return False  # LightHandles shows its open hand
        what = self._what(vp, x, y)
        vp.setCursor(
            {"move": Qt.OpenHandCursor, "new": Qt.CrossCursor}.get(what, Qt.PointingHandCursor)
        )
        return True

    def double_click(self, _vp, event) -> bool:
        # the second click of a double click is a click: no camera reset in this tool
        return self.tools.mode.tool == "profile" and event.button() == Qt.LeftButton

    # ---------------------------------------------------------------- paint
    def draw(self, p: QPainter, vp) -> None:
        line = self.tools.line.pixels()
        if line is None or vp.image_size() != self.tools.size():
            return
        s = vp.image_px_per_widget_px()
        x0, y0, x1, y1 = line
        a, b = QPointF(x0, y0), QPointF(x1, y1)
        halo = QPen(HALO, theme.line_width(5.0), Qt.SolidLine, Qt.RoundCap)
        halo.setCosmetic(True)
        main = QPen(LINE, theme.line_width(2.0), Qt.SolidLine, Qt.RoundCap)
        main.setCosmetic(True)
        head = self._head(x0, y0, x1, y1, 11.0 * s)
        for pen in (halo, main):
            p.setPen(pen)
            p.setBrush(Qt.NoBrush)
            p.drawLine(a, b)
            p.drawLines(head)
            p.drawEllipse(a, 5.0 * s, 5.0 * s)
        self._draw_ticks(p, s, line)
        cur = self.tools.line.cursor
        if cur is not None:
            ring = QPen(theme.ACCENT, theme.line_width(2.5))
            ring.setCosmetic(True)
            for pen in (halo, ring):
                p.setPen(pen)
                p.drawEllipse(QPointF(*cur), 7.0 * s, 7.0 * s)

    @staticmethod
    def _head(x0, y0, x1, y1, size) -> list[QLineF]:
        if x0 == x1 and y0 == y1:
            return []
        ang = math.atan2(y1 - y0, x1 - x0)
        tip = QPointF(x1, y1)
        return [
            QLineF(tip, QPointF(x1 + size * math.cos(ang + da), y1 + size * math.sin(ang + da)))
            for da in (2.6, -2.6)
        ]

    def _draw_ticks(self, p: QPainter, s: float, line) -> None:
        prof = self.tools.line.profile
        if prof is None or prof.size != self.tools.size() or not len(prof.edges):
            return
        x0, y0, x1, y1 = line
        if max(abs(prof.p0[0] - x0), abs(prof.p0[1] - y0), abs(prof.p1[0] - x1),
               abs(prof.p1[1] - y1)) > 1e-3:  # fmt: skip
            return  # the line moved since it was sampled: the next frame brings the ticks
        length = math.hypot(x1 - x0, y1 - y0)
        if length == 0.0:
            return
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        nx, ny = -uy * 7.0 * s, ux * 7.0 * s
        ticks = []
        for d, kind in zip(prof.edges.distance.tolist(), prof.edges.kind.tolist(), strict=True):
            if kind != "edge":
                continue
            cx, cy = x0 + d * ux, y0 + d * uy
            ticks.append(QLineF(cx - nx, cy - ny, cx + nx, cy + ny))
        pen = QPen(TICK, theme.line_width(2.0))
        pen.setCosmetic(True)
        p.setPen(pen)
        p.drawLines(ticks)
