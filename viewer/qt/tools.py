"""The analysis tools of the scene views: Navigate, Profile and Inspect, and what they share.

One :class:`AnalysisTools` per main window. It owns the *tool mode*, which
decides what a plain left button does in a scene viewport:

==========  =====  ============================================================
tool        key    left button in the software or reference view
==========  =====  ============================================================
Navigate    Esc    orbit (the default; every other gesture works in every tool)
Profile     P      drag: draw the profile line (drag an end or the line to move
                   it; Shift snaps to 45°); click: the scanline under the cursor
Inspect     I      click or drag: inspect the pixel under the cursor
==========  =====  ============================================================

Right and middle drags still pan, the wheel dollies, Ctrl+left drags the
selected light, and a light handle can be grabbed in every tool, so a
student can move the light while watching the profile or the inspector.

It also holds what the tools share: the profile line (stored in the
scene's ``view.profile``, fractions of the image, so a lesson opens with
it placed), the last sampled :class:`~viewer.analysis.profile.Profile`
(drawn on the view), the inspected pixel and its
:class:`~viewer.analysis.inspector.Inspection` (recomputed after every
frame, so it follows a light drag), the lateral-inhibition parameters
(:class:`PerceptionSettings`, shared with the Mach-band view), and the
slope-break map (:class:`~viewer.qt.slopebreak.overlay.SlopeBreakLayer`).

The analysis functions run shade stages of the controller's renderer (the
other models from the same G-buffer); :func:`~viewer.analysis.keys.keep_stats` puts
``Renderer.stats`` back afterwards, so it keeps describing the frame on
show (the status bar, the drag benchmark and the tests read it).
"""

from __future__ import annotations

import time
import weakref

from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtGui import QActionGroup
from PySide6.QtWidgets import QLabel, QSizePolicy, QToolBar, QWidget

from ..analysis.keys import keep_stats, scene_key
from ..analysis.perception import DEFAULT, LateralInhibition
from ..scene.schema import Shading
from . import theme
from .inspector.panel import InspectorPanel
from .panels.base import Panel
from .profile.panel import ProfilePanel
from .scheduler import SETTLE_MS

NAVIGATE, PROFILE, INSPECT = "navigate", "profile", "inspect"
TOOLS = (NAVIGATE, PROFILE, INSPECT)
TOOL_HINTS = {
    NAVIGATE: "left drag orbits · right drag pans · wheel dollies · Ctrl+drag moves the light",
    PROFILE: "drag: draw the line · drag an end: move it · click: a scanline · Shift: 45°",
    INSPECT: "click or drag over a pixel, in either view",
}
SLOPE_BREAKS = "slope-breaks"  # its name in the scene's view.overlays


# ------------------------------------------------------------ perception
class PerceptionSettings(QObject):
    """The lateral-inhibition model the plots use (one per controller, shared)."""

    changed = Signal()

    def __init__(self, model: LateralInhibition = DEFAULT):
        super().__init__()
        self._model = model

    @property
    def model(self) -> LateralInhibition:
        return self._model

    def set(self, **values) -> None:
        """Change ``centre``, ``surround`` or ``strength``; the surround stays the wider.

        Values a slider can reach on its way are made valid rather than
        refused: a centre at or past the surround pushes the surround out
        (and the other way round), the strength stays below 1.
        """
        m = self._model
        v = {"centre": m.centre, "surround": m.surround, "strength": m.strength}
        v.update({k: float(x) for k, x in values.items()})
        v["centre"] = max(0.0, v["centre"])
        v["strength"] = min(max(v["strength"], 0.0), 0.99)
        if v["surround"] <= v["centre"]:
            if "centre" in values:
                v["surround"] = v["centre"] + 0.5
            else:
                v["centre"] = max(0.0, v["surround"] - 0.5)
                v["surround"] = max(v["surround"], 0.5)
        new = LateralInhibition(**v)
        if new != m:
            self._model = new
            self.changed.emit()


_PERCEPTION: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def perception_for(controller) -> PerceptionSettings:
    """The :class:`PerceptionSettings` of ``controller`` (made on first use)."""
    s = _PERCEPTION.get(controller)
    if s is None:
        s = _PERCEPTION[controller] = PerceptionSettings()
    return s


