"""ImageViewport: a plain QWidget that paints an (H, W, 3) uint8 image, with hooks.

No OpenGL: the renderers produce numpy images and the viewport wraps the
array in a QImage (no copy) and paints it. When the image is the
viewport's render size (the normal case: the primary viewport drives
``render.size``) it is drawn 1:1; otherwise it is scaled to fit, keeping
its aspect ratio (a stale frame during a resize, or a secondary panel).

The render size is the widget's size in device pixels, except that it is
never taller than it is wide (:data:`MAX_HEIGHT_PER_WIDTH`): the camera's
view angle is vertical (VTK's ``ViewAngle``), so a tall, narrow panel (a
third of the triptych, half of a side-by-side beside the docks) would
crop the object at the sides. Such a panel shows a square image,
centred, with bands above and below.

Extension points, for the tools built on the app:

overlays
    :meth:`ImageViewport.add_overlay` registers ``draw(painter, viewport)``
    callables painted over the image in ``z`` order. The painter's
    transform maps *image pixel* coordinates (x right, y down, pixel (c, r)
    centred at (c + 0.5, r + 0.5)) to the widget, so an overlay draws in
    the renderer's screen space; use cosmetic pens for widths in device
    pixels.
mouse handlers
    :meth:`ImageViewport.add_mouse_handler` registers objects with any of
    ``press``, ``move``, ``release``, ``wheel``, ``double_click`` and
    ``hover`` methods, each ``(viewport, event) -> bool`` (True = handled).
    Handlers are asked newest first; the one that takes a press receives
    the moves and the release of that drag.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QPointF, QRectF, QSize, Qt, Signal
from PySide6.QtGui import QColor, QFont, QImage, QPainter, QTransform
from PySide6.QtWidgets import QSizePolicy, QWidget

from . import theme

if TYPE_CHECKING:
    from .contexts import MouseHandler

Overlay = Callable[[QPainter, "ImageViewport"], None]

#: The tallest render size, as a multiple of the width (see the module docstring).
MAX_HEIGHT_PER_WIDTH = 1.0


def qimage(array: np.ndarray) -> QImage:
    """A QImage viewing an (H, W, 3) or (H, W, 4) uint8 array (which must outlive it)."""
    a = np.ascontiguousarray(array)
    h, w, c = a.shape
    fmt = QImage.Format_RGB888 if c == 3 else QImage.Format_RGBA8888
    return QImage(a.data, w, h, a.strides[0], fmt)


def qimage_to_array(img: QImage) -> np.ndarray:
    """An (H, W, 3) uint8 copy of a QImage."""
    img = img.convertToFormat(QImage.Format_RGB888)
    w, h, bpl = img.width(), img.height(), img.bytesPerLine()
    buf = np.frombuffer(img.constBits(), dtype=np.uint8, count=bpl * h).reshape(h, bpl)
    return buf[:, : 3 * w].reshape(h, w, 3).copy()


class ImageViewport(QWidget):
    """Paints one image with a label; reports its size in device pixels.

    Signals
    -------
    resized(int, int)
        The size an image should have to be painted 1:1 (device pixels).
    """

    resized = Signal(int, int)

    def __init__(self, label: str = "", parent: QWidget | None = None):
        super().__init__(parent)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setMinimumSize(160, 120)
        self.setMouseTracking(True)
        self.setFocusPolicy(Qt.ClickFocus)
        self.setAttribute(Qt.WA_OpaquePaintEvent)
        self.label = label
        self.caption = ""  # a smaller note along the bottom edge
        self.placeholder = "Rendering..."
        #: what fills the widget around the image: the scene's background, so a
        #: letterboxed image reads as one picture (None: the viewport grey)
        self.backdrop: QColor | None = None
        self._array: np.ndarray | None = None
        self._image: QImage | None = None
        self._overlays: list[tuple[float, str, Overlay]] = []
        self._handlers: list[MouseHandler] = []
        self._grab: MouseHandler | None = None
        self.paints = 0  # paint events, and their total milliseconds (for the benchmark)
        self.paint_ms = 0.0

    # ---------------------------------------------------------------- image
    def set_image(self, array: np.ndarray | None) -> None:
        """Show ``array`` ((H, W, 3) uint8; kept by reference, not copied)."""
        self._array = None if array is None else np.ascontiguousarray(array)
        self._image = None if self._array is None else qimage(self._array)
        self.update()

    def image_array(self) -> np.ndarray | None:
        return self._array

    def image_size(self) -> tuple[int, int] | None:
        return None if self._array is None else (self._array.shape[1], self._array.shape[0])

    def set_label(self, label: str, caption: str | None = None) -> None:
        if label != self.label or (caption is not None and caption != self.caption):
            self.label = label
            if caption is not None:
                self.caption = caption
            self.update()

    def render_size(self) -> tuple[int, int]:
        """What the renderer should produce: the widget's size in device pixels, at most square."""
        dpr = self.devicePixelRatioF()
        w = max(1, round(self.width() * dpr))
        h = max(1, round(self.height() * dpr))
        return w, min(h, max(1, round(w * MAX_HEIGHT_PER_WIDTH)))

    def sizeHint(self) -> QSize:
        return QSize(640, 480)

    # ---------------------------------------------------------- geometry
    def image_rect(self) -> QRectF:
        """Where the image is painted, in widget (logical) coordinates."""
        size = self.image_size()
        if size is None:
            return QRectF(self.rect())
        dpr = self.devicePixelRatioF()
        w, h = size[0] / dpr, size[1] / dpr
        if size != self.render_size():  # not made for this widget: scale to fit
            s = min(self.width() / w, self.height() / h)
            w, h = w * s, h * s
        return QRectF((self.width() - w) / 2.0, (self.height() - h) / 2.0, w, h)

    def image_transform(self) -> QTransform:
        """Image pixel coordinates -> widget coordinates."""
        r = self.image_rect()
        size = self.image_size() or (max(1, self.width()), max(1, self.height()))
        return QTransform(r.width() / size[0], 0, 0, r.height() / size[1], r.x(), r.y())

    def image_px_per_widget_px(self) -> float:
        """Image pixels per widget pixel: how much larger, in image pixels, a mark must be
        drawn to keep its size on screen (1 at 1:1, 2 in a panel shown at half size)."""
        return 1.0 / max(self.image_transform().m11(), 1e-9)

    def to_image(self, pos: QPointF) -> tuple[float, float]:
        """A widget position as (x, y) in image pixel coordinates."""
        inv, _ = self.image_transform().inverted()
        p = inv.map(QPointF(pos))
        return p.x(), p.y()

    def from_image(self, x: float, y: float) -> QPointF:
        return self.image_transform().map(QPointF(x, y))

    def pixel_at(self, pos: QPointF) -> tuple[int, int] | None:
        """The image pixel (column, row) under a widget position, or None outside the image."""
        size = self.image_size()
        if size is None:
            return None
        x, y = self.to_image(pos)
        c, r = math.floor(x), math.floor(y)
        return (c, r) if 0 <= c < size[0] and 0 <= r < size[1] else None

    # ------------------------------------------------------------ overlays
    def add_overlay(self, name: str, draw: Overlay, z: float = 0.0) -> None:
        self.remove_overlay(name)
        self._overlays.append((z, name, draw))
        self._overlays.sort(key=lambda t: t[0])
        self.update()

    def remove_overlay(self, name: str) -> None:
        self._overlays = [o for o in self._overlays if o[1] != name]
        self.update()

    def overlay_names(self) -> list[str]:
        return [o[1] for o in self._overlays]

    # ------------------------------------------------------- mouse handlers
    def add_mouse_handler(self, handler: MouseHandler) -> None:
        if handler not in self._handlers:
            self._handlers.insert(0, handler)

    def remove_mouse_handler(self, handler: MouseHandler) -> None:
        if handler in self._handlers:
            self._handlers.remove(handler)
        if self._grab is handler:
            self._grab = None

    def _dispatch(self, method: str, event) -> bool:
        for h in list(self._handlers):
            fn = getattr(h, method, None)
            if fn is not None and fn(self, event):
                return h
        return None

    def mousePressEvent(self, event) -> None:
        self._grab = self._dispatch("press", event)
        event.accept()

    def mouseMoveEvent(self, event) -> None:
        if self._grab is not None:
            fn = getattr(self._grab, "move", None)
            if fn is not None:
                fn(self, event)
        else:
            self._dispatch("hover", event)
        event.accept()

    def mouseReleaseEvent(self, event) -> None:
        grab, self._grab = self._grab, None
        fn = getattr(grab, "release", None)
        if fn is not None:
            fn(self, event)
        event.accept()

    def mouseDoubleClickEvent(self, event) -> None:
        self._dispatch("double_click", event)
        event.accept()

    def wheelEvent(self, event) -> None:
        self._dispatch("wheel", event)
        event.accept()

    # ------------------------------------------------------------- events
    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self.resized.emit(*self.render_size())

    def paintEvent(self, _event) -> None:
        t0 = time.perf_counter()
        self.paints += 1
        p = QPainter(self)
        backdrop = self.backdrop if self._image is not None and self.backdrop else None
        p.fillRect(self.rect(), backdrop or theme.VIEWPORT_BACKGROUND)
        if self._image is not None:
            r = self.image_rect()
            p.setRenderHint(QPainter.SmoothPixmapTransform, self.image_size() != self.render_size())
            p.drawImage(r, self._image)
            p.save()
            p.setTransform(self.image_transform())
            p.setRenderHint(QPainter.Antialiasing, True)
            try:
                for _z, _name, draw in self._overlays:
                    p.save()
                    try:
                        draw(p, self)
                    finally:
                        p.restore()
            finally:
                p.restore()
        else:
            p.setPen(theme.MUTED)
            p.drawText(self.rect(), Qt.AlignCenter, self.placeholder)
        self._paint_label(p)
        p.end()
        self.paint_ms += 1e3 * (time.perf_counter() - t0)

    def label_lines(self, fm, width: float) -> list[str]:
        """The label broken into lines no wider than ``width`` (device-independent pixels).

        Labels are phrases joined by " · " ("Software · Gouraud ·
        perspective-correct"): a narrow view wraps between phrases, a phrase
        still too wide after its hyphens ("perspective-" / "correct"), and
        never cuts a word with an ellipsis.
        """
        phrases = []
        for part in self.label.split(" · "):
            if fm.horizontalAdvance(part) > width and "-" in part:
                head, _, tail = part.partition("-")
                phrases += [head + "-", tail]
            else:
                phrases.append(part)
        lines: list[str] = []
        for part in phrases:
            joint = "" if lines and lines[-1].endswith("-") else " · "
            trial = f"{lines[-1]}{joint}{part}" if lines else part
            if lines and fm.horizontalAdvance(trial) <= width:
                lines[-1] = trial
            else:
                lines.append(part)
        return lines

    def _paint_label(self, p: QPainter) -> None:
        font = QFont(self.font())
        font.setPointSizeF(font.pointSizeF() * 1.1)
        font.setWeight(QFont.DemiBold)
        pad = 6
        if self.label:
            p.setFont(font)
            fm = p.fontMetrics()
            lines = self.label_lines(fm, self.width() - 16 - 2 * pad)
            w = max(fm.horizontalAdvance(ln) for ln in lines) + 2 * pad
            box = QRectF(8, 8, w, fm.height() * len(lines) + pad)
            p.fillRect(box, QColor(0, 0, 0, 170))
            p.setPen(QColor(245, 245, 245))
            p.drawText(box.adjusted(pad, 0, 0, 0), Qt.AlignLeft | Qt.AlignVCenter, "\n".join(lines))
        if self.caption:
            small = QFont(self.font())
            small.setPointSizeF(small.pointSizeF() * 0.9)
            p.setFont(small)
            fm = p.fontMetrics()
            width = self.width() - 16
            text_rect = fm.boundingRect(
                0, 0, width - 2 * pad, 10_000, Qt.TextWordWrap, self.caption
            )
            h = text_rect.height() + pad
            box = QRectF(8, self.height() - 8 - h, text_rect.width() + 2 * pad, h)
            p.fillRect(box, QColor(0, 0, 0, 150))
            p.setPen(QColor(215, 218, 222))
            p.drawText(box.adjusted(pad, pad / 2, -pad, 0), Qt.TextWordWrap, self.caption)
