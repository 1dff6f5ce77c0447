"""A read-only code view: line numbers, lines marked as run, values at the ends of lines.

A :class:`QPlainTextEdit` (selectable, copyable, never editable) in a
monospace font, with a gutter of the file's line numbers on the left. The
lines a pixel ran through get an amber background across the full width
and an amber number; after a marked line's text the values recorded there
are painted in the margin (``NL = 0.577``), outside the document, so that
copying the code copies the code alone. A value too long for the view is
cut at its right edge and shown whole in the line's tooltip.
"""

from __future__ import annotations

from PySide6.QtCore import QRect, QSize, Qt
from PySide6.QtGui import QColor, QFont, QFontDatabase, QPainter, QTextCursor, QTextFormat
from PySide6.QtWidgets import QPlainTextEdit, QTextEdit, QToolTip, QWidget

from .. import theme
from .highlight import PythonHighlighter

MARK = QColor(theme.ACCENT.red(), theme.ACCENT.green(), theme.ACCENT.blue(), 52)
NOTE = QColor(120, 215, 235)  # the values: a colour of its own, not the code's
GAP = 3  # characters between a line's end and its values


def mono_font(point_size: float) -> QFont:
    """The system's fixed-pitch font at ``point_size``."""
    font = QFontDatabase.systemFont(QFontDatabase.FixedFont)
    font.setPointSizeF(point_size)
    font.setStyleHint(QFont.Monospace)
    return font


class _Gutter(QWidget):
    def __init__(self, view: CodeView):
        super().__init__(view)
        self.view = view

    def sizeHint(self) -> QSize:
        return QSize(self.view.gutter_width(), 0)

    def paintEvent(self, event) -> None:
        self.view.paint_gutter(event)


