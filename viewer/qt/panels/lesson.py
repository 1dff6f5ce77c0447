"""Lesson panel: the lecture presets in ``assets/scenes`` and the current scene's text.

Presets are listed in file-name order (name them ``01-...toml`` to fix the
lecture order) by their ``title``. Double-click, or select and press
Open, to load one; the scene's ``title`` and ``description`` (Markdown)
show below the list.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QLabel, QListWidget, QListWidgetItem, QPushButton, QTextBrowser

from ...assets import SCENES
from .base import Panel, register_panel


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
    watches = ("title", "description")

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
        self.refresh_presets()
        self.sync(None)

    def refresh_presets(self) -> None:
        self.list.clear()
        for path, title in presets(self.folder):
            item = QListWidgetItem(title)
            item.setData(Qt.UserRole, str(path))
            item.setToolTip(str(path))
            self.list.addItem(item)

    def _open_item(self, item) -> None:
        if item is not None:
            self.ctx.window.open_path(item.data(Qt.UserRole))

    def sync(self, _changed) -> None:
        cfg = self.controller.scene.config
        title = cfg.title or "Untitled scene"
        path = self.controller.path
        where = f"\n\n*{path.name}*" if path else ""
        self.text.setMarkdown(f"## {title}\n\n{cfg.description or ''}{where}")
        for k in range(self.list.count()):
            item = self.list.item(k)
            current = path is not None and Path(item.data(Qt.UserRole)) == path
            f = item.font()
            f.setBold(current)
            item.setFont(f)
