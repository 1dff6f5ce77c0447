"""Python syntax highlighting for the Code dock: keywords, strings, comments, numbers, def names.

One pass over each line, left to right, as a tokenizer reads it: a ``#``
outside a string starts a comment, a quote starts a string that ends at
the same unescaped quote, and a triple-quoted string (a docstring) may
run over lines: the block state carries it to the next line (1: inside
``\"\"\"``, 2: inside ``'''``). Names are looked up in :mod:`keyword` and in a
short list of the builtins the textbook calls; the name after ``def`` or
``class`` is a definition.
"""

from __future__ import annotations

import keyword
import re

from PySide6.QtGui import QColor, QFont, QSyntaxHighlighter, QTextCharFormat

BUILTINS = frozenset(
    "abs all any bool dict enumerate float int isinstance len list max min print range "
    "round sorted str sum tuple type zip self".split()
)
WORD = re.compile(r"[A-Za-z_]\w*")
NUMBER = re.compile(
    r"0[xXbBoO][0-9a-fA-F_]+"  # hexadecimal, binary, octal
    r"|(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(?:[eE][+-]?\d+)?j?"  # decimal, float, complex
)
TRIPLES = {1: '"""', 2: "'''"}


def _format(color: str, bold: bool = False, italic: bool = False) -> QTextCharFormat:
    f = QTextCharFormat()
    f.setForeground(QColor(color))
    if bold:
        f.setFontWeight(QFont.Bold)
    f.setFontItalic(italic)
    return f


#: colours that read on the dark theme's base and on a projector (no pale blue on grey)
STYLES = {
    "keyword": _format("#d89cff", bold=True),
    "builtin": _format("#7fb6ff"),
    "define": _format("#ffd479", bold=True),
    "string": _format("#b5e08a"),
    "docstring": _format("#9cc48a", italic=True),
    "comment": _format("#8f9aa6", italic=True),
    "number": _format("#ff9f6e"),
    "decorator": _format("#6fe0e0"),
}


class PythonHighlighter(QSyntaxHighlighter):
    """Colours a QTextDocument of Python source (see the module docstring)."""

    def highlightBlock(self, text: str) -> None:
        i, n = 0, len(text)
        self.setCurrentBlockState(0)
        state = self.previousBlockState()
        if state in TRIPLES:  # a docstring goes on from the line above
            i = self._triple(text, 0, TRIPLES[state], state)
        after_def = False
        while i < n:
            ch = text[i]
            if ch == "#":
                self.setFormat(i, n - i, STYLES["comment"])
                return
            if ch in "\"'":
                i = self._string(text, i)
                continue
            if ch == "@" and text[:i].strip() == "":
                m = WORD.match(text, i + 1)
                end = m.end() if m else i + 1
                self.setFormat(i, end - i, STYLES["decorator"])
                i = end
                continue
            m = WORD.match(text, i)
            if m:
                word = m.group()
                if after_def:
                    self.setFormat(i, len(word), STYLES["define"])
                elif keyword.iskeyword(word) or keyword.issoftkeyword(word):
                    self.setFormat(i, len(word), STYLES["keyword"])
                elif word in BUILTINS:
                    self.setFormat(i, len(word), STYLES["builtin"])
                after_def = word in ("def", "class")
                i = m.end()
                continue
            m = NUMBER.match(text, i)
            if m and m.end() > i and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
                self.setFormat(i, m.end() - i, STYLES["number"])
                i = m.end()
                continue
            i += 1

    def _string(self, text: str, i: int) -> int:
        """Colour the string starting at quote ``text[i]``; the index after it."""
        q = text[i]
        if text.startswith(q * 3, i):
            return self._triple(text, i + 3, q * 3, 1 if q == '"' else 2, start=i)
        j = i + 1
        while j < len(text) and text[j] != q:
            j += 2 if text[j] == "\\" else 1
        end = min(j + 1, len(text))
        self.setFormat(i, end - i, STYLES["string"])
        return end

    def _triple(self, text: str, i: int, quote: str, state: int, start: int | None = None) -> int:
        """Inside a triple-quoted string at ``i``: colour to its end, or on to the next line."""
        start = i if start is None else start
        end = text.find(quote, i)
        if end < 0:
            self.setFormat(start, len(text) - start, STYLES["docstring"])
            self.setCurrentBlockState(state)
            return len(text)
        self.setFormat(start, end + 3 - start, STYLES["docstring"])
        return end + 3
