"""SceneController: the one place the GUI changes the scene.

Every widget and mouse gesture goes through :meth:`SceneController.apply`
(a partial dict in the scene schema). A rejected value raises
:class:`~viewer.scene.SceneError` inside the Scene *before* anything
changes, so the controller only has to turn the exception into the
``error`` signal: the previous scene stays exactly as it was.

Opening a file follows the same rule: the new scene is loaded and
validated completely into a separate object first; only then is its
configuration swapped into the existing :class:`~viewer.scene.Scene`
(which keeps the software Renderer and the reference Plotter alive).

Display options live in the scene's ``[view]`` section (view mode,
overlays, the reference model, the normals' length), so a lesson can open
with them set and Save stores them; :class:`Display` is the app's typed
view of that section (plus ``light_handles``, an app preference that is
not part of a scene). A change of only ``view.*`` keys re-renders
nothing: it repaints the overlays, or switches the page.

Objects
    A scene of several objects (``[[objects]]``) has a *selected object*,
    as it has a selected light: the Geometry and Shading panels show and
    edit its mesh, transform and material, because :meth:`apply` sends
    those sections to it (:func:`viewer.qt.object_edit.route`). A classic
    scene, without ``[[objects]]``, gets every partial unchanged.

Undo
    Every edit that goes through the controller is a step of
    :class:`~viewer.qt.history.History` (Ctrl+Z, Ctrl+Shift+Z); the camera
    and the window's size are not edits. Opening a scene starts a new history.

Render size
    The viewports own ``render.size``: the primary viewport renders at its
    own size in device pixels and reports it through :meth:`request_size`,
    which the frame scheduler applies just before the next frame (so a
    window resize costs one transform per displayed frame, not per event).
    Opening a scene keeps the current viewport size; saving a scene writes
    the size on screen, so a headless ``--screenshot`` of the saved file
    reproduces the picture in the window.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path

from PySide6.QtCore import QObject, Signal

from ..imageio import ExportError, write_text
from ..render.pipeline import Renderer
from ..render.transform import model_matrix
from ..scene import Scene, SceneError, load_scene
from ..scene.camera import frame_camera
from ..scene.opening import SCENE_SUFFIXES
from ..scene.schema import (
    BUMP_NAMES,
    TEXTURE_NAMES,
    CameraConfig,
    NormalsMode,
    ObjectConfig,
    TextureFilter,
    TransformConfig,
    parse_scene,
    replace_objects,
)
from . import object_edit
from .history import History

#: Display attributes stored as names in ``view.overlays``.
OVERLAY_NAMES = {
    "wireframe": "wireframe",
    "silhouette": "silhouette",
    "vertex_normals": "vertex-normals",
    "face_normals": "face-normals",
}


@dataclass(frozen=True)
class Display:
    """What is drawn over the images, and which VTK model the reference shows."""

    wireframe: bool = False
    silhouette: bool = False
    vertex_normals: bool = False
    face_normals: bool = False
    normal_length: float = 0.1  # fraction of the mesh's bounding radius
    light_handles: bool = True  # an app preference, not stored in the scene
    reference_model: str = "auto"  # "auto" follows render.shading, else a RefModel value

    @classmethod
    def of(cls, view, light_handles: bool = True) -> Display:
        """The display options of a scene's ``view`` section."""
        flags = {attr: name in view.overlays for attr, name in OVERLAY_NAMES.items()}
        return cls(**flags, normal_length=view.normals_length, light_handles=light_handles,
                   reference_model=view.reference_model.value)  # fmt: skip

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _framed(mesh, transform: TransformConfig, camera: CameraConfig) -> dict:
    """The camera section that frames ``mesh`` as ``transform`` places it in the world."""
    m = model_matrix(transform)
    world = mesh.positions @ m[:3, :3].T + m[:3, 3]
    return frame_camera(world, camera, mesh.triangles)


