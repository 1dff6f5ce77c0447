"""The scene schema: defaults, enums and validation.

A scene is a nested dict (or a TOML file) with the sections ``mesh``,
``transform``, ``camera``, ``lights`` (a list), ``material``, ``render`` and
``view`` (the app's presentation, which the renderers ignore), plus an
optional ``title`` and ``description``. Every key is optional; the defaults
are the ones written in ``docs/ARCHITECTURE.md``, "Contract: the scene
schema".

A scene of several objects lists them in ``objects`` (``[[objects]]`` in
TOML), each with its own ``name``, ``visible``, ``mesh``, ``transform`` and
``material``; the top-level ``material`` is then what each new object's
material starts from, and a top-level ``mesh`` or ``transform`` is refused.
Without ``objects`` the scene is one object made of the top-level sections,
exactly as before. Whoever draws or inspects objects reads
:attr:`SceneConfig.effective_objects`, which is the same in both cases.

Validation turns the dict into frozen dataclasses (hashable, so the
renderer can key its stage caches on them). Every rejection raises
:class:`SceneError` with one line that names the key, the value and what is
allowed, e.g. ``camera.view_angle = 200.0: must be in (0, 180)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields
from enum import Enum
from typing import Any, Self


class SceneError(ValueError):
    """A scene value was rejected; the message names key, value and rule."""


class Choice(str, Enum):
    """An enum whose values are the schema strings; shared by schema, GUI and VTK mapping."""

    @classmethod
    def parse(cls, key: str, value: Any) -> Self:
        if isinstance(value, cls):
            return value
        for member in cls:
            if value == member.value:
                return member
        allowed = ", ".join(repr(m.value) for m in cls)
        raise SceneError(f"{key} = {value!r}: must be one of {allowed}")

    def __str__(self) -> str:
        return self.value


class Shading(Choice):
    FLAT = "flat"
    GOURAUD = "gouraud"
    PHONG = "phong"
    HYBRID = "hybrid"  # per triangle: interpolated where a bound allows it, else Phong
    FAST_PHONG = "fast-phong"  # Bishop and Weimer 1986: second order, forward differences

    @property
    def label(self) -> str:
        """The model's name in a label or a sentence: "Gouraud", "Fast Phong"."""
        return "Fast Phong" if self is Shading.FAST_PHONG else self.value.capitalize()


class Illumination(Choice):
    PHONG = "phong"
    BLINN_PHONG = "blinn-phong"


class LightKind(Choice):
    DIRECTIONAL = "directional"
    POINT = "point"


class Projection(Choice):
    PERSPECTIVE = "perspective"
    PARALLEL = "parallel"


class NormalWeighting(Choice):
    UNIFORM = "uniform"
    AREA = "area"
    ANGLE = "angle"


class NormalsMode(Choice):
    COMPUTED = "computed"
    FILE = "file"
    ANALYTIC = "analytic"


class UVMapping(Choice):
    """Where texture coordinates come from (``mesh.uv``; :mod:`viewer.scene.uv`)."""

    AUTO = "auto"  # the built-in's own parametrisation, or the file's coordinates
    SPHERICAL = "spherical"
    CYLINDRICAL = "cylindrical"
    PLANAR = "planar"
    NONE = "none"


class TextureFilter(Choice):
    """How a texture is looked up (``material.texture_filter``)."""

    NEAREST = "nearest"
    BILINEAR = "bilinear"
    MIPMAP = "mipmap"  # trilinear: the level from the screen-space derivatives of u, v


#: ``material.texture`` values that name a texture rather than an image file ("" is none)
TEXTURE_NAMES: tuple[str, ...] = ("checker", "uv-grid", "bricks", "earth")
#: ``material.bump`` values that name a height field rather than a height image ("" is none)
BUMP_NAMES: tuple[str, ...] = ("bumps", "ripples", "bricks", "noise")


class NormalMatrix(Choice):
    """How normals follow the model transform (lesson 10)."""

    INVERSE_TRANSPOSE = "inverse-transpose"
    MODEL = "model"


class ViewMode(Choice):
    """What the app's central area shows (the app's choice; the renderers ignore it)."""

    SIDE_BY_SIDE = "side-by-side"
    SOFTWARE = "software"
    REFERENCE = "reference"
    DIFF = "diff"
    TRIPTYCH = "triptych"


