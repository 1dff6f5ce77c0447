"""MainWindow: the view modes in the centre, dock panels, menus, status bar, settings.

The window owns the :class:`~viewer.qt.scheduler.FrameScheduler`; every
model change, resize and view-mode switch requests a frame from it, and it
calls back :meth:`MainWindow._render_frame` (the current page's fast
part) and :meth:`MainWindow._render_deferred` (the reference). Errors from
the controller arrive as a signal and are shown in a dialog; the scene is
untouched by then.

The dock layout is kept by :class:`~viewer.qt.layout.DockLayout`: a view
mode never resizes the window, and a detour (the Mach-band page, which
hides the profile dock, or presentation mode) puts the docks back exactly.
Presentation mode (F11) is for a projector: full screen, larger type and
thicker overlay lines, every dock and bar put away so the views fill the
screen; L shows the lesson text beside them (:mod:`viewer.qt.lesson.sheet`),
F9 the control panels.

Files: the shipped presets in ``assets/`` are read-only to the app. Save
writes back only to a file of the user's own; a preset (or a new scene) is
saved to the user's folder (Documents/Shading Viewer by default,
remembered), and a path inside ``assets/`` is refused with a message.
Export starts in the user's folder too.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import TypeVar

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import (
    QFileDialog,
    QHBoxLayout,
    QMainWindow,
    QMessageBox,
    QStackedWidget,
    QWidget,
)

from ..analysis.panel import DIFF_SCALE
from ..assets import ASSETS
from ..imageio import ExportError, write_png
from ..scene.schema import Illumination, Projection, SceneError, Shading
from ..scene.schema import ViewMode as SchemaViewMode
from .actions import build_menus
from .dialogs import OPEN_FILTER, ShortcutsDialog, show_about
from .docks import PANELS, CodePanel, LessonPanel, Panel, PanelContext, ProfilePanel
from .export import ExportDialog, render_panel
from .interaction import NavigationHandler
from .large_mesh import MeshOpener
from .layout import DockLayout, PageHolder
from .lesson.live_error import LiveError
from .lesson.overlays import LessonOverlays
from .lesson.sheet import LessonSheet
from .lights.handles import LightHandles
from .overlays import FrameOverlays
from .presentation import Presentation
from .scheduler import FrameScheduler
from .settings import Settings
from .statusbar import StatusPanel
from .tools import AnalysisTools
from .view_modes import VIEW_MODES
from .views import ViewContext

P = TypeVar("P", bound=Panel)

DEFAULT_MODE = "side-by-side"
SCHEMA_MODES = {m.value for m in SchemaViewMode}


def is_shipped(path) -> bool:
    """Whether ``path`` lies inside the package's ``assets/`` (read-only to the app)."""
    return Path(path).resolve().is_relative_to(ASSETS.resolve())


def shows_scene(page) -> bool:
    """Whether a view page shows the scene (the Mach-band page does not)."""
    return any(getattr(vp, "role", None) in ("software", "reference") for vp in page.viewports())


