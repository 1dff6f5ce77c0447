"""The checked state of a radio button or a check box is unmistakable, in both themes."""

import numpy as np
import pytest
from PySide6.QtWidgets import QCheckBox, QRadioButton, QStyle, QStyleOptionButton

from viewer.qt import theme
from viewer.qt.app import create_application
from viewer.qt.viewport import qimage_to_array


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Relative luminance (WCAG 2) of sRGB uint8 colours."""
    c = rgb.astype(np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return lin @ np.array([0.2126, 0.7152, 0.0722])


def contrast(a: float, b: float) -> float:
    hi, lo = max(a, b), min(a, b)
    return (hi + 0.05) / (lo + 0.05)


def indicator(widget) -> np.ndarray:
    """The pixels of the widget's indicator (its check box or radio circle)."""
    opt = QStyleOptionButton()
    widget.initStyleOption(opt)
    element = (
        QStyle.SE_RadioButtonIndicator
        if isinstance(widget, QRadioButton)
        else QStyle.SE_CheckBoxIndicator
    )
    r = widget.style().subElementRect(element, opt, widget)
    img = qimage_to_array(widget.grab().toImage())
    return img[r.top() : r.bottom() + 1, r.left() : r.right() + 1]


@pytest.fixture(params=[1.0, theme.PRESENTATION_SCALE], ids=["normal", "presentation"])
def themed(request, qtbot):
    app = create_application()
    theme.apply_theme(app, request.param)
    yield request.param
    theme.apply_theme(app, 1.0)


@pytest.mark.parametrize("kind", [QRadioButton, QCheckBox])
def test_the_checked_state_is_unmistakable(qtbot, themed, kind):
    pics = {}
    for checked in (False, True):
        w = kind("Gouraud [2]")
        w.setChecked(checked)
        qtbot.addWidget(w)
        w.show()
        qtbot.waitExposed(w)
        pics[checked] = indicator(w)
    on, off = pics[True], pics[False]
    accent = np.array([theme.ACCENT.red(), theme.ACCENT.green(), theme.ACCENT.blue()])
    amber = np.abs(on.astype(int) - accent).max(axis=-1) <= 40
    assert amber.mean() > 0.25  # checked: an amber mark, a good part of the indicator
    assert (np.abs(off.astype(int) - accent).max(axis=-1) <= 40).mean() < 0.02
    # the amber stands out from the window (WCAG's 3:1 for a control's state)
    window = luminance(np.array([theme.WINDOW.red(), theme.WINDOW.green(), theme.WINDOW.blue()]))
    assert contrast(float(luminance(accent)), float(window)) >= 3.0
    # and the indicator grows with the type: presentation mode's is larger
    assert on.shape[0] >= round(0.82 * w.fontMetrics().height()) - 1
    # unchecked: an outline that is visible against the field (not a dark hole)
    ring = off[0, :, :]
    field = luminance(np.array([theme.BASE.red(), theme.BASE.green(), theme.BASE.blue()]))
    assert contrast(float(luminance(ring).max()), float(field)) >= 3.0
