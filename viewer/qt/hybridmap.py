"""Hybrid's methods over the software views (``"hybrid-methods"`` in ``view.overlays``).

Hybrid shading (issue 20) draws each triangle one of two ways, decided by a
proved bound of how far per-pixel Phong could depart from interpolating the
triangle's exact corner colours (:mod:`viewer.render.hybrid`). This layer
tints every triangle by what it got:

* blue: **interpolated** (Gouraud's colours): the bound is under half a level;
* orange: **per pixel** (Phong): the bound is half a level or more (a
  highlight inside, or a curved diffuse shade across a large triangle);
* red: **per pixel, no bound**: N.L changes sign inside (the terminator),
  the colour may clamp at 1, and the other reasons in
  :data:`viewer.render.bounds.REASONS`.

While the view shows hybrid the tints are the very choices of the frame on
show (``Frame.bounds``); with another model they are the choices hybrid
would make on the same G-buffer. In a page of several models (the quad
view, the triptych) only a hybrid view is tinted: the others are there to
be compared untouched. A legend gives each method's share of the covered
pixels.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QColor, QFont, QPainter

from ..analysis.fastmodels import hybrid_choice
from ..render.bounds import BOUNDED, THRESHOLD
from ..scene.schema import Shading
from .viewport import qimage

if TYPE_CHECKING:
    from .tools import AnalysisTools

HYBRID_METHODS = "hybrid-methods"  # its name in the scene's view.overlays
INTERPOLATED, PER_PIXEL, NO_BOUND = range(3)
RGBA = np.array(
    [(60, 140, 255, 115), (255, 160, 30, 125), (235, 45, 45, 140)], np.uint8
)  # per method, over the image
LEGEND = (
    f"interpolated: bound < {THRESHOLD:g} level",
    f"per pixel: bound ≥ {THRESHOLD:g} level",
    "per pixel: no bound",
)


def methods(levels: np.ndarray, reasons: np.ndarray) -> np.ndarray:
    """(t,) int8 per triangle: INTERPOLATED, PER_PIXEL or NO_BOUND (from bound and reason)."""
    out = np.where(reasons == BOUNDED, PER_PIXEL, NO_BOUND).astype(np.int8)
    out[levels < THRESHOLD] = INTERPOLATED
    return out


class HybridMethodLayer:
    """Tints each triangle of the software views by the method hybrid gives it."""

    def __init__(self, tools: AnalysisTools):
        self.tools = tools
        self._key: tuple | None = None
        self._image = None
        self.shares = np.zeros(3)  # of the covered pixels, per method (the legend's numbers)

    @property
    def enabled(self) -> bool:
        return HYBRID_METHODS in self.tools.controller.scene.config.view.overlays

    def toggle(self, on: bool) -> None:
        """Show or hide the tints: the scene's ``view.overlays`` (View > Hybrid's methods)."""
        overlays = self.tools.controller.scene.config.view.overlays
        overlays = [o for o in overlays if o != HYBRID_METHODS] + ([HYBRID_METHODS] if on else [])
        self.tools.controller.apply({"view": {"overlays": overlays}})

    def sync_action(self) -> None:
        a = getattr(self.tools.window, "actions_", {}).get("hybrid_methods")
        if a is not None:
            a.blockSignals(True)
            a.setChecked(self.enabled)
            a.blockSignals(False)

    def method_map(self) -> np.ndarray | None:
        """(H, W) int8 per pixel of the frame on show: its triangle's method (-1: background)."""
        r = self.tools.controller.renderer
        f = r.frame
        if f.raster is None:
            return None
        tri = f.raster.gbuffer.tri
        if f.shading is Shading.HYBRID and f.bounds is not None:
            levels, reasons = f.bounds
            per_tri = methods(levels, reasons)
        else:  # what hybrid would choose on this G-buffer
            ids = np.flatnonzero(f.raster.visible)
            per_tri = np.full(f.raster.front.shape[0], -1, np.int8)
            if ids.size:
                levels, reasons, _ = hybrid_choice(r, ids)
                per_tri[ids] = methods(levels, reasons)
        out = np.full(tri.shape, -1, np.int8)
        covered = tri >= 0
        out[covered] = per_tri[tri[covered]]
        return out

    def _picture(self):
        f = self.tools.controller.renderer.frame
        cfg = self.tools.controller.scene.config
        r = cfg.render
        key = (f.serial if f.shading is Shading.HYBRID else None, f.geometry_serial,
               cfg.lights, tuple(o.material for o in cfg.effective_objects), r.illumination,
               r.renormalize)  # fmt: skip
        if key != self._key:
            m = self.method_map()
            if m is None:
                return None
            rgba = np.zeros((*m.shape, 4), np.uint8)
            covered = m >= 0
            rgba[covered] = RGBA[m[covered]]
            n = max(int(covered.sum()), 1)
            self.shares = np.bincount(m[covered], minlength=3)[:3] / n
            self._image = qimage(rgba)
            self._key = key
        return self._image

    def draw(self, p: QPainter, vp) -> None:
        if not self.enabled:
            return
        shown = getattr(vp, "shading", None)  # a view of several (quad, triptych): its model
        if shown is not None and shown is not Shading.HYBRID:
            return  # the tints would hide what the other models' views are there to show
        size = tuple(self.tools.controller.scene.config.render.size)
        f = self.tools.controller.renderer.frame
        if vp.image_size() != size or f.raster is None:
            return
        if f.raster.gbuffer.tri.shape != (size[1], size[0]):
            return  # the frame and the image on show differ (a resize in flight)
        image = self._picture()
        if image is None:
            return
        p.drawImage(QRectF(0, 0, size[0], size[1]), image)
        self._legend(p, vp)

    def _legend(self, p: QPainter, vp) -> None:
        p.save()
        p.resetTransform()
        p.setFont(QFont(vp.font()))
        fm = p.fontMetrics()
        model = getattr(vp, "shading", None) or self.tools.controller.scene.config.render.shading
        title = "hybrid's method per triangle (of the pixels)"
        if model is not Shading.HYBRID:  # the tints are what hybrid would do, not this picture
            title = "hybrid would give each triangle (of the pixels)"
        rows = [f"{100 * s:4.0f}%  {text}" for s, text in zip(self.shares, LEGEND, strict=True)]
        pad, sw = 8, fm.height() - 4
        w = max(fm.horizontalAdvance(t) for t in [title, *rows]) + 3 * pad + sw
        h = (len(rows) + 1) * fm.height() + 2 * pad
        r = vp.image_rect()
        if vp.height() - r.bottom() >= h + 8:  # a band under the image: the legend goes there
            box = QRectF(r.left() + 8, r.bottom() + 4, w, h)
        else:
            box = QRectF(r.left() + 8, r.bottom() - h - 8, w, h)
        p.fillRect(box, QColor(0, 0, 0, 190))
        p.setPen(QColor(235, 235, 235))
        y = box.top() + pad
        p.drawText(QRectF(box.left() + pad, y, w, fm.height()), Qt.AlignLeft, title)
        for i, text in enumerate(rows):
            y += fm.height()
            c = RGBA[i]
            p.fillRect(
                QRectF(box.left() + pad, y + 2, sw, sw), QColor(int(c[0]), int(c[1]), int(c[2]))
            )
            p.drawText(QRectF(box.left() + 2 * pad + sw, y, w, fm.height()), Qt.AlignLeft, text)
        p.restore()
