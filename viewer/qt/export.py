"""Export: the software view, the reference, both side by side, the difference, or the window.

At 2x or 4x the scene is copied with ``render.size`` multiplied and drawn
again by a fresh software Renderer (and, for the reference, a fresh
off-screen Plotter): the pixels are rendered at that size, not scaled up.
The whole window at 2x / 4x is painted into a larger image (text and
vector overlays are sharp; the viewport images are scaled). Files are
written by :func:`viewer.imageio.write_png`, which is atomic.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from PySide6.QtCore import QPoint, QSize
from PySide6.QtGui import QImage, QPainter
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QLineEdit,
    QPushButton,
)

from ..imageio import caption, side_by_side
from .viewport import qimage_to_array
from .views import reference_label, software_label

EXPORT_PANELS = (
    ("software", "Software view"),
    ("reference", "VTK reference"),
    ("side-by-side", "Software and reference side by side"),
    ("diff", "Difference heat map with legend"),
    ("window", "The whole window"),
)
SCALES = (1, 2, 4)


def _scaled_scene(scene, scale: int):
    if scale == 1:
        return scene
    w, h = scene.config.render.size
    s = scene.copy()
    s.update({"render": {"size": [w * scale, h * scale]}})
    return s


def _software(controller, scene, scale: int) -> np.ndarray:
    from ..render.pipeline import Renderer

    if scale == 1:
        return controller.renderer.render()
    return Renderer(scene).render()


def _legend_rows(leg, width: int, scale: int) -> np.ndarray:
    """The colour bar stretched to ``width``, with its range written under it."""
    strip = leg.strip[:1]
    cols = np.minimum((np.arange(width) * strip.shape[1]) // width, strip.shape[1] - 1)
    bar = np.repeat(strip[:, cols], 14 * scale, axis=0)
    pad = np.full((24 * scale, width, 3), 30, np.uint8)
    text = f"{leg.vmin:+.3g} (VTK brighter)  ...  0  ...  {leg.vmax:+.3g} (ours brighter) levels"
    return np.concatenate([bar, caption(pad, text, scale)], axis=0)


def render_panel(controller, panel: str, scale: int = 1, window=None) -> np.ndarray:
    """The (H, W, 3) uint8 image of ``panel`` at ``scale`` times the viewport's size."""
    if panel == "window":
        return grab_window(window, scale)
    from ..reference import render_reference

    scene = _scaled_scene(controller.scene, scale)
    model = controller.reference_model()
    cfg = scene.config
    if panel == "software":
        return np.array(_software(controller, scene, scale))
    ref = np.array(render_reference(scene, model))
    if panel == "reference":
        return ref
    sw = _software(controller, scene, scale)
    if panel == "side-by-side":
        return side_by_side(
            [
                caption(sw, software_label(cfg), scale),
                caption(ref, reference_label(cfg, model)[0], scale),
            ]
        )
    if panel == "diff":
        from .difference import difference_image

        heat, cmp, leg = difference_image(sw, ref, None, cfg.render.background)
        i = cmp.inside
        text = f"software - VTK: interior RMSE {i.rmse:.3f}, max {i.max:g} levels"
        heat = caption(heat, text, scale)
        return np.concatenate([heat, _legend_rows(leg, heat.shape[1], scale)], axis=0)
    raise ValueError(f"export panel {panel!r}: must be one of {[p for p, _ in EXPORT_PANELS]}")


def grab_window(window, scale: int = 1) -> np.ndarray:
    """The whole window as it is on screen, painted at ``scale``."""
    size = window.size()
    img = QImage(QSize(size.width() * scale, size.height() * scale), QImage.Format_RGB888)
    img.fill(0)
    p = QPainter(img)
    p.scale(scale, scale)
    window.render(p, QPoint())
    p.end()
    return qimage_to_array(img)


def default_name(controller, panel: str, scale: int) -> str:
    cfg = controller.scene.config
    stem = controller.path.stem if controller.path else Path(cfg.mesh.source).stem
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", stem) or "scene"
    w, h = cfg.render.size
    return f"{stem}-{panel}-{cfg.render.shading.value}-{w * scale}x{h * scale}.png"


class ExportDialog(QDialog):
    """Choose what to export, at which scale, and where."""

    def __init__(self, window, folder: Path, panel: str = "side-by-side"):
        super().__init__(window)
        self.setWindowTitle("Export screenshot")
        self.window_ = window
        self.folder = folder
        form = QFormLayout(self)
        self.panel = QComboBox()
        for value, text in EXPORT_PANELS:
            self.panel.addItem(text, value)
        self.panel.setCurrentIndex(max(0, self.panel.findData(panel)))
        self.scale = QComboBox()
        for s in SCALES:
            self.scale.addItem(f"{s}x", s)
        self.path = QLineEdit()
        browse = QPushButton("Browse...")
        browse.clicked.connect(self._browse)
        row = QHBoxLayout()
        row.addWidget(self.path, 1)
        row.addWidget(browse)
        form.addRow("What", self.panel)
        form.addRow("Resolution", self.scale)
        form.addRow("File", row)
        buttons = QDialogButtonBox(QDialogButtonBox.Save | QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        self.panel.currentIndexChanged.connect(self._rename)
        self.scale.currentIndexChanged.connect(self._rename)
        self._rename()
        self.resize(640, self.sizeHint().height())

    def choice(self) -> tuple[str, int, Path]:
        return self.panel.currentData(), int(self.scale.currentData()), Path(self.path.text())

    def _rename(self) -> None:
        name = default_name(
            self.window_.controller, self.panel.currentData(), int(self.scale.currentData())
        )
        folder = Path(self.path.text()).parent if self.path.text() else self.folder
        self.path.setText(str(folder / name))

    def _browse(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Export to", self.path.text(), "PNG (*.png)")
        if path:
            self.path.setText(path if path.lower().endswith(".png") else path + ".png")
