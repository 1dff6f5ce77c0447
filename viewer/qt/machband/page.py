"""The Mach-band view: the illusion on its own, without any shading (View > Mode, Ctrl+6).

Registered by :mod:`.views` (which imports this module on the mode's first use).

Two classic stimuli (:mod:`viewer.analysis.machband`), each drawn 1:1 at
the width of the page and, right under it on the same pixel axis, its
luminance (what is there) and the perceived brightness of the
difference-of-Gaussians lateral-inhibition model
(:mod:`viewer.analysis.perception`, the parameters shared with the profile
dock):

* the stepped strip (Chevreul's staircase): each uniform step looks
  lighter at its darker neighbour and darker at its lighter one, so the
  model's curve is scalloped although the luminance is flat on each step;
* the ramp to a plateau (Mach's own stimulus): a bright band where the ramp
  meets the light plateau and a dark band where it leaves the dark one,
  although the luminance has no extremum there, only a change of slope,
  which is what Gouraud shading draws at every triangle edge.

The widths are in screen pixels: how wide the bands look depends on how
far the viewer sits from the screen, so a class can widen σs until the
model's bands match what they see. The markers on each plot are the
stimulus's features (the steps, the two knees); the labels name the
extremes of the perceived curve beside the knees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSizePolicy,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from ...analysis.machband import ramp_plateau, stepped_strip
from .. import plots, theme
from ..viewport import ImageViewport
from ..views import ViewPage
from ..widgets import LabeledSlider
from .perception import perception_for

STRIP_HEIGHT = 100  # pixels of each stimulus on screen
AXIS_WIDTH = 64  # the plots' left axis; the stimuli are inset by as much, to line up
RIGHT_MARGIN = 12


class _Demo:
    """One stimulus: its viewport, and its plot on the same x axis (pixels)."""

    def __init__(self, title: str, make):
        self.make = make
        self.stimulus = None
        self.viewport = ImageViewport(title)
        self.viewport.setMinimumHeight(STRIP_HEIGHT)
        self.viewport.setMaximumHeight(STRIP_HEIGHT)
        self.viewport.backdrop = QColor(20, 21, 23)
        self.description = QLabel("")
        self.description.setWordWrap(True)
        self.description.setStyleSheet(f"color: {theme.MUTED.name()};")
        self.glw = pg.GraphicsLayoutWidget()
        self.glw.setMinimumHeight(210)
        self.glw.ci.setContentsMargins(0, 4, RIGHT_MARGIN, 2)
        self.plot = self.glw.addPlot(row=0, col=0)
        plots.style_plot(self.plot, "", "levels")
        # the bands on their own scale: what the model adds to the luminance
        self.bands = self.glw.addPlot(row=1, col=0)
        plots.style_plot(self.bands, "x (pixels, the stimulus above)", "P − L")
        self.glw.ci.layout.setRowStretchFactor(0, 3)
        self.glw.ci.layout.setRowStretchFactor(1, 2)
        self.bands.setXLink(self.plot)
        for p in (self.plot, self.bands):
            p.getAxis("left").setWidth(AXIS_WIDTH)
            p.setMouseEnabled(x=False, y=False)
        self.legend = plots.legend(self.plot, offset=(10, 6))  # top left: the curves rise
        self.lum = self.plot.plot(name="luminance (what is there)")
        self.per = self.plot.plot(name="perceived brightness (model)")
        self.diff = self.bands.plot()
        self.bands.addItem(pg.InfiniteLine(pos=0.0, angle=0, pen=plots.pen(plots.EDGE, 1.0)))
        self.features: list[pg.InfiniteLine] = []
        self.band_features: list[pg.InfiniteLine] = []
        # bright band: its name right of the peak; dark band: left of the trough
        self.labels = [pg.TextItem(anchor=(-0.08, 0.5)), pg.TextItem(anchor=(1.08, 0.5))]
        for t in self.labels:
            self.bands.addItem(t, ignoreBounds=True)

    def widgets(self) -> QWidget:
        w = QWidget()
        col = QVBoxLayout(w)
        col.setContentsMargins(0, 0, 0, 0)
        col.setSpacing(2)
        inset = QHBoxLayout()
        # the plot's data area starts after its left axis: inset the image as much
        inset.setContentsMargins(AXIS_WIDTH, 0, RIGHT_MARGIN, 0)
        inset.addWidget(self.viewport)
        col.addLayout(inset)
        col.addWidget(self.glw, 1)
        col.addWidget(self.description)
        return w

    def update(self, width: int, model, **kwargs) -> None:
        s = self.make(width=max(2, width), height=STRIP_HEIGHT, **kwargs)
        self.stimulus = s
        self.viewport.set_image(s.image)
        self.description.setText(s.description)
        per = model(s.luminance)
        # the luminance wide and pale underneath: where the two agree the model's curve runs
        # inside it, and the bands stand out of it
        halo = QColor(plots.LUMINANCE)
        halo.setAlpha(150)
        self.lum.setData(s.distance, s.luminance, pen=plots.pen(halo, 6.0))
        self.per.setData(s.distance, per, pen=plots.pen(plots.PERCEIVED, 2.2))
        band = per - s.luminance
        self.diff.setData(s.distance, band, pen=plots.pen(plots.PERCEIVED, 2.2))
        for plot, pool in ((self.plot, self.features), (self.bands, self.band_features)):
            while len(pool) < len(s.features):
                line = pg.InfiniteLine(angle=90, pen=plots.pen(plots.EDGE, 1.4, Qt.DashLine))
                plot.addItem(line, ignoreBounds=True)
                pool.append(line)
            for line, x in zip(pool, s.features, strict=False):
                line.setPos(float(x))
                line.show()
            for line in pool[len(s.features) :]:
                line.hide()
        lo = float(min(per.min(), s.luminance.min()))
        hi = float(max(per.max(), s.luminance.max()))
        pad = 0.1 * (hi - lo + 1.0)
        self.plot.setXRange(0.0, float(width), padding=0.0)
        self.plot.setYRange(lo - pad, hi + pad, padding=0.0)
        # the ends of the strip reflect, and show bands of their own: the scale is the inside's
        x = s.distance
        inside = (x > 0.05 * width) & (x < 0.95 * width)
        m = max(float(np.abs(band[inside]).max(initial=0.0)), 0.5)
        self.bands.setYRange(-1.7 * m, 1.7 * m, padding=0.0)
        self._label_bands(s, band)

    def _label_bands(self, s, band) -> None:
        for t in self.labels:
            t.setText("")
        if s.name != "ramp to plateau":
            return
        xa, xb = s.features
        near = 0.25 * (xb - xa)
        x = s.distance
        hi = (x > xb - near) & (x < xb + 3 * near)
        lo = (x > xa - 3 * near) & (x < xa + near)
        if hi.any():
            k = np.flatnonzero(hi)[np.argmax(band[hi])]
            self.labels[0].setText("bright band", color=plots.PERCEIVED)
            self.labels[0].setPos(float(x[k]), float(band[k]))
        if lo.any():
            k = np.flatnonzero(lo)[np.argmin(band[lo])]
            self.labels[1].setText("dark band", color=plots.PERCEIVED)
            self.labels[1].setPos(float(x[k]), float(band[k]))


class MachBandPage(ViewPage):
    """The stepped strip and the ramp to a plateau, with their perceived-brightness curves."""

    def __init__(self, ctx):
        super().__init__(ctx)
        self.perception = perception_for(ctx.controller)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(10, 8, 10, 6)
        lay.setSpacing(6)
        lay.addLayout(self._controls())
        self.strip = _Demo("Stepped strip: every step is uniform", stepped_strip)
        self.ramp = _Demo("Ramp to a plateau: the luminance only bends", ramp_plateau)
        for demo in (self.strip, self.ramp):
            lay.addWidget(demo.widgets(), 1)
            self._viewports.append(demo.viewport)
            demo.viewport.resized.connect(lambda *_a: self.rebuild())
        self._width: int | None = None
        self.perception.changed.connect(self._on_perception)
        self._on_perception()

    def _controls(self) -> QVBoxLayout:
        col = QVBoxLayout()
        col.setSpacing(4)
        top = QHBoxLayout()
        title = QLabel(
            "<b>Lateral inhibition</b>: perceived = (G<sub>σc</sub> − k G<sub>σs</sub>) ∗ L "
            "/ (1 − k), a difference of Gaussians; widths in screen pixels"
        )
        title.setTextFormat(Qt.RichText)
        top.addWidget(title, 1)
        self.csv_button = QPushButton("Export CSV...")
        self.csv_button.setToolTip("Both stimuli: x, luminance and perceived brightness")
        self.csv_button.clicked.connect(self.export_csv_dialog)
        self.png_button = QPushButton("Export PNG...")
        self.png_button.setToolTip("This view as on screen")
        self.png_button.clicked.connect(self.export_png_dialog)
        top.addWidget(self.csv_button)
        top.addWidget(self.png_button)
        col.addLayout(top)
        row = QHBoxLayout()
        row.setSpacing(16)
        self.surround = LabeledSlider(
            "surround σs", 1.5, 40.0, 1, log=True,
            tip="How far the inhibition reaches, pixels: widen it to widen the bands",
        )  # fmt: skip
        self.strength = LabeledSlider("strength k", 0.0, 0.95, 2, tip="Inhibition strength")
        self.centre = LabeledSlider("centre σc", 0.0, 5.0, 1, tip="The receptor's own blur, pixels")
        for s, name in (
            (self.surround, "surround"),
            (self.strength, "strength"),
            (self.centre, "centre"),
        ):
            s.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Fixed)
            s.slider.setMinimumWidth(90)
            s.valueChanged.connect(lambda v, n=name: self.perception.set(**{n: float(v)}))
            row.addWidget(s, 1)
        self.steps = QSpinBox()
        self.steps.setRange(2, 24)
        self.steps.setValue(8)
        self.steps.setPrefix("steps ")
        self.steps.setToolTip("Steps of the stepped strip")
        self.steps.valueChanged.connect(lambda _v: self.rebuild(force=True))
        row.addWidget(self.steps)
        col.addLayout(row)
        m = self.perception.model
        self.surround.set_value(m.surround)
        self.strength.set_value(m.strength)
        self.centre.set_value(m.centre)
        return col

    def _on_perception(self) -> None:
        m = self.perception.model
        self.surround.set_value(m.surround)
        self.strength.set_value(m.strength)
        self.centre.set_value(m.centre)
        self.rebuild(force=True)

    def rebuild(self, force: bool = False) -> None:
        """The stimuli at the width of their viewports (1:1 pixels), and their curves."""
        width = self.strip.viewport.render_size()[0]
        if not force and width == self._width:
            return
        self._width = width
        model = self.perception.model
        self.strip.update(width, model, n_steps=int(self.steps.value()))
        self.ramp.update(width, model)

    def render_frame(self):
        self.rebuild()
        return [], False  # nothing of the scene is rendered here

    def images(self):
        return {
            "stepped-strip": self.strip.viewport.image_array(),
            "ramp-plateau": self.ramp.viewport.image_array(),
        }

    # --------------------------------------------------------------- export
    def _folder(self) -> Path:
        win = self.window()
        return win.export_folder() if hasattr(win, "export_folder") else Path.cwd()

    def export_csv(self, folder) -> list[Path]:
        """``mach-stepped-strip.csv`` and ``mach-ramp-plateau.csv`` in ``folder``."""
        from ...analysis.export import write_stimulus_csv

        model = self.perception.model
        out = []
        for demo, name in ((self.strip, "stepped-strip"), (self.ramp, "ramp-plateau")):
            out.append(write_stimulus_csv(Path(folder) / f"mach-{name}.csv", demo.stimulus, model))
        return out

    def export_png(self, path) -> Path:
        """The page as on screen (stimuli and plots), atomically."""
        from ...imageio import write_png
        from ..viewport import qimage_to_array

        return write_png(path, qimage_to_array(self.grab().toImage()))

    def export_csv_dialog(self) -> None:
        from ...imageio import ExportError

        folder = QFileDialog.getExistingDirectory(
            self, "Export the Mach-band data to", str(self._folder())
        )
        if folder:
            try:
                self.export_csv(folder)
            except (ExportError, OSError) as e:
                self.window().show_error("Export failed", str(e))

    def export_png_dialog(self) -> None:
        from ...imageio import ExportError

        start = str(self._folder() / "mach-bands.png")
        path, _ = QFileDialog.getSaveFileName(
            self, "Export the Mach-band view", start, "PNG (*.png)"
        )
        if path:
            try:
                self.export_png(path if path.lower().endswith(".png") else path + ".png")
            except (ExportError, OSError) as e:
                self.window().show_error("Export failed", str(e))
