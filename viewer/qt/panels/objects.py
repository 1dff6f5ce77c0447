"""Objects panel: the scene's objects (select, show or hide, add, duplicate, remove, rename).

The selected object is the one the Geometry and Shading panels show and
edit (its mesh, transform and material): selecting here sets
:attr:`SceneController.selected_object`, and every edit goes through the
controller, so Ctrl+Z takes it back. A classic scene (no ``[[objects]]``)
lists its single object, "object 1", always shown; adding a second one
(or renaming it) turns it into a scene of objects, the first keeping
everything it had.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QBrush
from PySide6.QtWidgets import (
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QMenu,
    QPushButton,
    QVBoxLayout,
)

from .. import theme
from ..object_edit import ADDABLE
from .base import Panel, register_panel

HINT = (
    "The Geometry and Shading panels edit the selected object: its mesh, transform "
    "and material. Double-click a name to rename it; the box shows or hides it."
)


def describe_source(source: str) -> str:
    """A mesh source for a label: a built-in's name, a file's name."""
    from pathlib import Path

    from ...scene.sources import BUILTINS

    return source if source in BUILTINS else Path(source).name


@register_panel
class ObjectsPanel(Panel):
    title = "Objects"
    order = 25
    watches = ("objects", "mesh.source")

    def __init__(self, ctx):
        super().__init__(ctx)
        c = self.controller
        box = QGroupBox("Objects in the scene")
        col = QVBoxLayout(box)
        self.list = QListWidget()
        self.list.setMaximumHeight(180)
        self.list.setToolTip(
            "Click to select (. next, , previous); the box shows or hides (V); "
            "double-click or F2 renames"
        )
        self.list.currentRowChanged.connect(lambda row: row >= 0 and c.select_object(row))
        self.list.itemChanged.connect(self._item_changed)
        col.addWidget(self.list)

        buttons = QHBoxLayout()
        self.add_button = QPushButton("Add")
        self.add_button.setToolTip("Add a built-in object, placed beside the scene (Edit menu)")
        self.add_menu = QMenu(self.add_button)
        self._fill_add_menu(self.add_menu)
        menu = getattr(ctx.window, "add_object_menu", None)  # Edit > Add object
        if menu is not None:
            self._fill_add_menu(menu)
        self.add_button.setMenu(self.add_menu)
        self.duplicate_button = QPushButton("Duplicate")
        self.duplicate_button.setToolTip("A copy of the selected object, beside it  [Ctrl+D]")
        self.duplicate_button.clicked.connect(lambda: c.duplicate_object())
        self.remove_button = QPushButton("Remove")
        self.remove_button.setToolTip("Remove the selected object; not the last one  [Del]")
        self.remove_button.clicked.connect(lambda: c.remove_object())
        for b in (self.add_button, self.duplicate_button, self.remove_button):
            buttons.addWidget(b)
        col.addLayout(buttons)
        self.body.addWidget(box)

        sel = QGroupBox("Selected object")
        form = QFormLayout(sel)
        self.name = QLineEdit()
        self.name.setToolTip("Its name, unique in the scene (saved in the scene file)")
        self.name.editingFinished.connect(self._rename_from_field)
        form.addRow("Name", self.name)
        self.source = QLabel("")
        form.addRow("Mesh", self.source)
        self.where = QLabel("")
        form.addRow("At", self.where)
        self.body.addWidget(sel)
        hint = QLabel(HINT)
        hint.setWordWrap(True)
        hint.setStyleSheet("color: #a0a6ae;")
        self.body.addWidget(hint)
        c.object_selected.connect(lambda _i: self.sync(None))
        self.finish()

    def _fill_add_menu(self, menu: QMenu) -> None:
        for source in ADDABLE:
            a = QAction(source.capitalize(), menu)
            a.triggered.connect(lambda _c=False, s=source: self.controller.add_object(s))
            menu.addAction(a)

    # ------------------------------------------------------------ actions
    def _item_changed(self, item: QListWidgetItem) -> None:
        """A box ticked (show or hide) or a name edited in the list."""
        c = self.controller
        row = self.list.row(item)
        objects = c.scene.config.effective_objects
        if not 0 <= row < len(objects):
            return
        obj = objects[row]
        visible = item.checkState() == Qt.Checked if c.scene.config.has_objects else True
        if visible != obj.visible:
            c.set_object_visible(row, visible)
        elif item.text().strip() != obj.name:
            c.rename_object(row, item.text())
        self.sync(None)  # a refused name: the old one shows again

    def _rename_from_field(self) -> None:
        c = self.controller
        text = self.name.text().strip()
        if text != c.object.name and not c.rename_object(c.selected_object, text):
            self.name.setText(c.object.name)

    # --------------------------------------------------------------- sync
    def sync(self, _changed) -> None:
        c = self.controller
        objects = c.scene.config.effective_objects
        i = min(c.selected_object, len(objects) - 1)
        self.list.blockSignals(True)
        if self.list.count() != len(objects):
            self.list.clear()
            for _ in objects:
                item = QListWidgetItem()
                item.setFlags(item.flags() | Qt.ItemIsEditable)
                self.list.addItem(item)
        # a classic scene's one object is always shown: no box (hiding it would leave nothing)
        checkable = c.scene.config.has_objects
        for k, obj in enumerate(objects):
            item = self.list.item(k)
            box = Qt.ItemIsUserCheckable
            item.setFlags(item.flags() | box if checkable else item.flags() & ~box)
            if item.text() != obj.name:
                item.setText(obj.name)
            if checkable:
                item.setCheckState(Qt.Checked if obj.visible else Qt.Unchecked)
            else:
                item.setData(Qt.CheckStateRole, None)  # no box at all
            hidden = "" if obj.visible else " (hidden)"
            item.setToolTip(f"{obj.name}: {describe_source(obj.mesh.source)}{hidden}")
            font = item.font()
            font.setItalic(not obj.visible)  # a hidden object reads as such in the list
            item.setFont(font)
            item.setForeground(self.palette().text() if obj.visible else QBrush(theme.MUTED))
        self.list.setCurrentRow(i)
        self.list.blockSignals(False)
        obj = objects[i]
        if not self.name.hasFocus():
            self.name.setText(obj.name)
        self.source.setText(describe_source(obj.mesh.source))
        self.source.setToolTip(obj.mesh.source)
        t = obj.transform.translate
        hidden = "" if obj.visible else "  (hidden)"
        self.where.setText(f"({t[0]:.3g}, {t[1]:.3g}, {t[2]:.3g}){hidden}")
        several = len(objects) > 1
        self.remove_button.setEnabled(several)
