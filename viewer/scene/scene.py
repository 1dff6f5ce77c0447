"""Scene: the evented container of one validated scene configuration.

``Scene.update(partial)`` merges a partial dict in the schema (lists merge
by index), validates the result as a whole, and either replaces the
configuration and reports the dotted keys that changed, or raises
:class:`SceneError` and leaves the scene exactly as it was.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .schema import (
    BUMP_NAMES,
    TEXTURE_NAMES,
    ObjectConfig,
    SceneConfig,
    SceneError,
    diff,
    parse_scene,
    replace_lights,
    replace_objects,
    to_dict,
)

Listener = Callable[[set[str]], None]


def _texture_needs(obj: ObjectConfig) -> tuple:
    """What the texture check of one object reads: a change of it is checked again."""
    m = obj.material
    return (obj.mesh, m.texture, m.bump)


class Scene:
    """One scene: its configuration, where relative mesh paths resolve, and listeners.

    Parameters
    ----------
    config
        A validated :class:`SceneConfig`, or a dict in the schema.
    base_dir
        The folder that a relative ``mesh.source`` path is relative to
        (the scene file's folder; the working directory for a dict).
    """

    def __init__(self, config: SceneConfig | dict | None = None, base_dir: str | Path = "."):
        self.base_dir = Path(base_dir)
        if config is None:
            config = SceneConfig()
        elif isinstance(config, dict):
            config = parse_scene(config)
        elif not isinstance(config, SceneConfig):
            hint = (
                " (a scene file: viewer.load_scene(path))" if isinstance(config, str | Path) else ""
            )
            raise TypeError(
                f"Scene({config!r}): allowed: a dict in the schema or a SceneConfig{hint}"
            )
        self._check_mesh(config)
        self._check_textures(config)
        self._config = config
        self._listeners: list[Listener] = []

    # -------------------------------------------------------------- access
    @property
    def config(self) -> SceneConfig:
        return self._config

    def __getattr__(self, name: str) -> Any:
        # scene.camera, scene.lights, ... read through to the frozen config
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return getattr(self._config, name)
        except AttributeError:
            raise AttributeError(f"Scene has no attribute {name!r}") from None

    # ------------------------------------------------------------- changes
    def update(self, partial: dict) -> set[str]:
        """Merge ``partial`` into the scene; return the dotted keys that changed.

        Nothing changes when a value is rejected: the error is raised before
        the new configuration replaces the old one.
        """
        new = parse_scene(partial, base=self._config)
        return self._replace(new)

    def set_lights(self, lights: list[dict]) -> set[str]:
        """Replace the whole light list (to add or remove lights)."""
        return self._replace(replace_lights(self._config, lights))

    def set_objects(self, objects: list) -> set[str]:
        """Replace the whole object list (to add or remove objects): dicts in the schema.

        Each element is an object table (or an ``ObjectConfig``), built from
        the defaults and the top-level ``material``, not merged with the
        object that was at its index. A scene without objects gets them.
        """
        return self._replace(replace_objects(self._config, objects))

    def add_object(self, obj: dict | None = None) -> int:
        """Append an object (a table in the schema; {} gives the defaults); its index."""
        from .schema import to_dict as plain

        objects = [plain(o) for o in self._config.effective_objects]
        self.set_objects([*objects, obj or {}])
        return len(objects)

    def remove_object(self, index: int) -> set[str]:
        """Remove object ``index`` (the last one cannot be removed: a scene draws one)."""
        from .schema import to_dict as plain

        objects = [plain(o) for o in self._config.effective_objects]
        if not -len(objects) <= index < len(objects):
            raise SceneError(f"objects[{index}]: no such object (the scene has {len(objects)})")
        if len(objects) == 1:
            raise SceneError(f"objects[{index}]: the scene needs at least one object")
        del objects[index]
        return self.set_objects(objects)

    def set_config(self, config: SceneConfig, base_dir: str | Path | None = None) -> set[str]:
        """Replace everything (opening another scene into the same Scene object)."""
        old_base = self.base_dir
        if base_dir is not None:
            self.base_dir = Path(base_dir)
        try:
            return self._replace(config)
        except SceneError:
            self.base_dir = old_base
            raise

    def _replace(self, new: SceneConfig) -> set[str]:
        old_meshes = {o.mesh for o in self._config.effective_objects}
        if any(o.mesh not in old_meshes for o in new.effective_objects):
            self._check_mesh(new)
        old_maps = {_texture_needs(o) for o in self._config.effective_objects}
        if any(_texture_needs(o) not in old_maps for o in new.effective_objects):
            self._check_textures(new)
        changed = diff(self._config, new)
        self._config = new
        if changed:
            for listener in list(self._listeners):
                listener(changed)
        return changed

    def _check_mesh(self, config: SceneConfig) -> None:
        # imported here: sources pulls in pyvista lazily only for files
        from .sources import load_mesh

        for i, obj in enumerate(config.effective_objects):
            try:
                load_mesh(obj.mesh, self.base_dir)
            except SceneError as e:
                if not config.objects:
                    raise
                # name the object: "objects[1].mesh.source = ..." rather than "mesh.source"
                msg = str(e)
                raise SceneError(
                    f"objects[{i}].{msg}" if msg.startswith("mesh.") else msg
                ) from None

    def _check_textures(self, config: SceneConfig) -> None:
        """Every object's texture and bump image readable, and its mesh with (u, v) to map them.

        Checked here, as a missing mesh file is, so that a bad value is refused
        before the scene changes (the renderer then finds the image in its cache).
        """
        from . import images
        from .sources import load_mesh
        from .uv import corner_uv

        for i, obj in enumerate(config.effective_objects):
            m = obj.material
            where = f"objects[{i}]." if config.objects else ""
            for name, names in (("texture", TEXTURE_NAMES), ("bump", BUMP_NAMES)):
                value = getattr(m, name)
                if value and value not in names:
                    key = f"{where}material.{name}"
                    path = images.resolve(value, self.base_dir)
                    if not path.exists():
                        raise SceneError(
                            f"{key} = {value!r}: not one of {', '.join(names)} and no such file "
                            f"({path}); allowed: {images.ALLOWED}, or one of the names"
                        )
                    images.read_image(path, key, value)
            if not (m.texture or m.bump):
                continue
            mesh = load_mesh(obj.mesh, self.base_dir)
            if corner_uv(mesh, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value) is None:
                what = "texture" if m.texture else "bump"
                raise SceneError(
                    f"{where}material.{what} = {getattr(m, what)!r}: the mesh "
                    f"{obj.mesh.source!r} has no texture coordinates with {where}mesh.uv = "
                    f"{obj.mesh.uv.value!r}; choose 'spherical', 'cylindrical' or 'planar'"
                )

    def connect(self, listener: Listener) -> None:
        """Call ``listener(changed_keys)`` after every change."""
        self._listeners.append(listener)

    def disconnect(self, listener: Listener) -> None:
        self._listeners.remove(listener)

    # ------------------------------------------------------------- output
    def to_dict(self) -> dict:
        return to_dict(self._config)

    def to_toml(self) -> str:
        """The whole scene as TOML; ``load_scene`` of it gives the same config."""
        return dumps_toml(self.to_dict())

    def copy(self) -> Scene:
        s = Scene.__new__(Scene)
        s.base_dir, s._config, s._listeners = self.base_dir, self._config, []
        return s

    def __repr__(self) -> str:
        c = self._config
        what = f"objects={len(c.objects)}" if c.objects else f"mesh={c.mesh.source!r}"
        return f"Scene({what}, shading={c.render.shading})"


def load_scene(source: str | Path | dict | Scene) -> Scene:
    """A Scene from a TOML file, a dict in the schema, or an existing Scene (copied)."""
    if isinstance(source, Scene):
        return source.copy()
    if isinstance(source, dict):
        return Scene(parse_scene(source))
    path = Path(source)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError(f"scene file {str(path)!r}: not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"scene file {str(path)!r}: cannot be read ({e})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"scene file {str(path)!r}: invalid TOML ({e})") from None
    return Scene(parse_scene(data), base_dir=path.parent)


# ------------------------------------------------------------ TOML output
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        esc = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
        return f'"{esc}"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def dumps_toml(data: dict) -> str:
    """Write the schema's shape of dict (scalars, then tables, then arrays of tables).

    An element of an array of tables writes its own scalars, then its tables
    as ``[name.key]`` (an object's ``[objects.mesh]``).
    """
    lines: list[str] = []
    for k, v in data.items():
        if not isinstance(v, dict | list) or (
            isinstance(v, list) and v and not isinstance(v[0], dict)
        ):
            lines.append(f"{k} = {_toml_value(v)}")
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    for k, v in data.items():
        if isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                lines += ["", f"[[{k}]]"]
                lines += [
                    f"{kk} = {_toml_value(vv)}"
                    for kk, vv in item.items()
                    if not isinstance(vv, dict)
                ]
                for kk, vv in item.items():
                    if isinstance(vv, dict):
                        lines += [f"[{k}.{kk}]"] + [
                            f"{a} = {_toml_value(b)}" for a, b in vv.items()
                        ]
    return "\n".join(lines) + "\n"
