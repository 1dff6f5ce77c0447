"""Lesson panel: the lecture presets in ``assets/scenes`` and the current scene's text.

Presets are listed in file-name order (name them ``01-...toml`` to fix the
lecture order) by their ``title``. Double-click, or select and press
Open, to load one (a lesson opens with this tab in front); the scene's
``title`` and ``description`` (Markdown) show below the list (large, beside
the views, with L: :mod:`viewer.qt.lesson.sheet`), then the live error
against the ideal surface (for the sources that have one,
:mod:`viewer.qt.lesson.live_error`) and the switches of the lesson overlays
(:mod:`viewer.qt.lesson.overlays`).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QCheckBox,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QPushButton,
    QTextBrowser,
)

from ...assets import SCENES
from ...scene.schema import Shading
from ..panels.base import Panel, register_panel
from .sheet import lesson_markdown


def presets(folder: Path = SCENES) -> list[tuple[Path, str]]:
    """(path, title) of every preset scene in ``folder``, in file-name order."""
    out = []
    for path in sorted(folder.glob("*.toml")):
        try:
            title = tomllib.loads(path.read_text(encoding="utf-8")).get("title", "")
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            continue  # a broken preset is reported when opened, not while listing
        out.append((path, str(title) or path.stem.replace("_", " ")))
    return out


@register_panel
class LessonPanel(Panel):
    title = "Lesson"
    order = 40
    area = Qt.RightDockWidgetArea
    watches = ("title", "description", "view.overlays")

    def __init__(self, ctx, folder: Path = SCENES):
        super().__init__(ctx)
        self.folder = folder
        self.body.addWidget(QLabel("Presets"))
        self.list = QListWidget()
        self.list.setWordWrap(True)
        self.list.itemActivated.connect(self._open_item)
        self.list.setMinimumHeight(230)
        self.body.addWidget(self.list, 1)
        self.open_button = QPushButton("Open preset")
        self.open_button.clicked.connect(lambda: self._open_item(self.list.currentItem()))
        self.body.addWidget(self.open_button)
        self.text = QTextBrowser()
        self.text.setOpenExternalLinks(True)
        self.text.setMinimumHeight(200)
        self.body.addWidget(self.text, 2)
        self.error = QLabel("")
        self.error.setWordWrap(True)
        self.error.setTextFormat(Qt.RichText)
        self.error.hide()
        self.body.addWidget(self.error)
        self.overlay_boxes: dict[str, QCheckBox] = {}
        for name, text, tip in (
            ("halfway", "Halfway scanline and halfway z",
             "On the most receding edge: where screen-space interpolation puts the mean of "
             "its two vertex values, and where the point halfway in depth projects"),
            ("clip-vertices", "Vertices made by near-plane clipping",
             "The new vertices on the near plane, filled with their recomputed colour, "
             "and the outline of the cut"),
        ):  # fmt: skip
            box = QCheckBox(text)
            box.setToolTip(tip)
            box.toggled.connect(lambda on, n=name: self._toggle_overlay(n, on))
            self.body.addWidget(box)
            self.overlay_boxes[name] = box
        self.refresh_presets()
        self.sync(None)

    def refresh_presets(self) -> None:
        self.list.clear()
        for path, title in presets(self.folder):
            item = QListWidgetItem(title)
            item.setData(Qt.UserRole, str(path))
            item.setToolTip(str(path))
            self.list.addItem(item)

    def _toggle_overlay(self, name: str, on: bool) -> None:
        overlays = [o for o in self.controller.scene.config.view.overlays if o != name]
        self.controller.apply({"view": {"overlays": overlays + [name] * on}})

    def show_live_error(self, figures: dict[str, float]) -> None:
        """The error against the ideal surface, one figure per model on show (empty: hide)."""
        if not figures:
            self.error.hide()
            return
        parts = ", ".join(f"{Shading(m).label} <b>{v:.1f}</b>" for m, v in figures.items())
        self.error.setText(
            f"Error against the ideal surface: {parts} levels "
            "<span style='color:#a0a6ae'>(RMSE over the interior, 8-bit)</span>"
        )
        self.error.show()

    def _open_item(self, item) -> None:
        if item is not None:
            self.ctx.window.open_path(item.data(Qt.UserRole))

    def sync(self, _changed) -> None:
        cfg = self.controller.scene.config
        path = self.controller.path
        self.text.setMarkdown(lesson_markdown(cfg, path))
        for name, box in self.overlay_boxes.items():
            box.blockSignals(True)
            box.setChecked(name in cfg.view.overlays)
            box.blockSignals(False)
        for k in range(self.list.count()):
            item = self.list.item(k)
            current = path is not None and Path(item.data(Qt.UserRole)) == path
            f = item.font()
            f.setBold(current)
            item.setFont(f)
