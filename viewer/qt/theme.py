"""The look: a neutral dark Fusion palette and type sizes that read on a projector.

Images of shaded surfaces are judged against their surroundings, so the
chrome is a flat mid-dark grey with no colour of its own; the one accent
colour marks what is active (a stage that ran, the selected light, a
checked control). Presentation mode (F11) scales every font by
:data:`PRESENTATION_SCALE` and every overlay line (normals, handles, the
profile line, wireframe and silhouette) by :data:`PRESENTATION_LINES`:
the overlays take their widths from :func:`line_width`.

Checked controls are unmistakable in both themes: a checked check box is
an amber square with a dark tick, a checked radio button an amber ring
around an amber dot; unchecked ones are a grey outline on the dark field.
The indicators are sized from the type, so they grow in presentation
mode with the text beside them.
"""

from __future__ import annotations

from PySide6.QtGui import QColor, QFont, QFontMetrics, QPalette
from PySide6.QtWidgets import QApplication

from ..assets import ASSETS

BASE_POINT_SIZE = 11.0
PRESENTATION_SCALE = 1.4
PRESENTATION_LINES = 2.0
CHECK_MARK = ASSETS / "ui" / "check.svg"

_line_scale = 1.0  # set by apply_theme: PRESENTATION_LINES in presentation mode


def line_width(width: float) -> float:
    """An overlay pen width (device pixels) in the current theme: thicker on a projector."""
    return width * _line_scale


def line_scale() -> float:
    """How much thicker than normal the overlay lines are drawn now (1 or PRESENTATION_LINES)."""
    return _line_scale


def label_font(base: QFont, pixels: float, bold: bool = True) -> QFont:
    """``base`` at ``pixels`` high (at least 1), bold or not: an overlay's painted label."""
    font = QFont(base)
    font.setPixelSize(max(1, round(pixels)))
    font.setWeight(QFont.Bold if bold else QFont.Normal)
    return font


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


def stylesheet(scale: float = 1.0, indicator_px: int = 16) -> str:
    """Widget rules that the palette cannot express (sizes in points follow ``scale``)."""
    title = BASE_POINT_SIZE * scale * 1.05
    box = WINDOW.lighter(140).name()
    ind = max(12, int(indicator_px))
    border = 2 if ind < 20 else 3
    radius = ind // 2 + border  # a circle: half the outer size
    off = MUTED.name()
    on = ACCENT.name()
    field = BASE.name()
    dim = MUTED.darker(150).name()
    check = CHECK_MARK.as_posix()
    return f"""
    QDockWidget {{ font-weight: 600; }}
    QDockWidget::title {{ background: {WINDOW.darker(118).name()}; padding: 6px 8px; }}
    QGroupBox {{ border: 1px solid {box}; border-radius: 4px;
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
    QTabBar::tab {{ color: {MUTED.lighter(125).name()}; background: {WINDOW.darker(112).name()};
                    border: 1px solid {box}; }}
    QTabBar::tab:top {{ padding: 5px 10px; margin-right: 2px; border-bottom: none;
                        border-top-left-radius: 4px; border-top-right-radius: 4px; }}
    QTabBar::tab:left {{ padding: 10px 5px; margin-bottom: 2px; border-right: none;
                         border-top-left-radius: 4px; border-bottom-left-radius: 4px; }}
    QTabBar::tab:selected {{ color: {TEXT.name()}; background: {WINDOW.lighter(118).name()};
                             font-weight: 600; }}
    QTabBar::tab:selected:top {{ border-top: 3px solid {on}; }}
    QTabBar::tab:selected:left {{ border-left: 3px solid {on}; }}
    QTabBar::tab:hover:!selected {{ color: {TEXT.name()}; }}
    QCheckBox::indicator, QRadioButton::indicator {{ width: {ind}px; height: {ind}px; }}
    QCheckBox::indicator {{ border: {border}px solid {off}; border-radius: 3px;
                            background: {field}; }}
    QCheckBox::indicator:hover, QRadioButton::indicator:hover {{ border-color: {TEXT.name()}; }}
    QCheckBox::indicator:checked {{ border-color: {on}; background: {on};
                                    image: url({check}); }}
    QCheckBox::indicator:disabled {{ border-color: {dim}; background: {WINDOW.name()}; }}
    QCheckBox::indicator:checked:disabled {{ background: {dim}; }}
    QRadioButton::indicator {{ border: {border}px solid {off}; border-radius: {radius}px;
                               background: {field}; }}
    QRadioButton::indicator:checked {{ border-color: {on};
        background: qradialgradient(cx: 0.5, cy: 0.5, radius: 0.5, fx: 0.5, fy: 0.5,
                                    stop: 0 {on}, stop: 0.5 {on}, stop: 0.62 {field},
                                    stop: 1 {field}); }}
    QRadioButton::indicator:disabled {{ border-color: {dim}; }}
    """


def apply_theme(app: QApplication, scale: float = 1.0) -> None:
    """Fusion style, the palette, the base font at ``scale`` (1 or presentation), and the
    overlay line widths that go with it."""
    global _line_scale
    app.setStyle("Fusion")
    app.setPalette(palette())
    font = QFont(app.font())
    font.setPointSizeF(BASE_POINT_SIZE * scale)
    app.setFont(font)
    _line_scale = PRESENTATION_LINES if scale > 1.0 else 1.0
    indicator = round(0.82 * QFontMetrics(font).height())
    app.setStyleSheet(stylesheet(scale, indicator))
