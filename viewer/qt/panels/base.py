"""The dock-panel registry and the base class every panel derives from.

A panel is a :class:`QDockWidget` built from a :class:`PanelContext`.
:func:`register_panel` adds a class to :data:`PANELS`; the main window
makes one instance of each, docks it, and lists it under View > Panels,
so later tools (the profile plot, the pixel inspector) add a panel with a
decorator and no edit to the window.

Each panel writes to the scene only through ``controller.apply`` and
reads it back in :meth:`Panel.sync` with the widgets' signals blocked
(see :mod:`viewer.qt.widgets`), so an undo of a rejected value, a scene
opened from disk, or a light dragged in the viewport all show up in the
controls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from PySide6.QtCore import QSize, Qt
from PySide6.QtWidgets import QDockWidget, QScrollArea, QVBoxLayout, QWidget

if TYPE_CHECKING:
    from ..contexts import PanelHost
    from ..controller import SceneController
    from ..scheduler import FrameScheduler


@dataclass
class PanelContext:
    """What a panel is built from: the scene's controller, the scheduler, the window."""

    controller: SceneController
    scheduler: FrameScheduler
    window: PanelHost  # the MainWindow: open dialogs, errors, the tools


PANELS: list[type[Panel]] = []


def register_panel(cls: type[Panel]) -> type[Panel]:
    """Class decorator: add a dock panel to every main window made afterwards."""
    if cls not in PANELS:
        PANELS.append(cls)
        PANELS.sort(key=lambda c: c.order)
    return cls


class Panel(QDockWidget):
    """A dock with a scrolling body; subclasses fill ``self.body`` and implement ``sync``."""

    title = "Panel"
    #: the name on the dock's tab and title bar, if shorter than ``title`` (which becomes the
    #: tooltip): the tabs of one dock area must fit side by side, whole
    tab_title: str | None = None
    #: a tool's dock (the profile plot, the inspector): closed until its tool or a lesson
    #: asks for it, so that the views have the room
    on_demand = False
    area = Qt.RightDockWidgetArea
    order = 100  # position among the docks (tabs) of its area
    #: keys whose change re-syncs this panel (prefixes of the dotted keys); None = any
    watches: tuple[str, ...] | None = None

    def __init__(self, ctx: PanelContext):
        super().__init__(self.tab_title or self.title)
        self.setToolTip(self.title)
        self.ctx = ctx
        self.controller = ctx.controller
        self.setObjectName(f"panel-{type(self).__name__}")
        self.setFeatures(
            QDockWidget.DockWidgetMovable
            | QDockWidget.DockWidgetClosable
            | QDockWidget.DockWidgetFloatable
        )
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QScrollArea.NoFrame)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)  # the dock fits its content
        self._scroll = scroll
        inner = QWidget()
        self.body = QVBoxLayout(inner)
        self.body.setContentsMargins(8, 8, 8, 8)
        self.body.setSpacing(8)
        scroll.setWidget(inner)
        self.setWidget(scroll)
        self.controller.changed.connect(self._on_changed)
        self.controller.replaced.connect(lambda: self.sync(None))
        # another object selected: the panels that show an object's sections follow it
        self.controller.object_selected.connect(lambda _i: self._on_changed({"objects"}))
        # a rejected value: show the model's (unchanged) values again
        self.controller.error.connect(lambda *_: self.sync(None))

    def finish(self) -> None:
        """Call at the end of a subclass's ``__init__``: stretch, then a first sync."""
        self.body.addStretch(1)
        self.sync(None)

    def fit_width(self) -> int:
        """Make the dock as wide as its content needs at the current type size; that width."""
        inner = self._scroll.widget()
        need = inner.minimumSizeHint().width() + self._scroll.verticalScrollBar().sizeHint().width()
        self.setMinimumWidth(need + 4)
        return need + 4

    def _on_changed(self, changed: set[str]) -> None:
        if self.watches is None or any(k.startswith(self.watches) for k in changed):
            self.sync(changed)

    def sync(self, changed: set[str] | None) -> None:
        """Show the model's values (``changed`` = dotted keys, None = everything)."""

    def on_frame(self, stats: dict) -> None:
        """Called after each software frame with its ``Renderer.stats`` (optional)."""

    def drag_hooks(self, widget) -> None:
        """Tell the scheduler while a slider is held (the reference waits)."""
        widget.pressed.connect(self.ctx.scheduler.begin_interaction)  # also a new undo step
        widget.released.connect(self.ctx.scheduler.end_interaction)


class BottomPanel(Panel):
    """A dock under the views, as wide as they are (the profile plot, the Code dock)."""

    area = Qt.BottomDockWidgetArea

    def fit_width(self) -> int:
        """No minimum width forced on the window: the dock takes the views' width."""
        return 480

    def sizeHint(self) -> QSize:
        from ..layout import bottom_height

        # the height the dock opens with (later: as left): a share of the window's
        return QSize(900, bottom_height(self.ctx.window.height()))