class SceneController(QObject):
    """The scene, its software renderer, the display options and file I/O.

    Signals
    -------
    changed(set)
        Dotted keys that changed (forwarded from :meth:`Scene.connect`).
    replaced()
        Another scene or mesh was opened (title, home camera, path changed).
    display_changed(str)
        The name of the display option that changed.
    light_selected(int)
        The light that drags and the Lights panel act on.
    object_selected(int)
        The object the Geometry, Shading and Objects panels edit.
    history_changed()
        The undo or redo stack changed (the Edit menu's actions follow).
    error(str, str)
        A title and the one-line message of a rejected change or a failed load.
    """

    changed = Signal(object)
    replaced = Signal()
    display_changed = Signal(str)
    light_selected = Signal(int)
    object_selected = Signal(int)
    history_changed = Signal()
    error = Signal(str, str)

    def __init__(self, scene: Scene | None = None, path: str | Path | None = None):
        super().__init__()
        self.scene = scene if scene is not None else Scene()
        self.renderer = Renderer(self.scene)
        self.path: Path | None = Path(path).resolve() if path else None
        self.home: CameraConfig = self.scene.config.camera
        self.selected_light = 0
        self.selected_object = 0
        self.history = History()
        self._light_handles = True
        self._display = Display.of(self.scene.config.view)
        self._pending_size: tuple[int, int] | None = None
        self.reference_stats: dict | None = None
        #: bumped by every change the VTK reference can see (not by view.* keys)
        self.reference_version = 0
        self.scene.connect(self._on_scene)

    def _on_scene(self, changed: set[str]) -> None:
        n_lights = len(self.scene.config.lights)
        if self.selected_light >= n_lights:  # a scene with fewer lights: drags must not index past
            self.select_light(n_lights - 1)
        n_objects = len(self.scene.config.effective_objects)
        if self.selected_object >= n_objects:  # an object removed (or undone): stay in range
            self.select_object(n_objects - 1)
        if any(not k.startswith("view.") or k == "view.reference_model" for k in changed):
            self.reference_version += 1
        self.changed.emit(changed)
        self._emit_display()

    def _emit_display(self) -> None:
        old, self._display = self._display, Display.of(self.scene.config.view, self._light_handles)
        for f in fields(Display):
            if getattr(old, f.name) != getattr(self._display, f.name):
                self.display_changed.emit(f.name)

    @property
    def display(self) -> Display:
        return self._display

    # ------------------------------------------------------------- changes
    def apply(self, partial: dict, title: str = "Invalid value") -> bool:
        """``scene.update(partial)``; on a SceneError emit ``error`` and change nothing.

        A scene with ``[[objects]]`` gets the partial's ``mesh``, ``transform``
        and ``material`` in its selected object's table instead.
        """
        if not partial:
            return True
        partial = object_edit.route(partial, self.scene.config, self.selected_object)
        return self._edit(lambda: self.scene.update(partial), title)

    def _edit(self, change, title: str) -> bool:
        """Run ``change()`` (a Scene method returning the changed keys) as an undo step."""
        before = self.scene.config
        try:
            changed = change()
        except SceneError as e:
            self.error.emit(title, str(e))
            return False
        if changed:
            self.history.record(before, changed)
            self.history_changed.emit()
        return True

    def set_lights(self, lights: list[dict]) -> bool:
        """Replace the whole light list (add / remove)."""
        if not self._edit(lambda: self.scene.set_lights(lights), "Invalid lights"):
            return False
        self.select_light(min(self.selected_light, len(self.scene.config.lights) - 1))
        return True

    # -------------------------------------------------------------- objects
    @property
    def object(self) -> ObjectConfig:
        """The selected object (a classic scene's single object is "object 1")."""
        objects = self.scene.config.effective_objects
        return objects[min(self.selected_object, len(objects) - 1)]

    def select_object(self, index: int) -> None:
        index = max(0, min(int(index), len(self.scene.config.effective_objects) - 1))
        if index != self.selected_object:
            self.selected_object = index
            self.object_selected.emit(index)

    def step_object(self, step: int) -> None:
        """Select the next (+1) or previous (-1) object, round the list."""
        n = len(self.scene.config.effective_objects)
        self.select_object((self.selected_object + step) % n)

    def next_object(self) -> None:
        self.step_object(+1)

    def previous_object(self) -> None:
        self.step_object(-1)

    def toggle_object_visible(self) -> bool:
        """Hide the selected object, or show it again (V); a classic scene's is always shown."""
        if not self.scene.config.has_objects:
            return False
        return self.set_object_visible(self.selected_object, not self.object.visible)

    def set_objects(self, objects: list[dict], select: int | None = None) -> bool:
        """Replace the whole object list (add, duplicate, remove); select ``select``."""
        if not self._edit(lambda: self.scene.set_objects(objects), "Invalid objects"):
            return False
        n = len(self.scene.config.effective_objects)
        self.select_object(min(self.selected_object if select is None else select, n - 1))
        return True

    def add_object(self, source: str) -> bool:
        """Append a built-in ``source`` where it is seen (beside the scene; a floor under
        it) and select it; the camera steps back if the scene no longer fits. One undo step."""
        cfg = self.scene.config
        tables = object_edit.object_tables(cfg)
        table = {
            "name": object_edit.unique_name(source, {t["name"] for t in tables}),
            "mesh": {"source": source},
            "transform": object_edit.placement(source, cfg, self.scene.base_dir),
        }
        tables.append(table)
        try:
            camera = {}
            if source != "floor":  # the floor is large: the camera keeps its view of the rest
                camera = object_edit.fit_camera(replace_objects(cfg, tables), self.scene.base_dir)
        except SceneError as e:
            self.error.emit("Cannot add the object", str(e))
            return False

        def change() -> set[str]:
            changed = self.scene.set_objects(tables)
            return changed | (self.scene.update({"camera": camera}) if camera else set())

        if not self._edit(change, "Cannot add the object"):
            return False
        self.select_object(len(tables) - 1)
        return True

    def duplicate_object(self, index: int | None = None) -> bool:
        """A copy of object ``index`` (default: the selected one), right after it in the
        list and beside it in the scene, selected."""
        i = self.selected_object if index is None else index
        cfg = self.scene.config
        tables = object_edit.object_tables(cfg)
        copy = dict(tables[i])
        copy["transform"] = object_edit.beside(i, cfg, self.scene.base_dir)
        taken = {t["name"] for t in tables}
        copy["name"] = object_edit.unique_name(f"{tables[i]['name']} copy", taken)
        tables.insert(i + 1, copy)
        return self.set_objects(tables, select=i + 1)

    def remove_object(self, index: int | None = None) -> bool:
        """Remove object ``index`` (default: the selected one); never the last one."""
        i = self.selected_object if index is None else index
        tables = object_edit.object_tables(self.scene.config)
        if len(tables) <= 1:
            self.error.emit("Cannot remove the object", "A scene draws at least one object.")
            return False
        del tables[i]
        return self.set_objects(tables, select=min(i, len(tables) - 1))

    def open_object_mesh(self, path: str | Path) -> bool:
        """A mesh file as the selected object's mesh, where the old one was and as large
        (:func:`viewer.qt.object_edit.refit`): in a scene of objects the camera stays."""
        from ..scene.sources import load_mesh

        path, obj = Path(path), self.object
        source = str(path.resolve())
        try:
            if not path.exists():
                raise SceneError(f"{str(path)!r}: no such mesh file")
            new = load_mesh(replace(obj.mesh, source=source, normals=NormalsMode.COMPUTED))
            old = load_mesh(obj.mesh, self.scene.base_dir)
        except SceneError as e:
            self.error.emit(f"Cannot open {path.name}", str(e))
            return False
        partial = {
            "mesh": {"source": source, "normals": NormalsMode.COMPUTED.value},
            "transform": object_edit.refit(obj.transform, old, new),
        }
        return self.apply(partial, title=f"Cannot open {path.name}")

    def rename_object(self, index: int, name: str) -> bool:
        """Rename object ``index``; a name in use or an empty one is refused with a message."""
        name = str(name).strip()
        return self._edit_object(index, {"name": name}, "Cannot rename the object")

    def set_object_visible(self, index: int, visible: bool) -> bool:
        return self._edit_object(index, {"visible": bool(visible)}, "Cannot hide the object")

    def _edit_object(self, index: int, table: dict, title: str) -> bool:
        objects = [{} for _ in range(index)] + [table]
        return self._edit(lambda: self.scene.update({"objects": objects}), title)

    # ------------------------------------------------------------- textures
    def step_material(self, key: str, values: tuple) -> bool:
        """The selected object's ``material.<key>`` set to the value after its own in
        ``values``, round the list (a value not in it, such as an image file: the first)."""
        current = getattr(self.object.material, key)
        current = getattr(current, "value", current)
        i = values.index(current) + 1 if current in values else 0
        return self.apply({"material": {key: values[i % len(values)]}})

    def next_texture(self) -> bool:
        """T: none, checker, uv-grid, bricks, earth, none, ..."""
        return self.step_material("texture", ("", *TEXTURE_NAMES))

    def next_texture_filter(self) -> bool:
        """F: nearest, bilinear, mipmap, nearest, ..."""
        return self.step_material("texture_filter", tuple(f.value for f in TextureFilter))

    def next_bump(self) -> bool:
        """Shift+B: none, bumps, ripples, bricks, noise, none, ..."""
        return self.step_material("bump", ("", *BUMP_NAMES))

    def toggle_displace(self) -> bool:
        """D: the vertices displaced by the height field, or the normal bumped."""
        return self.apply({"material": {"displace": not self.object.material.displace}})

    # ------------------------------------------------------------------ undo
    def undo(self) -> bool:
        """Go back one edit (False: nothing to undo)."""
        return self._travel(self.history.undo, "Cannot undo")

    def redo(self) -> bool:
        """Do again the edit undone last (False: nothing to redo)."""
        return self._travel(self.history.redo, "Cannot redo")

    def _travel(self, move, title: str) -> bool:
        config = move(self.scene.config)
        if config is None:
            return False
        try:
            self.scene.set_config(config)
        except SceneError as e:  # a mesh file deleted since: say so, keep the scene
            self.error.emit(title, str(e))
            return False
        finally:
            self.history_changed.emit()
        return True

    def select_light(self, index: int) -> None:
        index = max(0, min(int(index), len(self.scene.config.lights) - 1))
        if index != self.selected_light:
            self.selected_light = index
            self.light_selected.emit(index)

    def set_display(self, **values) -> None:
        """Change display options: written to the scene's ``view`` section (undoable, saved)."""
        new = replace(self._display, **values)
        if new.light_handles != self._light_handles:
            self._light_handles = new.light_handles
            self._emit_display()
        view = self.scene.config.view
        overlays = list(view.overlays)  # keeps overlays other tools own, in order
        for attr, name in OVERLAY_NAMES.items():
            on = getattr(new, attr)
            if on and name not in overlays:
                overlays.append(name)
            elif not on and name in overlays:
                overlays.remove(name)
        partial = {}
        if tuple(overlays) != view.overlays:
            partial["overlays"] = overlays
        if new.normal_length != view.normals_length:
            partial["normals_length"] = float(new.normal_length)
        if new.reference_model != view.reference_model.value:
            partial["reference_model"] = new.reference_model
        if partial:
            self.apply({"view": partial})

    def reference_model(self) -> str | None:
        m = self.display.reference_model
        return None if m == "auto" else m

    def set_projection(self, projection: str) -> bool:
        """Perspective or parallel projection, keeping the framing (lesson 05)."""
        from ..scene.navigation import set_projection

        return self.apply(set_projection(self.scene.config.camera, projection))

    def reset_camera(self) -> bool:
        from ..scene.navigation import reset

        return self.apply(reset(self.home))

    # ---------------------------------------------------------------- size
    def request_size(self, width: int, height: int) -> None:
        """The primary viewport's size; applied by :meth:`apply_pending_size`."""
        self._pending_size = (max(1, int(width)), max(1, int(height)))

    def apply_pending_size(self) -> None:
        size, self._pending_size = self._pending_size, None
        if size is not None and tuple(self.scene.config.render.size) != size:
            self.apply({"render": {"size": list(size)}})

    # ----------------------------------------------------------------- files
    def open(self, path: str | Path) -> bool:
        """Open a scene (.toml) or any mesh file; on failure emit ``error`` and keep the scene."""
        path = Path(path)
        try:
            if path.suffix.lower() in SCENE_SUFFIXES:
                self._open_scene(path)
            else:
                self._open_mesh(path)
        except SceneError as e:
            self.error.emit(f"Cannot open {path.name}", str(e))
            return False
        except (OSError, ValueError, RuntimeError) as e:  # a reader failing in an unforeseen way
            self.error.emit(f"Cannot open {path.name}", f"{path}: {e}")
            return False
        self.replaced.emit()
        return True

    def _swap(self, config, base_dir) -> None:
        size = list(self.scene.config.render.size)
        config = parse_scene({"render": {"size": size}}, base=config)  # the viewport's size
        self.scene.set_config(config, base_dir)
        self.home = config.camera
        self.history.clear()
        self.history_changed.emit()
        self.select_object(0)

    def _open_scene(self, path: Path) -> None:
        loaded = load_scene(path)  # validates everything, mesh included, before we touch ours
        self._swap(loaded.config, loaded.base_dir)
        self.path = path.resolve()

    def _open_mesh(self, path: Path) -> None:
        from ..scene.sources import load_mesh

        if not path.exists():
            raise SceneError(f"{str(path)!r}: no such scene or mesh file")
        source = str(path.resolve())
        cfg = self.scene.config
        normals = cfg.mesh.normals
        mesh_cfg = replace(cfg.mesh, source=source, normals=NormalsMode.COMPUTED)
        mesh = load_mesh(mesh_cfg, self.scene.base_dir)
        if normals is NormalsMode.FILE and mesh.has_file_normals:
            mesh_cfg = replace(mesh_cfg, normals=normals)
        identity = TransformConfig()
        partial = {
            "mesh": {"source": source, "normals": mesh_cfg.normals.value},
            "transform": {"scale": [1.0] * 3, "rotate": [0.0] * 3, "translate": [0.0] * 3},
            "camera": _framed(mesh, identity, cfg.camera),
        }
        # a scene of several objects becomes the file's one object (lights, render kept)
        new = parse_scene(partial, base=replace(cfg, objects=()))
        self._swap(new, self.scene.base_dir)  # the framed camera is home: R comes back to it
        self.path = None

    def restore(self, data: dict, base_dir, path=None) -> bool:
        """Reopen a scene saved by the last session (a dict); False, silently, if it fails.

        The scene comes back with the camera as it was left; home (where R
        goes) is where the scene started: its file's camera, or, for a mesh
        file opened on its own, the mesh framed.
        """
        try:
            probe = Scene(parse_scene(data), base_dir)  # validates, mesh included
        except SceneError:
            return False
        self._swap(probe.config, probe.base_dir)
        self.path = Path(path) if path and Path(path).exists() else None
        self.home = self._restored_home()
        self.replaced.emit()
        return True

    def _restored_home(self) -> CameraConfig:
        from ..scene.sources import BUILTINS, load_mesh

        cfg = self.scene.config
        if self.path is not None and self.path.suffix.lower() in SCENE_SUFFIXES:
            try:
                return parse_scene(tomllib.loads(self.path.read_text(encoding="utf-8"))).camera
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, SceneError):
                return cfg.camera  # the file changed since: the camera as it was left
        if cfg.objects:  # a scene of several objects: framed on all, if one is a file
            if all(o.mesh.source in BUILTINS for o in cfg.objects):
                return cfg.camera
            from ..render.geometry import scene_world_mesh

            try:
                camera = frame_camera(*scene_world_mesh(self.scene), cfg.camera)
            except SceneError:
                return cfg.camera
            return parse_scene({"camera": camera}, base=cfg).camera
        if cfg.mesh.source in BUILTINS:
            return cfg.camera
        try:
            mesh = load_mesh(cfg.mesh, self.scene.base_dir)  # a cache hit: the probe loaded it
        except SceneError:
            return cfg.camera
        return parse_scene({"camera": _framed(mesh, cfg.transform, cfg.camera)}, base=cfg).camera

    def open_source(self, name: str) -> bool:
        """Switch to a built-in source, keeping every other setting (normals mode if possible).

        Leaving a mesh file, the camera is framed on the built-in (the file's
        framing may look at a point far away, at another scale) and becomes home.
        """
        from ..scene.sources import ANALYTIC, BUILTINS, load_mesh

        cfg, obj = self.scene.config, self.object
        mesh = {"source": name}
        if obj.mesh.normals is NormalsMode.ANALYTIC and name not in ANALYTIC:
            mesh["normals"] = "computed"
        if obj.mesh.normals is NormalsMode.FILE:
            mesh["normals"] = "computed"
        partial: dict = {"mesh": mesh}
        # leaving a file (of a classic scene; several objects keep the camera on all of them)
        leaving_file = not cfg.has_objects and obj.mesh.source not in BUILTINS and name in BUILTINS
        if leaving_file:
            builtin = load_mesh(replace(obj.mesh, source=name, normals=NormalsMode.COMPUTED))
            partial["camera"] = _framed(builtin, obj.transform, cfg.camera)
        if not self.apply(partial, title=f"Cannot use {name}"):
            return False
        if leaving_file:
            self.home = self.scene.config.camera
        return True

    def scene_toml(self, folder: Path | None = None) -> str:
        """The scene as TOML; a mesh file inside ``folder`` is written relative to it."""
        data = self.scene.to_dict()
        from ..scene.sources import BUILTINS

        # the top-level mesh, or each object's
        meshes = [o["mesh"] for o in data["objects"]] if "objects" in data else [data["mesh"]]
        for mesh in meshes:
            src = mesh["source"]
            if src in BUILTINS:
                continue
            mesh_path = Path(src)
            if not mesh_path.is_absolute():
                mesh_path = (self.scene.base_dir / mesh_path).resolve()
            if folder is not None and mesh_path.is_relative_to(folder.resolve()):
                mesh["source"] = mesh_path.relative_to(folder.resolve()).as_posix()
            else:
                mesh["source"] = str(mesh_path)
        # texture and height images likewise (a name such as "checker" is not a path)
        materials = [o["material"] for o in data["objects"]] if "objects" in data else []
        for mat in [data["material"], *materials]:
            for key, names in (("texture", TEXTURE_NAMES), ("bump", BUMP_NAMES)):
                value = mat.get(key, "")
                if value and value not in names:
                    mat[key] = self._portable(value, folder)
        from ..scene.scene import dumps_toml

        return dumps_toml(data)

    def _portable(self, value: str, folder: Path | None) -> str:
        """An image path as a scene saved into ``folder`` must write it: relative inside it,
        absolute elsewhere (the scene's own folder may not be the one it is saved to)."""
        from ..scene.images import resolve

        path = resolve(value, self.scene.base_dir).resolve()
        if folder is not None and path.is_relative_to(folder.resolve()):
            return path.relative_to(folder.resolve()).as_posix()
        return str(path)

    def save(self, path: str | Path) -> bool:
        """Write the scene (atomically) so that opening it reproduces this image exactly."""
        path = Path(path)
        try:
            write_text(path, self.scene_toml(path.parent))
        except ExportError as e:  # its message names the path already
            self.error.emit("Cannot save the scene", str(e))
            return False
        except OSError as e:
            self.error.emit("Cannot save the scene", f"{path}: {e.strerror or e}")
            return False
        self.path = path.resolve()
        self.replaced.emit()
        return True
