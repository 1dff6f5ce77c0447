"""The profile dock's pyqtgraph plots, built when the dock is first shown.

Kept apart from :mod:`.panel` so that opening the window does not import
pyqtgraph (slow to import); :meth:`.panel.ProfilePanel._ensure_plots` calls
:func:`build_plot_area` once.
"""

from __future__ import annotations

from PySide6.QtCore import QSize, Qt
from PySide6.QtWidgets import QApplication

from ...scene.schema import Shading
from .. import plots

pg = plots.load_pyqtgraph()


class _LinePool:
    """Vertical lines at the edge crossings, reused from frame to frame."""

    def __init__(self, plot: pg.PlotItem):
        self.plot = plot
        self.lines: list[pg.InfiniteLine] = []
        self.kinds: list[str | None] = []  # the pen each line has
        self.edge_pen = plots.pen(plots.EDGE, 1.4, Qt.DashLine)
        self.sil_pen = plots.pen(plots.SILHOUETTE, 1.4, Qt.SolidLine)

    def show(self, distances, kinds) -> None:
        while len(self.lines) < len(distances):
            line = pg.InfiniteLine(angle=90, movable=False)
            line.setZValue(-10)
            self.plot.addItem(line, ignoreBounds=True)
            self.lines.append(line)
            self.kinds.append(None)
        for i, (line, d, k) in enumerate(zip(self.lines, distances, kinds, strict=False)):
            if self.kinds[i] != k:
                line.setPen(self.edge_pen if k == "edge" else self.sil_pen)
                self.kinds[i] = k
            line.setPos(float(d))
            line.show()
        for line in self.lines[len(distances) :]:
            line.hide()


class _PlotArea(pg.GraphicsLayoutWidget):
    """The plots; its size hint is modest, so the dock's scroll area (which sizes its
    word-wrapping content from the hints) fills the dock instead of scrolling."""

    def sizeHint(self) -> QSize:
        return QSize(600, 240)


class _Heading(pg.LabelItem):
    """A LabelItem that does not ask for its text's width.

    pyqtgraph's asks for it as its minimum; in a dock narrower than the text
    the layout would then grow wider than the view and cut the plots off on
    the right. This one lets the text be clipped instead.
    """

    def updateMin(self) -> None:
        super().updateMin()
        h = self.minimumHeight()
        self.setMinimumWidth(10)
        self._sizeHint[Qt.SizeHint.MinimumSize] = (10, h)
        self._sizeHint[Qt.SizeHint.PreferredSize] = (10, h)
        self.updateGeometry()


def build_plot_area(panel):
    """The value plot over the derivative plot, with heading and legend; the widget.

    Sets the plot items on ``panel`` (``PLOT_ATTRIBUTES`` in :mod:`.panel`)
    and connects the mouse to its ``hover``.
    """
    glw = panel.glw = _PlotArea()
    glw.setMinimumHeight(190)
    glw.setMinimumWidth(360)
    glw.ci.setContentsMargins(4, 2, 10, 4)
    panel.heading = _Heading("", justify="left")
    glw.addItem(panel.heading, row=0, col=0)
    # the legend in a row of its own, above the plot: it never hides a curve
    panel.legend = pg.LegendItem(
        colCount=4, labelTextSize=f"{QApplication.font().pointSizeF():.0f}pt"
    )
    panel.legend.setLabelTextColor(plots.theme.TEXT)
    panel.legend.setMinimumWidth(10)  # as the heading: never wider than the view
    glw.addItem(panel.legend, row=1, col=0)
    plot = panel.plot = glw.addPlot(row=2, col=0)
    dplot = panel.dplot = glw.addPlot(row=3, col=0)
    glw.ci.layout.setRowStretchFactor(2, 2)
    glw.ci.layout.setRowStretchFactor(3, 1)
    dplot.setXLink(plot)
    panel.style_axes()
    panel.curves = {m: plot.plot(name=plots.MODEL_NAMES[m]) for m in Shading}
    panel.dcurves = {m: dplot.plot() for m in Shading}
    panel.rgb = {ch: plot.plot(name=ch.upper()) for ch in "rgb"}
    panel.perceived_curve = plot.plot(name="perceived")
    panel.zero = pg.InfiniteLine(pos=0.0, angle=0, pen=plots.pen(plots.EDGE, 1.0))
    dplot.addItem(panel.zero, ignoreBounds=True)
    panel.edge_lines = _LinePool(plot)
    panel.dedge_lines = _LinePool(dplot)
    panel.cursor_lines = []
    for p in (plot, dplot):
        c = pg.InfiniteLine(angle=90, movable=False, pen=plots.pen(plots.theme.ACCENT, 1.5))
        c.hide()
        p.addItem(c, ignoreBounds=True)
        panel.cursor_lines.append(c)
    glw.scene().sigMouseMoved.connect(panel.hover)
    return glw
