"""The lesson sheet: the lesson's text in large type beside the views, on demand (L).

The Lesson dock is for preparing a lecture; on a projector its text is
too small and scrolls. The sheet shows the scene's ``title`` and
``description`` (Markdown) in a column to the right of the views, in the
largest type that fits the column whole (between :data:`MIN_POINTS` and
:data:`MAX_POINTS` times the current base size), so the back of the room
reads it without scrolling. It follows the scene (another lesson opened,
the text edited) and is toggled by View > Lesson sheet (L), in
presentation mode as in the window.
"""

from __future__ import annotations

from PySide6.QtGui import QFont, QTextDocument
from PySide6.QtWidgets import QApplication, QFrame, QTextBrowser, QVBoxLayout

from .. import theme

#: the column's share of the window's width
WIDTH_FRACTION = 0.36
#: the type, as multiples of the application's point size: the largest that fits is used
MIN_POINTS, MAX_POINTS = 1.0, 1.9


def lesson_markdown(cfg, path=None) -> str:
    """The scene's title and description as one Markdown text."""
    title = cfg.title or "Untitled scene"
    where = f"\n\n*{path.name}*" if path else ""
    return f"## {title}\n\n{cfg.description or ''}{where}"


class LessonSheet(QFrame):
    """A column with the lesson's text; hidden until :meth:`toggle`."""

    def __init__(self, controller, parent=None):
        super().__init__(parent)
        self.controller = controller
        self.setObjectName("lesson-sheet")
        self.setStyleSheet(
            f"QFrame#lesson-sheet {{ background: {theme.BASE.name()};"
            f" border-left: 3px solid {theme.ACCENT.darker(140).name()}; }}"
        )
        lay = QVBoxLayout(self)
        lay.setContentsMargins(18, 14, 14, 14)
        self.text = QTextBrowser()
        self.text.setOpenExternalLinks(True)
        self.text.setFrameShape(QFrame.NoFrame)
        self.text.setStyleSheet("background: transparent;")
        lay.addWidget(self.text)
        self._markdown = ""
        self._fitted: tuple | None = None
        controller.changed.connect(self._on_changed)
        controller.replaced.connect(self.sync)
        self.hide()
        self.sync()

    # ------------------------------------------------------------ showing
    def toggle(self, on: bool | None = None) -> bool:
        """Show or hide the sheet (``None``: the other way); whether it is now shown."""
        on = not self.isVisible() if on is None else bool(on)
        self.setVisible(on)
        if on:
            self.fit()
        return on

    def preferred_width(self, window_width: int) -> int:
        return max(280, int(WIDTH_FRACTION * window_width))

    # -------------------------------------------------------------- text
    def _on_changed(self, changed: set[str]) -> None:
        if {"title", "description"} & set(changed):
            self.sync()

    def sync(self) -> None:
        self._markdown = lesson_markdown(self.controller.scene.config, self.controller.path)
        self._fitted = None
        self.fit()

    def point_size(self) -> float:
        """The type size in points the text is shown at."""
        return self.text.font().pointSizeF()

    def fit(self) -> None:
        """The largest type in [MIN_POINTS, MAX_POINTS] x the base size at which the text
        fits the column without scrolling (the smallest if none does)."""
        if not self.isVisible():
            return
        vw = self.text.viewport().width()
        vh = self.text.viewport().height()
        base = QApplication.font().pointSizeF()
        key = (self._markdown, vw, vh, base)
        if key == self._fitted or vw < 50 or vh < 50:
            return
        self._fitted = key
        doc = QTextDocument()
        doc.setDocumentMargin(self.text.document().documentMargin())
        doc.setMarkdown(self._markdown)
        doc.setTextWidth(vw)
        lo, hi = MIN_POINTS * base, MAX_POINTS * base
        best = lo
        for _ in range(12):  # bisection on the point size: the text's height grows with it
            mid = 0.5 * (lo + hi)
            doc.setDefaultFont(_sized(self.text.font(), mid))
            if doc.size().height() <= vh:
                best, lo = mid, mid
            else:
                hi = mid
        self.text.setFont(_sized(self.text.font(), best))
        self.text.setMarkdown(self._markdown)

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self.fit()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self.fit()

    def changeEvent(self, event) -> None:
        super().changeEvent(event)
        if event.type() == event.Type.FontChange:  # presentation mode: the base size changed
            self._fitted = None
            self.fit()


def _sized(font: QFont, points: float) -> QFont:
    f = QFont(font)
    f.setPointSizeF(round(points, 1))
    return f
