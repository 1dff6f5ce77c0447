"""Shading panel: the model, the illumination terms, the material, and edge overlays.

The ambient / diffuse / specular switches set ka, kd or ks to 0 (what the
renderer skips) and remember the value, so switching a term back on
restores it; a saved scene stores what is on screen (0 for a term that is
off).
"""

from __future__ import annotations

import html

from PySide6.QtWidgets import (
    QButtonGroup,
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QRadioButton,
    QVBoxLayout,
)

from ...scene.schema import Illumination, MaterialConfig, Projection, Shading
from ..plots import MODEL_NAMES
from ..widgets import ColorButton, LabeledSlider
from .base import Panel, register_panel

TERMS = (("ambient", "Ambient", "ka"), ("diffuse", "Diffuse", "kd"), ("specular", "Specular", "ks"))
REFERENCE_MODELS = (
    ("auto", "as the shading model"),
    ("phong", "VTK Phong"),
    ("flat", "VTK flat"),
    ("vtk-gouraud", "VTK 'Gouraud' (per pixel!)"),
    ("true-gouraud", "true Gouraud"),
)


@register_panel
class ShadingPanel(Panel):
    title = "Shading"
    order = 10
    # a scene of several objects: the selected object's material (see SceneController.apply)
    watches = ("render", "material", "objects", "camera.projection")

    def __init__(self, ctx):
        super().__init__(ctx)
        c = self.controller

        model = QGroupBox("Shading model")
        rows = QVBoxLayout(model)  # the lecture's three, then the two between Gouraud and Phong
        lines = (QHBoxLayout(), QHBoxLayout())
        for line in lines:
            line.addStretch(1)  # the buttons go in before it: each row keeps to the left
            rows.addLayout(line)
        self.shading = QButtonGroup(self)
        self.shading_buttons = {}
        for i, (s, key) in enumerate(zip(Shading, "12345", strict=True)):
            b = QRadioButton(f"{MODEL_NAMES[s]}  [{key}]")
            b.setToolTip(
                {
                    Shading.FLAT: "Once per polygon, at its centroid, with the face normal",
                    Shading.GOURAUD: "Once per vertex; colours interpolated along edges and spans",
                    Shading.PHONG: "Normals interpolated; illumination per pixel",
                    Shading.HYBRID: "Per triangle: Gouraud where a proved bound says Phong "
                    "would differ by under half a level, Phong per pixel elsewhere",
                    Shading.FAST_PHONG: "Bishop and Weimer (1986): diffuse and specular expanded "
                    "to second order over each triangle, two additions a pixel",
                }[s]
            )
            self.shading.addButton(b, i)
            self.shading_buttons[s] = b
            line = lines[i // 3]
            line.insertWidget(line.count() - 1, b)
        self.shading.idClicked.connect(
            lambda i: c.apply({"render": {"shading": list(Shading)[i].value}})
        )
        self.body.addWidget(model)

        illum = QGroupBox("Illumination")
        form = QVBoxLayout(illum)
        self.illumination = QComboBox()
        self.illumination.addItem("Phong: specular from R·V", Illumination.PHONG.value)
        self.illumination.addItem("Blinn-Phong: specular from N·H", Illumination.BLINN_PHONG.value)
        self.illumination.activated.connect(
            lambda i: c.apply({"render": {"illumination": self.illumination.itemData(i)}})
        )
        form.addWidget(self.illumination)
        # a scene of several objects: whose material the sliders and colours below set
        self.material_of = QLabel("")
        self.material_of.setWordWrap(True)
        self.material_of.setToolTip(
            "ka, kd, ks, n and the colours below are this object's; choose another in the "
            "Objects panel, or with . and ,"
        )
        form.addWidget(self.material_of)
        terms = QHBoxLayout()
        self.terms: dict[str, QCheckBox] = {}
        self._remembered = {name: getattr(MaterialConfig(), name) for name, _, _ in TERMS}
        for name, label, _k in TERMS:
            box = QCheckBox(label)
            box.toggled.connect(lambda on, n=name: self._toggle_term(n, on))
            terms.addWidget(box)
            self.terms[name] = box
        form.addLayout(terms)
        self.sliders: dict[str, LabeledSlider] = {}
        for name, _label, k in TERMS:
            s = LabeledSlider(k, 0.0, 1.0, 2, tip=f"{name} coefficient {k}", label_width=28)
            s.valueChanged.connect(lambda v, n=name: c.apply({"material": {n: v}}))
            self.drag_hooks(s)
            self.sliders[name] = s
            form.addWidget(s)
        n = LabeledSlider(
            "n",
            1.0,
            1000.0,
            1,
            log=True,
            label_width=28,
            tip="specular exponent (shininess), logarithmic",
        )
        n.valueChanged.connect(lambda v: c.apply({"material": {"shininess": v}}))
        self.drag_hooks(n)
        self.sliders["shininess"] = n
        form.addWidget(n)
        k = LabeledSlider(
            "Blinn ×",
            0.25,
            8.0,
            2,
            label_width=28,
            tip="Blinn-Phong's exponent is this factor times n (Phong's exponent): about 4 "
            "makes the two highlights match (lesson 12)",
        )
        k.valueChanged.connect(lambda v: c.apply({"material": {"blinn_factor": v}}))
        self.drag_hooks(k)
        self.sliders["blinn_factor"] = k
        form.addWidget(k)
        self.exponents = QLabel()
        self.exponents.setWordWrap(True)
        form.addWidget(self.exponents)
        self.body.addWidget(illum)

        mat = QGroupBox("Colours")
        colors = QFormLayout(mat)
        self.color = ColorButton("Material colour (ambient and diffuse)")
        self.color.colorChanged.connect(lambda rgb: c.apply({"material": {"color": list(rgb)}}))
        self.specular_color = ColorButton("Specular colour")
        self.specular_color.colorChanged.connect(
            lambda rgb: c.apply({"material": {"specular_color": list(rgb)}})
        )
        self.background = ColorButton("Background")
        self.background.colorChanged.connect(
            lambda rgb: c.apply({"render": {"background": list(rgb)}})
        )
        colors.addRow("Material", self.color)
        colors.addRow("Specular colour", self.specular_color)
        colors.addRow("Background", self.background)
        self.body.addWidget(mat)

        opts = QGroupBox("Rasterization and overlays")
        col = QVBoxLayout(opts)
        self.projection = QComboBox()
        self.projection.setToolTip(
            "Perspective: rays from the eye. Parallel (orthographic): parallel rays, no "
            "foreshortening; the framing of the focal plane is kept when switching  [O]"
        )
        self.projection.addItem("Perspective projection", Projection.PERSPECTIVE.value)
        self.projection.addItem("Parallel projection", Projection.PARALLEL.value)
        self.projection.activated.connect(lambda i: c.set_projection(self.projection.itemData(i)))
        col.addWidget(self.projection)
        self.perspective = QCheckBox("Perspective-correct")
        self.perspective.setToolTip("Off: interpolate in screen space, as the scanline algorithm")
        self.perspective.toggled.connect(
            lambda on: c.apply({"render": {"perspective_correct": on}})
        )
        self.cull = QCheckBox("Back-face culling")
        self.cull.toggled.connect(lambda on: c.apply({"render": {"cull_backfaces": on}}))
        self.wireframe = QCheckBox("Wireframe overlay  [W]")
        self.wireframe.toggled.connect(lambda on: c.set_display(wireframe=on))
        self.silhouette = QCheckBox("Silhouette edges  [E]")
        self.silhouette.toggled.connect(lambda on: c.set_display(silhouette=on))
        for w in (self.perspective, self.cull, self.wireframe, self.silhouette):
            col.addWidget(w)
        col.addWidget(self._reference_row())
        self.body.addWidget(opts)
        c.display_changed.connect(lambda _name: self.sync(None))
        self.finish()

    def _reference_row(self) -> QComboBox:
        self.reference = QComboBox()
        self.reference.setToolTip(
            "Which VTK rendering the reference panel shows. VTK's own 'Gouraud' is lit per "
            "pixel like Phong; 'true Gouraud' draws our per-vertex colours through VTK."
        )
        for value, text in REFERENCE_MODELS:
            self.reference.addItem(f"Reference: {text}", value)
        self.reference.activated.connect(
            lambda i: self.controller.set_display(reference_model=self.reference.itemData(i))
        )
        return self.reference

    def _toggle_term(self, name: str, on: bool) -> None:
        mat = self.controller.object.material
        current = getattr(mat, name)
        if on:
            value = self._remembered[name] or getattr(MaterialConfig(), name)
        else:
            if current > 0:
                self._remembered[name] = current
            value = 0.0
        self.controller.apply({"material": {name: value}})

    def sync(self, _changed) -> None:
        cfg, obj = self.controller.scene.config, self.controller.object
        r, m, d = cfg.render, obj.material, self.controller.display
        several = len(cfg.effective_objects) > 1
        self.material_of.setVisible(several)
        if several:
            name = html.escape(obj.name, quote=False)
            self.material_of.setText(f"Material of <b>{name}</b>")
        for s, b in self.shading_buttons.items():
            b.blockSignals(True)
            b.setChecked(s is r.shading)
            b.blockSignals(False)
        self.illumination.setCurrentIndex(self.illumination.findData(r.illumination.value))
        for name, _label, _k in TERMS:
            v = getattr(m, name)
            if v > 0:
                self._remembered[name] = v
            self._set_checked(self.terms[name], v > 0)
            self.sliders[name].set_value(v)
            self.sliders[name].setEnabled(v > 0)
        self.sliders["shininess"].set_value(m.shininess)
        self.sliders["shininess"].setEnabled(m.specular > 0)
        blinn = r.illumination is Illumination.BLINN_PHONG
        self.sliders["blinn_factor"].set_value(m.blinn_factor)
        self.sliders["blinn_factor"].setEnabled(m.specular > 0 and blinn)
        self.exponents.setText(
            f"Exponent: Blinn-Phong {m.blinn_factor:g} × {m.shininess:g} = "
            f"{m.exponent(Illumination.BLINN_PHONG):.4g}; Phong {m.shininess:g}"
        )
        self.color.set_rgb(m.color)
        self.specular_color.set_rgb(m.specular_color)
        self.background.set_rgb(r.background)
        self.projection.setCurrentIndex(self.projection.findData(cfg.camera.projection.value))
        self._set_checked(self.perspective, r.perspective_correct)
        self._set_checked(self.cull, r.cull_backfaces)
        self._set_checked(self.wireframe, d.wireframe)
        self._set_checked(self.silhouette, d.silhouette)
        self.reference.setCurrentIndex(self.reference.findData(d.reference_model))

    @staticmethod
    def _set_checked(box, on: bool) -> None:
        box.blockSignals(True)
        box.setChecked(bool(on))
        box.blockSignals(False)
