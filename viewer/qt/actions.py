"""Menus, actions and keyboard shortcuts, from one table (also shown in Help).

Each :class:`ActionSpec` names a method of the main window. The table is
the single source for the menus, the shortcuts and the Help > Keyboard
shortcuts dialog, so they cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import attrgetter

from PySide6.QtGui import QAction, QActionGroup, QKeySequence

from ..scene.schema import Shading
from .view_modes import VIEW_MODES


@dataclass(frozen=True)
class ActionSpec:
    key: str
    text: str
    shortcut: str
    slot: str  # MainWindow method ("tools.x": of an attribute); gets the checked state if checkable
    menu: str
    checkable: bool = False
    tip: str = ""


ACTIONS: tuple[ActionSpec, ...] = (
    ActionSpec("open", "&Open scene or mesh...", "Ctrl+O", "open_dialog", "File"),
    ActionSpec("open_mesh", "Open &mesh...", "Ctrl+Shift+O", "open_mesh_dialog", "File"),
    ActionSpec(
        "save",
        "&Save scene",
        "Ctrl+S",
        "save",
        "File",
        tip="Everything on screen, as TOML that reloads identically: over your own file, or "
        "into your folder for a shipped lesson (the presets are read-only)",
    ),
    ActionSpec(
        "save_as",
        "Save scene &as...",
        "Ctrl+Shift+S",
        "save_dialog",
        "File",
        tip="Save a copy under another name (never into the shipped presets)",
    ),
    ActionSpec("export", "&Export screenshot...", "Ctrl+E", "export_dialog", "File"),
    ActionSpec(
        "export_profile_png",
        "Export profile &plot (PNG)...",
        "",
        "tools.export_profile_png_dialog",
        "File",
    ),
    ActionSpec(
        "export_profile_csv",
        "Export profile &data (CSV)...",
        "",
        "tools.export_profile_csv_dialog",
        "File",
    ),
    ActionSpec(
        "export_inspection_csv",
        "Export &inspector values (CSV)...",
        "",
        "tools.export_inspection_csv_dialog",
        "File",
    ),
    ActionSpec("quit", "&Quit", "Ctrl+Q", "close", "File"),
    ActionSpec(
        "undo",
        "&Undo",
        "Ctrl+Z",
        "controller.undo",
        "Edit",
        tip="Take back the last edit (a slider drag is one); the camera is not an edit",
    ),
    ActionSpec("redo", "&Redo", "Ctrl+Shift+Z", "controller.redo", "Edit"),
    ActionSpec(
        "next_object",
        "&Next object",
        ".",
        "controller.next_object",
        "Edit",
        tip="Select the next object: the Geometry and Shading panels edit it",
    ),
    ActionSpec(
        "previous_object",
        "&Previous object",
        ",",
        "controller.previous_object",
        "Edit",
        tip="Select the previous object: the Geometry and Shading panels edit it",
    ),
    ActionSpec(
        "object_visible",
        "&Show or hide the object",
        "V",
        "controller.toggle_object_visible",
        "Edit",
        tip="Hide the selected object (it stays in the scene and is saved), or show it",
    ),
    ActionSpec(
        "duplicate_object",
        "&Duplicate the object",
        "Ctrl+D",
        "controller.duplicate_object",
        "Edit",
        tip="A copy of the selected object, beside it",
    ),
    ActionSpec(
        "remove_object",
        "Re&move the object",
        "Del",
        "controller.remove_object",
        "Edit",
        tip="Remove the selected object (not the last one; Ctrl+Z brings it back)",
    ),
    ActionSpec("reset", "&Reset camera", "R", "reset_camera", "View"),
    ActionSpec(
        "presentation",
        "&Presentation mode",
        "F11",
        "set_presentation",
        "View",
        True,
        "Full screen with larger type",
    ),
    ActionSpec(
        "parallel",
        "P&arallel projection",
        "O",
        "toggle_parallel",
        "View",
        True,
        "Orthographic: parallel rays, no foreshortening; off: perspective (the framing stays)",
    ),
    ActionSpec(
        "lesson_sheet",
        "Lesson &text, large",
        "L",
        "toggle_lesson_sheet",
        "View",
        True,
        "The lesson's text in large type beside the views (for the back of the room)",
    ),
    ActionSpec(
        "panels",
        "Show the control &panels",
        "F9",
        "toggle_panels",
        "View",
        True,
        "Hide Shading, Geometry, Lights and Lesson (the views get the width), or show them",
    ),
    ActionSpec(
        "code",
        "&Code behind the picture",
        "C",
        "toggle_code",
        "View",
        True,
        "The textbook renderer's function for this shading model; with a pixel inspected, "
        "the lines it ran and their values",
    ),
    ActionSpec("wireframe", "&Wireframe overlay", "W", "toggle_wireframe", "View", True),
    ActionSpec("silhouette", "Sil&houette edges", "E", "toggle_silhouette", "View", True),
    ActionSpec("vertex_normals", "Vertex &normals", "N", "toggle_vertex_normals", "View", True),
    ActionSpec("light_handles", "&Light handles", "H", "toggle_light_handles", "View", True),
    ActionSpec(
        "slope_breaks",
        "Slope-brea&k map",
        "K",
        "tools.slope_breaks.toggle",
        "View",
        True,
        "Where the intensity's slope jumps across a triangle edge: where Mach bands appear",
    ),
    ActionSpec(
        "hybrid_methods",
        "Hybrid's &methods",
        "M",
        "tools.hybrid_methods.toggle",
        "View",
        True,
        "Each triangle tinted by the method hybrid shading gives it: interpolated (blue), "
        "per pixel (orange), per pixel without a bound (red)",
    ),
    ActionSpec(
        "tool:navigate",
        "&Navigate",
        "Esc",
        "tools.mode.set_navigate",
        "Tools",
        True,
        "Left drag orbits the camera",
    ),
    ActionSpec(
        "tool:profile",
        "&Profile line",
        "P",
        "tools.mode.set_profile",
        "Tools",
        True,
        "Left drag draws the intensity-profile line; a click picks a scanline",
    ),
    ActionSpec(
        "tool:inspect",
        "&Inspect pixel",
        "I",
        "tools.mode.set_inspect",
        "Tools",
        True,
        "Left click inspects a pixel: every term of the shading equation there",
    ),
    ActionSpec("flat", "&Flat", "1", "set_flat", "Shading", True),
    ActionSpec("gouraud", "&Gouraud", "2", "set_gouraud", "Shading", True),
    ActionSpec("phong", "&Phong", "3", "set_phong", "Shading", True),
    ActionSpec(
        "hybrid", "H&ybrid (Gouraud or Phong per triangle)", "4", "set_hybrid", "Shading", True
    ),
    ActionSpec("fast-phong", "Fast Phong (Bishop-&Weimer)", "5", "set_fast_phong", "Shading", True),
    ActionSpec("blinn", "&Blinn-Phong illumination", "B", "toggle_blinn", "Shading", True),
    ActionSpec(
        "next_texture",
        "Next &texture",
        "T",
        "controller.next_texture",
        "Shading",
        tip="The selected object's texture: none, checker, uv-grid, bricks, earth, none, ...",
    ),
    ActionSpec(
        "next_texture_filter",
        "Next texture &filter",
        "F",
        "controller.next_texture_filter",
        "Shading",
        tip="Nearest, bilinear, mipmapped (trilinear), nearest, ...",
    ),
    ActionSpec(
        "next_bump",
        "Next b&ump field",
        "Shift+B",
        "controller.next_bump",
        "Shading",
        tip="The selected object's height field: none, bumps, ripples, bricks, noise, ...",
    ),
    ActionSpec(
        "displace",
        "&Displace instead of bump",
        "D",
        "controller.toggle_displace",
        "Shading",
        tip="Move the vertices by the height field (true geometry), or tilt the normal only",
    ),
    ActionSpec("shortcuts", "&Keyboard shortcuts", "F1", "show_shortcuts", "Help"),
    ActionSpec("about", "&About", "", "show_about", "Help"),
)

MOUSE = (
    ("Left drag", "Orbit the camera (both panels)"),
    ("Right drag, middle drag or Shift+left drag", "Pan"),
    ("Wheel", "Dolly in and out"),
    ("Double-click", "Reset the camera"),
    ("Drag a light handle", "Move that light (software view)"),
    ("Ctrl+left drag", "Move the selected light"),
    ("Ctrl+wheel", "Move the selected point light in depth"),
    ("Drop a file on the window", "Open a scene or a mesh"),
    ("Profile tool (P): left drag", "Draw the profile line (Shift: in 45° steps)"),
    ("Profile tool: click", "The scanline under the cursor"),
    ("Profile tool: drag an end or the line", "Move that end, or the whole line"),
    ("Inspect tool (I): left click or drag", "Inspect the pixel under the cursor (either view)"),
)


def build_menus(window) -> dict[str, QAction]:
    """Create every action and menu of ``window``; return the actions by key."""
    bar = window.menuBar()
    names = ("File", "Edit", "View", "Shading", "Tools", "Help")
    menus = {name: bar.addMenu(f"&{name}") for name in names}
    actions: dict[str, QAction] = {}
    shading_group = QActionGroup(window)
    for spec in ACTIONS:
        a = QAction(spec.text, window)
        if spec.shortcut:
            a.setShortcut(QKeySequence(spec.shortcut))
        a.setToolTip(spec.tip or spec.text.replace("&", ""))
        a.setCheckable(spec.checkable)
        slot = attrgetter(spec.slot)(window)
        a.triggered.connect(slot if spec.checkable else (lambda _c=False, s=slot: s()))
        if spec.key in {s.value for s in Shading}:
            shading_group.addAction(a)
        window.addAction(a)  # shortcuts work in full screen with the menu bar hidden
        actions[spec.key] = a
    menu = menus["File"]
    for key in ("open", "open_mesh"):
        menu.addAction(actions[key])
    window.recent_menu = menu.addMenu("Open &recent")
    menu.addSeparator()
    menu.addAction(actions["save"])
    menu.addAction(actions["save_as"])
    menu.addAction(actions["export"])
    for key in ("export_profile_png", "export_profile_csv", "export_inspection_csv"):
        menu.addAction(actions[key])
    menu.addSeparator()
    menu.addAction(actions["quit"])

    menu = menus["Edit"]
    menu.addAction(actions["undo"])
    menu.addAction(actions["redo"])
    menu.addSeparator()
    window.add_object_menu = menu.addMenu("&Add object")  # filled by the Objects panel
    for key in ("next_object", "previous_object", "object_visible", "duplicate_object"):
        menu.addAction(actions[key])
    menu.addAction(actions["remove_object"])

    menu = menus["View"]
    modes = menu.addMenu("&Mode")
    window.mode_group = QActionGroup(window)
    for mode in VIEW_MODES.values():
        a = QAction(mode.label, window, checkable=True)
        a.setShortcut(QKeySequence(mode.shortcut))
        a.setToolTip(mode.tip)
        a.triggered.connect(lambda _c=False, n=mode.name: window.set_view_mode(n))
        window.mode_group.addAction(a)
        modes.addAction(a)
        window.addAction(a)
        actions[f"mode:{mode.name}"] = a
    for key in ("reset", "parallel", "presentation", "lesson_sheet", "panels", "code"):
        menu.addAction(actions[key])
    menu.addSeparator()
    for key in ("wireframe", "silhouette", "vertex_normals", "light_handles", "slope_breaks",
                "hybrid_methods"):  # fmt: skip
        menu.addAction(actions[key])
    menu.addSeparator()
    window.panels_menu = menu.addMenu("&Panels")

    for key in ("flat", "gouraud", "phong", "hybrid", "fast-phong"):
        menus["Shading"].addAction(actions[key])
    menus["Shading"].addSeparator()
    menus["Shading"].addAction(actions["blinn"])
    menus["Shading"].addSeparator()
    for key in ("next_texture", "next_texture_filter", "next_bump", "displace"):
        menus["Shading"].addAction(actions[key])
    for key in ("tool:navigate", "tool:profile", "tool:inspect"):
        menus["Tools"].addAction(actions[key])
    for key in ("shortcuts", "about"):
        menus["Help"].addAction(actions[key])
    return actions


def shortcut_rows() -> list[tuple[str, str]]:
    """(keys, what) for the Help dialog: the keyboard table, then the mouse."""
    rows = [(s.shortcut, s.text.replace("&", "")) for s in ACTIONS if s.shortcut]
    rows += [(m.shortcut, f"View: {m.label}") for m in VIEW_MODES.values()]
    return rows + list(MOUSE)