class ReferenceChoice(Choice):
    """Which VTK rendering the reference panel shows; "auto" follows render.shading."""

    AUTO = "auto"
    PHONG = "phong"
    FLAT = "flat"
    VTK_GOURAUD = "vtk-gouraud"
    TRUE_GOURAUD = "true-gouraud"


OVERLAYS = (
    "wireframe",
    "silhouette",
    "vertex-normals",
    "face-normals",
    "lights",
    "slope-breaks",
    "clip-vertices",
    "halfway",
    "hybrid-methods",
)

Vec3 = tuple[float, float, float]

MAX_SIZE = 16384


# ----------------------------------------------------------------- sections
@dataclass(frozen=True)
class MeshConfig:
    source: str = "sphere"
    resolution: int = 16
    crease_angle: float = 180.0
    normal_weighting: NormalWeighting = NormalWeighting.UNIFORM
    normals: NormalsMode = NormalsMode.COMPUTED
    #: texture coordinates: the built-in's (or the file's), a projection, or none
    uv: UVMapping = UVMapping.AUTO


@dataclass(frozen=True)
class TransformConfig:
    scale: Vec3 = (1.0, 1.0, 1.0)
    rotate: Vec3 = (0.0, 0.0, 0.0)
    translate: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CameraConfig:
    position: Vec3 = (0.0, 0.0, 5.0)
    focal_point: Vec3 = (0.0, 0.0, 0.0)
    view_up: Vec3 = (0.0, 1.0, 0.0)
    view_angle: float = 30.0
    clipping_range: tuple[float, float] = (0.1, 100.0)
    projection: Projection = Projection.PERSPECTIVE
    parallel_scale: float = 1.0


@dataclass(frozen=True)
class LightConfig:
    kind: LightKind = LightKind.DIRECTIONAL
    position: Vec3 = (1.0, 1.0, 1.0)
    focal_point: Vec3 = (0.0, 0.0, 0.0)
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    follow_camera: bool = False


@dataclass(frozen=True)
class MaterialConfig:
    color: Vec3 = (0.8, 0.3, 0.2)
    ambient: float = 0.1
    diffuse: float = 0.7
    specular: float = 0.5
    shininess: float = 32.0
    specular_color: Vec3 = (1.0, 1.0, 1.0)
    #: Blinn-Phong's exponent is ``blinn_factor * shininess`` (lesson 12: about 4
    #: makes its highlight match Phong's at ``shininess``); Phong's is ``shininess``.
    blinn_factor: float = 1.0
    #: "" none, a name in TEXTURE_NAMES, or an image path (relative to the scene file);
    #: the texel replaces ``color`` in the ambient and diffuse terms
    texture: str = ""
    texture_scale: tuple[float, float] = (1.0, 1.0)  # repeats in u and v
    texture_filter: TextureFilter = TextureFilter.MIPMAP
    #: "" none, a name in BUMP_NAMES, or a height image path: Blinn's perturbed normal
    bump: str = ""
    bump_height: float = 0.02  # of the height field, object units (< 0: dents)
    #: true: the vertices are moved by the same height field (true geometry), no bump
    displace: bool = False

    @property
    def textured(self) -> bool:
        """True when a texel replaces the colour."""
        return self.texture != ""

    @property
    def bumped(self) -> bool:
        """True when the shade stage perturbs the normal (a field, not displaced)."""
        return self.bump != "" and not self.displace

    @property
    def displaced(self) -> bool:
        """True when the geometry stage moves the vertices by the height field."""
        return self.bump != "" and self.displace

    def exponent(self, illumination: Illumination) -> float:
        """The specular exponent n the illumination model uses."""
        if Illumination(illumination) is Illumination.BLINN_PHONG:
            return self.shininess * self.blinn_factor
        return self.shininess


@dataclass(frozen=True)
class RenderConfig:
    shading: Shading = Shading.PHONG
    illumination: Illumination = Illumination.PHONG
    perspective_correct: bool = True
    cull_backfaces: bool = False
    size: tuple[int, int] = (640, 480)
    background: Vec3 = (0.0, 0.0, 0.0)
    normal_matrix: NormalMatrix = NormalMatrix.INVERSE_TRANSPOSE
    renormalize: bool = True


