"""The difference view: software minus VTK as a signed heat map, with legend and figures.

Left: the live software view (drags stay fluid). Right: the heat map of
``software - reference`` per pixel (:func:`viewer.analysis.metrics.compare`,
the channel that differs most, diverging map: red where ours is
brighter, blue where VTK is), pixels that are background in both drawn
dark grey, the colour bar, and the figures over the interior (pixels
away from either silhouette) and the coverage disagreement. The heat map
is computed with the reference: during a drag from its preview (see
:mod:`.preview`), at the preview's resolution, with the figures marked
preliminary, and in full when the hand rests; it always compares two
images of the same frame.
"""

from __future__ import annotations

import time

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QColor, QFont, QPainter
from PySide6.QtWidgets import QLabel, QSizePolicy, QSplitter, QVBoxLayout, QWidget

from . import theme
from .preview import preview_note, resample
from .viewport import ImageViewport, qimage
from .views import ViewPage

HEAT_LABEL = "Difference · software − VTK"
#: The colour scale never ends below this many levels, so that the one-level
#: rounding differences of two correct renderers look faint, not alarming.
MIN_VMAX = 4.0


def difference_image(sw: np.ndarray, ref: np.ndarray, sw_mask, background):
    """(heat map (H, W, 3) uint8, Comparison, Legend) of ``sw - ref``."""
    from ..analysis.metrics import compare, heatmap, legend

    cmp = compare(sw, ref, mask_a=sw_mask, background=background)
    vmax = max(MIN_VMAX, float(np.max(np.abs(cmp.signed))) if cmp.signed.size else 1.0)
    heat = heatmap(cmp.signed, vmax=vmax, signed=True, mask=cmp.mask_a | cmp.mask_b)
    return heat, cmp, legend(vmax, True)


def figures_text(cmp) -> str:
    i = cmp.inside
    psnr = "∞" if np.isinf(i.psnr) else f"{i.psnr:.1f} dB"
    return (
        f"<b>Interior</b> ({i.pixels:,} px): max {i.max:g} · mean {i.mean:.3f} · "
        f"RMSE {i.rmse:.3f} levels · PSNR {psnr}<br>"
        f"<b>Coverage</b>: {cmp.coverage_mismatch:,} px differ "
        f"({100 * cmp.coverage_fraction_of_object:.2f}% of the object)"
    )


class LegendBar(QWidget):
    """The colour bar with its ticks and title."""

    def __init__(self):
        super().__init__()
        self.legend = None
        self._strip = None
        self.setMinimumHeight(64)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Fixed)

    def set_legend(self, legend) -> None:
        self.legend = legend
        self._strip = (np.ascontiguousarray(legend.strip), None)
        self._strip = (self._strip[0], qimage(self._strip[0]))
        self.update()

    def paintEvent(self, _event) -> None:
        p = QPainter(self)
        p.fillRect(self.rect(), theme.WINDOW)
        if self.legend is None:
            return
        m = 16
        bar = QRectF(m, 22, self.width() - 2 * m, 14)
        p.drawImage(bar, self._strip[1])
        p.setPen(theme.TEXT)
        f = QFont(self.font())
        p.setFont(f)
        p.drawText(
            QRectF(m, 0, bar.width(), 20),
            Qt.AlignLeft | Qt.AlignVCenter,
            "software − VTK, 8-bit levels (red: ours brighter)",
        )
        for t, text in self.legend.ticks:
            x = bar.left() + t * bar.width()
            p.drawLine(int(x), int(bar.bottom()), int(x), int(bar.bottom() + 4))
            p.drawText(QRectF(x - 40, bar.bottom() + 4, 80, 20), Qt.AlignCenter, text)


class DifferencePage(ViewPage):
    def __init__(self, ctx):
        super().__init__(ctx)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        split = QSplitter(Qt.Horizontal)
        split.setChildrenCollapsible(False)
        split.addWidget(self.software_viewport())
        right = QWidget()
        col = QVBoxLayout(right)
        col.setContentsMargins(0, 0, 0, 0)
        col.setSpacing(0)
        self.heat = ImageViewport(HEAT_LABEL)
        self.heat.placeholder = "Waiting for the VTK reference..."
        self.heat.backdrop = QColor(40, 40, 40)  # the heat map's own "background in both" grey
        self.heat.add_mouse_handler(ctx.navigation)
        self.heat.add_overlay("preview", self._draw_preview_mark, z=40)
        self._viewports.append(self.heat)
        col.addWidget(self.heat, 1)
        self.legend = LegendBar()
        col.addWidget(self.legend)
        self.figures = QLabel("")
        self.figures.setTextFormat(Qt.RichText)
        self.figures.setWordWrap(True)
        self.figures.setMargin(10)
        self.figures.setStyleSheet(f"background: {QColor(theme.WINDOW).name()};")
        col.addWidget(self.figures)
        split.addWidget(right)
        split.setSizes([1, 1])
        lay.addWidget(split)
        self.comparison = None
        self.preliminary = False  # the comparison on show is of a preview (during a drag)
        self._ref = None

    def render_frame(self):
        stats = self._render_software(self._viewports[0])
        self._mark_reference(self.heat, HEAT_LABEL)
        return [stats], True

    def render_deferred(self):
        c = self.controller
        factor = self.preview_factor()
        shown = self._shown_version == c.reference_version and self.heat.image_array() is not None
        if shown and (factor > 1 or self.preview_size is None):
            return
        t0 = time.perf_counter()
        ref, rendered = self._reference_image(factor)
        sw = c.renderer.frame.image
        if sw is None:
            return
        mask = c.renderer.frame.raster.gbuffer.mask
        if factor > 1:  # a preview: compare at its resolution, ours sampled to it
            size = (ref.shape[1], ref.shape[0])
            sw, mask = resample(sw, size), resample(mask, size)
        if sw.shape != ref.shape:
            return
        heat, cmp, leg = difference_image(sw, ref, mask, c.scene.config.render.background)
        self.comparison = cmp
        self.preliminary = factor > 1
        self.legend.set_legend(leg)
        if factor > 1:
            self.heat.set_image(resample(heat, tuple(c.scene.config.render.size)))
            self.heat.set_label(f"{HEAT_LABEL} · {preview_note(factor)}")
            self.figures.setText(
                f"<b>Preliminary</b> (while dragging: {preview_note(factor)})<br>"
                + figures_text(cmp)
            )
        else:
            self._ref = ref
            self.heat.set_image(heat)
            self.heat.set_label(HEAT_LABEL)
            self.figures.setText(figures_text(cmp))
        self._note_drawn(factor, ref, rendered, t0)

    def images(self):
        return {"software": self._viewports[0].image_array(), "difference": self.heat.image_array()}