class MainWindow(QMainWindow):
    def __init__(self, controller, settings: Settings | None = None):
        super().__init__()
        self.controller = controller
        self.settings = settings if settings is not None else Settings()
        self.setAcceptDrops(True)
        self.setDockOptions(QMainWindow.AnimatedDocks | QMainWindow.AllowTabbedDocks)
        self.scheduler = FrameScheduler(self._render_frame, self._render_deferred, self)
        self.scheduler.painted = self._frame_painted
        #: the helper compiling the kernels for later frames on a first start
        #: (warmup.Background, set by run_app), or None
        self.background_compile = None
        self._paints_at_frame: int | None = None  # the primary view's paints at the last frame
        self.opener = MeshOpener(self)  # large meshes: warned about, decimated on request
        self.overlays = FrameOverlays(controller)
        handles = LightHandles(controller, self.scheduler, self.overlays)
        nav = NavigationHandler(controller, self.scheduler)
        self.lesson_overlays = LessonOverlays(controller, lambda: self._repaint())
        self.view_context = ViewContext(
            controller, self.scheduler, nav, self.overlays, handles, self.lesson_overlays
        )
        self.stack = QStackedWidget()
        self.lesson_sheet = LessonSheet(controller)
        central = QWidget()
        row = QHBoxLayout(central)
        row.setContentsMargins(0, 0, 0, 0)
        row.setSpacing(0)
        row.addWidget(self.stack, 1)
        row.addWidget(self.lesson_sheet)
        self.setCentralWidget(central)
        self.layout_ = DockLayout(self)
        self._scene_layout = None  # the docks as a scene page left them (see _show_mode)
        self.diff_scale = self.settings.get("diff/scale", DIFF_SCALE, float)
        self.pages: dict = {}
        self.page = None
        self.mode: str | None = None
        self.last_stats: list[dict] = []
        self.status = StatusPanel(self.statusBar(), self.scheduler)
        self.tools = AnalysisTools(self)  # Navigate / Profile / Inspect: before the menus
        self.actions_ = build_menus(self)
        self.tools.mode.build_toolbar(self.actions_)
        self.tools.slope_breaks.sync_action()
        self.tools.hybrid_methods.sync_action()
        self._build_panels()
        self.live_error = LiveError(self)
        self.live_error.updated.connect(self.panel(LessonPanel).show_live_error)
        controller.changed.connect(self._on_changed)
        controller.display_changed.connect(self._on_display)
        controller.replaced.connect(self._on_replaced)
        controller.error.connect(self.show_error)
        controller.light_selected.connect(lambda _i: self._repaint())
        controller.object_selected.connect(lambda _i: self._show_object())
        controller.history_changed.connect(self._sync_history)
        self.scheduler.interaction_started.connect(controller.history.seal)  # a new undo step
        screen = self.screen().availableGeometry()
        self.resize(min(1500, int(0.96 * screen.width())), min(940, int(0.94 * screen.height())))
        self.presentation = Presentation(self)
        self._sheet_took_panels = False  # L put the control panels away (and brings them back)
        self._restored = False
        self._restore_settings()
        self.rebuild_recent()
        self._sync_actions()
        self._sync_history()
        self._show_object()

    # ------------------------------------------------------------ building
    def _build_panels(self) -> None:
        ctx = PanelContext(self.controller, self.scheduler, self)
        self.panels = []
        first_in_area: dict = {}
        for cls in PANELS:
            panel = cls(ctx)
            panel.fit_width()
            self.addDockWidget(cls.area, panel)
            if cls.area in first_in_area:
                self.tabifyDockWidget(first_in_area[cls.area], panel)
            else:
                first_in_area[cls.area] = panel
            self.panels_menu.addAction(panel.toggleViewAction())
            self.panels.append(panel)
        for panel in first_in_area.values():
            panel.raise_()
        for panel in self.panels:
            if panel.on_demand:
                panel.hide()  # until its tool or a lesson asks (restoreState may show it)

    def panel(self, cls: type[P]) -> P:
        """This window's dock of class ``cls`` (LookupError if it has none)."""
        for p in self.panels:
            if isinstance(p, cls):
                return p
        raise LookupError(f"no {cls.__name__} in this window")

    # ----------------------------------------------------------- view modes
    def set_view_mode(self, name: str) -> None:
        """Show view mode ``name``; a mode the schema knows is stored in ``view.mode``."""
        if name not in VIEW_MODES:
            name = DEFAULT_MODE
        if name in SCHEMA_MODES and self.controller.scene.config.view.mode.value != name:
            self.controller.apply({"view": {"mode": name}})  # -> _on_changed -> _show_mode
        self._show_mode(name)

    def _show_mode(self, name: str) -> None:
        if name not in VIEW_MODES:
            name = DEFAULT_MODE
        if name == self.mode:
            return
        page = self.pages.get(name)
        if page is None:
            page = VIEW_MODES[name].build(self.view_context)
            self.pages[name] = page
            # in a scroll area: a large page must not widen the window for every other one
            page.holder = PageHolder(page)
            self.stack.addWidget(page.holder)
            self.tools.attach(page)  # the Profile and Inspect tools on its scene views
            if hasattr(page, "scale_changed"):  # the difference view's colour scale
                page.set_scale(self.diff_scale)
                page.scale_changed.connect(self._on_diff_scale)
        old = self.page
        if old is not None:
            old.primary().resized.disconnect(self._on_resized)
            if shows_scene(old) and not shows_scene(page):
                self._scene_layout = self.layout_.snapshot()  # the detour hides docks
        self.page, self.mode = page, name
        self.stack.setCurrentWidget(page.holder)
        if self._scene_layout is not None and shows_scene(page):
            snap, self._scene_layout = self._scene_layout, None
            self.layout_.restore(snap, geometry=False)  # back from the detour: docks as they were
        page.primary().resized.connect(self._on_resized)
        self.controller.request_size(*page.primary().render_size())
        self.actions_[f"mode:{name}"].setChecked(True)
        self.scheduler.request()

    def _on_diff_scale(self, vmax: float) -> None:
        self.diff_scale = float(vmax)
        self.settings.set("diff/scale", self.diff_scale)

    def _on_resized(self, w: int, h: int) -> None:
        self.controller.request_size(w, h)
        if (w, h) != tuple(self.controller.scene.config.render.size):
            self.scheduler.request()  # else the same picture: the viewport just repaints

    # ------------------------------------------------------------ rendering
    def _render_frame(self) -> bool:
        self.controller.apply_pending_size()
        try:
            stats, due = self.page.render_frame()
        except (SceneError, MemoryError, ValueError) as e:
            self.show_error("Rendering failed", f"{type(e).__name__}: {e}")
            return False
        self.last_stats = stats
        self.status.show_frame(stats)
        for p in self.panels:
            p.on_frame(stats[0] if stats else {})
        self._paints_at_frame = getattr(self.page.primary(), "paints", None)
        return due

    def _frame_painted(self) -> bool:
        """Whether the software frame just rendered is on screen (or cannot be: hidden)."""
        vp = self.page.primary() if self.page is not None else None
        before = self._paints_at_frame
        if vp is None or not vp.isVisible() or before is None:
            return True  # hidden, or a page that does not count its paints (the stepper)
        return vp.paints > before

    def _render_deferred(self) -> None:
        try:
            self.page.render_deferred()
        except (SceneError, MemoryError, ValueError, RuntimeError) as e:
            self.show_error("The VTK reference failed", f"{type(e).__name__}: {e}")
            return
        self.status.show_reference(getattr(self.controller, "reference_stats", None))

    def _repaint(self) -> None:
        for vp in self.page.viewports() if self.page else ():
            vp.update()

    # --------------------------------------------------------- model events
    def _on_changed(self, changed: set[str]) -> None:
        if "view.mode" in changed:
            self._show_mode(self.controller.scene.config.view.mode.value)
        if any(not k.startswith("view.") for k in changed):
            self.scheduler.request()  # view.* alone changes no rendered pixel
        if any(k.startswith("render.") or k in ("title", "camera.projection") for k in changed):
            self._sync_actions()
            self._update_title()
        if any(k.startswith("objects") for k in changed):
            self._show_object()

    def _on_display(self, name: str) -> None:
        self._sync_actions()
        if name == "reference_model":
            self.scheduler.request()
        else:
            self._repaint()

    def _on_replaced(self) -> None:
        self._show_mode(self.controller.scene.config.view.mode.value)
        self._show_object()
        self._sync_actions()
        self.scheduler.request()

    def _sync_actions(self) -> None:
        cfg, d = self.controller.scene.config, self.controller.display
        states = {
            "flat": cfg.render.shading is Shading.FLAT,
            "gouraud": cfg.render.shading is Shading.GOURAUD,
            "phong": cfg.render.shading is Shading.PHONG,
            "hybrid": cfg.render.shading is Shading.HYBRID,
            "fast-phong": cfg.render.shading is Shading.FAST_PHONG,
            "blinn": cfg.render.illumination is Illumination.BLINN_PHONG,
            "parallel": cfg.camera.projection is Projection.PARALLEL,
            "wireframe": d.wireframe,
            "silhouette": d.silhouette,
            "vertex_normals": d.vertex_normals,
            "light_handles": d.light_handles,
            "presentation": self.presenting,
            "lesson_sheet": self.lesson_sheet.isVisible(),
            "panels": self.layout_.panels_shown(),
        }
        for key, on in states.items():
            a = self.actions_[key]
            a.blockSignals(True)
            a.setChecked(on)
            a.blockSignals(False)

    def _update_title(self) -> None:
        c = self.controller
        cfg = c.scene.config
        objects = cfg.effective_objects
        name = cfg.title or (Path(cfg.mesh.source).name if not cfg.has_objects else "scene")
        if len(objects) > 1:  # which object the panels edit
            name += f" · {c.object.name} ({c.selected_object + 1} of {len(objects)})"
        path = c.path
        self.setWindowTitle(f"Shading Viewer — {name}" + (f"  [{path.name}]" if path else ""))

    def _show_object(self) -> None:
        """The selected object in the title and the status bar; the object actions' state."""
        c = self.controller
        objects = c.scene.config.effective_objects
        self.status.show_object(c.object, c.selected_object, len(objects))
        several = len(objects) > 1
        for key in ("next_object", "previous_object", "remove_object"):
            self.actions_[key].setEnabled(several)
        # a classic scene's one object is always shown (hiding it would leave nothing)
        self.actions_["object_visible"].setEnabled(c.scene.config.has_objects)
        self._update_title()

    def _sync_history(self) -> None:
        h = self.controller.history
        self.actions_["undo"].setEnabled(bool(h.undo_steps))
        self.actions_["redo"].setEnabled(bool(h.redo_steps))

    # ---------------------------------------------------------- action slots
    def set_flat(self, on=True):
        on and self.controller.apply({"render": {"shading": "flat"}})

    def set_gouraud(self, on=True):
        on and self.controller.apply({"render": {"shading": "gouraud"}})

    def set_phong(self, on=True):
        on and self.controller.apply({"render": {"shading": "phong"}})

    def set_hybrid(self, on=True):
        on and self.controller.apply({"render": {"shading": "hybrid"}})

    def set_fast_phong(self, on=True):
        on and self.controller.apply({"render": {"shading": "fast-phong"}})

    def toggle_blinn(self, on: bool) -> None:
        self.controller.apply({"render": {"illumination": "blinn-phong" if on else "phong"}})

    def toggle_parallel(self, on: bool) -> None:
        self.controller.set_projection("parallel" if on else "perspective")

    def toggle_wireframe(self, on: bool) -> None:
        self.controller.set_display(wireframe=on)

    def toggle_silhouette(self, on: bool) -> None:
        self.controller.set_display(silhouette=on)

    def toggle_vertex_normals(self, on: bool) -> None:
        self.controller.set_display(vertex_normals=on)

    def toggle_light_handles(self, on: bool) -> None:
        self.controller.set_display(light_handles=on)

    def reset_camera(self) -> None:
        self.controller.reset_camera()

    @property
    def presenting(self) -> bool:
        """Presentation mode is on (the window manager's "full screen" may lag or not exist)."""
        return self.presentation.on

    def set_presentation(self, on: bool) -> None:
        """Presentation mode on or off (F11): see :mod:`viewer.qt.presentation`."""
        if self.presentation.set(on):
            self._repaint()
        self._sync_actions()

    def toggle_lesson_sheet(self, on: bool | None = None) -> None:
        """The lesson text in large type beside the views (L).

        Outside presentation mode the sheet takes the control panels' place
        (the Lesson dock says the same, smaller), and gives it back when it
        closes: the views keep their width.
        """
        was = self.lesson_sheet.isVisible()
        on = not was if on is None else bool(on)
        if on and not was and not self.presenting and self.layout_.panels_shown():
            self.layout_.toggle_panels()  # first: their sizes as they are now
            self._sheet_took_panels = True
        self.lesson_sheet.setFixedWidth(self.lesson_sheet.preferred_width(self.width()))
        now = self.lesson_sheet.toggle(on)
        if was and not now and self._sheet_took_panels:
            self._sheet_took_panels = False
            if not self.presenting and not self.layout_.panels_shown():
                self.layout_.toggle_panels()
        self._sync_actions()

    def toggle_panels(self, _on: bool = False) -> None:
        """Hide the control panels, or show the ones hidden so (F9): the views (and the
        profile plot, if open) get the whole width."""
        self.layout_.toggle_panels()
        self._sync_actions()

    def toggle_code(self, on: bool) -> None:
        """The Code dock (C): the textbook function behind the picture and the inspected pixel."""
        dock = self.panel(CodePanel)
        dock.setVisible(bool(on))
        if on:
            dock.raise_()

    def raise_lesson(self) -> None:
        """Bring the lesson's text to the front: the Lesson tab, or the sheet in presentation."""
        if self.presenting:
            self.toggle_lesson_sheet(True)
            return
        panel = self.panel(LessonPanel)
        if self.layout_.hidden_by_user is None or panel not in self.layout_.hidden_by_user:
            panel.show()
        panel.raise_()

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        if self.lesson_sheet.isVisible():
            self.lesson_sheet.setFixedWidth(self.lesson_sheet.preferred_width(self.width()))

    def show_shortcuts(self) -> None:
        ShortcutsDialog(self).exec()

    def show_about(self) -> None:
        show_about(self)

    def show_error(self, title: str, message: str) -> None:
        QMessageBox.warning(self, title, message)

    # ----------------------------------------------------------------- files
    def open_path(self, path) -> bool:
        """Open a scene or mesh file (File > Open, the presets, a drop, the command line).

        A scene opens with its lesson's text in front (the Lesson tab); the
        profile dock stays open only if the new scene places a profile line.
        """
        if not self.opener.open(path):
            return False
        self.rebuild_recent(self.settings.add_recent(path))
        if not self.controller.scene.config.view.profile:
            self.panel(ProfilePanel).hide()  # a dock this scene did not ask for
        if Path(path).suffix.lower() == ".toml":
            self.raise_lesson()
        return True

    def open_dialog(self) -> None:
        start = str(self.controller.path.parent if self.controller.path else ASSETS / "scenes")
        path, _ = QFileDialog.getOpenFileName(self, "Open a scene or a mesh", start, OPEN_FILTER)
        if path:
            self.open_path(path)

    def open_mesh_dialog(self) -> None:
        path, _ = QFileDialog.getOpenFileName(
            self,
            "Open a mesh",
            str(ASSETS / "meshes"),
            OPEN_FILTER.split(";;", 1)[0] + ";;All files (*)",
        )
        if path:
            self.open_path(path)

    def user_folder(self, create: bool = True) -> Path:
        """The user's folder for scenes and exports (created on first use)."""
        folder = self.settings.user_folder()
        if create:
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError:
                return Path.home()
        return folder

    def save(self) -> bool:
        """Save (Ctrl+S): over the user's own file; a preset or a new scene asks where."""
        path = self.controller.path
        if path is not None and not is_shipped(path):
            return self.save_scene(path)
        return self.save_dialog()

    def save_target(self) -> Path:
        """Where Save As starts: the user's own file, else its name in the user's folder."""
        path = self.controller.path
        if path is not None and not is_shipped(path):
            return path
        name = path.name if path is not None else "scene.toml"
        return self.user_folder() / name

    def save_dialog(self) -> bool:
        """Save As (Ctrl+Shift+S); a path inside ``assets/`` is refused and asked again."""
        start = self.save_target()
        while True:
            path, _ = QFileDialog.getSaveFileName(self, "Save scene", str(start), "Scenes (*.toml)")
            if not path:
                return False
            path = Path(path if path.lower().endswith(".toml") else path + ".toml")
            if not is_shipped(path):
                return self.save_scene(path)
            self._refuse_shipped(path)
            start = self.user_folder() / path.name

    def _refuse_shipped(self, path: Path) -> None:
        self.show_error(
            "The presets are read-only",
            f"{path.name} is one of the lessons shipped in {ASSETS / 'scenes'}: the app does "
            f"not change them. Save your version in your own folder, e.g. "
            f"{self.user_folder(create=False) / path.name}.",
        )

    def save_scene(self, path) -> bool:
        """Write the scene to ``path``; never inside ``assets/`` (refused with a message)."""
        path = Path(path)
        if is_shipped(path):
            self._refuse_shipped(path)
            return False
        if not self.controller.save(path):
            return False
        self.settings.set_user_folder(path.parent)
        self.rebuild_recent(self.settings.add_recent(path))
        self.statusBar().showMessage(f"Saved {path}", 4000)
        return True

    def rebuild_recent(self, files: list[str] | None = None) -> None:
        self.recent_menu.clear()
        for f in files if files is not None else self.settings.recent_files():
            a = self.recent_menu.addAction(Path(f).name)
            a.setToolTip(f)
            a.triggered.connect(lambda _c=False, p=f: self.open_path(p))
        self.recent_menu.setEnabled(bool(self.recent_menu.actions()))

    def export_folder(self) -> Path:
        """Where Export starts: the last export folder, else the user's folder."""
        folder = self.settings.export_dir(self.settings.user_folder())
        if folder == self.settings.user_folder():
            folder = self.user_folder()  # made on first use
        return folder

    def export_dialog(self) -> None:
        from .export import MODE_PANELS

        panel = MODE_PANELS.get(self.mode, "side-by-side")
        dlg = ExportDialog(self, self.export_folder(), panel)
        if dlg.exec():
            what, scale, path = dlg.choice()
            self.export(path, scale, what)

    def export(self, path, scale: int = 1, panel: str = "software") -> Path | None:
        """Write ``panel`` at ``scale`` to ``path`` (PNG); errors go to a dialog.

        The picture is ``python -m viewer --screenshot --panel`` 's (one composer);
        the difference uses the difference view's colour scale.
        """
        path = Path(path)
        self.scheduler.flush()  # export what the scene says, not a frame behind
        try:
            img = render_panel(self.controller, panel, int(scale), self, self.diff_scale)
            write_png(path, img)
        except (ExportError, SceneError, MemoryError, ValueError) as e:
            self.show_error("Export failed", str(e))
            return None
        self.settings.set_export_dir(path.parent)
        self.statusBar().showMessage(f"Exported {path} ({img.shape[1]}x{img.shape[0]})", 5000)
        return path

    # ------------------------------------------------------------ drag & drop
    def dragEnterEvent(self, event) -> None:
        if any(u.isLocalFile() for u in event.mimeData().urls()):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        files = [u.toLocalFile() for u in event.mimeData().urls() if u.isLocalFile()]
        if files:
            event.acceptProposedAction()
            self.open_path(files[0])

    # --------------------------------------------------------------- settings
    def _restore_settings(self) -> None:
        s = self.settings
        geometry, state = s.window_state()
        if geometry is not None:
            self.restoreGeometry(geometry)
        if state is not None:
            self.restoreState(state)
        self._restored = state is not None
        self.controller.set_display(light_handles=s.get("display/light_handles", True, bool))
        self._show_mode(self.controller.scene.config.view.mode.value)

    def restore_last_scene(self) -> bool:
        """Reopen the scene of the last session (exactly as it was left); False if none."""
        last = self.settings.last_scene()
        if last is None:
            return False
        text, base_dir, path = last
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError:
            return False
        return self.controller.restore(data, base_dir, path or None)

    def save_settings(self) -> None:
        s = self.settings
        s.save_window_state(self.saveGeometry(), self.saveState())
        s.set("display/light_handles", self.controller.display.light_handles)
        c = self.controller
        s.save_last_scene(c.scene.to_toml(), str(c.scene.base_dir), str(c.path or ""))
        s.sync()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        if not getattr(self, "_fitted_once", False):
            self._fitted_once = True
            if self._restored:
                QTimer.singleShot(0, self.layout_.polish_tabs)
            else:  # a first start: the views get what the docks' content does not need
                QTimer.singleShot(0, self.layout_.first_fit)

    def closeEvent(self, event) -> None:
        if self.presenting:
            self.set_presentation(False)
        self.save_settings()
        super().closeEvent(event)
