"""Texture panel: the selected object's texture, its scale and filter, the mapping, the bump.

Every control writes one key of the selected object (the controller routes
``material`` and ``mesh`` to it in a scene of several objects, and sends
them unchanged to a classic scene's one object):

* texture: none, a built-in (``checker``, ``uv-grid``, ``bricks``,
  ``earth``), or an image chosen with "Open image..." (``material.texture``);
* scale: the repeats in u and in v (``material.texture_scale``);
* filter: nearest, bilinear or mipmapped (``material.texture_filter``);
* mapping: where (u, v) come from (``mesh.uv``);
* bump: none, a height field or a height image (``material.bump``), its
  height in object units (``material.bump_height``, negative for dents),
  and whether the vertices are really moved instead (``material.displace``).

A bad image (not an image, too large) or a mapping that leaves a textured
mesh without coordinates is refused by the scene before anything changes:
the window says why and the controls show the scene as it still is.
"""

from __future__ import annotations

import html
from pathlib import Path

from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFileDialog,
    QFormLayout,
    QGroupBox,
    QLabel,
    QPushButton,
)

from ...scene.schema import TextureFilter, UVMapping
from ..widgets import LabeledSlider
from .base import Panel, register_panel

TEXTURE_TEXT = {
    "": "None (material colour)",
    "checker": "Checkerboard",
    "uv-grid": "UV grid (numbered)",
    "bricks": "Bricks",
    "earth": "Earth",
}
BUMP_TEXT = {
    "": "None (smooth)",
    "bumps": "Bumps",
    "ripples": "Ripples",
    "bricks": "Bricks",
    "noise": "Noise",
}
FILTER_TEXT = {
    TextureFilter.NEAREST: "Nearest texel",
    TextureFilter.BILINEAR: "Bilinear",
    TextureFilter.MIPMAP: "Mipmapped (trilinear)",
}
MAPPING_TEXT = {
    UVMapping.AUTO: "The mesh's own",
    UVMapping.SPHERICAL: "Spherical",
    UVMapping.CYLINDRICAL: "Cylindrical",
    UVMapping.PLANAR: "Planar",
    UVMapping.NONE: "None",
}
#: what "Open image..." offers (Pillow reads more; these are what a teacher has)
IMAGE_FILTER = "Images (*.png *.jpg *.jpeg *.bmp *.tif *.tiff);;All files (*)"
SCALE_RANGE = (0.25, 64.0)
BUMP_HEIGHT_RANGE = (-0.2, 0.2)


def _file_entry(combo: QComboBox, value: str, names) -> None:
    """Show ``value`` in ``combo``: its entry, or a "File: name" entry at the end for a path."""
    for i in range(combo.count() - 1, -1, -1):
        if str(combo.itemData(i)).startswith("file:"):
            combo.removeItem(i)
    combo.blockSignals(True)
    if value in names:
        combo.setCurrentIndex(combo.findData(value))
        combo.setToolTip(combo.property("tip"))
    else:
        combo.addItem(f"File: {Path(value).name}", f"file:{value}")
        combo.setCurrentIndex(combo.count() - 1)
        combo.setToolTip(value)
    combo.blockSignals(False)


