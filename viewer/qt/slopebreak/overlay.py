"""The slope-break map over the software views (``"slope-breaks"`` in ``view.overlays``).

Where the luminance's slope jumps across a triangle edge the eye sees a
Mach band; :func:`viewer.analysis.slopebreak.slope_breaks` measures that
jump exactly at every boundary between two triangles. This layer draws
the map of the model each software view shows, on one fixed colour scale
(:attr:`SlopeBreakLayer.scale`) so flat, Gouraud and Phong can be compared
at a glance: Gouraud lights up along every edge, Phong barely, and flat
has no slopes to break, only *steps*, which ``kind="value"`` (and
``"auto"`` for flat) shows instead.

The exact map costs more than a frame for Gouraud and Phong at a
window's size, so it is computed after the frame settles (no
frame for :data:`viewer.qt.scheduler.SETTLE_MS` and the hand at rest), never
during a drag. While a light moves the old map stays on show: the edges
have not moved, only the sizes of the breaks lag. While the camera moves
the map is hidden, as it would no longer line up with the image.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QLinearGradient, QPainter

from ...analysis.keys import geometry_key, scene_key
from ...analysis.slopebreak import OVERLAY_STOPS, overlay, slope_breaks
from ...scene.schema import Shading
from ..viewport import qimage

if TYPE_CHECKING:
    from ..tools import AnalysisTools

SLOPE_BREAKS = "slope-breaks"  # its name in the scene's view.overlays
KINDS = ("auto", "slope", "value")
UNITS = {"slope": "levels/px", "value": "levels"}
TITLES = {"slope": "slope break |Δ dL/ds|", "value": "value jump |ΔL|"}


@dataclass
class _Entry:
    scene: tuple  # scene_key the map was computed for
    geometry: tuple  # geometry_key: the map lines up with any image of this G-buffer
    maps: dict  # "slope" / "value": (H, W) float32, the two maps of the SlopeBreaks
    ms: float
    style: tuple | None = None  # (kind, vmax, opacity) of the picture below
    rgba: np.ndarray | None = None
    image: object = None


class SlopeBreakLayer:
    """Computes (deferred) and draws the slope-break map of each software view's model."""

    def __init__(self, tools: AnalysisTools):
        self.tools = tools
        self.kind = "auto"
        #: full colour at this many levels per pixel (slope) or levels (value)
        self.scale = {"slope": 1.0, "value": 12.0}
        self.opacity = 0.95
        self._cache: dict[Shading, _Entry] = {}
        self.last_ms: dict[Shading, float] = {}

    @property
    def enabled(self) -> bool:
        """Whether the scene asks for the map (``"slope-breaks"`` in ``view.overlays``)."""
        return SLOPE_BREAKS in self.tools.controller.scene.config.view.overlays

    def toggle(self, on: bool) -> None:
        """Show or hide the map: the scene's ``view.overlays`` (the Tools toolbar's button)."""
        overlays = self.tools.controller.scene.config.view.overlays
        overlays = [o for o in overlays if o != SLOPE_BREAKS] + ([SLOPE_BREAKS] if on else [])
        self.tools.controller.apply({"view": {"overlays": overlays}})

    def sync_action(self) -> None:
        """Check the window's ``slope_breaks`` action as the scene says."""
        a = getattr(self.tools.window, "actions_", {}).get("slope_breaks")
        if a is not None:
            a.blockSignals(True)
            a.setChecked(self.enabled)
            a.blockSignals(False)

    def kind_for(self, shading: Shading) -> str:
        if self.kind == "auto":
            return "value" if shading is Shading.FLAT else "slope"
        return self.kind

    def models(self) -> set[Shading]:
        """The shading models the page's software views show."""
        cur = self.tools.controller.scene.config.render.shading
        return {
            getattr(vp, "shading", None) or cur for vp in self.tools.scene_viewports("software")
        }

    def stale(self) -> list[Shading]:
        key = scene_key(self.tools.controller.scene.config)
        return [m for m in self.models() if m not in self._cache or self._cache[m].scene != key]

    # --------------------------------------------------------------- timing
    def on_frame(self) -> None:
        """After a frame: if the map is out of date, the settle timer computes it."""
        if not self.enabled:
            self._cache.clear()  # off: nothing kept
        elif self.stale():
            self.tools.settle_later()

    def settled(self) -> None:
        """The hand rests: compute the maps that are out of date."""
        if not self.enabled:
            return
        cfg = self.tools.controller.scene.config
        r = self.tools.controller.renderer
        todo = self.stale()
        if not todo:
            return
        gk = geometry_key(cfg)
        self._cache = {m: e for m, e in self._cache.items() if e.geometry == gk}
        if (
            r.frame.raster is None
            or r.frame.raster.gbuffer.tri.shape != tuple(cfg.render.size)[::-1]
        ):
            return  # no frame of this scene yet: the next frame re-arms the timer
        for m in todo:
            t0 = time.perf_counter()
            sb = slope_breaks(r, m, method="analytic")
            ms = 1e3 * (time.perf_counter() - t0)
            # keep the two (H, W) maps only: the boundary arrays are ten times as large
            maps = {k: getattr(sb, k).astype(np.float32) for k in ("slope", "value")}
            self._cache[m] = _Entry(scene_key(cfg), geometry_key(cfg), maps, ms)
            self.last_ms[m] = ms
        self.tools.repaint()

    def restyle(self) -> None:
        """The kind, scale or opacity changed: the pictures are redrawn from the cached maps."""
        for e in self._cache.values():
            e.style = None
        self.tools.repaint()

    def compute_now(self) -> None:
        """Compute what is out of date at once (tests, exports)."""
        self.settled()

    # ----------------------------------------------------------------- paint
    def _picture(self, m: Shading, e: _Entry):
        kind = self.kind_for(m)
        style = (kind, self.scale[kind], self.opacity)
        if e.style != style:
            e.rgba = overlay(e.maps[kind], self.scale[kind], self.opacity)
            e.image = qimage(e.rgba)
            e.style = style
        return e.image

    def draw(self, p: QPainter, vp) -> None:
        if not self.enabled:
            return
        cfg = self.tools.controller.scene.config
        size = tuple(cfg.render.size)
        if vp.image_size() != size:
            return
        m = getattr(vp, "shading", None) or cfg.render.shading
        e = self._cache.get(m)
        if e is None or e.geometry != geometry_key(cfg):
            return  # not computed yet, or the camera moved: it would not line up
        p.drawImage(QRectF(0, 0, size[0], size[1]), self._picture(m, e))
        self._legend(p, vp, m, e)

    def _legend(self, p: QPainter, vp, m: Shading, e: _Entry) -> None:
        kind = self.kind_for(m)
        p.save()
        p.resetTransform()
        font = QFont(vp.font())
        p.setFont(font)
        fm = p.fontMetrics()
        title = f"{TITLES[kind]} · {m.value}"
        scale = f"0 … {self.scale[kind]:g} {UNITS[kind]}"
        pad, bar_w, bar_h = 8, 150, 10
        w = max(fm.horizontalAdvance(title), bar_w + fm.horizontalAdvance(scale) + 8) + 2 * pad
        h = fm.height() + bar_h + 3 * pad
        r = vp.image_rect()
        if vp.height() - r.bottom() >= h + 8:  # a band under the image: the legend goes there
            box = QRectF(r.right() - w - 8, r.bottom() + 4, w, h)
        else:
            box = QRectF(r.right() - w - 8, r.bottom() - h - 8, w, h)
        p.fillRect(box, QColor(0, 0, 0, 170))
        p.setPen(QColor(235, 235, 235))
        p.drawText(
            QRectF(box.left() + pad, box.top() + pad / 2, w, fm.height()), Qt.AlignLeft, title
        )
        bar = QRectF(box.left() + pad, box.top() + pad + fm.height(), bar_w, bar_h)
        grad = QLinearGradient(QPointF(bar.left(), 0), QPointF(bar.right(), 0))
        for t, rgb in OVERLAY_STOPS:
            grad.setColorAt(t, QColor(*rgb))
        p.fillRect(bar, grad)
        p.drawText(
            QRectF(bar.right() + 8, bar.top() - 4, w, bar_h + 8),
            Qt.AlignLeft | Qt.AlignVCenter,
            scale,
        )
        p.restore()
