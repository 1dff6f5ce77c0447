"""What a page, a panel or a tool may ask of the objects it is given: typed, not ``object``.

The view pages get a :class:`~viewer.qt.views.ViewContext` and the dock
panels a :class:`~viewer.qt.panels.base.PanelContext`. Their controller
and scheduler are the concrete :class:`~viewer.qt.controller.SceneController`
and :class:`~viewer.qt.scheduler.FrameScheduler`; the rest are described
here as :class:`typing.Protocol` classes, by the few methods used, so a
reader sees what a page may call on the window without reading the window,
and a test may hand in anything that has them.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from PySide6.QtGui import QMouseEvent, QPainter
    from PySide6.QtWidgets import QStatusBar

    from .tools import AnalysisTools
    from .viewport import ImageViewport


class MouseHandler(Protocol):
    """A gesture a viewport offers each press to, newest first.

    ``press`` returns True to take the gesture: that handler then gets the
    drag's ``move`` and ``release``. It may also define ``hover``,
    ``wheel`` and ``double_click`` (asked in the same order); the viewport
    calls only the methods a handler has.
    """

    def press(self, vp: ImageViewport, event: QMouseEvent) -> bool: ...


class Overlay(Protocol):
    """Something painted over a viewport's image, in image pixels (``vp.image_to_widget``)."""

    def draw(self, p: QPainter, vp: ImageViewport) -> None: ...


class SceneOverlays(Protocol):
    """The wireframe and normals of the frame on show (:class:`.overlays.FrameOverlays`)."""

    def draw_edges(self, p: QPainter, vp: ImageViewport) -> None: ...

    def draw_normals(self, p: QPainter, vp: ImageViewport) -> None: ...


class LightHandleLayer(MouseHandler, Overlay, Protocol):
    """The lights' handles: drawn on the software views, and grabbed by a press on one."""


class LessonLayer(Overlay, Protocol):
    """The lessons' constructions (halfway vectors, clip vertices), on both kinds of view."""

    def draw_reference(self, p: QPainter, vp: ImageViewport) -> None: ...


class PanelHost(Protocol):
    """The main window, as the dock panels use it: messages, dialogs, the tools."""

    tools: AnalysisTools

    def show_error(self, title: str, message: str) -> None: ...

    def statusBar(self) -> QStatusBar: ...  # Qt's name

    def export_folder(self) -> Path: ...

    def open_path(self, path: str | Path) -> bool: ...

    def open_mesh_dialog(self) -> None: ...

    def height(self) -> int: ...
