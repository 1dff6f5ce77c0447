"""The analysis tools of the scene views, and what ties them to the window.

One :class:`AnalysisTools` per main window. It puts together the
features' own state and tools, each in its package:

- :attr:`~AnalysisTools.mode`, the tool mode (:mod:`.toolmode`: Navigate,
  Profile, Inspect, what a plain left button does, and the Tools toolbar);
- :attr:`~AnalysisTools.line`, the profile line and the profile sampled
  along it (:mod:`.profile.line`), drawn and moved by
  :attr:`~AnalysisTools.line_tool` (:mod:`.profile.tool`);
- :attr:`~AnalysisTools.inspector`, the inspected pixel and its numbers
  (:mod:`.inspector.pixel`), picked and drawn by
  :attr:`~AnalysisTools.inspect_tool` (:mod:`.inspector.tool`);
- :attr:`~AnalysisTools.slope_breaks`, the slope-break map
  (:mod:`.slopebreak.overlay`);
- :attr:`~AnalysisTools.hybrid_methods`, hybrid's method per triangle
  (:mod:`.hybridmap`);
- :attr:`~AnalysisTools.perception`, the lateral-inhibition parameters
  shared with the Mach-band view (:mod:`.machband.perception`).

What is left here is the glue: the tools' handlers and overlays on each
new page's scene views, their docks shown when a tool or a lesson asks,
and the slow work done once the frame settles (:data:`SETTLE_MS` without
a frame and the hand at rest): the VTK pixel under the inspected one and
the slope-break map.
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, Qt, QTimer

from .hybridmap import HybridMethodLayer
from .inspector.panel import InspectorPanel
from .inspector.pixel import InspectedPixel
from .inspector.tool import InspectTool
from .machband.perception import perception_for
from .panels.base import Panel
from .profile.line import ProfileLine
from .profile.panel import ProfilePanel
from .profile.tool import ProfileLineTool
from .scheduler import SETTLE_MS
from .slopebreak.overlay import SlopeBreakLayer
from .toolmode import INSPECT, PROFILE, ToolMode

if TYPE_CHECKING:
    from .main_window import MainWindow


class AnalysisTools(QObject):
    """The window's analysis tools: their mode, their state, their docks and their timing."""

    def __init__(self, window: MainWindow):
        super().__init__(window)
        self.window = window
        self.controller = window.controller
        self.scheduler = window.scheduler
        self.mode = ToolMode(window)
        self.perception = perception_for(self.controller)
        self.line = ProfileLine(self.controller, self.scheduler, self.repaint)
        self.inspector = InspectedPixel(self.controller, self.page, self.repaint, self)
        self.line_tool = ProfileLineTool(self)
        self.inspect_tool = InspectTool(self)
        self.slope_breaks = SlopeBreakLayer(self)
        self.hybrid_methods = HybridMethodLayer(self)
        self._pages: weakref.WeakSet = weakref.WeakSet()
        self._first_page = True
        self._settle = QTimer(self, singleShot=True, interval=SETTLE_MS)
        self._settle.timeout.connect(self.settle_if_at_rest)
        # the right-hand docks run the full height; the profile dock sits under the views
        window.setCorner(Qt.BottomRightCorner, Qt.RightDockWidgetArea)
        window.setCorner(Qt.TopRightCorner, Qt.RightDockWidgetArea)
        self._profile_put_away = False
        self.mode.changed.connect(self._on_tool)
        self.inspector.picked.connect(lambda: self._show_panel(InspectorPanel))
        self.inspector.picked.connect(self.settle_later)  # its VTK pixel, even with no new frame
        window.stack.currentChanged.connect(self._on_page)
        self.scheduler.frame_done.connect(self._on_frame)
        self.scheduler.deferred_done.connect(self.inspector.fill_reference)
        self.controller.changed.connect(self._on_changed)
        self.controller.replaced.connect(self._on_replaced)

    def size(self) -> tuple[int, int]:
        return tuple(self.controller.scene.config.render.size)

    def _on_tool(self, name: str) -> None:
        for vp in self.scene_viewports():
            vp.unsetCursor()
        if name == PROFILE:
            self._show_panel(ProfilePanel)
        elif name == INSPECT:
            self._show_panel(InspectorPanel)

    def _show_panel(self, cls: type[Panel]):
        try:
            panel = self.window.panel(cls)
        except LookupError:
            return None
        panel.show()
        panel.raise_()
        return panel

    # ---------------------------------------------------------------- pages
    def attach(self, page) -> None:
        """Give the scene viewports of a new page the tools' mouse handlers and overlays."""
        if page in self._pages:
            return
        self._pages.add(page)
        for vp in page.viewports():
            role = getattr(vp, "role", None)
            if role not in ("software", "reference"):
                continue
            vp.add_mouse_handler(self.inspect_tool)
            vp.add_mouse_handler(self.line_tool)  # asked first (newest): profile mode
            if role == "software":
                vp.add_overlay("slope-breaks", self.slope_breaks.draw, z=12)
                vp.add_overlay("hybrid-methods", self.hybrid_methods.draw, z=11)
            vp.add_overlay("profile-line", self.line_tool.draw, z=40)
            vp.add_overlay("inspector", self.inspect_tool.draw, z=45)
        if self._first_page:  # after the window restored its docks
            self._first_page = False
            self._first_layout()

    def _first_layout(self) -> None:
        """The profile dock opens with a placed line, else it waits for the Profile tool."""
        settings = getattr(self.window, "settings", None)
        restored = settings is not None and settings.window_state()[1] is not None
        try:
            dock = self.window.panel(ProfilePanel)
        except LookupError:
            return
        if not restored:  # a first start: the plot gets 45% of the height once shown
            QTimer.singleShot(0, lambda: self._dock_height(dock))
        if self.controller.scene.config.view.profile:
            self._show_panel(ProfilePanel)
        elif not restored:  # no dock under the views until it is wanted
            dock.hide()

    def _dock_height(self, dock) -> None:
        self.window.resizeDocks([dock], [int(0.45 * self.window.height())], Qt.Vertical)

    def page(self):
        return getattr(self.window, "page", None)

    def _on_page(self, _index: int) -> None:
        """A page without the scene (the Mach-band view) has no use for the profile dock."""
        try:
            dock = self.window.panel(ProfilePanel)
        except (LookupError, AttributeError):
            return
        if not self.scene_viewports():
            if dock.isVisible():
                self._profile_put_away = True
                dock.hide()
        elif self._profile_put_away:
            self._profile_put_away = False
            dock.show()

    def scene_viewports(self, role: str | None = None) -> list:
        page = self.page()
        if page is None:
            return []
        out = [
            vp for vp in page.viewports() if getattr(vp, "role", None) in ("software", "reference")
        ]
        return [vp for vp in out if role is None or vp.role == role]

    def repaint(self) -> None:
        for vp in self.scene_viewports():
            vp.update()

    # --------------------------------------------------------------- events
    def _on_frame(self) -> None:
        self.inspector.refresh()
        self.slope_breaks.on_frame()
        self._settle.start()

    def settle_later(self) -> None:
        """Do the settled work :data:`SETTLE_MS` from now (again), once the hand rests."""
        self._settle.start()

    def settle_if_at_rest(self) -> None:
        """The settle timer's work: :meth:`flush` if the hand rests, else wait again."""
        left = self.scheduler.settle_left_ms()  # the scheduler's own "the hand rests"
        if left > 0.0 or self.scheduler.frame_due:  # moving, or a frame is on its way
            self._settle.start(max(10, int(left)))
            return
        self.flush()

    def flush(self) -> None:
        """Do the settled work now: the VTK pixel under the inspected one, the slope-break map."""
        self._settle.stop()
        self.inspector.fill_reference()
        self.slope_breaks.settled()

    def _on_changed(self, changed: set[str]) -> None:
        if "view.overlays" in changed:
            self.slope_breaks.sync_action()
            self.hybrid_methods.sync_action()
            self.slope_breaks.on_frame()
            self.repaint()
        if "view.profile" in changed:
            self.repaint()

    def _on_replaced(self) -> None:
        self.slope_breaks.sync_action()
        self.hybrid_methods.sync_action()
        self.inspector.clear()
        if self.controller.scene.config.view.profile:
            self._show_panel(ProfilePanel)

    # -------------------------------------------------------------- exports
    def export_profile_png_dialog(self) -> None:
        panel = self._show_panel(ProfilePanel)
        if panel is not None:
            panel.export_png_dialog()

    def export_profile_csv_dialog(self) -> None:
        panel = self._show_panel(ProfilePanel)
        if panel is not None:
            panel.export_csv_dialog()

    def export_inspection_csv_dialog(self) -> None:
        panel = self._show_panel(InspectorPanel)
        if panel is not None:
            panel.export_csv_dialog()
