"""Help dialogs: the keyboard and mouse table, and About."""

from __future__ import annotations

from PySide6.QtWidgets import (
    QAbstractItemView,
    QDialog,
    QDialogButtonBox,
    QHeaderView,
    QMessageBox,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
)

from .actions import shortcut_rows

#: the file dialog's filter for File > Open and a panel's Open...: what the readers read
OPEN_FILTER = (
    "Scenes and meshes (*.toml *.obj *.ply *.stl *.vtk *.vtp *.vtu *.gltf *.glb *.3ds);;"
    "Scenes (*.toml);;All files (*)"
)

ABOUT = """<h2>Shading Viewer</h2>
<p>A teaching viewer for the classic lecture on shading: the Phong illumination
model (ambient, diffuse, specular) and the three shading algorithms that apply it,
flat, Gouraud and Phong.</p>
<p>Left: our software renderer (transforms, near-plane clipping, an edge-function
rasterizer with a z-buffer, per-stage caching). Right: VTK, through pyvista, drawing
the same scene with the same camera, lights and material, as a reference.</p>"""


class ShortcutsDialog(QDialog):
    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWindowTitle("Keyboard and mouse")
        lay = QVBoxLayout(self)
        rows = shortcut_rows()
        table = QTableWidget(len(rows), 2)
        table.setHorizontalHeaderLabels(["Keys", "Action"])
        table.verticalHeader().hide()
        table.setEditTriggers(QAbstractItemView.NoEditTriggers)
        table.setSelectionMode(QAbstractItemView.NoSelection)
        for r, (keys, what) in enumerate(rows):
            table.setItem(r, 0, QTableWidgetItem(keys))
            table.setItem(r, 1, QTableWidgetItem(what))
        table.horizontalHeader().setSectionResizeMode(0, QHeaderView.ResizeToContents)
        table.horizontalHeader().setSectionResizeMode(1, QHeaderView.Stretch)
        lay.addWidget(table)
        buttons = QDialogButtonBox(QDialogButtonBox.Close)
        buttons.rejected.connect(self.reject)
        lay.addWidget(buttons)
        self.table = table
        self.resize(640, 640)


def show_about(parent) -> None:
    QMessageBox.about(parent, "About Shading Viewer", ABOUT)
