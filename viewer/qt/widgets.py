"""Small controls the panels are built from.

Each emits its value only when the *user* changes it; ``set_value`` (the
model echoing a change back) never emits, so model and widget never
fight (the napari rule).
"""

from __future__ import annotations

import math

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QColorDialog,
    QDoubleSpinBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSlider,
    QWidget,
)

STEPS = 1000


class LabeledSlider(QWidget):
    """A name, a slider and an exact spin box for one number.

    ``log=True`` maps the slider logarithmically (shininess from 1 to 1000
    gets as much travel per decade). ``pressed`` / ``released`` tell the
    scheduler a drag is in progress.
    """

    valueChanged = Signal(float)
    pressed = Signal()
    released = Signal()

    def __init__(
        self,
        name: str,
        lo: float,
        hi: float,
        decimals: int = 2,
        log: bool = False,
        integer: bool = False,
        tip: str = "",
        label_width: int = 0,
    ):
        super().__init__()
        self.lo, self.hi, self.log, self.integer = lo, hi, log, integer
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.label = QLabel(name)
        if label_width:
            self.label.setMinimumWidth(label_width)
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, STEPS if not integer else int(hi - lo))
        self.spin = QDoubleSpinBox()
        self.spin.setDecimals(0 if integer else decimals)
        self.spin.setRange(lo, hi)
        self.spin.setSingleStep(1.0 if integer else (hi - lo) / 100.0)
        self.spin.setKeyboardTracking(False)
        self.spin.setMinimumWidth(84)
        for w in (self.label, self.slider, self.spin):
            w.setToolTip(tip)
        lay.addWidget(self.label)
        lay.addWidget(self.slider, 1)
        lay.addWidget(self.spin)
        self.slider.valueChanged.connect(self._from_slider)
        self.slider.sliderPressed.connect(self.pressed)
        self.slider.sliderReleased.connect(self.released)
        self.spin.valueChanged.connect(self._from_spin)

    # slider position <-> value
    def position_of(self, v: float) -> int:
        """The slider position that stands for value ``v`` (clamped to the range)."""
        if self.integer:
            return round(v - self.lo)
        if self.log:
            t = math.log(max(v, self.lo) / self.lo) / math.log(self.hi / self.lo)
        else:
            t = (v - self.lo) / (self.hi - self.lo)
        return round(min(max(t, 0.0), 1.0) * STEPS)

    def _from_pos(self, pos: int) -> float:
        if self.integer:
            return float(self.lo + pos)
        t = pos / STEPS
        if self.log:
            return self.lo * (self.hi / self.lo) ** t
        return self.lo + t * (self.hi - self.lo)

    def _from_slider(self, pos: int) -> None:
        v = self._from_pos(pos)
        self.spin.blockSignals(True)
        self.spin.setValue(v)
        self.spin.blockSignals(False)
        self.valueChanged.emit(self.value())

    def _from_spin(self, v: float) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(self.position_of(v))
        self.slider.blockSignals(False)
        self.valueChanged.emit(self.value())

    def value(self) -> float:
        v = self.spin.value()
        return float(round(v)) if self.integer else float(v)

    def set_value(self, v: float) -> None:
        for w, val in ((self.spin, v), (self.slider, self.position_of(v))):
            w.blockSignals(True)
            w.setValue(val)
            w.blockSignals(False)


class ColorButton(QPushButton):
    """A swatch that opens a colour dialog; emits (r, g, b) in [0, 1]."""

    colorChanged = Signal(tuple)

    def __init__(self, title: str = "Choose a colour"):
        super().__init__()
        self.title = title
        self._rgb = (1.0, 1.0, 1.0)
        self.setMinimumWidth(72)
        self.clicked.connect(self.choose)
        self._paint()

    def rgb(self) -> tuple[float, float, float]:
        return self._rgb

    def set_rgb(self, rgb) -> None:
        self._rgb = tuple(float(c) for c in rgb)
        self._paint()

    def choose(self) -> None:
        c = QColorDialog.getColor(QColor.fromRgbF(*self._rgb), self, self.title)
        if c.isValid():
            rgb = (round(c.redF(), 4), round(c.greenF(), 4), round(c.blueF(), 4))
            self.set_rgb(rgb)
            self.colorChanged.emit(rgb)

    def _paint(self) -> None:
        c = QColor.fromRgbF(*self._rgb)
        text = "#000" if c.lightnessF() > 0.55 else "#fff"
        self.setText(c.name())
        self.setStyleSheet(
            f"QPushButton {{ background: {c.name()}; color: {text}; border: 1px solid #111;"
            " border-radius: 3px; padding: 4px 8px; }"
        )


class Vec3Edit(QWidget):
    """Three spin boxes for x, y, z; emits the tuple when the user edits one."""

    valueChanged = Signal(tuple)

    def __init__(self, lo: float = -1e3, hi: float = 1e3, step: float = 0.1, decimals: int = 3):
        super().__init__()
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.spins = []
        for _axis in "xyz":
            s = QDoubleSpinBox()
            s.setRange(lo, hi)
            s.setDecimals(decimals)
            s.setSingleStep(step)
            s.setKeyboardTracking(False)
            s.setMinimumWidth(60)  # not the width of the longest value in range: docks stay narrow
            s.valueChanged.connect(self._emit)
            lay.addWidget(s)
            self.spins.append(s)

    def value(self) -> tuple[float, float, float]:
        return tuple(float(s.value()) for s in self.spins)

    def set_value(self, v) -> None:
        for s, x in zip(self.spins, v, strict=True):
            s.blockSignals(True)
            s.setValue(float(x))
            s.blockSignals(False)

    def _emit(self, _v) -> None:
        self.valueChanged.emit(self.value())
