"""The stepper's board: one triangle on a grid of large pixels, drawn as the lecture draws it.

What is on the board at step k of a :class:`~viewer.analysis.stepper.ScanConversion`:

* every pixel written by steps 0..k in its colour; covered pixels still to
  come in a lighter grey with a dot at their centre (coverage is decided at
  the centre), uncovered pixels dark;
* the triangle, its three vertices (draggable) filled with their shade
  (Gouraud) or carrying their normal as an arrow (Phong: the normal's x, y
  in the image plane, so a normal facing the viewer is a short arrow);
* on the current scanline ``y = r + 0.5``: the active edges, P on the
  left and Q on the right with their x, the trail of P and Q on the
  scanlines before (the incremental steps down each edge), the span from P
  to Q, and the pixel X being written, ringed in amber.

Grid coordinates are the renderer's screen space: x right, y down, pixel
(c, r) the square [c, c + 1) x [r, r + 1) centred at (c + 0.5, r + 0.5).
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QColor, QFont, QFontMetricsF, QImage, QPainter, QPen, QPolygonF
from PySide6.QtWidgets import QSizePolicy, QWidget

from ...analysis.stepper_context import StepContext, step_context
from ...render.illumination import to_8bit
from ...scene.schema import Shading
from .. import theme
from ..viewport import qimage_to_array

P_COLOR = QColor(90, 215, 255)  # P, the left end of the span, and its edge: cyan
Q_COLOR = QColor(255, 120, 205)  # Q, the right end: pink
X_COLOR = theme.ACCENT  # the pixel being written, the current vertex: amber
UNCOVERED = QColor(27, 28, 31)
TO_COME = QColor(52, 55, 61)
GRID_LINE = QColor(78, 82, 90)
EDGE = QColor(235, 238, 242)
HIT_RADIUS = 0.6  # cells: how near a press must be to grab a vertex
ARROW = 1.8  # cells per unit of a normal's image-plane length


def qcolor(c) -> QColor:
    r, g, b = to_8bit(c).tolist()
    return QColor(r, g, b)


class StepperCanvas(QWidget):
    """Paints the board and lets the user drag the triangle's vertices.

    Signals
    -------
    resized(int, int)
        For the main window's page protocol; never emitted: the stepper
        does not render the scene, so it asks for no render size.
    vertex_pressed(int), vertex_moved(int, float, float), vertex_released(int)
        A vertex drag, in grid coordinates.
    """

    resized = Signal(int, int)
    vertex_pressed = Signal(int)
    vertex_moved = Signal(int, float, float)
    vertex_released = Signal(int)

    def __init__(self, page):
        super().__init__()
        self.page = page
        self.conv = None
        self.k = 0
        self.ctx: StepContext | None = None
        self._grab: int | None = None
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setMinimumSize(320, 320)
        self.setFocusPolicy(Qt.StrongFocus)
        self.setMouseTracking(True)
        self.setAttribute(Qt.WA_OpaquePaintEvent)

    # --------------------------------------------------------- page protocol
    def render_size(self) -> tuple[int, int]:
        """The scene's render size, unchanged: nothing here renders the scene."""
        return tuple(self.page.controller.scene.config.render.size)

    def image_array(self) -> np.ndarray:
        """What the board shows, as an (H, W, 3) uint8 array (exports, tests)."""
        return qimage_to_array(self.grab().toImage().convertToFormat(QImage.Format_RGB888))

    def set_state(self, conv, k: int) -> None:
        self.conv, self.k = conv, k
        self.ctx = step_context(conv, k) if conv is not None and conv.steps else None
        self.update()

    # ------------------------------------------------------------ geometry
    def grid_rect(self) -> QRectF:
        """Where the grid is drawn (widget coordinates), square cells, room for the numbers."""
        w, h = self.conv.grid if self.conv is not None else (16, 16)
        margin = 10.0
        cell = min(
            (self.width() - 2 * margin) / (w + 1.0), (self.height() - 2 * margin) / (h + 1.0)
        )
        cell = max(cell, 4.0)
        x0 = (self.width() - (w + 1.0) * cell) / 2.0 + cell  # one cell for the row numbers
        y0 = (self.height() - (h + 1.0) * cell) / 2.0 + cell  # and for the column numbers
        return QRectF(x0, y0, w * cell, h * cell)

    def cell(self) -> float:
        return self.grid_rect().width() / (self.conv.grid[0] if self.conv is not None else 16)

    def from_grid(self, x: float, y: float) -> QPointF:
        r, c = self.grid_rect(), self.cell()
        return QPointF(r.x() + x * c, r.y() + y * c)

    def to_grid(self, pos: QPointF) -> tuple[float, float]:
        r, c = self.grid_rect(), self.cell()
        return (pos.x() - r.x()) / c, (pos.y() - r.y()) / c

    def cell_colors(self) -> np.ndarray:
        """(H, W, 3) int: the 8-bit colour each written pixel is filled with; -1 elsewhere."""
        w, h = self.conv.grid
        out = np.full((h, w, 3), -1, dtype=int)
        img = self.conv.image_at(self.k)
        done = ~np.isnan(img[..., 0])
        out[done] = to_8bit(img[done])
        return out

    def vertex_at(self, pos: QPointF) -> int | None:
        if self.conv is None:
            return None
        x, y = self.to_grid(pos)
        d = np.hypot(self.conv.screen[:, 0] - x, self.conv.screen[:, 1] - y)
        i = int(np.argmin(d))
        return i if d[i] <= HIT_RADIUS else None

    # --------------------------------------------------------------- mouse
    def mousePressEvent(self, event) -> None:
        self.setFocus(Qt.MouseFocusReason)
        i = self.vertex_at(event.position()) if event.button() == Qt.LeftButton else None
        if i is not None:
            self._grab = i
            self.setCursor(Qt.ClosedHandCursor)
            self.vertex_pressed.emit(i)
        event.accept()

    def mouseMoveEvent(self, event) -> None:
        if self._grab is not None:
            x, y = self.to_grid(event.position())
            self.vertex_moved.emit(self._grab, x, y)
        elif self.vertex_at(event.position()) is not None:
            self.setCursor(Qt.OpenHandCursor)
        else:
            self.unsetCursor()
        event.accept()

    def mouseReleaseEvent(self, event) -> None:
        if self._grab is not None:
            i, self._grab = self._grab, None
            self.setCursor(Qt.OpenHandCursor)
            self.vertex_released.emit(i)
        event.accept()

    # ---------------------------------------------------------------- keys
    def event(self, e) -> bool:
        # the stepper's keys win over any window shortcut while the board has focus
        if e.type() == QEvent.ShortcutOverride and self.page.handles_key(e):
            e.accept()
            return True
        return super().event(e)

    def keyPressEvent(self, event) -> None:
        if not self.page.key(event):
            super().keyPressEvent(event)

    # --------------------------------------------------------------- paint
    def paintEvent(self, _event) -> None:
        p = QPainter(self)
        p.fillRect(self.rect(), theme.VIEWPORT_BACKGROUND)
        if self.conv is None:
            p.end()
            return
        p.setRenderHint(QPainter.Antialiasing, True)
        c = self.cell()
        r = self.grid_rect()
        p.translate(r.x(), r.y())
        p.scale(c, c)  # from here on: grid coordinates
        self._paint_cells(p)
        self._paint_numbers(p, c)
        self._paint_triangle(p, c)
        if self.ctx is not None and self.ctx.row >= 0:
            self._paint_scanline(p, c)
        self._paint_vertices(p, c)
        p.end()

    def _pen(self, color: QColor, width_px: float, style=Qt.SolidLine) -> QPen:
        pen = QPen(color, width_px, style, Qt.RoundCap, Qt.RoundJoin)
        pen.setCosmetic(True)
        return pen

    def _font(self, c: float, scale: float = 0.34, bold: bool = True) -> QFont:
        """A font ``scale`` cells high, in grid units (the painter is scaled by the cell)."""
        return theme.label_font(self.font(), min(max(scale * c, 11.0), 30.0), bold)

    def _text(
        self,
        p: QPainter,
        c: float,
        x: float,
        y: float,
        text: str,
        color: QColor,
        align=Qt.AlignCenter,
        scale: float = 0.34,
        box: bool = False,
    ) -> None:
        """Text centred (or aligned) at grid (x, y), drawn unscaled so it stays crisp."""
        p.save()
        p.scale(1.0 / c, 1.0 / c)  # back to pixels
        font = self._font(c, scale)
        p.setFont(font)
        fm = QFontMetricsF(font)
        w, h = fm.horizontalAdvance(text) + 8, fm.height() + 2
        px, py = x * c, y * c
        left = px - w / 2 if align & Qt.AlignHCenter else (px if align & Qt.AlignLeft else px - w)
        rect = QRectF(left, py - h / 2, w, h)
        origin = self.grid_rect().topLeft()  # kept inside the widget
        rect.moveLeft(min(max(rect.left(), 2 - origin.x()), self.width() - origin.x() - w - 2))
        rect.moveTop(min(max(rect.top(), 2 - origin.y()), self.height() - origin.y() - h - 2))
        if box:
            p.setPen(Qt.NoPen)
            p.setBrush(QColor(0, 0, 0, 190))
            p.drawRoundedRect(rect, 4, 4)
        p.setPen(color)
        p.drawText(rect, Qt.AlignCenter, text)
        p.restore()

    def _paint_cells(self, p: QPainter) -> None:
        conv = self.conv
        w, h = conv.grid
        colors = self.cell_colors()
        p.setPen(Qt.NoPen)
        for row in range(h):
            for col in range(w):
                if colors[row, col, 0] >= 0:
                    p.setBrush(QColor(*colors[row, col].tolist()))
                elif conv.mask[row, col]:
                    p.setBrush(TO_COME)
                else:
                    p.setBrush(UNCOVERED)
                p.drawRect(QRectF(col, row, 1.0, 1.0))
        p.setPen(self._pen(GRID_LINE, 1.0))
        for x in range(w + 1):
            p.drawLine(QPointF(x, 0), QPointF(x, h))
        for y in range(h + 1):
            p.drawLine(QPointF(0, y), QPointF(w, y))
        # the centres still to come: coverage is decided there
        p.setPen(Qt.NoPen)
        p.setBrush(QColor(150, 155, 165))
        for row, col in zip(*np.nonzero(conv.mask & (colors[..., 0] < 0)), strict=True):
            p.drawEllipse(QPointF(col + 0.5, row + 0.5), 0.06, 0.06)

    def _paint_numbers(self, p: QPainter, c: float) -> None:
        w, h = self.conv.grid
        row = self.ctx.row if self.ctx is not None else -1
        for x in range(w):
            self._text(p, c, x + 0.5, -0.5, str(x), theme.MUTED, scale=0.3)
        for y in range(h):
            color = X_COLOR if y == row else theme.MUTED
            self._text(p, c, -0.5, y + 0.5, str(y), color, scale=0.3)

    def _paint_triangle(self, p: QPainter, c: float) -> None:
        xy = self.conv.corners
        p.setBrush(Qt.NoBrush)
        p.setPen(self._pen(EDGE, 2.0))
        p.drawPolygon(QPolygonF([QPointF(*v) for v in xy.tolist()]))
        ctx = self.ctx
        if ctx is None or ctx.row < 0:
            return
        for j, color in ((ctx.p, P_COLOR), (ctx.q, Q_COLOR)):
            if j < 0:
                continue
            a, b = self.conv.steps[j].edge
            p.setPen(self._pen(color, 4.5))
            p.drawLine(QPointF(*xy[a]), QPointF(*xy[b]))

    def _paint_scanline(self, p: QPainter, c: float) -> None:
        conv, ctx = self.conv, self.ctx
        w, _h = conv.grid
        y = ctx.row + 0.5
        p.setPen(self._pen(X_COLOR, 1.5, Qt.DashLine))
        p.drawLine(QPointF(0, y), QPointF(w, y))
        # the trail: P and Q on the scanlines already done, one incremental step apart
        for s in conv.steps[: ctx.k + 1]:
            if s.kind == "edge" and s.row < ctx.row:
                p.setPen(Qt.NoPen)
                p.setBrush(P_COLOR if s.side == "P" else Q_COLOR)
                p.drawEllipse(QPointF(s.x, s.y), 0.09, 0.09)
        ends = [(ctx.p, "P", P_COLOR), (ctx.q, "Q", Q_COLOR)]
        if ctx.span >= 0 and ctx.p >= 0 and ctx.q >= 0:
            p.setPen(self._pen(QColor(255, 255, 255, 150), 5.0))
            p.drawLine(QPointF(conv.steps[ctx.p].x, y), QPointF(conv.steps[ctx.q].x, y))
        if ctx.pixel >= 0:
            s = conv.steps[ctx.pixel]
            p.setBrush(Qt.NoBrush)
            p.setPen(self._pen(X_COLOR, 4.0))
            p.drawRect(QRectF(s.col, s.row, 1.0, 1.0))
            p.setPen(Qt.NoPen)
            p.setBrush(X_COLOR)
            p.drawEllipse(QPointF(s.x, s.y), 0.1, 0.1)
            self._arrow(p, s.x, s.y, s.value, X_COLOR)
            self._text(p, c, s.x, s.row - 0.45, "X", X_COLOR, scale=0.36, box=True)
        elif ctx.span >= 0:
            s = conv.steps[ctx.span]
            p.setBrush(Qt.NoBrush)
            p.setPen(self._pen(X_COLOR, 2.5, Qt.DotLine))
            p.drawRect(QRectF(s.col, s.row, 1.0, 1.0))
        for j, name, color in ends:
            if j < 0:
                continue
            s = conv.steps[j]
            p.setPen(self._pen(QColor(10, 10, 10), 1.5))
            p.setBrush(color)
            p.drawEllipse(QPointF(s.x, y), 0.17, 0.17)
            self._arrow(p, s.x, y, s.value, color)
            current = j == ctx.k
            label = f"{name}  x = {s.x:.2f}"
            # P's label to the left of the span, Q's to the right, below the line
            align = Qt.AlignRight if name == "P" else Qt.AlignLeft
            dx = -0.3 if name == "P" else 0.3
            self._text(
                p,
                c,
                s.x + dx,
                y + 0.62,
                label,
                color if not current else X_COLOR,
                align=align,
                scale=0.32,
                box=True,
            )
            if conv.shading is Shading.GOURAUD:
                p.setPen(self._pen(QColor(10, 10, 10), 1.0))
                p.setBrush(qcolor(s.value))
                p.drawRect(QRectF(s.x - 0.16, y - 0.62, 0.32, 0.32))

    def _arrow(self, p: QPainter, x: float, y: float, value, color: QColor) -> None:
        """Phong: the (interpolated) normal's image-plane part as an arrow from (x, y)."""
        if self.conv.shading is not Shading.PHONG:
            return
        nx, ny = float(value[0]), float(value[1])
        ex, ey = x + ARROW * nx, y - ARROW * ny  # screen y is down, view y up
        length = math.hypot(ex - x, ey - y)
        p.setPen(self._pen(color, 2.5))
        p.drawLine(QPointF(x, y), QPointF(ex, ey))
        if length > 0.15:
            a = math.atan2(ey - y, ex - x)
            for da in (2.6, -2.6):
                p.drawLine(
                    QPointF(ex, ey),
                    QPointF(ex + 0.22 * math.cos(a + da), ey + 0.22 * math.sin(a + da)),
                )

    def _paint_vertices(self, p: QPainter, c: float) -> None:
        conv, ctx = self.conv, self.ctx
        for i, (x, y) in enumerate(conv.corners.tolist()):
            current = ctx is not None and ctx.vertex == i
            if conv.shading is Shading.GOURAUD:
                fill = qcolor(conv.shades[i])
            else:
                fill = QColor(200, 203, 210)
                self._arrow(p, x, y, conv.normals[i], QColor(255, 255, 255))
            p.setPen(
                self._pen(X_COLOR if current else QColor(255, 255, 255), 4.0 if current else 2.0)
            )
            p.setBrush(fill)
            p.drawEllipse(QPointF(x, y), 0.34, 0.34)
            dark = fill.lightnessF() > 0.55
            ink = QColor(15, 15, 15) if dark else QColor(250, 250, 250)
            self._text(p, c, x, y, str(i + 1), ink, scale=0.36)
            if current:
                self._text(p, c, x, y - 0.75, f"({x:.2f}, {y:.2f})", X_COLOR, scale=0.32, box=True)