@register_panel
class TexturePanel(Panel):
    title = "Texture and bump mapping"
    tab_title = "Texture"
    order = 22
    # a scene of several objects: the selected object's (see SceneController.apply)
    watches = ("material", "mesh", "objects", "render.shading")

    def __init__(self, ctx):
        super().__init__(ctx)
        c = self.controller
        tex = self.texture_box = QGroupBox("Texture")
        form = QFormLayout(tex)
        self.texture = QComboBox()
        for value, text in TEXTURE_TEXT.items():
            self.texture.addItem(text, value)
        self.texture.setProperty(
            "tip", "The texel replaces the material colour in the ambient and diffuse terms "
            "(the highlight keeps the specular colour)  [T: the next one]",
        )  # fmt: skip
        self.texture.activated.connect(lambda i: self._choose("texture", self.texture, i))
        self.open_texture = QPushButton("Open image...")
        self.open_texture.setToolTip("A PNG or JPEG file as the texture (at most 8192 on a side)")
        self.open_texture.clicked.connect(lambda: self._open_image("texture"))
        form.addRow("Texture", self.texture)
        form.addRow("", self.open_texture)
        self.scale: dict[str, LabeledSlider] = {}
        for k, axis in enumerate("uv"):
            s = LabeledSlider(
                f"{axis} ×", *SCALE_RANGE, 2, log=True,
                tip=f"How many times the texture repeats along {axis} (logarithmic)",
            )  # fmt: skip
            s.valueChanged.connect(lambda v, k=k: self._scale(k, v))
            self.drag_hooks(s)
            self.scale[axis] = s
            form.addRow("Repeats" if k == 0 else "", s)
        self.filter = QComboBox()
        self.filter.setToolTip(
            "Nearest: the texel under the pixel (blocky up close, aliasing far off). Bilinear: "
            "the four around it mixed. Mipmapped: bilinear in the two pre-shrunk levels whose "
            "texels match the pixel's footprint, mixed (no moiré)  [F: the next one]"
        )
        for f, text in FILTER_TEXT.items():
            self.filter.addItem(text, f.value)
        self.filter.activated.connect(
            lambda i: c.apply({"material": {"texture_filter": self.filter.itemData(i)}})
        )
        form.addRow("Filter", self.filter)
        self.mapping = QComboBox()
        self.mapping.setToolTip(
            "Where the texture coordinates (u, v) come from: the built-in's parametrisation "
            "(or the file's), or a projection of the positions in object space"
        )
        for m, text in MAPPING_TEXT.items():
            self.mapping.addItem(text, m.value)
        self.mapping.activated.connect(
            lambda i: c.apply({"mesh": {"uv": self.mapping.itemData(i)}}, "Cannot map the texture")
        )
        form.addRow("Mapping (u, v)", self.mapping)
        self.body.addWidget(tex)

        bump = self.bump_box = QGroupBox("Bump mapping")
        form = QFormLayout(bump)
        self.bump = QComboBox()
        for value, text in BUMP_TEXT.items():
            self.bump.addItem(text, value)
        self.bump.setProperty(
            "tip", "A height field: the normal is tilted by its slopes (Blinn 1978); the "
            "geometry stays flat  [Shift+B: the next one]",
        )  # fmt: skip
        self.bump.activated.connect(lambda i: self._choose("bump", self.bump, i))
        self.open_bump = QPushButton("Open image...")
        self.open_bump.setToolTip("A greyscale image as the height field (white is high)")
        self.open_bump.clicked.connect(lambda: self._open_image("bump"))
        form.addRow("Height field", self.bump)
        form.addRow("", self.open_bump)
        self.bump_height = LabeledSlider(
            "", *BUMP_HEIGHT_RANGE, 3,
            tip="The height of the field in object units; below 0 the bumps are dents",
        )  # fmt: skip
        self.bump_height.valueChanged.connect(lambda v: c.apply({"material": {"bump_height": v}}))
        self.drag_hooks(self.bump_height)
        form.addRow("Height", self.bump_height)
        self.displace = QCheckBox("Displace the vertices  [D]")
        self.displace.setToolTip(
            "Move the vertices by the same height field instead: true geometry, the shape "
            "bump mapping imitates (its silhouette is bumpy too; use a high resolution)"
        )
        self.displace.toggled.connect(lambda on: c.apply({"material": {"displace": on}}))
        form.addRow("", self.displace)
        self.where = QLabel("")
        self.where.setWordWrap(True)
        form.addRow(self.where)
        self.body.addWidget(bump)
        for combo in (self.texture, self.filter, self.mapping, self.bump):
            # a file's name can be long: the combo shortens it rather than widen the dock
            combo.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
            combo.setMinimumContentsLength(14)
        self.finish()

    # ------------------------------------------------------------- edits
    def _choose(self, key: str, combo: QComboBox, i: int) -> None:
        value = combo.itemData(i)
        if str(value).startswith("file:"):  # the file already shown: nothing to change
            return
        self.controller.apply({"material": {key: value}})

    def _scale(self, k: int, v: float) -> None:
        scale = list(self.controller.object.material.texture_scale)
        scale[k] = float(v)
        self.controller.apply({"material": {"texture_scale": scale}}, "Invalid repeats")

    def _open_image(self, key: str) -> None:
        """An image file as the texture or the height field; a bad one is refused, kept out."""
        from ...assets import ASSETS

        what = "texture" if key == "texture" else "height field"
        start = self.controller.path.parent if self.controller.path else ASSETS / "textures"
        path, _ = QFileDialog.getOpenFileName(
            self, f"An image as the {what} of {self.controller.object.name}", str(start),
            IMAGE_FILTER,
        )  # fmt: skip
        if path:
            self.open_image(key, path)

    def open_image(self, key: str, path: str | Path) -> bool:
        """``material.<key>`` = the image at ``path``; False (and a message) if it is refused."""
        path = Path(path)
        return self.controller.apply(
            {"material": {key: str(path.resolve())}}, title=f"Cannot use {path.name}"
        )

    # -------------------------------------------------------------- sync
    def sync(self, _changed) -> None:
        cfg, obj = self.controller.scene.config, self.controller.object
        m = obj.material
        several = len(cfg.effective_objects) > 1
        of = f" of {obj.name}" if several else ""
        self.texture_box.setTitle(f"Texture{of}")
        self.bump_box.setTitle(f"Bump mapping{of}")
        _file_entry(self.texture, m.texture, TEXTURE_TEXT)
        _file_entry(self.bump, m.bump, BUMP_TEXT)
        for k, axis in enumerate("uv"):
            self.scale[axis].set_value(m.texture_scale[k])
        self.filter.setCurrentIndex(self.filter.findData(m.texture_filter.value))
        self.mapping.setCurrentIndex(self.mapping.findData(obj.mesh.uv.value))
        self.bump_height.set_value(m.bump_height)
        self.displace.blockSignals(True)
        self.displace.setChecked(m.displace)
        self.displace.blockSignals(False)
        for s in self.scale.values():  # the repeats scale the height field's (u, v) too
            s.setEnabled(bool(m.texture or m.bump))
        self.filter.setEnabled(m.textured)
        self.bump_height.setEnabled(bool(m.bump))
        self.displace.setEnabled(bool(m.bump))
        if not m.bump:
            text = ""
        elif m.displace:
            text = "The vertices move: true bumps, also on the silhouette."
        else:
            text = {
                "phong": "Per pixel: the tilted normal is lit at every pixel.",
                "gouraud": "Per vertex only: the bumps mostly vanish between the vertices.",
                "flat": "Not under flat shading: one face normal per triangle.",
            }[cfg.render.shading.value]
        self.where.setText(html.escape(text))
