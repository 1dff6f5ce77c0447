"""What the app remembers between launches (QSettings, INI format).

- the window geometry and the dock layout;
- the last scene: the whole configuration as TOML plus the folder its
  relative mesh paths resolve against, and the file it came from; the next
  launch without an argument reopens exactly that state;
- the user's own folder, where Save puts scenes (the shipped presets in
  ``assets/`` are read-only to the app), and the last export folder; both
  start in :func:`default_user_folder` (Documents/Shading Viewer);
- recent files, the view mode, display options, the difference view's
  colour scale.

Tests pass ``path`` (and ``user_folder``) to keep their settings and files
in a temporary folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from PySide6.QtCore import QByteArray, QSettings, QStandardPaths

ORGANIZATION = "shading-viewer"
APPLICATION = "Shading Viewer"
MAX_RECENT = 8


def default_user_folder() -> Path:
    """Where a user's scenes and exports go first: ``<Documents>/Shading Viewer``.

    The platform's documents folder (``QStandardPaths``), else the home
    folder; created when something is first written there.
    """
    docs = QStandardPaths.writableLocation(QStandardPaths.DocumentsLocation)
    return Path(docs or Path.home()) / APPLICATION


class Settings:
    """A thin typed layer over :class:`QSettings`."""

    def __init__(
        self,
        path: str | Path | None = None,
        organization: str = ORGANIZATION,
        application: str = APPLICATION,
        user_folder: str | Path | None = None,
    ):
        self.default_folder = Path(user_folder) if user_folder else default_user_folder()
        if path is not None:
            self.qs = QSettings(str(path), QSettings.IniFormat)
        else:
            self.qs = QSettings(QSettings.IniFormat, QSettings.UserScope, organization, application)

    # ------------------------------------------------------------- generic
    def get(self, key: str, default: Any = None, kind: type | None = None) -> Any:
        value = self.qs.value(key, default)
        if value is None or kind is None:
            return value
        if kind is bool:  # INI stores booleans as "true" / "false"
            return value if isinstance(value, bool) else str(value).lower() == "true"
        try:
            return kind(value)
        except (TypeError, ValueError):
            return default

    def set(self, key: str, value: Any) -> None:
        self.qs.setValue(key, value)

    def sync(self) -> None:
        self.qs.sync()

    # ------------------------------------------------------------- window
    def window_state(self) -> tuple[QByteArray | None, QByteArray | None]:
        return self.qs.value("window/geometry"), self.qs.value("window/state")

    def save_window_state(self, geometry: QByteArray, state: QByteArray) -> None:
        self.set("window/geometry", geometry)
        self.set("window/state", state)

    # --------------------------------------------------------------- scene
    def last_scene(self) -> tuple[str, str, str] | None:
        """(TOML text, base folder, file path or "") of the last session, or None."""
        text = self.get("scene/toml", "", str)
        if not text:
            return None
        return text, self.get("scene/base_dir", ".", str), self.get("scene/path", "", str)

    def save_last_scene(self, toml: str, base_dir: str, path: str) -> None:
        self.set("scene/toml", toml)
        self.set("scene/base_dir", base_dir)
        self.set("scene/path", path)

    # ------------------------------------------------------------- folders
    def user_folder(self) -> Path:
        """The folder Save offers: the last one saved to, else the default user folder."""
        d = Path(self.get("folders/user", str(self.default_folder), str))
        return d if d.is_dir() else self.default_folder

    def set_user_folder(self, folder: str | Path) -> None:
        self.set("folders/user", str(folder))

    def export_dir(self, default: Path | None = None) -> Path:
        """The folder Export offers: the last one exported to, else ``default``
        (the user folder)."""
        default = self.default_folder if default is None else default
        d = Path(self.get("export/dir", str(default), str))
        return d if d.is_dir() else default

    def set_export_dir(self, folder: str | Path) -> None:
        self.set("export/dir", str(folder))

    def recent_files(self) -> list[str]:
        value = self.qs.value("recent/files", [])
        if isinstance(value, str):  # one entry comes back as a plain string
            value = [value]
        return [v for v in (value or []) if v]

    def add_recent(self, path: str | Path) -> list[str]:
        p = str(Path(path).resolve())
        files = [p] + [f for f in self.recent_files() if f != p]
        files = files[:MAX_RECENT]
        self.set("recent/files", files)
        return files