@dataclass(frozen=True)
class ViewConfig:
    """How the app presents the scene: view mode, overlays, a placed profile line.

    ``profile`` is empty, or [x0, y0, x1, y1] in viewport fractions (0..1,
    y down), so a lesson can open with the profile tool already placed.
    """

    mode: ViewMode = ViewMode.SIDE_BY_SIDE
    reference_model: ReferenceChoice = ReferenceChoice.AUTO
    overlays: tuple[str, ...] = ()
    profile: tuple[float, ...] = ()
    normals_length: float = 0.1


@dataclass(frozen=True)
class ObjectConfig:
    """One object of a scene: a mesh placed by its transform, in its own material."""

    name: str = ""  # unique in the scene; "object N" (N counts from 1) when not given
    visible: bool = True
    mesh: MeshConfig = MeshConfig()
    transform: TransformConfig = TransformConfig()
    material: MaterialConfig = MaterialConfig()


#: the name of the one object a scene without ``objects`` is made of
SINGLE_OBJECT_NAME = "object 1"


@dataclass(frozen=True)
class SceneConfig:
    title: str = ""
    description: str = ""
    mesh: MeshConfig = MeshConfig()
    transform: TransformConfig = TransformConfig()
    camera: CameraConfig = CameraConfig()
    lights: tuple[LightConfig, ...] = (LightConfig(),)
    material: MaterialConfig = MaterialConfig()
    render: RenderConfig = RenderConfig()
    view: ViewConfig = ViewConfig()
    #: the scene's objects in draw order; empty: the classic single object, made of
    #: ``mesh``, ``transform`` and ``material`` (read ``effective_objects`` either way)
    objects: tuple[ObjectConfig, ...] = ()

    @functools.cached_property
    def effective_objects(self) -> tuple[ObjectConfig, ...]:
        """The objects to draw, inspect and save: ``objects``, or the single classic object.

        Every caller that knows about several objects reads this, never
        ``objects`` or the top-level ``mesh`` directly, so a classic scene
        and its one-element ``[[objects]]`` twin are handled the same way.
        """
        if self.objects:
            return self.objects
        single = ObjectConfig(SINGLE_OBJECT_NAME, True, self.mesh, self.transform, self.material)
        return (single,)

    @property
    def has_objects(self) -> bool:
        """True when the scene lists ``[[objects]]`` (even just one)."""
        return bool(self.objects)


SECTIONS = {
    "mesh": MeshConfig,
    "transform": TransformConfig,
    "camera": CameraConfig,
    "material": MaterialConfig,
    "render": RenderConfig,
    "view": ViewConfig,
}


# ----------------------------------------------------------- value parsers
def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SceneError(f"{key} = {value!r}: must be a number")
    x = float(value)
    if not math.isfinite(x):
        raise SceneError(f"{key} = {value!r}: must be a finite number")
    return x


def _vector(key: str, value: Any, n: int = 3) -> tuple[float, ...]:
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != n:
        raise SceneError(f"{key} = {value!r}: must be a list of {n} numbers")
    return tuple(_number(f"{key}[{i}]", v) for i, v in enumerate(value))


