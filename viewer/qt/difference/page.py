"""The difference view: software minus VTK as a signed heat map, with legend and figures.

The page is here; its colour bar and the figures' text are in :mod:`.legend`.

Left: the live software view (drags stay fluid). Right: the heat map of
``software - reference`` per pixel (:func:`viewer.analysis.metrics.compare`,
the channel that differs most, diverging map: red where ours is
brighter, blue where VTK is), pixels that are background in both drawn
dark grey, the colour bar, and the figures of
:func:`viewer.analysis.panel.diff_lines`: the scale, the interior's
maximum, how many of its pixels differ and the RMSE, and the coverage.

The colour scale is fixed (+-16 levels by default, chosen in the combo
above the colour bar and used by File > Export too): a scale fitted to
each image would draw one level of rounding noise as strong stripes.
The heat map is computed with the reference: during a drag from its
preview (see :mod:`viewer.analysis.preview`), at the preview's resolution, with the
figures marked preliminary, and in full when the hand rests; it always
compares two images of the same frame.
"""

from __future__ import annotations

import time

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QComboBox,
    QHBoxLayout,
    QLabel,
    QSizePolicy,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from ...analysis.panel import DIFF_SCALE, DIFF_SCALES, diff_heat
from ...analysis.preview import preview_note, resample
from .. import theme
from ..viewport import ImageViewport
from ..views import ViewPage
from .legend import HEAT_LABEL, LegendBar, figures_text


class DifferencePage(ViewPage):
    """The software view beside the heat map; ``scale_changed`` tells the window the new scale."""

    scale_changed = Signal(float)

    def __init__(self, ctx):
        super().__init__(ctx)
        self.vmax = DIFF_SCALE
        self.comparison = None
        self._ref = None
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
        col.addWidget(self._scale_row())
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
        self._split, self._split_even = split, False
        lay.addWidget(split)
        self.preliminary = False  # the comparison on show is of a preview (during a drag)
        self._factor = 1  # the resolution divisor of the reference compared

    def _scale_row(self) -> QWidget:
        row = QWidget()
        row.setStyleSheet(f"background: {QColor(theme.WINDOW).name()};")
        h = QHBoxLayout(row)
        h.setContentsMargins(16, 6, 16, 0)
        label = QLabel("Colour scale")
        self.scale_combo = QComboBox()
        for v in DIFF_SCALES:
            default = " (default)" if v == DIFF_SCALE else ""
            self.scale_combo.addItem(f"±{v:g} levels{default}", v)
        self.scale_combo.setToolTip(
            "The difference drawn at full red or blue (larger ones saturate). Fixed, so that "
            "one level of rounding noise stays faint; File > Export uses the same scale."
        )
        self.scale_combo.setSizePolicy(QSizePolicy.Maximum, QSizePolicy.Fixed)
        self.scale_combo.currentIndexChanged.connect(
            lambda _i: self.set_scale(self.scale_combo.currentData())
        )
        label.setBuddy(self.scale_combo)
        h.addWidget(label)
        h.addWidget(self.scale_combo)
        h.addStretch(1)
        self.scale_combo.setCurrentIndex(self.scale_combo.findData(self.vmax))
        return row

    def set_scale(self, vmax: float) -> None:
        """Draw the heat map on +-``vmax`` levels (one of :data:`DIFF_SCALES`)."""
        vmax = float(vmax)
        k = self.scale_combo.findData(vmax)
        if k < 0:
            return
        self.scale_combo.blockSignals(True)
        self.scale_combo.setCurrentIndex(k)
        self.scale_combo.blockSignals(False)
        if vmax == self.vmax:
            return
        self.vmax = vmax
        if self.comparison is not None:
            self._show(self.comparison)
        self.scale_changed.emit(vmax)

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._even_split()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self._even_split()

    def _even_split(self) -> None:
        """The two halves even, once, when the page first has its real width: a splitter
        laid out at a small size first grows its columns in proportion, not evenly."""
        if not self._split_even and self.isVisible() and self.width() > 400:
            self._split_even = True
            half = self._split.width() // 2
            self._split.setSizes([half, half])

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
        from ...analysis.metrics import compare

        mask = c.renderer.frame.raster.gbuffer.mask
        if factor > 1:  # a preview: compare at its resolution, ours sampled to it
            size = (ref.shape[1], ref.shape[0])
            sw, mask = resample(sw, size), resample(mask, size)
        if sw.shape != ref.shape:
            return
        cmp = compare(sw, ref, mask_a=mask, background=c.scene.config.render.background)
        self.preliminary, self._factor = factor > 1, factor
        if factor == 1:
            self._ref = ref
        self._show(cmp)
        self._note_drawn(factor, ref, rendered, t0)

    def _show(self, cmp) -> None:
        from ...analysis.metrics import legend

        self.comparison = cmp
        heat = diff_heat(cmp, self.vmax)
        self.legend.set_legend(legend(self.vmax, True))
        if self.preliminary:
            note = preview_note(self._factor)
            self.heat.set_image(resample(heat, tuple(self.controller.scene.config.render.size)))
            self.heat.set_label(f"{HEAT_LABEL} · {note}")
            self.figures.setText(
                f"<b>Preliminary</b> (while dragging: {note})<br>" + figures_text(cmp, self.vmax)
            )
        else:
            self.heat.set_image(heat)
            self.heat.set_label(HEAT_LABEL)
            self.figures.setText(figures_text(cmp, self.vmax))

    def images(self):
        return {"software": self._viewports[0].image_array(), "difference": self.heat.image_array()}

    def reference_image(self):
        """The VTK image the heat map was computed from (not on show itself)."""
        return self._ref
