"""Presentation mode (F11): the window on a projector, and back exactly as it was.

On: full screen; every font :data:`~viewer.qt.theme.PRESENTATION_SCALE`
times larger and every overlay line (normals, light handles, the profile
line, wireframe, silhouette) :data:`~viewer.qt.theme.PRESENTATION_LINES`
times thicker; the docks, the menu bar, the toolbar and the status bar put
away, so the views fill the screen. The keys keep working (the actions
belong to the window); a line at the top says the ones that matter here
for a few seconds: L shows the lesson's text large beside the views
(:mod:`viewer.qt.lesson.sheet`), F9 brings the docks back, F11 leaves.

Off: the type, the bars, the docks with their sizes and tabs, the lesson
sheet and the window's geometry exactly as before
(:class:`~viewer.qt.layout.DockLayout` snapshots).
"""

from __future__ import annotations

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication, QLabel

from . import theme

HINT = "Presentation · F11 leaves · L lesson text · F9 panels · F1 keys"
HINT_MS = 4500


class Presentation:
    """Presentation mode of one main window."""

    def __init__(self, window):
        self.window = window
        self.on = False
        self._before = None  # the layout's snapshot
        self._sheet_before = False
        self.hint = QLabel(window)
        self.hint.setObjectName("presentation-hint")
        self.hint.hide()

    def bars(self) -> list:
        w = self.window
        toolbar = w.tools.mode.toolbar
        return [b for b in (w.menuBar(), toolbar, w.statusBar()) if b is not None]

    def set(self, on: bool) -> bool:
        """Presentation mode on or off; False if it already was so."""
        on = bool(on)
        if on == self.on:
            return False
        self.on = on
        w, layout = self.window, self.window.layout_
        app = QApplication.instance()
        if on:
            self._before = layout.snapshot()
            self._sheet_before = w.lesson_sheet.isVisible()
            shown = layout.docked_panels()
            for p in shown:
                p.hide()
            layout.hidden_by_user = shown or None  # put away: F9 brings them back
            for bar in self.bars():
                bar.hide()
            theme.apply_theme(app, theme.PRESENTATION_SCALE)
            w.showFullScreen()
            # the whole screen also where no window manager honours "full screen" (a kiosk
            # session on a lecture-hall PC, a bare X server): where one does, a no-op
            w.setGeometry(w.screen().geometry())
            self.show_hint(HINT)
            return True
        theme.apply_theme(app, 1.0)
        w.showNormal()
        for bar in self.bars():
            bar.show()
        self.hint.hide()
        app.processEvents()  # the base type size reaches every widget before measuring
        layout.hidden_by_user = None
        snap, self._before = self._before, None
        if snap is not None:
            layout.restore(snap)
            # once more after the style sheet has re-polished the docks and the window
            # (its minimum size was still the large type's, the docks' widths spread
            # again): then it holds
            QTimer.singleShot(0, lambda: layout.restore(snap))
        w.toggle_lesson_sheet(self._sheet_before)
        return True

    def show_hint(self, text: str, ms: int = HINT_MS) -> None:
        """A line of text at the top of the screen for ``ms`` milliseconds."""
        h = self.hint
        h.setText(text)
        h.setStyleSheet(
            "QLabel#presentation-hint { background: rgba(0, 0, 0, 200); color: white;"
            f" border: 1px solid {theme.ACCENT.name()}; border-radius: 6px; padding: 8px 16px; }}"
        )
        h.adjustSize()
        h.move(max(0, (self.window.width() - h.width()) // 2), 24)
        h.show()
        h.raise_()
        QTimer.singleShot(ms, h.hide)