class CodeView(QPlainTextEdit):
    """The source of one function, numbered from ``first_line``, with marks and values."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setReadOnly(True)
        self.setTextInteractionFlags(Qt.TextSelectableByMouse | Qt.TextSelectableByKeyboard)
        self.setLineWrapMode(QPlainTextEdit.NoWrap)
        self.setObjectName("code-view")
        self.first_line = 1
        self.marked: set[int] = set()  # file line numbers that ran
        self.notes: dict[int, str] = {}  # file line number -> its values
        self.highlighter = PythonHighlighter(self.document())
        self.gutter = _Gutter(self)
        self.updateRequest.connect(self._scroll_gutter)
        self.blockCountChanged.connect(lambda _n: self._fit_gutter())
        self._fit_gutter()

    # ------------------------------------------------------------- content
    def show_source(self, text: str, first_line: int) -> None:
        """Show ``text``, its first line numbered ``first_line``; no marks."""
        self.first_line = first_line
        self.marked, self.notes = set(), {}
        self.setPlainText(text)
        self._fit_gutter()
        self._apply_marks()

    def mark(self, lines: set[int], notes: dict[int, str]) -> None:
        """Mark file lines ``lines`` as run and show ``notes`` (file line -> text) after them."""
        self.marked, self.notes = set(lines), dict(notes)
        self._apply_marks()
        first = min(self.marked, default=None)
        if first is not None:  # the first line that ran at the top, two lines of context above
            # (a plain text edit scrolls by whole lines: the bar's value is a line number)
            self.verticalScrollBar().setValue(max(0, first - self.first_line - 2))
        self.viewport().update()
        self.gutter.update()

    def marked_text(self) -> list[str]:
        """The text of the marked lines, in order (what a test or a reader checks)."""
        doc = self.document()
        rows = sorted(n - self.first_line for n in self.marked)
        return [doc.findBlockByNumber(r).text() for r in rows if 0 <= r < doc.blockCount()]

    def set_font_size(self, point_size: float) -> None:
        """The monospace font at ``point_size``: by a style sheet, which a re-polish keeps
        (the application's style sheet, set again for presentation mode, would otherwise
        give the view the application's proportional font)."""
        font = mono_font(point_size)
        self.setStyleSheet(
            f'QPlainTextEdit#code-view {{ font-family: "{font.family()}", monospace;'
            f" font-size: {point_size:.2f}pt; }}"
        )
        self.setFont(font)
        self.gutter.setFont(font)
        self._fit_gutter()

    def _apply_marks(self) -> None:
        fmt_selections = []
        doc = self.document()
        for n in sorted(self.marked):
            block = doc.findBlockByNumber(n - self.first_line)
            if not block.isValid():
                continue
            sel = QTextEdit.ExtraSelection()
            sel.format.setBackground(MARK)
            sel.format.setProperty(QTextFormat.FullWidthSelection, True)
            sel.cursor = QTextCursor(block)
            fmt_selections.append(sel)
        self.setExtraSelections(fmt_selections)

    # -------------------------------------------------------------- gutter
    def gutter_width(self) -> int:
        last = self.first_line + max(1, self.blockCount()) - 1
        digits = len(str(last))
        return 14 + self.fontMetrics().horizontalAdvance("9") * (digits + 1)

    def _fit_gutter(self) -> None:
        self.setViewportMargins(self.gutter_width(), 0, 0, 0)
        self._place_gutter()

    def _place_gutter(self) -> None:
        r = self.contentsRect()
        self.gutter.setGeometry(QRect(r.left(), r.top(), self.gutter_width(), r.height()))

    def _scroll_gutter(self, rect, dy) -> None:
        if dy:
            self.gutter.scroll(0, dy)
        else:
            self.gutter.update(0, rect.y(), self.gutter.width(), rect.height())

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._place_gutter()

    def paint_gutter(self, event) -> None:
        p = QPainter(self.gutter)
        p.setFont(self.font())
        p.fillRect(event.rect(), theme.WINDOW.darker(112))
        fm = self.fontMetrics()
        block = self.firstVisibleBlock()
        top = self.blockBoundingGeometry(block).translated(self.contentOffset()).top()
        while block.isValid() and top <= event.rect().bottom():
            height = self.blockBoundingRect(block).height()
            n = self.first_line + block.blockNumber()
            ran = n in self.marked
            if ran:  # a bar on the left: the line ran
                p.fillRect(QRect(0, int(top), 4, int(height)), theme.ACCENT)
            p.setPen(theme.ACCENT if ran else theme.MUTED)
            rect = QRect(0, int(top), self.gutter.width() - 6, fm.height())
            p.drawText(rect, Qt.AlignRight | Qt.AlignVCenter, str(n))
            block = block.next()
            top += height
        p.end()

    # -------------------------------------------------------------- values
    def _note_at(self, block) -> tuple[str, QRect] | None:
        n = self.first_line + block.blockNumber()
        note = self.notes.get(n)
        if not note:
            return None
        geo = self.blockBoundingGeometry(block).translated(self.contentOffset())
        fm = self.fontMetrics()
        x = geo.left() + self.document().documentMargin() + fm.horizontalAdvance(block.text())
        x += fm.horizontalAdvance(" ") * GAP
        return note, QRect(int(x), int(geo.top()), max(0, self.viewport().width() - int(x)),
                           int(geo.height()))  # fmt: skip

    def paintEvent(self, event) -> None:
        super().paintEvent(event)
        if not self.notes:
            return
        p = QPainter(self.viewport())
        font = QFont(self.font())
        font.setItalic(True)
        p.setFont(font)
        p.setPen(NOTE)
        fm = p.fontMetrics()
        block = self.firstVisibleBlock()
        while block.isValid():
            found = self._note_at(block)
            if found is not None:
                note, rect = found
                if rect.top() > event.rect().bottom():
                    break
                text = fm.elidedText("← " + note, Qt.ElideRight, rect.width())
                p.drawText(rect, Qt.AlignLeft | Qt.AlignVCenter, text)
            elif self.blockBoundingGeometry(block).translated(self.contentOffset()).top() > (
                event.rect().bottom()
            ):
                break
            block = block.next()
        p.end()

    def viewportEvent(self, event) -> bool:
        if event.type() == event.Type.ToolTip:
            block = self.cursorForPosition(event.pos()).block()
            found = self._note_at(block)
            if found is not None:
                QToolTip.showText(event.globalPos(), found[0].replace(" | ", "\n"), self)
            else:
                QToolTip.hideText()
            return True
        return super().viewportEvent(event)
