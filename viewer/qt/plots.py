"""pyqtgraph plots styled for a projector, shared by the profile dock and the Mach-band view.

One colour per shading model everywhere (curves, legends, the summary
text), thick lines, type at the app's size, the app's dark chrome; and
:func:`export_plot_png`, which writes a plot through pyqtgraph's
``ImageExporter`` atomically (a temporary file in the target folder,
renamed into place by :func:`viewer.imageio.atomic_write`).

pyqtgraph is imported on first use (:func:`load_pyqtgraph`), not with this
module: it is slow to import, and the window's first frame needs no plot
(the profile dock starts hidden, the Mach-band view is a later mode).
"""

from __future__ import annotations

import functools
from pathlib import Path

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QFont
from PySide6.QtWidgets import QApplication

from ..imageio import ExportError, atomic_write
from ..scene.schema import Shading
from . import theme

#: One colour per shading model (curves, legend, summary text).
MODEL_COLORS = {
    Shading.FLAT: QColor(100, 175, 255),
    Shading.GOURAUD: QColor(255, 170, 60),
    Shading.PHONG: QColor(110, 215, 120),
    Shading.HYBRID: QColor(235, 215, 70),
    Shading.FAST_PHONG: QColor(80, 210, 220),
}
#: What the panels, legends and curves call each shading model.
MODEL_NAMES = {m: m.label for m in Shading}
CHANNEL_COLORS = {"r": QColor(245, 90, 90), "g": QColor(95, 215, 95), "b": QColor(100, 150, 255)}
PERCEIVED = QColor(240, 110, 240)
LUMINANCE = QColor(240, 240, 240)
EDGE = QColor(200, 205, 215, 120)
SILHOUETTE = QColor(200, 205, 215, 70)
PLOT_BACKGROUND = QColor(28, 29, 32)
GRID_ALPHA = 0.18


@functools.cache
def load_pyqtgraph():
    """The pyqtgraph module, imported and configured for the app on the first call."""
    import pyqtgraph as pg

    pg.setConfigOptions(antialias=True, background=PLOT_BACKGROUND, foreground=theme.TEXT)
    return pg


def pen(color: QColor, width: float = 2.0, style=Qt.SolidLine):
    p = load_pyqtgraph().mkPen(color, width=width)
    p.setStyle(style)
    p.setCapStyle(Qt.FlatCap)  # round caps on dashes cost a lot in Qt's stroker
    return p


def style_plot(plot, x_label: str = "", y_label: str = "") -> None:
    """Axis labels and tick type at the app's size, a faint grid, no mouse zoom surprises."""
    pg = load_pyqtgraph()
    font = QFont(QApplication.font())
    size = font.pointSizeF()
    for name in ("left", "bottom", "right", "top"):
        ax = plot.getAxis(name)
        ax.setTickFont(font)
        ax.setTextPen(pg.mkPen(theme.TEXT))
        ax.setPen(pg.mkPen(theme.MUTED))
    css = {"color": theme.TEXT.name(), "font-size": f"{size:.0f}pt"}
    if x_label:
        plot.setLabel("bottom", x_label, **css)
    if y_label:
        plot.setLabel("left", y_label, **css)
    plot.showGrid(x=True, y=True, alpha=GRID_ALPHA)
    plot.setMenuEnabled(False)
    plot.hideButtons()  # the "A" auto-range button: the plots range themselves


def legend(plot, offset=(-10, 8)):
    """A legend (pg.LegendItem) in the plot's top-right corner, on a translucent dark box."""
    pg = load_pyqtgraph()
    item = plot.addLegend(offset=offset, labelTextSize=f"{QApplication.font().pointSizeF():.0f}pt")
    item.setBrush(pg.mkBrush(20, 21, 23, 200))
    item.setPen(pg.mkPen(theme.MUTED))
    item.setLabelTextColor(theme.TEXT)
    return item


def export_plot_png(item, path: str | Path, scale: float = 2.0) -> Path:
    """Write ``item`` (a GraphicsLayoutWidget's scene, a PlotItem...) as PNG, atomically.

    ``scale`` multiplies the on-screen width (the text and lines grow with
    it, so a 2x export reads well in a slide or a printed handout).
    """
    load_pyqtgraph()
    import pyqtgraph.exporters

    exporter = pyqtgraph.exporters.ImageExporter(item)
    width = int(exporter.parameters()["width"])
    exporter.parameters()["width"] = max(1, round(width * scale))

    def write(tmp: Path) -> None:
        # ImageExporter returns nothing useful; QImage.save failing leaves no file behind
        exporter.export(str(tmp))
        if not tmp.exists() or tmp.stat().st_size == 0:
            raise ExportError(f"export path {str(path)!r}: the plot could not be written")

    return atomic_write(path, write)
