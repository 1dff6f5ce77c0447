"""The difference view's colour bar and the rich text of its figures.

The bar is :func:`viewer.analysis.metrics.legend` drawn as a widget, on the
page's fixed scale; the figures are :func:`viewer.analysis.panel.diff_lines`
(the same lines File > Export prints) with the numbers in bold.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QFont, QPainter
from PySide6.QtWidgets import QSizePolicy, QWidget

from ...analysis.panel import DIFF_SCALE, DIFF_TITLE, diff_lines
from .. import theme
from ..viewport import qimage

HEAT_LABEL = DIFF_TITLE.replace(" - ", " − ")  # the panel's title: a real minus sign


def figures_text(cmp, vmax: float = DIFF_SCALE) -> str:
    """:func:`~viewer.analysis.panel.diff_lines` as rich text, the figures in bold."""
    import html
    import re

    lines = [html.escape(ln) for ln in diff_lines(cmp, vmax)]
    figure = r"(max [0-9.]+|[0-9,]+ px differ|RMSE [0-9.]+|[0-9,]+ px object)"
    bold = [re.sub(figure, r"<b>\1</b>", ln) for ln in lines[1:]]
    muted = theme.MUTED.name()
    return f"<span style='color:{muted}'>{lines[0]}</span><br>" + "<br>".join(bold)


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
            f"software − VTK, 8-bit levels, fixed ±{self.legend.vmax:g} (red: ours brighter)",
        )
        for t, text in self.legend.ticks:
            x = bar.left() + t * bar.width()
            p.drawLine(int(x), int(bar.bottom()), int(x), int(bar.bottom() + 4))
            p.drawText(QRectF(x - 40, bar.bottom() + 4, 80, 20), Qt.AlignCenter, text)
