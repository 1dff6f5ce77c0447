"""Export: a view (software, reference, side by side, difference, triptych) or the window.

The pictures are those of ``python -m viewer --screenshot --panel ...``
and ``python -m viewer.lessons``: :func:`viewer.pictures.export_picture`
renders and composes them for all three (the same labels, heat map and
figures). At 2x or 4x the scene is drawn again at that size by a fresh
software Renderer (and, for the reference, a fresh off-screen Plotter):
the pixels are rendered at that size, not scaled up. The whole window at
2x / 4x is painted into a larger image (text and vector overlays are
sharp; the viewport images are scaled). Files are written by
:func:`viewer.imageio.write_png`, which is atomic.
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

from ..analysis.panel import DIFF_SCALE
from .viewport import qimage_to_array

EXPORT_PANELS = (
    ("software", "Software view"),
    ("reference", "VTK reference"),
    ("side-by-side", "Software and reference side by side"),
    ("triptych", "Flat · Gouraud · Phong (triptych)"),
    ("diff", "Difference heat map with legend and figures"),
    ("window", "The whole window"),
)
SCALES = (1, 2, 4)
#: the view mode -> the panel the dialog offers first
MODE_PANELS = {m: m for m in ("diff", "reference", "software", "triptych")}


def render_panel(
    controller, panel: str, scale: int = 1, window=None, diff_scale: float = DIFF_SCALE
) -> np.ndarray:
    """The (H, W, 3) uint8 image of ``panel`` at ``scale`` times the viewport's size."""
    if panel == "window":
        return grab_window(window, scale)
    from ..pictures import export_picture

    renderer = controller.renderer if scale == 1 else None
    return export_picture(
        controller.scene, panel, controller.reference_model(), scale, renderer, diff_scale
    )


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
    stem = controller.path.stem if controller.path else Path(controller.object.mesh.source).stem
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", stem) or "scene"
    w, h = cfg.render.size
    model = "" if panel in ("triptych", "window") else f"-{cfg.render.shading.value}"
    return f"{stem}-{panel}{model}-{w * scale}x{h * scale}.png"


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