def _boolean(key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise SceneError(f"{key} = {value!r}: must be true or false")
    return value


def _string(key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise SceneError(f"{key} = {value!r}: must be a string")
    return value


def _integer(key: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise SceneError(f"{key} = {value!r}: must be a whole number")
    return int(value)


def _require(ok: bool, key: str, value: Any, rule: str) -> None:
    if not ok:
        raise SceneError(f"{key} = {value!r}: {rule}")


def _color(key: str, value: Any) -> Vec3:
    r, g, b = c = _vector(key, value)
    _require(all(0.0 <= v <= 1.0 for v in c), key, value, "each channel must be in [0, 1]")
    return r, g, b


def _nonneg(key: str, value: Any) -> float:
    x = _number(key, value)
    _require(x >= 0.0, key, value, "must be >= 0")
    return x


def _parse_field(section: str, name: str, default: Any, value: Any) -> Any:
    """Parse one value according to the type of its default, then its section's rules."""
    key = f"{section}.{name}" if section else name
    if isinstance(default, Choice):
        return type(default).parse(key, value)
    if isinstance(default, bool):
        return _boolean(key, value)
    if isinstance(default, int):
        return _integer(key, value)
    if isinstance(default, float):
        return _number(key, value)
    if isinstance(default, str):
        return _string(key, value)
    if isinstance(default, tuple):
        if name == "overlays":
            if isinstance(value, str) or not isinstance(value, list | tuple):
                raise SceneError(f"{key} = {value!r}: must be a list of overlay names")
            for v in value:
                if v not in OVERLAYS:
                    allowed = ", ".join(repr(o) for o in OVERLAYS)
                    raise SceneError(f"{key} = {value!r}: {v!r} is not one of {allowed}")
            return tuple(dict.fromkeys(value))
        if name == "profile":
            if isinstance(value, list | tuple) and len(value) == 0:
                return ()
            v = _vector(key, value, 4)
            _require(all(0.0 <= x <= 1.0 for x in v), key, value, "fractions must be in [0, 1]")
            return v
        if name == "size":
            v = _vector(key, value, 2)
            w, h = (_integer(f"{key}[{i}]", x) for i, x in enumerate(v))
            _require(
                1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE,
                key,
                value,
                f"width and height must be whole numbers in [1, {MAX_SIZE}]",
            )
            return (w, h)
        if name in ("color", "specular_color", "background"):
            return _color(key, value)
        return _vector(key, value, len(default))
    raise AssertionError(f"no parser for {key}")  # pragma: no cover


def _parse_section(section: str, cls: type, data: Any, base: Any) -> Any:
    """Merge ``data`` (a dict of this section's keys) over ``base`` (a dataclass)."""
    if not isinstance(data, dict):
        raise SceneError(f"{section} = {data!r}: must be a table of keys")
    names = {f.name: f for f in fields(cls)}
    values = {n: getattr(base, n) for n in names}
    for k, v in data.items():
        if k not in names:
            allowed = ", ".join(sorted(names))
            raise SceneError(f"{section}.{k} = {v!r}: unknown key; allowed keys: {allowed}")
        values[k] = _parse_field(section, k, getattr(cls(), k), v)
    obj = cls(**values)
    _check_section(section, obj)
    return obj


# ----------------------------------------------------- cross-field rules
def _norm(v: tuple[float, ...]) -> float:
    return math.sqrt(sum(x * x for x in v))


def _check_section(section: str, obj: Any) -> None:
    if isinstance(obj, MeshConfig):
        _require(obj.resolution >= 1, f"{section}.resolution", obj.resolution, "must be >= 1")
        _require(obj.resolution <= 4096, f"{section}.resolution", obj.resolution, "must be <= 4096")
        _require(
            0.0 <= obj.crease_angle <= 180.0,
            f"{section}.crease_angle",
            obj.crease_angle,
            "must be in [0, 180] degrees",
        )
        _require(bool(obj.source.strip()), f"{section}.source", obj.source, "must not be empty")
    elif isinstance(obj, TransformConfig):
        _require(
            all(abs(s) > 0.0 for s in obj.scale),
            f"{section}.scale",
            list(obj.scale),
            "every factor must be non-zero",
        )
    elif isinstance(obj, CameraConfig):
        d = tuple(f - p for f, p in zip(obj.focal_point, obj.position, strict=True))
        dn = _norm(d)
        _require(
            dn > 0.0,
            f"{section}.focal_point",
            list(obj.focal_point),
            "must differ from camera.position (zero-length view direction)",
        )
        un = _norm(obj.view_up)
        _require(un > 0.0, f"{section}.view_up", list(obj.view_up), "must not be zero")
        cross = (
            d[1] * obj.view_up[2] - d[2] * obj.view_up[1],
            d[2] * obj.view_up[0] - d[0] * obj.view_up[2],
            d[0] * obj.view_up[1] - d[1] * obj.view_up[0],
        )
        # sin of the angle between up and the view direction; 1e-6 rad is ~0 for a camera
        _require(
            _norm(cross) > 1e-6 * dn * un,
            f"{section}.view_up",
            list(obj.view_up),
            "must not be parallel to the view direction (focal_point - position)",
        )
        _require(
            0.0 < obj.view_angle < 180.0,
            f"{section}.view_angle",
            obj.view_angle,
            "must be in (0, 180) degrees",
        )
        near, far = obj.clipping_range
        _require(
            near > 0.0, f"{section}.clipping_range", list(obj.clipping_range), "near must be > 0"
        )
        _require(
            near < far, f"{section}.clipping_range", list(obj.clipping_range), "near must be < far"
        )
        _require(
            obj.parallel_scale > 0.0,
            f"{section}.parallel_scale",
            obj.parallel_scale,
            "must be > 0",
        )
    elif isinstance(obj, LightConfig):
        if obj.kind is LightKind.DIRECTIONAL:
            d = tuple(f - p for f, p in zip(obj.focal_point, obj.position, strict=True))
            _require(
                _norm(d) > 0.0,
                f"{section}.focal_point",
                list(obj.focal_point),
                "must differ from the light's position (a directional light needs a direction)",
            )
        _nonneg(f"{section}.intensity", obj.intensity)
    elif isinstance(obj, ViewConfig):
        _nonneg(f"{section}.normals_length", obj.normals_length)
    elif isinstance(obj, MaterialConfig):
        for name in ("ambient", "diffuse", "specular", "shininess"):
            _nonneg(f"{section}.{name}", getattr(obj, name))
        _require(obj.blinn_factor > 0.0, f"{section}.blinn_factor", obj.blinn_factor, "must be > 0")
        _require(
            all(s > 0.0 for s in obj.texture_scale),
            f"{section}.texture_scale",
            list(obj.texture_scale),
            "both repeats must be > 0",
        )
        for name, names in (("texture", TEXTURE_NAMES), ("bump", BUMP_NAMES)):
            value = getattr(obj, name)
            _require(
                value == "" or bool(value.strip()),
                f"{section}.{name}",
                value,
                f'must be "" (none), one of {", ".join(names)}, or an image path',
            )


# ------------------------------------------------------------ whole scene
def parse_scene(data: Any, base: SceneConfig | None = None) -> SceneConfig:
    """Validate a scene dict, merging it over ``base`` (default: the schema defaults).

    Lists (``lights``, ``objects``) merge by index: element i updates light
    (object) i; extra elements are new lights built from the defaults (new
    objects from the defaults and the top-level ``material``). Merging
    ``objects`` into a scene without them starts from its single object, so
    ``{"objects": [{}, {...}]}`` keeps what was drawn and adds a second one.
    """
    base = base or SceneConfig()
    if not isinstance(data, dict):
        raise SceneError(f"scene = {data!r}: must be a table of sections")
    known = {"title", "description", "lights", "objects", *SECTIONS}
    for k, v in data.items():
        if k not in known:
            raise SceneError(f"{k} = {v!r}: unknown key; allowed keys: {', '.join(sorted(known))}")
    values: dict[str, Any] = {f.name: getattr(base, f.name) for f in fields(SceneConfig)}
    # the material first: it is what new objects start from, wherever the file puts it
    for k in sorted(data, key=lambda k: k != "material"):
        v = data[k]
        if k in ("title", "description"):
            values[k] = _string(k, v)
        elif k == "lights":
            values[k] = _parse_lights(v, base.lights)
        elif k == "objects":
            # a scene without objects merges over its single object, whose material
            # is the top-level one (as merged just now): what it drew, or the template
            single = ObjectConfig("", True, base.mesh, base.transform, values["material"])
            values[k] = _parse_objects(v, base.objects or (single,), values["material"])
        else:
            values[k] = _parse_section(k, SECTIONS[k], v, getattr(base, k))
    if values["objects"]:
        for k in ("mesh", "transform"):
            if k in data:
                raise SceneError(
                    f"{k} = {data[k]!r}: a scene with [[objects]] has no top-level [{k}]; "
                    f"give each object its own [objects.{k}]"
                )
        # the single object's sections moved into objects[0]; kept at their defaults
        values["mesh"], values["transform"] = MeshConfig(), TransformConfig()
    config = SceneConfig(**values)
    why = untextured_only(config, config.render.shading)
    if why is not None:
        raise SceneError(why)
    return config


#: the models that draw untextured scenes only: hybrid's bound and fast Phong's
#: expansion are of the lighting alone, and neither knows texels or bumps yet
UNTEXTURED_MODELS = (Shading.HYBRID, Shading.FAST_PHONG)


def untextured_only(config: SceneConfig, shading: Shading) -> str | None:
    """Why ``shading`` cannot draw ``config`` (a texture or bump under hybrid or fast
    Phong), as one line naming the key and the value; None when it can."""
    if shading not in UNTEXTURED_MODELS:
        return None
    for i, obj in enumerate(config.effective_objects):
        m = obj.material
        if m.textured or m.bumped:
            key = f"objects[{i}].material" if config.objects else "material"
            what = f"{key}.texture = {m.texture!r}" if m.textured else f"{key}.bump = {m.bump!r}"
            return (
                f"render.shading = {shading.value!r}: draws untextured scenes only, and {what}; "
                "choose phong, gouraud or flat, or remove the texture and bump"
            )
    return None


OBJECT_KEYS = {f.name for f in fields(ObjectConfig)}
OBJECT_SECTIONS = {"mesh": MeshConfig, "transform": TransformConfig, "material": MaterialConfig}


def _parse_objects(
    data: Any, base: tuple[ObjectConfig, ...], material: MaterialConfig
) -> tuple[ObjectConfig, ...]:
    """Merge a list of object tables by index over ``base``; new ones start from
    the schema defaults and ``material``. Names are filled in and checked unique."""
    if isinstance(data, dict) or isinstance(data, str) or not hasattr(data, "__iter__"):
        raise SceneError(f"objects = {data!r}: must be a list of object tables")
    data = list(data)
    if not data:  # merging nothing would quietly keep the old objects: say what is wrong
        raise SceneError("objects = []: the scene needs at least one object")
    objects = list(base)
    for i, item in enumerate(data):
        prior = objects[i] if i < len(objects) else ObjectConfig(material=material)
        obj = _parse_object(i, item, prior)
        if i < len(objects):
            objects[i] = obj
        else:
            objects.append(obj)
    return _named(objects)


def _parse_object(i: int, item: Any, prior: ObjectConfig) -> ObjectConfig:
    key = f"objects[{i}]"
    if isinstance(item, ObjectConfig):
        item = to_dict(item)  # validated again: it may have been built by hand
    if not isinstance(item, dict):
        raise SceneError(f"{key} = {item!r}: must be a table of keys")
    values = {n: getattr(prior, n) for n in OBJECT_KEYS}
    for k, v in item.items():
        if k not in OBJECT_KEYS:
            allowed = ", ".join(sorted(OBJECT_KEYS))
            raise SceneError(f"{key}.{k} = {v!r}: unknown key; allowed keys: {allowed}")
        if k == "name":
            name = _string(f"{key}.name", v)
            _require(bool(name.strip()), f"{key}.name", v, "must not be empty")
            values[k] = name
        elif k == "visible":
            values[k] = _boolean(f"{key}.visible", v)
        else:
            values[k] = _parse_section(f"{key}.{k}", OBJECT_SECTIONS[k], v, values[k])
    return ObjectConfig(**values)


def _named(objects: list[ObjectConfig]) -> tuple[ObjectConfig, ...]:
    """The objects with "object N" for every missing name; a name used twice is refused."""
    seen: dict[str, int] = {}
    for i, obj in enumerate(objects):
        if obj.name:
            if obj.name in seen:
                raise SceneError(
                    f"objects[{i}].name = {obj.name!r}: must be unique "
                    f"(objects[{seen[obj.name]}] is called that)"
                )
            seen[obj.name] = i
    out = []
    for i, obj in enumerate(objects):
        if not obj.name:
            n = i + 1
            while f"object {n}" in seen:
                n += 1
            obj = ObjectConfig(f"object {n}", obj.visible, obj.mesh, obj.transform, obj.material)
            seen[obj.name] = i
        out.append(obj)
    return tuple(out)


def replace_objects(config: SceneConfig, data: list) -> SceneConfig:
    """A new config whose objects are exactly ``data`` (no merge): add and remove.

    Each new object starts from the schema defaults and the top-level
    ``material``; the list may not be empty.
    """
    if not isinstance(data, list | tuple) or not data:
        raise SceneError(f"objects = {data!r}: the scene needs at least one object")
    objects = _parse_objects(data, (), config.material)
    return SceneConfig(
        **{
            **{f.name: getattr(config, f.name) for f in fields(config)},
            "objects": objects,
            "mesh": MeshConfig(),
            "transform": TransformConfig(),
        }
    )


def _parse_lights(data: Any, base: tuple[LightConfig, ...]) -> tuple[LightConfig, ...]:
    if isinstance(data, dict) or isinstance(data, str) or not hasattr(data, "__iter__"):
        raise SceneError(f"lights = {data!r}: must be a list of light tables")
    data = list(data)
    if not data:  # merging nothing would quietly keep the old lights: say what is wrong
        raise SceneError("lights = []: the scene needs at least one light")
    lights = list(base)
    for i, item in enumerate(data):
        prior = lights[i] if i < len(lights) else LightConfig()
        light = _parse_section(f"lights[{i}]", LightConfig, item, prior)
        if i < len(lights):
            lights[i] = light
        else:
            lights.append(light)
    if not lights:
        raise SceneError("lights = []: the scene needs at least one light")
    return tuple(lights)


def replace_lights(config: SceneConfig, data: list) -> SceneConfig:
    """A new config whose lights are exactly ``data`` (no merge): add and remove."""
    if not isinstance(data, list | tuple) or not data:
        raise SceneError(f"lights = {data!r}: the scene needs at least one light")
    lights = _parse_lights(data, ())
    return SceneConfig(
        **{**{f.name: getattr(config, f.name) for f in fields(config)}, "lights": lights}
    )


def to_dict(config: Any) -> dict:
    """The config as a plain dict in the schema (enums as strings, tuples as lists).

    A scene without objects has no ``objects`` key (it writes what it always
    wrote); a scene with them has no top-level ``mesh`` or ``transform``.
    """

    def plain(v: Any) -> Any:
        if isinstance(v, Choice):
            return v.value
        if isinstance(v, tuple):
            return [plain(x) for x in v]
        if hasattr(v, "__dataclass_fields__"):
            return {f.name: plain(getattr(v, f.name)) for f in fields(v)}
        return v

    out = plain(config)
    if isinstance(config, SceneConfig):
        if config.objects:
            del out["mesh"], out["transform"]
        else:
            del out["objects"]
    return out


def diff(old: SceneConfig, new: SceneConfig) -> set[str]:
    """The dotted keys whose values differ, e.g. {"camera.position", "lights[0].color"}."""
    changed: set[str] = set()
    for f in fields(SceneConfig):
        a, b = getattr(old, f.name), getattr(new, f.name)
        if a == b:
            continue
        if f.name == "objects":
            changed |= _diff_objects(a, b)
        elif f.name == "lights":
            for i in range(max(len(a), len(b))):
                if i >= len(a) or i >= len(b):
                    changed.add(f"lights[{i}]")
                    continue
                for g in fields(LightConfig):
                    if getattr(a[i], g.name) != getattr(b[i], g.name):
                        changed.add(f"lights[{i}].{g.name}")
        elif hasattr(a, "__dataclass_fields__"):
            for g in fields(a):
                if getattr(a, g.name) != getattr(b, g.name):
                    changed.add(f"{f.name}.{g.name}")
        else:
            changed.add(f.name)
    return changed


def _diff_objects(a: tuple[ObjectConfig, ...], b: tuple[ObjectConfig, ...]) -> set[str]:
    """ "objects[i]" for an object added or removed, else "objects[i].material.color" etc."""
    changed: set[str] = set()
    for i in range(max(len(a), len(b))):
        if i >= len(a) or i >= len(b):
            changed.add(f"objects[{i}]")
            continue
        for g in fields(ObjectConfig):
            x, y = getattr(a[i], g.name), getattr(b[i], g.name)
            if x == y:
                continue
            if hasattr(x, "__dataclass_fields__"):
                changed |= {
                    f"objects[{i}].{g.name}.{h.name}"
                    for h in fields(x)
                    if getattr(x, h.name) != getattr(y, h.name)
                }
            else:
                changed.add(f"objects[{i}].{g.name}")
    return changed
