"""The tool mode: what a plain left button does in a scene view (Navigate, Profile, Inspect).

==========  =====  ============================================================
tool        key    left button in the software or reference view
==========  =====  ============================================================
Navigate    Esc    orbit (the default; every other gesture works in every tool)
Profile     P      drag: draw the profile line (drag an end or the line to move
                   it; Shift snaps to 45°); click: the scanline under the cursor
Inspect     I      click or drag: inspect the pixel under the cursor
==========  =====  ============================================================

Right and middle drags still pan, the wheel dollies, Ctrl+left drags the
selected light, and a light handle can be grabbed in every tool. One
:class:`ToolMode` per window; it also builds the Tools toolbar, whose
buttons are the window's ``tool:*`` actions (one checked) and whose
right end says what the left button does now.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, Qt, Signal
from PySide6.QtGui import QAction, QActionGroup
from PySide6.QtWidgets import QLabel, QMainWindow, QSizePolicy, QToolBar, QWidget

from . import theme

NAVIGATE, PROFILE, INSPECT = "navigate", "profile", "inspect"
TOOLS = (NAVIGATE, PROFILE, INSPECT)
TOOL_HINTS = {
    NAVIGATE: "left drag orbits · right drag pans · wheel dollies · Ctrl+drag moves the light",
    PROFILE: "drag: draw the line · drag an end: move it · click: a scanline · Shift: 45°",
    INSPECT: "click or drag over a pixel, in either view",
}


class ToolMode(QObject):
    """The current tool, its actions and its toolbar.

    Signals
    -------
    changed(str)
        The tool mode: ``"navigate"``, ``"profile"`` or ``"inspect"``.
    """

    changed = Signal(str)

    def __init__(self, window: QMainWindow):
        super().__init__(window)
        self.window = window
        self.tool = NAVIGATE
        self.toolbar: QToolBar | None = None
        self.hint: QLabel | None = None

    def _actions(self) -> dict[str, QAction]:
        return getattr(self.window, "actions_", {})

    def set(self, name: str) -> None:
        """Make ``name`` the tool (ValueError for a name not in :data:`TOOLS`)."""
        if name not in TOOLS:
            raise ValueError(f"tool {name!r}: must be one of {', '.join(TOOLS)}")
        actions = self._actions()
        for t in TOOLS:
            a = actions.get(f"tool:{t}")
            if a is not None:
                a.blockSignals(True)
                a.setChecked(t == name)
                a.blockSignals(False)
        if name == self.tool:
            return
        self.tool = name
        self._show_hint()
        self.changed.emit(name)

    # the action slots (checkable actions pass their state)
    def set_navigate(self, on: bool = True) -> None:
        self.set(NAVIGATE) if on else self.set(self.tool)

    def set_profile(self, on: bool = True) -> None:
        self.set(PROFILE if on else NAVIGATE)

    def set_inspect(self, on: bool = True) -> None:
        self.set(INSPECT if on else NAVIGATE)

    def _show_hint(self) -> None:
        if self.hint is not None:
            self.hint.setText(TOOL_HINTS[self.tool])
            self.hint.setToolTip(TOOL_HINTS[self.tool])

    def build_toolbar(self, actions: dict[str, QAction]) -> QToolBar:
        """The Tools toolbar: the three tools (one checked) and the slope-break map."""
        bar = QToolBar("Tools", self.window)
        bar.setObjectName("toolbar-tools")
        bar.setMovable(False)
        bar.setToolButtonStyle(Qt.ToolButtonTextOnly)
        checked = theme.ACCENT.darker(150).name()
        bar.setStyleSheet(
            "QToolButton { padding: 3px 10px; border-radius: 3px; }"
            f"QToolButton:checked {{ background: {checked}; color: white; }}"
        )
        group = QActionGroup(self)
        group.setExclusive(True)
        bar.addWidget(QLabel("  Tool  "))
        for t in TOOLS:
            a = actions[f"tool:{t}"]
            group.addAction(a)
            a.setIconText(f"{a.text().replace('&', '')}  [{a.shortcut().toString()}]")
            bar.addAction(a)
        actions[f"tool:{self.tool}"].setChecked(True)
        bar.addSeparator()
        a = actions["slope_breaks"]
        a.setIconText(f"Slope-break map  [{a.shortcut().toString()}]")
        bar.addAction(a)
        # what the left button does now, in the toolbar (the status bar is the frame's)
        spacer = QWidget()
        spacer.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Preferred)
        bar.addWidget(spacer)
        self.hint = QLabel("")
        self.hint.setStyleSheet(f"color: {theme.MUTED.name()}; padding-right: 8px;")
        bar.addWidget(self.hint)
        self.window.addToolBar(Qt.TopToolBarArea, bar)
        self.toolbar = bar
        self._show_hint()
        return bar
