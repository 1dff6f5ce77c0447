"""The look: a neutral dark Fusion palette and type sizes that read on a projector.

Images of shaded surfaces are judged against their surroundings, so the
chrome is a flat mid-dark grey with no colour of its own; the one accent
colour marks what is active (a stage that ran, the selected light, a
checked control). Presentation mode (F11) scales every font by
:data:`PRESENTATION_SCALE`.
"""

from __future__ import annotations

from PySide6.QtGui import QColor, QFont, QPalette
from PySide6.QtWidgets import QApplication

BASE_POINT_SIZE = 11.0
PRESENTATION_SCALE = 1.4

ACCENT = QColor(255, 176, 59)  # amber: active, ran, selected
MUTED = QColor(140, 146, 156)  # skipped, secondary text
WINDOW = QColor(46, 48, 52)
BASE = QColor(34, 36, 39)
TEXT = QColor(226, 228, 232)
VIEWPORT_BACKGROUND = QColor(20, 21, 23)
ERROR = QColor(235, 94, 85)


def palette() -> QPalette:
    p = QPalette()
    roles = {
        QPalette.Window: WINDOW,
        QPalette.WindowText: TEXT,
        QPalette.Base: BASE,
        QPalette.AlternateBase: WINDOW.lighter(110),
        QPalette.ToolTipBase: BASE,
        QPalette.ToolTipText: TEXT,
        QPalette.Text: TEXT,
        QPalette.Button: WINDOW.lighter(115),
        QPalette.ButtonText: TEXT,
        QPalette.BrightText: ACCENT,
        QPalette.Highlight: ACCENT.darker(135),
        QPalette.HighlightedText: QColor(20, 20, 20),
        QPalette.Link: ACCENT,
        QPalette.PlaceholderText: MUTED,
    }
    for role, color in roles.items():
        p.setColor(role, color)
    for role in (QPalette.Text, QPalette.ButtonText, QPalette.WindowText):
        p.setColor(QPalette.Disabled, role, MUTED.darker(130))
    return p


def stylesheet(scale: float = 1.0) -> str:
    """Widget rules that the palette cannot express (sizes in points follow ``scale``)."""
    title = BASE_POINT_SIZE * scale * 1.05
    return f"""
    QDockWidget {{ font-weight: 600; }}
    QDockWidget::title {{ background: {WINDOW.darker(118).name()}; padding: 6px 8px; }}
    QGroupBox {{ border: 1px solid {WINDOW.lighter(140).name()}; border-radius: 4px;
                 margin-top: 1.1em; padding-top: 0.5em; font-weight: 600;
                 font-size: {title:.1f}pt; }}
    QGroupBox::title {{ subcontrol-origin: margin; left: 8px; padding: 0 4px;
                        color: {ACCENT.name()}; }}
    QStatusBar {{ background: {WINDOW.darker(118).name()}; }}
    QStatusBar QLabel {{ padding: 2px 8px; }}
    QToolTip {{ border: 1px solid {MUTED.name()}; padding: 4px; }}
    QSplitter::handle {{ background: {WINDOW.darker(130).name()}; }}
    QTextBrowser {{ border: none; }}
    QListWidget::item {{ padding: 4px 2px; }}
    QListWidget::item:selected {{ background: {ACCENT.darker(170).name()}; color: white; }}
    QRadioButton::indicator:checked, QCheckBox::indicator:checked {{ color: {ACCENT.name()}; }}
    """


def apply_theme(app: QApplication, scale: float = 1.0) -> None:
    """Fusion style, the palette, and the base font at ``scale`` (1 or presentation)."""
    app.setStyle("Fusion")
    app.setPalette(palette())
    font = QFont(app.font())
    font.setPointSizeF(BASE_POINT_SIZE * scale)
    app.setFont(font)
    app.setStyleSheet(stylesheet(scale))
