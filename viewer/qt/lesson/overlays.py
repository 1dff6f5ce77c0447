"""The lesson overlays: the halfway lines (preset 09) and the near-plane clip vertices (14).

Both are switched by name in the scene's ``view.overlays`` ("halfway",
"clip-vertices"), so a preset opens with them on and Save keeps them; the
geometry comes from the renderer's last frame
(:mod:`viewer.analysis.lesson_geometry`), cached per raster output, so a
light drag with an overlay on costs nothing extra.

* **halfway**: on the most receding edge, from its near vertex to its far
  one, the *halfway scanline* (where screen-space interpolation puts the
  mean of the two vertex values) and the *halfway z* line (where the point
  halfway in view space projects, where the mean belongs), each labelled,
  with the edge and both midpoints marked. Drawn over the software and the
  reference images (same camera, same lines).
* **clip-vertices**: each vertex the clipper made on the near plane, as a
  dot filled with the colour Gouraud computed for it (recomputed, not
  copied), ringed; the cut outline joins them.

A change of ``view.overlays`` renders nothing (view keys never do), so this
module asks the window to repaint when one of its names is switched.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QFontMetricsF, QPainter, QPen

from ...analysis.lesson_geometry import clip_vertices, halfway
from .. import theme

HALFWAY = "halfway"
CLIP_VERTICES = "clip-vertices"
NAMES = (HALFWAY, CLIP_VERTICES)

SCANLINE_COLOR = QColor(90, 215, 255)  # the screen-space line: cyan
DEPTH_COLOR = QColor(255, 176, 59)  # the true midpoint: the app's amber
CLIP_RING = QColor(255, 70, 200)  # magenta: not a colour the lessons' surfaces use


def _pen(color: QColor, width: float, style=Qt.SolidLine) -> QPen:
    pen = QPen(color, theme.line_width(width), style, Qt.RoundCap)
    pen.setCosmetic(True)  # widths in device pixels whatever the image scale
    return pen


class LessonOverlays:
    """Draws the lesson overlays over the viewports of the controller's renderer.

    Parameters
    ----------
    controller
        The SceneController (its scene's ``view.overlays`` and renderer frame).
    repaint
        Called when one of :data:`NAMES` is switched on or off.
    """

    def __init__(self, controller, repaint: Callable[[], None] | None = None):
        self.controller = controller
        self.repaint = repaint
        self._key: tuple | None = None
        self._cache: dict[str, object] = {}
        self._on = self.enabled()
        controller.changed.connect(self._on_changed)
        controller.replaced.connect(self._on_changed)

    # ------------------------------------------------------------ state
    def enabled(self) -> set[str]:
        return set(self.controller.scene.config.view.overlays) & set(NAMES)

    def set_enabled(self, name: str, on: bool) -> None:
        """Switch overlay ``name`` in the scene's ``view.overlays`` (keeps every other name)."""
        overlays = list(self.controller.scene.config.view.overlays)
        if on and name not in overlays:
            overlays.append(name)
        elif not on and name in overlays:
            overlays.remove(name)
        else:
            return
        self.controller.apply({"view": {"overlays": overlays}})

    def _on_changed(self, _changed=None) -> None:
        on = self.enabled()
        if on != self._on:
            self._on = on
            if self.repaint is not None:
                self.repaint()

    # ---------------------------------------------------------- geometry
    def _size(self) -> tuple[int, int]:
        return tuple(self.controller.scene.config.render.size)

    def geometry(self, name: str):
        """The cached Halfway or ClipVertices of the current frame (None if nothing to draw)."""
        f = self.controller.renderer.frame
        if f.raster is None or f.view is None:
            return None
        key = (f.geometry_serial, self._size())
        if key != self._key:
            self._key, self._cache = key, {}
        if name not in self._cache:
            fn = halfway if name == HALFWAY else clip_vertices
            self._cache[name] = fn(f, self._size())
        return self._cache[name]

    # --------------------------------------------------------------- draw
    def draw(self, p: QPainter, vp) -> None:
        """Software viewports: every lesson overlay that is on."""
        self._draw(p, vp, self._on)

    def draw_reference(self, p: QPainter, vp) -> None:
        """The reference shares the camera: the halfway lines hold there too."""
        self._draw(p, vp, self._on & {HALFWAY})

    def _draw(self, p: QPainter, vp, names: set[str]) -> None:
        if not names or vp.image_size() != self._size():
            return  # off, or the image on show is not this frame's (a resize in flight)
        s = vp.image_px_per_widget_px()
        if HALFWAY in names:
            hw = self.geometry(HALFWAY)
            if hw is not None:
                self._draw_halfway(p, vp, hw, s)
        if CLIP_VERTICES in names:
            cv = self.geometry(CLIP_VERTICES)
            if cv is not None:
                self._draw_clip(p, vp, cv, s)

    def _font(self, vp, s: float, bold: bool = True) -> QFont:
        return theme.label_font(vp.font(), 15 * s, bold)  # 15 widget pixels, in image units

    def _tag(
        self,
        p: QPainter,
        x: float,
        y: float,
        text: str,
        color: QColor,
        s: float,
        right: bool = False,
    ) -> QRectF:
        """A label with a dark backing box; its left (or right) edge at x, centred on y."""
        fm = QFontMetricsF(p.font())
        pad = 4 * s
        w, h = fm.horizontalAdvance(text) + 2 * pad, fm.height() + pad
        box = QRectF(x - w if right else x, y - h / 2, w, h)
        iw, ih = self._size()  # kept inside the image, whatever the point
        box.moveLeft(max(min(box.left(), iw - 2 * s - w), 2 * s))  # the start shows, if any
        box.moveTop(max(min(box.top(), ih - 2 * s - h), 2 * s))
        p.setPen(Qt.NoPen)
        p.setBrush(QColor(0, 0, 0, 185))
        p.drawRoundedRect(box, 3 * s, 3 * s)
        p.setPen(color)
        p.drawText(box, Qt.AlignCenter, text)
        return box

    def _draw_halfway(self, p: QPainter, vp, hw, s: float) -> None:
        w, _h = self._size()
        p.setFont(self._font(vp, s))
        # the receding edge and its two ends
        p.setPen(_pen(QColor(255, 255, 255, 200), 1.5, Qt.DashLine))
        p.drawLine(QPointF(*hw.near), QPointF(*hw.far))
        lines = [(hw.screen_mid, hw.span_scanline, SCANLINE_COLOR, "halfway scanline")]
        lines.append((hw.depth_mid, hw.span_depth, DEPTH_COLOR, "halfway z"))
        if not hw.recedes:
            lines = [(hw.screen_mid, hw.span_scanline, SCANLINE_COLOR, "halfway scanline = z")]
        for mid, span, color, _text in lines:
            y = float(mid[1])
            p.setPen(_pen(color, 2.5))
            p.drawLine(QLineF(span[0], y, span[1], y))
            p.setPen(_pen(QColor(15, 15, 15), 1.5))
            p.setBrush(color)
            p.drawEllipse(QPointF(*mid), 5.5 * s, 5.5 * s)
        for pt, text in ((hw.near, "near"), (hw.far, "far")):
            p.setPen(_pen(QColor(15, 15, 15), 1.5))
            p.setBrush(QColor(255, 255, 255))
            p.drawEllipse(QPointF(*pt), 4.5 * s, 4.5 * s)
            label = f"{text} · depth {self._z(hw, text):.1f}"
            self._tag(p, float(pt[0]) + 9 * s, float(pt[1]), label, QColor(235, 235, 235), s)
        # labels at the right end of each line, kept inside the image; the two
        # lines may lie close, so the lower label moves down out of the way
        tags = sorted(lines, key=lambda t: float(t[0][1]))
        last_bottom = -1e9
        mean = self._mean_color(hw)
        for mid, span, color, text in tags:
            y = max(float(mid[1]), last_bottom + 22 * s)
            x = min(float(span[1]) + 8 * s, w - 4 * s)
            right = x > w - 200 * s
            box = self._tag(p, float(span[1]) - 8 * s if right else x, y, text, color, s, right)
            if mean is not None:  # the colour that belongs halfway: which line does it sit on?
                side = 1.2 * box.height()
                swatch = QRectF(box.right() + 4 * s, box.top(), side, box.height())
                if swatch.right() > w:
                    swatch.moveRight(box.left() - 4 * s)
                p.setPen(_pen(QColor(15, 15, 15), 1.0))
                p.setBrush(mean)
                p.drawRect(swatch)
            last_bottom = y
        if mean is not None:
            self._tag(p, w - 8 * s, 16 * s, "■ mean of the near and far vertex colours",
                      QColor(235, 235, 235), s, right=True)  # fmt: skip

    def _mean_color(self, hw) -> QColor | None:
        """Gouraud: the mean of the near and far vertex colours; None for the other models."""
        vc = self.controller.renderer.frame.vertex_colors
        if vc is None or min(hw.ids) < 0:
            return None
        rgb = 0.5 * (vc[0][hw.ids[0]] + vc[0][hw.ids[1]])
        if not np.any(rgb > 0):  # seen from behind: the back-facing colours
            rgb = 0.5 * (vc[1][hw.ids[0]] + vc[1][hw.ids[1]])
        return QColor.fromRgbF(*np.clip(rgb, 0.0, 1.0).tolist())

    @staticmethod
    def _z(hw, which: str) -> float:
        return hw.depth_near if which == "near" else hw.depth_far

    def _draw_clip(self, p: QPainter, vp, cv, s: float) -> None:
        if cv.segments.size:
            p.setPen(_pen(CLIP_RING, 2.0))
            p.drawLines([QLineF(*seg) for seg in cv.segments.tolist()])
        colors = None
        vc = self.controller.renderer.frame.vertex_colors
        if vc is not None:  # Gouraud lit every drawn vertex: the new ones from their own normal
            front, back = vc
            rgb = np.where(np.any(front[cv.ids] > 0, axis=1)[:, None], front[cv.ids], back[cv.ids])
            colors = np.clip(rgb, 0.0, 1.0)
        ring = _pen(CLIP_RING, 2.0)
        r = 5.0 * s
        for k, (x, y) in enumerate(cv.screen.tolist()):
            p.setPen(ring)
            p.setBrush(QColor(255, 255, 255) if colors is None else QColor.fromRgbF(*colors[k]))
            p.drawEllipse(QPointF(x, y), r, r)
        p.setFont(self._font(vp, s))
        n_unique = len({(round(x, 3), round(y, 3)) for x, y in cv.screen.tolist()})
        text = f"{n_unique} new vertices on the near plane"
        w, h = self._size()
        self._tag(p, w - 8 * s, h - 18 * s, text, CLIP_RING.lighter(130), s, right=True)
