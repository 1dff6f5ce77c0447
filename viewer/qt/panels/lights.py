"""Lights panel: the list (add, remove, select) and the selected light's settings.

The selected light is the one a handle drag or a Ctrl+drag moves.
"""

from __future__ import annotations

from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QListWidget,
    QPushButton,
    QVBoxLayout,
)

from ...scene.schema import LightKind, to_dict
from ..widgets import ColorButton, LabeledSlider, Vec3Edit
from .base import Panel, register_panel

HINT = (
    "Drag a light's handle in the software view, or Ctrl+drag anywhere, to move the "
    "selected light. Directional: turns on a sphere about its focal point. "
    "Point: moves in the view plane; Ctrl+wheel moves it in depth."
)


def describe_light(i: int, light) -> str:
    where = "camera" if light.follow_camera else "world"
    return f"{i + 1}  ·  {light.kind.value}  ·  intensity {light.intensity:g}  ·  {where}"


@register_panel
class LightsPanel(Panel):
    title = "Lights"
    order = 30
    watches = ("lights",)

    def __init__(self, ctx):
        super().__init__(ctx)
        c = self.controller
        box = QGroupBox("Scene lights")
        col = QVBoxLayout(box)
        self.list = QListWidget()
        self.list.setMaximumHeight(140)
        self.list.currentRowChanged.connect(lambda row: row >= 0 and c.select_light(row))
        col.addWidget(self.list)
        buttons = QHBoxLayout()
        self.add_button = QPushButton("Add light")
        self.add_button.clicked.connect(self.add_light)
        self.remove_button = QPushButton("Remove")
        self.remove_button.clicked.connect(self.remove_light)
        buttons.addWidget(self.add_button)
        buttons.addWidget(self.remove_button)
        col.addLayout(buttons)
        self.body.addWidget(box)

        sel = QGroupBox("Selected light")
        form = QFormLayout(sel)
        self.kind = QComboBox()
        self.kind.addItem("Directional (at infinity)", LightKind.DIRECTIONAL.value)
        self.kind.addItem("Point (no attenuation)", LightKind.POINT.value)
        self.kind.activated.connect(lambda i: self._set({"kind": self.kind.itemData(i)}))
        form.addRow("Kind", self.kind)
        self.color = ColorButton("Light colour")
        self.color.colorChanged.connect(lambda rgb: self._set({"color": list(rgb)}))
        form.addRow("Colour", self.color)
        self.intensity = LabeledSlider("", 0.0, 2.0, 2)
        self.intensity.valueChanged.connect(lambda v: self._set({"intensity": v}))
        self.drag_hooks(self.intensity)
        form.addRow("Intensity", self.intensity)
        self.follow = QCheckBox("Follows the camera")
        self.follow.setToolTip("A headlight: position and focal point in camera coordinates")
        self.follow.toggled.connect(self._follow)
        form.addRow("", self.follow)
        self.position = Vec3Edit(-1e4, 1e4, 0.1)
        self.position.valueChanged.connect(lambda v: self._set({"position": list(v)}))
        form.addRow("Position", self.position)
        self.focal = Vec3Edit(-1e4, 1e4, 0.1)
        self.focal.valueChanged.connect(lambda v: self._set({"focal_point": list(v)}))
        form.addRow("Focal point", self.focal)
        self.body.addWidget(sel)
        hint = QLabel(HINT)
        hint.setWordWrap(True)
        hint.setStyleSheet("color: #a0a6ae;")
        self.body.addWidget(hint)
        c.light_selected.connect(lambda _i: self.sync(None))
        self.finish()

    # ------------------------------------------------------------ actions
    def _set(self, values: dict) -> None:
        i = self.controller.selected_light
        if not self.controller.apply(
            {"lights": [{} for _ in range(i)] + [values]}, "Invalid light"
        ):
            self.sync(None)

    def _follow(self, on: bool) -> None:
        """Switch frames keeping the light where it is (world <-> camera coordinates)."""
        from ...scene import navigation as nav

        c = self.controller
        cfg = c.scene.config
        light = cfg.lights[c.selected_light]
        pos, foc = nav.light_world(light, cfg.camera)
        if on:
            rot, eye = nav.basis(cfg.camera)
            pos, foc = rot @ (pos - eye), rot @ (foc - eye)
        self._set({"follow_camera": on, "position": pos.tolist(), "focal_point": foc.tolist()})

    def add_light(self) -> None:
        cfg = self.controller.scene.config
        lights = [to_dict(cfg)["lights"][i] for i in range(len(cfg.lights))]
        # a dimmer white light from the upper left, so the new one is visible at once
        lights.append({"position": [-1.0, 1.0, 0.5], "intensity": 0.5})
        if self.controller.set_lights(lights):
            self.controller.select_light(len(lights) - 1)

    def remove_light(self) -> None:
        cfg = self.controller.scene.config
        if len(cfg.lights) <= 1:
            return  # the scene needs a light; the button is disabled anyway
        i = self.controller.selected_light
        lights = [d for k, d in enumerate(to_dict(cfg)["lights"]) if k != i]
        self.controller.set_lights(lights)
        self.sync(None)

    # --------------------------------------------------------------- sync
    def sync(self, _changed) -> None:
        c = self.controller
        lights = c.scene.config.lights
        i = min(c.selected_light, len(lights) - 1)
        self.list.blockSignals(True)
        if self.list.count() != len(lights):
            self.list.clear()
            self.list.addItems([describe_light(k, lt) for k, lt in enumerate(lights)])
        else:
            for k, lt in enumerate(lights):
                text = describe_light(k, lt)
                if self.list.item(k).text() != text:
                    self.list.item(k).setText(text)
        self.list.setCurrentRow(i)
        self.list.blockSignals(False)
        light = lights[i]
        self.kind.setCurrentIndex(self.kind.findData(light.kind.value))
        self.color.set_rgb(light.color)
        self.intensity.set_value(light.intensity)
        self.follow.blockSignals(True)
        self.follow.setChecked(light.follow_camera)
        self.follow.blockSignals(False)
        self.position.set_value(light.position)
        self.focal.set_value(light.focal_point)
        self.remove_button.setEnabled(len(lights) > 1)