# ----------------------------------------------------------------- tools
class AnalysisTools(QObject):
    """The window's tool mode and the state the profile and inspector tools share.

    Signals
    -------
    tool_changed(str)
        The tool mode: ``"navigate"``, ``"profile"`` or ``"inspect"``.
    inspection_changed()
        A new :attr:`inspection` (another pixel, or the same one re-evaluated).
    """

    tool_changed = Signal(str)
    inspection_changed = Signal()

    def __init__(self, window):
        super().__init__(window)
        from .inspector.tool import InspectTool
        from .profile.tool import ProfileLineTool
        from .slopebreak.overlay import SlopeBreakLayer

        self.window = window
        self.controller = window.controller
        self.scheduler = window.scheduler
        self.tool = NAVIGATE
        self.perception = perception_for(self.controller)
        self.profile = None  # the last Profile sampled by the profile dock
        self.cursor: tuple[float, float] | None = None  # the plot's hover point, image px
        #: the inspected pixel: its centre as fractions of the image, and the model it showed
        self.pixel: tuple[float, float, Shading | None] | None = None
        self.inspection = None
        self.inspect_ms = 0.0
        self._inspected_key = None
        self._reference_key = None
        self.line_tool = ProfileLineTool(self)
        self.inspect_tool = InspectTool(self)
        self.slope_breaks = SlopeBreakLayer(self)
        self._pages: weakref.WeakSet = weakref.WeakSet()
        self._first_page = True
        self._settle = QTimer(self, singleShot=True, interval=SETTLE_MS)
        self._settle.timeout.connect(self._settled)
        # the right-hand docks run the full height; the profile dock sits under the views
        window.setCorner(Qt.BottomRightCorner, Qt.RightDockWidgetArea)
        window.setCorner(Qt.TopRightCorner, Qt.RightDockWidgetArea)
        self._profile_put_away = False
        window.stack.currentChanged.connect(self._on_page)
        self.scheduler.frame_done.connect(self._on_frame)
        self.scheduler.deferred_done.connect(self._fill_reference_pixel)
        self.controller.changed.connect(self._on_changed)
        self.controller.replaced.connect(self._on_replaced)

    # ------------------------------------------------------------ tool mode
    def set_tool(self, name: str) -> None:
        if name not in TOOLS:
            raise ValueError(f"tool {name!r}: must be one of {', '.join(TOOLS)}")
        actions = getattr(self.window, "actions_", {})
        for t in TOOLS:
            a = actions.get(f"tool:{t}")
            if a is not None:
                a.blockSignals(True)
                a.setChecked(t == name)
                a.blockSignals(False)
        if name == self.tool:
            return
        self.tool = name
        for vp in self.scene_viewports():
            vp.unsetCursor()
        if name == PROFILE:
            self._show_panel(ProfilePanel)
        elif name == INSPECT:
            self._show_panel(InspectorPanel)
        self._show_hint()
        self.tool_changed.emit(name)

    # the action slots (checkable actions pass their state)
    def set_navigate(self, on: bool = True) -> None:
        self.set_tool(NAVIGATE) if on else self.set_tool(self.tool)

    def set_profile(self, on: bool = True) -> None:
        self.set_tool(PROFILE if on else NAVIGATE)

    def set_inspect(self, on: bool = True) -> None:
        self.set_tool(INSPECT if on else NAVIGATE)

    def _show_hint(self) -> None:
        hint = getattr(self, "hint", None)
        if hint is not None:
            hint.setText(TOOL_HINTS[self.tool])
            hint.setToolTip(TOOL_HINTS[self.tool])

    def _show_panel(self, cls: type[Panel]):
        try:
            panel = self.window.panel(cls)
        except LookupError:
            return None
        panel.show()
        panel.raise_()
        return panel

    def build_toolbar(self, actions: dict) -> QToolBar:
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
        self.sync_actions()
        return bar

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

    # --------------------------------------------------------- profile line
    def size(self) -> tuple[int, int]:
        return tuple(self.controller.scene.config.render.size)

    def profile_line(self) -> tuple[float, float, float, float] | None:
        """The placed line in image pixels (x0, y0, x1, y1), or None."""
        f = self.controller.scene.config.view.profile
        if not f:
            return None
        w, h = self.size()
        return (f[0] * w, f[1] * h, f[2] * w, f[3] * h)

    def set_profile_line(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Place the line (image pixels; clamped to the image), as ``view.profile``."""
        w, h = self.size()
        fr = [round(min(max(v / s, 0.0), 1.0), 6) for v, s in ((x0, w), (y0, h), (x1, w), (y1, h))]
        ok = self.controller.apply({"view": {"profile": fr}})
        self.scheduler.request()  # view.* renders nothing; the dock resamples after the frame
        return ok

    def set_scanline(self, row: int) -> bool:
        """The line through the centres of image row ``row``, one sample per pixel."""
        from ..analysis.profile import scanline

        w, h = self.size()
        (x0, y0), (x1, y1) = scanline((w, h), min(max(int(row), 0), h - 1))
        return self.set_profile_line(x0, y0, x1, y1)

    def clear_profile(self) -> None:
        self.controller.apply({"view": {"profile": []}})
        self.profile = None
        self.cursor = None
        self.repaint()

    # ------------------------------------------------------------ inspector
    def inspect_pixel(self, col: int, row: int, shading: Shading | None = None) -> None:
        """Inspect image pixel (``col``, ``row``) of the model ``shading`` (None: the scene's)."""
        w, h = self.size()
        self.pixel = ((col + 0.5) / w, (row + 0.5) / h, shading)
        self._inspected_key = None
        self._reference_key = None
        self.refresh_inspection()
        self._show_panel(InspectorPanel)

    def clear_inspection(self) -> None:
        self.pixel = None
        self.inspection = None
        self.inspection_changed.emit()
        self.repaint()

    def pixel_position(self) -> tuple[int, int] | None:
        """The inspected pixel (column, row) at the current image size."""
        if self.pixel is None:
            return None
        w, h = self.size()
        return min(int(self.pixel[0] * w), w - 1), min(int(self.pixel[1] * h), h - 1)

    def refresh_inspection(self) -> None:
        """Evaluate the inspected pixel again if anything it depends on changed."""
        from ..analysis.inspector import inspect

        pos = self.pixel_position()
        if pos is None:
            return
        cfg = self.controller.scene.config
        shading = self.pixel[2]
        key = (scene_key(cfg), pos, shading)
        if key == self._inspected_key:
            return
        r = self.controller.renderer
        t0 = time.perf_counter()
        try:
            with keep_stats(r):
                insp = inspect(r, pos[0], pos[1], shading)
        except ValueError:
            return  # the image is being resized: the next frame tries again
        self.inspect_ms = 1e3 * (time.perf_counter() - t0)
        self._inspected_key = key
        old = self.inspection
        if old is not None and self._reference_key == (scene_key(cfg), pos):
            insp.reference_pixel = old.reference_pixel
        self.inspection = insp
        self._reference_from_page()
        self.inspection_changed.emit()
        self.repaint()

    def _reference_image(self):
        """The VTK image on show, if the page has one of the current scene."""
        page = self.page()
        if page is None or not hasattr(page, "reference_stale") or page.reference_stale():
            return None
        return page.reference_image()

    def _reference_from_page(self) -> bool:
        insp = self.inspection
        if insp is None:
            return False
        img = self._reference_image()
        if img is None or img.shape[:2] != self.size()[::-1]:
            return False
        insp.reference_pixel = img[insp.y, insp.x].copy()
        self._reference_key = (scene_key(self.controller.scene.config), (insp.x, insp.y))
        return True

    def _fill_reference_pixel(self) -> None:
        """After the frame settled: the VTK pixel under the inspected one (renders if need be)."""
        insp = self.inspection
        if insp is None:
            return
        key = (scene_key(self.controller.scene.config), (insp.x, insp.y))
        if key == self._reference_key:
            return
        if not self._reference_from_page():
            from ..reference import reference_renderer

            try:
                img = reference_renderer(self.controller.scene).render(
                    self.controller.reference_model()
                )
            except (RuntimeError, ValueError, MemoryError):
                return
            if img.shape[:2] != self.size()[::-1]:
                return
            insp.reference_pixel = img[insp.y, insp.x].copy()
            self._reference_key = key
        self.inspection_changed.emit()

    # ------------------------------------------------------------- overlays
    def slope_breaks_on(self) -> bool:
        return SLOPE_BREAKS in self.controller.scene.config.view.overlays

    def toggle_slope_breaks(self, on: bool) -> None:
        overlays = [o for o in self.controller.scene.config.view.overlays if o != SLOPE_BREAKS]
        if on:
            overlays.append(SLOPE_BREAKS)
        self.controller.apply({"view": {"overlays": overlays}})

    def sync_actions(self) -> None:
        a = getattr(self.window, "actions_", {}).get("slope_breaks")
        if a is not None:
            a.blockSignals(True)
            a.setChecked(self.slope_breaks_on())
            a.blockSignals(False)

    # --------------------------------------------------------------- events
    def _on_frame(self) -> None:
        self.refresh_inspection()
        self.slope_breaks.on_frame()
        self._settle.start()

    def settle_later(self) -> None:
        """Do the settled work :data:`SETTLE_MS` from now (again), once the hand rests."""
        self._settle.start()

    def _settled(self) -> None:
        left = self.scheduler.settle_left_ms()  # the scheduler's own "the hand rests"
        if left > 0.0 or self.scheduler.frame_due:  # moving, or a frame is on its way
            self._settle.start(max(10, int(left)))
            return
        self.flush()

    def flush(self) -> None:
        """Do the settled work now: the VTK pixel under the inspected one, the slope-break map."""
        self._settle.stop()
        self._fill_reference_pixel()
        self.slope_breaks.settled()

    def _on_changed(self, changed: set[str]) -> None:
        if "view.overlays" in changed:
            self.sync_actions()
            self.slope_breaks.on_frame()
            self.repaint()
        if "view.profile" in changed:
            self.repaint()

    def _on_replaced(self) -> None:
        self.sync_actions()
        self.clear_inspection()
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
