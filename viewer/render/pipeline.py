"""Renderer: the stage graph that re-runs only what a change needs.

=============  ==========================================  ==============================
stage          inputs (its cache key)                      output
=============  ==========================================  ==============================
geometry       mesh source, resolution, scene folder       object-space Mesh
normals        geometry + crease angle, weighting, mode    NormalMesh (split at creases)
transform      normals + transform, camera, size,          view-space positions/normals,
               normal matrix, renormalise                  clip coordinates, facing
raster         transform + culling (back faces, the        clipped triangles, G-buffer
               hidden side of closed solids)               (per pixel: triangle id)
shade          raster + lights, material, shading,         the image
               illumination, perspective correction
=============  ==========================================  ==============================

Each stage's key is the tuple of the frozen config values it reads plus the
key of the stage before it, so one rule invalidates every cache: a stage
re-runs exactly when its key differs from the one it last ran with. A light
drag changes only the shade key (no re-rasterization); a camera orbit
changes the transform key but not the normals key.

A scene of several objects (``[[objects]]``) runs geometry, normals and
transform per object, each result kept under the values it was made from:
when a stage runs, an object whose own inputs did not change reuses its
result (``stats["objects"][i]["stages_run"]`` says which ran). The visible
objects' view geometries are then concatenated (:mod:`viewer.render.objects`)
and rasterized into one G-buffer; the shade stage lights each object's
pixels with its own material.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..scene.mesh import Mesh, NormalMesh
from ..scene.schema import (
    Illumination,
    MaterialConfig,
    ObjectConfig,
    SceneError,
    Shading,
    UVMapping,
    untextured_only,
)
from . import geometry as geo
from . import texstage
from .boundkernel import bound_geometry, light_bounds
from .bounds import NOT_RENORMALISED, THRESHOLD
from .clip import Clipped, clip_triangles, extend, guard_factor
from .fastkernel import power_table, shade_fast_phong, triangle_jets
from .hybridshade import hide_triangles, shade_hybrid
from .illumination import ViewLights, view_lights
from .memo import by_value, readonly, readonly_view
from .objects import SceneObjects, combine, combine_meshes, scene_objects
from .phong import (
    INTERPOLATE,
    KEEP,
    KEPT_ROWS,
    RAY_KX,
    RAY_SIZE,
    REUSE,
    pixel_rays,
    row_starts,
    shade_phong,
    triangle_planes,
)
from .raster import GBuffer, marks, max_abs, rasterize_clip
from .shading import (
    COLOR_COLUMNS,
    FLAT,
    GOURAUD,
    MAT_N,
    color_planes,
    material_vector,
    shade_colors,
    shade_points,
)
from .transform import normalize
from .vertex import ViewGeometry, face_data, object_face_planes, transform_vertices

STAGES = ("geometry", "normals", "transform", "raster", "shade")

# Bytes a frame of W x H pixels may need at its peak, per pixel: the G-buffer's triangle
# id (4; depth and barycentrics are per-triangle planes), the depth and the two weights
# the inspector and the overlays evaluate from them on first use (4 + 4 + 4), the image
# (3) and the copy an export makes on its way to a PNG (3), rounded up
FRAME_BYTES_PER_PIXEL = 24


def available_memory() -> int | None:
    """Bytes this process can still allocate without swapping, or None if unknown.

    Linux's MemAvailable, lowered to what the cgroup (container) limit leaves.
    """
    avail = None
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        return None
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as f:
            limit = f.read().strip()
        with open("/sys/fs/cgroup/memory.current", encoding="ascii") as f:
            used = int(f.read().strip())
        if limit != "max" and avail is not None:
            avail = min(avail, max(int(limit) - used, 0))
    except (OSError, ValueError):
        pass
    return avail


def check_frame_memory(width: int, height: int) -> None:
    """Raise SceneError naming render.size when a frame that large cannot fit in memory.

    Without this a 16384 x 16384 frame (about 6 GB) on a smaller machine is not a
    MemoryError but the kernel's out-of-memory killer: no message, no exit status 2.
    """
    need = int(width) * int(height) * FRAME_BYTES_PER_PIXEL
    avail = available_memory()
    if avail is None or need <= avail:
        return
    side = int((avail / FRAME_BYTES_PER_PIXEL) ** 0.5)
    raise SceneError(
        f"render.size = [{width}, {height}]: a frame this size needs about "
        f"{need / 2**30:.1f} GB of memory and {avail / 2**30:.1f} GB is available; "
        f"allowed here: at most about {side * side / 1e6:.0f} megapixels (e.g. {side}x{side})"
    )


# Phong keeps each pixel's P and N (28 bytes) for the next light move up to this many
# covered pixels (112 MB); beyond, every light move interpolates them again
MAX_KEPT_PIXELS = 4_000_000
# what shade_phong is handed when it neither keeps nor reuses them (never read)
_NO_STARTS = np.zeros(1, np.int64)
_NO_PIX = np.zeros((KEPT_ROWS, 0), np.float32)
_NO_COLS = np.zeros(0, np.int32)
_NO_RAYS = np.zeros(RAY_SIZE, np.float32)  # the kernel interpolates P instead of following rays
# what shade_phong is handed in a scene of one object: no material table (never read)
_NO_TRI_MAT = readonly_view(np.zeros(0, np.int32))
_NO_MATS = readonly_view(np.zeros((0, 10)))
_NO_N_INTS = readonly_view(np.zeros(0, np.int64))
GEOMETRY_NAMES = {INTERPOLATE: "interpolated", KEEP: "interpolated, kept", REUSE: "reused"}
# what shade_colors is handed for the model it does not draw (never read)
_NO_PLANES = np.zeros((0, COLOR_COLUMNS))
_NO_COLORS = np.zeros((0, 3), np.float32)


def _point_counts(n_spec: int, n_lit: int) -> dict:
    """The shade stats of flat and Gouraud: they light points outside the pixel loop."""
    return {"specular_evaluations": int(n_spec), "points_lit": int(n_lit), "phong_geometry": None}


@by_value()
def _background_bytes(background: tuple[float, float, float]) -> np.ndarray:
    out = np.floor(np.clip(np.asarray(background), 0, 1) * 255 + 0.5).astype(np.uint8)
    readonly(out)
    return out


@dataclass
class Raster:
    """Output of the raster stage: the clipped triangle list and the G-buffer."""

    clipped: Clipped
    P: np.ndarray  # (v, 3) extended (original + clip-generated) view positions
    N: np.ndarray  # (v, 3) extended normals, renormalised
    inv_w: np.ndarray  # (v,) 1 / clip w
    front: np.ndarray  # (t,) bool per clipped triangle
    gbuffer: GBuffer
    visible: np.ndarray  # (t,) bool: covers at least one pixel
    screen: np.ndarray  # (v, 2) float64 screen x, y (pixels, y down), before snapping
    # 1/w only weighs one triangle's corners against each other (the weights are
    # renormalised), so any common factor will do: in units of the largest 1/w that
    # is drawn it lies in (0, 1] and fits float32 at any scene scale, and a vertex
    # that is never drawn, (almost) in the eye plane, cannot overflow it
    inv_w_top: float  # max |1/w| over the corners of the drawn triangles (0: none)
    extent: float  # max |P| (L-inf norm, view space)
    objects: SceneObjects | None = None  # which object owns each triangle

    def __post_init__(self) -> None:
        # the per-pixel Phong kernel computes in float32, as a GPU does. It squares
        # view positions (and light offsets), which leaves float32's range for a scene
        # 1e20 (or 1e-20) across; in units of the farthest vertex from the eye they are
        # all within [-1, 1]. V and L are directions, so nothing else changes.
        self.unit = self.extent if 0.0 < self.extent < np.inf else 1.0
        self._planes: dict[tuple[bool, bool], np.ndarray] = {}
        self._points: dict[Any, tuple] = {}
        self._rays: dict[bool, np.ndarray] = {}
        self._phong_shaded: set[Any] = set()
        self._phong_kept: dict[Any, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._owners: dict[str, np.ndarray] = {}
        self._bound_corners: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._jets: dict[tuple[bool, bytes], np.ndarray] = {}
        #: the texture passes of this G-buffer (``texstage.TexturePass``), by their settings
        self.textures: dict[Any, Any] = {}

    # Which object each clipped triangle and each pixel belongs to (scene indices)

    def triangle_objects(self) -> np.ndarray:
        """(t,) int32: the scene index of each clipped triangle's object."""
        if "tri" not in self._owners:
            so = _need(self.objects, "transform")
            out = so.triangle_object[self.clipped.source]
            readonly(out)
            self._owners["tri"] = out
        return self._owners["tri"]

    def pixel_objects(self) -> np.ndarray:
        """(H, W) int32: the scene index of the object each pixel shows; -1 background."""
        if "pixel" not in self._owners:
            tri = self.gbuffer.tri
            out = np.full(tri.shape, -1, np.int32)
            covered = tri >= 0
            out[covered] = self.triangle_objects()[tri[covered]]
            readonly(out)
            self._owners["pixel"] = out
        return self._owners["pixel"]

    # What flat and Gouraud shading light depends on the G-buffer only, not on the
    # lights: worked out once per G-buffer, so a light drag only evaluates the equation

    def flat_points(self, view: ViewGeometry):
        """Flat shading's points: the visible original triangles, their view-space
        centroids and face normals, and which are seen from behind (ids, C, N, flip)."""
        if "flat" not in self._points:
            src = self.clipped.source[self.visible]
            orig = np.flatnonzero(marks(src, view.front.shape[0]))
            normals, centroids = face_data(view.P, view.triangles[orig])
            self._points["flat"] = (orig, centroids, normals, ~view.front[orig])
        return self._points["flat"]

    def gouraud_points(self, facing: bool):
        """Gouraud's points for one facing: the vertices of the visible triangles seen
        with it, their positions and normals, and the flip flags (ids, P, N, flip)."""
        if facing not in self._points:
            k = self.P.shape[0]
            sel = self.visible & (self.front == facing)
            ids = np.flatnonzero(marks(self.clipped.triangles[sel].ravel(), k))
            self._points[facing] = (ids, self.P[ids], self.N[ids], np.full(ids.size, not facing))
        return self._points[facing]

    def bound_corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Hybrid's bound's part that the G-buffer alone decides: the visible triangles
        (ids), their corners' P and N (t, 3, 3), N facing the viewer, and their
        ``bound_geometry``. A light drag then redoes only ``light_bounds``."""
        if self._bound_corners is None:
            ids = np.flatnonzero(self.visible)
            corners = self.clipped.triangles[ids]
            sign = np.where(self.front[ids], 1.0, -1.0)[:, None, None]
            P = np.ascontiguousarray(self.P[corners])
            N = np.ascontiguousarray(sign * self.N[corners])
            self._bound_corners = (ids, P, N, bound_geometry.sized(ids.size)(P, N))
        return self._bound_corners

    def jets(self, lights: ViewLights, blinn: bool) -> np.ndarray:
        """Fast Phong's per-triangle expansions for these lights (the last few kept)."""
        key = (blinn, lights.kind.tobytes() + lights.vec.tobytes())
        if key not in self._jets:
            if len(self._jets) >= 4:  # a light drag makes a new key every frame
                self._jets.clear()
            self._jets[key] = triangle_jets(
                readonly_view(self.clipped.triangles), readonly_view(self.screen),
                readonly_view(self.P), readonly_view(self.N), readonly_view(self.front),
                readonly_view(self.visible), lights.kind, lights.vec, blinn,
            )  # fmt: skip
        return self._jets[key]

    def phong_geometry(self, key) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
        """What the Phong kernel does with each pixel's P and N this time, and the arrays.

        A light, material or shading change keeps the G-buffer, and with it the
        P and N that the kernel interpolates at every pixel. The first Phong
        shade of a G-buffer interpolates them (a camera move is drawn once);
        the second, usually the first frame of a light drag, also keeps them
        (``KEEP``, see ``keep_phong_geometry``); the later ones read them
        back (``REUSE``): a light move then skips the gather pass, which
        interpolates and renormalises P and N, a large share of the kernel's
        work. ``key`` names what else the values depend on (perspective
        correction, renormalisation).
        """
        kept = self._phong_kept.get(key)
        if kept is not None:
            return (REUSE, *kept)
        if key in self._phong_shaded and 0 < self.gbuffer.covered <= MAX_KEPT_PIXELS:
            starts = row_starts(self.gbuffer.tri, self.gbuffer.extent)
            n = int(starts[-1])
            return KEEP, starts, np.empty((KEPT_ROWS, n), np.float32), np.empty(n, np.int32)
        self._phong_shaded.add(key)
        return INTERPOLATE, _NO_STARTS, _NO_PIX, _NO_COLS

    def kept_phong_geometry(self, key) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The arrays a ``KEEP`` shade filled for ``key``, or None; asking changes nothing."""
        return self._phong_kept.get(key)

    def keep_phong_geometry(self, key, starts, pix, cols) -> None:
        """Remember the arrays a ``KEEP`` shade filled, for the next shades.

        They stay writable (the kernel is compiled for writable arrays) and private.
        """
        self._phong_kept[key] = (starts, pix, cols)

    def rays(self, perspective_correct: bool, proj: np.ndarray, size) -> np.ndarray:
        """The Phong kernel's ``pixel_rays`` for this G-buffer (zeros: interpolate P).

        Only in perspective-correct perspective, and only when the scale of
        the scene leaves them in float32's range.
        """
        if perspective_correct not in self._rays:
            ray = _NO_RAYS
            if perspective_correct and self.inv_w_top > 0.0:
                ray = pixel_rays(proj[0, 0], proj[1, 1], self.unit, self.inv_w_top, *size)
                values = ray.tolist()  # (math on five floats: numpy's isfinite costs more)
                if not all(map(math.isfinite, values)) or values[RAY_KX] == 0.0:
                    ray = _NO_RAYS  # out of float32's range: interpolate P
            self._rays[perspective_correct] = ray
        return self._rays[perspective_correct]

    def planes(self, perspective_correct: bool, positions: bool = True) -> np.ndarray:
        """The per-triangle interpolation table of the Phong kernel, built once per G-buffer.

        Positions are in units of ``unit``, 1/w in units of ``inv_w_top``;
        ``positions=False`` leaves them out (the kernel follows the pixel rays).
        """
        key = (perspective_correct, positions)
        if key not in self._planes:
            # read-only, whichever stage made them: one compiled type (see readonly_view)
            inputs = (self.clipped.triangles, self.gbuffer.planes, self.inv_w, self.front)
            tris, weights, inv_w, front, P, N = map(readonly_view, (*inputs, self.P, self.N))
            self._planes[key] = triangle_planes(
                tris, weights, inv_w, self.inv_w_top, perspective_correct, front, P,
                1.0 / self.unit, N, positions,
            )  # fmt: skip
        return self._planes[key]


# every snapshot's serial number, across renderers: a cache keyed on it cannot mistake
# one frame for another (``id()`` of a freed frame is reused by the next)
_SERIALS = itertools.count(1)


@dataclass
class _Stages:
    """The renderer's working state: what the stages up to rasterization last made."""

    mesh: Mesh | None = None
    normal_mesh: NormalMesh | None = None
    view: ViewGeometry | None = None
    raster: Raster | None = None
    geometry_serial: int = 0  # names the raster stage's last G-buffer (see Frame)
    objects: SceneObjects | None = None  # who owns the view geometry's triangles


@dataclass
class _ObjectStages:
    """One object's results of the first three stages, in the renderer's caches.

    The renderer keeps these per scene object, keyed by the values each was
    made from, so a stage that runs because one object changed reuses the
    others' results.
    """

    mesh: Mesh
    normal_mesh: NormalMesh | None = None
    face_planes: np.ndarray | None = None  # object-space planes: facing in one product
    view: ViewGeometry | None = None  # None: not drawn (invisible)


@dataclass(frozen=True)
class _Shaded:
    """What one shade stage made from the G-buffer."""

    shading: Shading
    image: np.ndarray
    lights: ViewLights
    counts: dict[str, Any]
    vertex_colors: tuple[np.ndarray, np.ndarray] | None = None
    tri_colors: np.ndarray | None = None
    names: tuple[str, ...] = ()  # per scene object, as shaded
    materials: tuple[MaterialConfig, ...] = ()
    bounds: tuple[np.ndarray, np.ndarray] | None = None
    texture: Any = None  # the texstage.TexturePass the image was textured with, or None


@dataclass(frozen=True, eq=False)  # frames are compared by identity (or serial)
class Frame:
    """One image the renderer made and everything it was made from: a snapshot.

    It never changes: a later render makes a new ``Frame`` (``Renderer.frame``
    is replaced, not updated), and its arrays are read-only. ``serial``
    grows with every snapshot (of any renderer), so a cache keyed on it is
    never fooled. ``geometry_serial`` names the G-buffer (from the same
    counter): a light or model change keeps it, a camera, mesh or size
    change gives a new one (key caches of geometry on it).
    Before the first render every field is None and the serials are 0.
    """

    serial: int = 0
    geometry_serial: int = 0
    shading: Shading | None = None
    mesh: Mesh | None = None
    normal_mesh: NormalMesh | None = None
    view: ViewGeometry | None = None
    raster: Raster | None = None
    lights: ViewLights | None = None
    vertex_colors: tuple[np.ndarray, np.ndarray] | None = None  # Gouraud front, back
    tri_colors: np.ndarray | None = None  # flat, per clipped triangle
    image: np.ndarray | None = None
    shade_counts: dict[str, Any] = field(default_factory=dict)  # the shade stage's stats
    #: who owns each triangle (scene object indices; see ``object_at``)
    objects: SceneObjects | None = None
    object_names: tuple[str, ...] = ()  # per scene object, as drawn
    object_materials: tuple[MaterialConfig, ...] = ()  # per scene object, as shaded
    # hybrid: per clipped triangle its departure bound (levels; NaN: not visible) and
    # reason code (bounds.REASONS; -1: not visible). Interpolated where under THRESHOLD
    bounds: tuple[np.ndarray, np.ndarray] | None = None
    #: the texture pass (``texstage.TexturePass``: per-pixel u, v planes, texel, mip level,
    #: bump slopes) when a drawn object is textured or bump-mapped; None otherwise
    texture: Any = None

    def object_at(self, row: int, col: int) -> int:
        """The scene index of the object pixel (row, col) shows, or -1 (background)."""
        ras = _need(self.raster, "raster")
        t = int(ras.gbuffer.tri[row, col])
        return -1 if t < 0 else int(ras.triangle_objects()[t])

    def pixel_objects(self) -> np.ndarray:
        """(H, W) int32 the object each pixel shows (scene index; -1 background)."""
        return _need(self.raster, "raster").pixel_objects()


def _snapshot(work: _Stages, shaded: _Shaded) -> Frame:
    """A new Frame of ``shaded`` on the G-buffer in ``work``, its own arrays read-only."""
    own = [shaded.image, *(shaded.vertex_colors or ()), shaded.tri_colors, *(shaded.bounds or ())]
    readonly(*(a for a in own if a is not None))
    return Frame(
        next(_SERIALS), work.geometry_serial, shaded.shading, work.mesh, work.normal_mesh,
        work.view, work.raster, shaded.lights, shaded.vertex_colors, shaded.tri_colors,
        shaded.image, shaded.counts, work.objects, shaded.names, shaded.materials,
        shaded.bounds, shaded.texture,
    )  # fmt: skip


def _need(value: Any, stage: str) -> Any:
    """``value``, which the stage ``stage`` made: a stage only runs after the one it needs."""
    if value is None:
        raise RuntimeError(f"the {stage} stage has not run")
    return value


class Renderer:
    """The software renderer of one Scene.

    ``render()`` returns the (H, W, 3) uint8 image, row 0 at the top, and
    re-runs only the stages whose inputs changed since the last call.
    ``stats`` describes the last call: ``stages_run``, ``stages_skipped``,
    ``ms`` per stage and in total, triangle counts, covered pixels,
    which illumination terms were evaluated, and (``phong_geometry``) whether
    Phong interpolated each pixel's P and N, also kept them, or reused them.
    ``frame`` is the last render's :class:`Frame`, a read-only snapshot; the
    analysis tools shade the same G-buffer with another model with
    :meth:`shade_as`, which changes neither ``frame`` nor ``stats``.
    """

    #: skip the faces of a closed solid that its own front faces must hide (see
    #: ``hidden_side``); off only to show that the image does not change
    occlusion_culling = True

    def __init__(self, scene, count_writes: bool = False):
        self.scene = scene
        self.frame = Frame()
        self._work = _Stages()
        self._shading_arg: Shading | None = None  # what the last render() was asked for
        self.stats: dict[str, Any] = {}
        self.count_writes = count_writes
        self._keys: dict[str, Any] = {}
        self._memory_checked: tuple[int, int] | None = None
        self._shaded: _Shaded | None = None
        self._n_hidden = 0
        # per scene object (index in effective_objects): its stage results, and which
        # of geometry, normals and transform it ran in the last render
        self._objects: list[_ObjectStages] = []
        self._object_runs: list[list[str]] = []
        self._object_hidden: list[int] = []
        # the same results by the values they were made from (pruned every run)
        self._meshes: dict[Any, Mesh] = {}
        self._normal_meshes: dict[Any, tuple[NormalMesh, np.ndarray]] = {}
        self._views: dict[Any, ViewGeometry] = {}
        self._world: tuple[Any, tuple[Mesh, NormalMesh]] | None = None

    # ------------------------------------------------------------ keys
    def _object_keys(self, obj: ObjectConfig) -> tuple[Any, Any, Any]:
        """One object's geometry, normals and transform keys (what each result depends on)."""
        r = self.scene.config.render
        # mesh.uv is read by the shade stage only (a displaced mesh's geometry is keyed on it)
        k_geo = (obj.mesh.source, obj.mesh.resolution, str(self.scene.base_dir),
                 geo.displacement_key(obj))  # fmt: skip
        k_nrm = (k_geo, replace(obj.mesh, uv=UVMapping.AUTO))
        k_xf = (k_nrm, obj.transform, self.scene.config.camera, r.size, r.normal_matrix,
                r.renormalize)  # fmt: skip
        return k_geo, k_nrm, k_xf

    def _stage_keys(self, shading: Shading | None = None) -> dict[str, Any]:
        c = self.scene.config
        r = c.render
        objects = c.effective_objects
        per = [self._object_keys(o) for o in objects]
        k_geo = tuple(k[0] for k in per)
        k_nrm = (k_geo, tuple(k[1] for k in per))
        k_xf = (k_nrm, tuple(k[2] for k in per), tuple(o.visible for o in objects))
        k_ras = (k_xf, r.cull_backfaces, self.count_writes, self.occlusion_culling)
        k_sh = (
            k_ras,
            c.lights,
            tuple((o.name, o.material, o.mesh.uv) for o in objects),
            shading or r.shading,
            r.illumination,
            r.perspective_correct,
            r.background,
        )
        return dict(zip(STAGES, (k_geo, k_nrm, k_xf, k_ras, k_sh), strict=True))

    def invalidate(self) -> None:
        """Forget every cache (the next render runs all stages)."""
        self._keys.clear()

    # ---------------------------------------------------------- render
    def render(self, shading: Shading | str | None = None) -> np.ndarray:
        """Render the scene (optionally with another shading model, from the same G-buffer)."""
        model = Shading.parse("render.shading", shading) if shading is not None else None
        self._shading_arg = model
        keys = self._stage_keys(model)
        run, ms = [], {}
        for runs in self._object_runs:  # which of its own stages each object runs now
            runs.clear()
        dirty = False
        t_all = time.perf_counter()
        for stage in STAGES:
            dirty = dirty or self._keys.get(stage) != keys[stage]
            if not dirty:
                continue
            t0 = time.perf_counter()
            getattr(self, f"_run_{stage}")(model)
            ms[stage] = (time.perf_counter() - t0) * 1e3
            self._keys[stage] = keys[stage]
            run.append(stage)
        if "raster" in run:
            self._work.geometry_serial = next(_SERIALS)  # names the new G-buffer
        if "shade" in run:
            self.frame = _snapshot(self._work, _need(self._shaded, "shade"))
        ms["total"] = (time.perf_counter() - t_all) * 1e3
        self._update_stats(run, ms)
        return _need(self.frame.image, "shade")

    def shade_as(self, shading: Shading | str) -> Frame:
        """The current G-buffer shaded with ``shading``: a new snapshot, no side effect.

        ``frame``, ``stats`` and what the next ``render()`` does are left as
        they are. The analysis tools use it to compare models on one
        G-buffer. If the scene changed since the last render, it renders
        first (as ``render()`` would be asked to).
        """
        model = Shading.parse("shading", shading)
        if self._stage_keys(self._shading_arg) != self._keys:
            self.render(self._shading_arg)
        if model is self.frame.shading:
            return self.frame  # a snapshot already
        return _snapshot(self._work, self._shade(model, record=False))

    # ---------------------------------------------------------- stages
    def _run_geometry(self, _shading) -> None:
        objects = self.scene.config.effective_objects
        kept: dict[Any, Mesh] = {}
        self._objects, self._object_runs = [], []
        for obj in objects:
            key = self._object_keys(obj)[0]
            runs = []
            mesh = kept.get(key) or self._meshes.get(key)
            if mesh is None:
                mesh = geo.object_mesh(obj, self.scene.base_dir)
                runs.append("geometry")
            kept[key] = mesh
            self._objects.append(_ObjectStages(mesh))
            self._object_runs.append(runs)
        self._meshes = kept
        self._work.mesh = self._objects[0].mesh

    def _run_normals(self, _shading) -> None:
        objects = self.scene.config.effective_objects
        kept: dict[Any, tuple[NormalMesh, np.ndarray]] = {}
        for obj, work, runs in zip(objects, self._objects, self._object_runs, strict=True):
            key = self._object_keys(obj)[1]
            made = kept.get(key) or self._normal_meshes.get(key)
            if made is None:
                nm = geo.normals(work.mesh, obj.mesh, geo.displacement_key(obj) is not None)
                # once per mesh, so that a camera move tells each triangle's facing in one
                # product
                made = (nm, object_face_planes(nm.positions, nm.triangles))
                runs.append("normals")
            kept[key] = made
            work.normal_mesh, work.face_planes = made
        self._normal_meshes = kept
        self._work.normal_mesh = self._objects[0].normal_mesh

    def _run_transform(self, _shading) -> None:
        c = self.scene.config
        w, h = c.render.size
        objects = c.effective_objects
        kept: dict[Any, ViewGeometry] = {}
        drawn = []
        for i, (obj, work) in enumerate(zip(objects, self._objects, strict=True)):
            work.view = None
            if not obj.visible:
                continue
            key = self._object_keys(obj)[2]
            view = kept.get(key) or self._views.get(key)
            if view is None:
                nm: NormalMesh = _need(work.normal_mesh, "normals")
                view = transform_vertices(
                    nm.positions, nm.normals, nm.triangles, obj.transform, c.camera, w / h,
                    c.render.normal_matrix, c.render.renormalize, work.face_planes,
                    guard_factor(w, h),
                )  # fmt: skip
                self._object_runs[i].append("transform")
            kept[key] = work.view = view
            drawn.append(i)
        self._views = kept
        views = [_need(self._objects[i].view, "transform") for i in drawn]
        views = views or [self._nothing(c, w / h)]
        if not drawn:
            drawn = [0]  # nothing visible: an empty geometry, owned by no triangle
        self._work.objects = scene_objects(drawn, views)
        self._work.view = combine(views)
        if len(drawn) == 1:  # the object's own mesh, in its own object space
            self._work.mesh = self._objects[drawn[0]].mesh
            self._work.normal_mesh = self._objects[drawn[0]].normal_mesh
        else:  # the analysis tools' one mesh: the objects placed in world space
            self._work.mesh, self._work.normal_mesh = self._world_meshes(objects, drawn)

    @staticmethod
    def _nothing(c, aspect: float) -> ViewGeometry:
        """The view geometry of no triangles (every object hidden)."""
        none = np.zeros((0, 3))
        return transform_vertices(
            none, none, np.zeros((0, 3), np.int32), c.effective_objects[0].transform, c.camera,
            aspect, c.render.normal_matrix, c.render.renormalize, np.zeros((0, 4)),
        )  # fmt: skip

    def _world_meshes(self, objects, drawn: list[int]) -> tuple[Mesh, NormalMesh]:
        """The drawn objects as one world-space mesh (kept while no object moves)."""
        key = tuple((i, self._object_keys(objects[i])[1], objects[i].transform) for i in drawn)
        if self._world is None or self._world[0] != key:
            meshes = [self._objects[i].mesh for i in drawn]
            nms = [_need(self._objects[i].normal_mesh, "normals") for i in drawn]
            self._world = (key, combine_meshes(objects, drawn, meshes, nms))
        return self._world[1]

    def _run_raster(self, _shading) -> None:
        c = self.scene.config
        v: ViewGeometry = _need(self._work.view, "transform")
        so: SceneObjects = _need(self._work.objects, "transform")
        tri = v.triangles
        w, h = c.render.size
        if self._memory_checked != (w, h):  # once per size, not on every camera move
            check_frame_memory(w, h)
            self._memory_checked = (w, h)
        # per object: the side that can be seen of a closed solid, else what culling asks
        hidden = [self.hidden_side(i) for i in so.drawn]
        facings = [
            (1 if side is False else -1) if side is not None else int(c.render.cull_backfaces)
            for side in hidden
        ]
        if len(set(facings)) == 1:  # the same for every triangle (one object: always)
            cl = clip_triangles(v.clip, v.codes, tri, v.front, facings[0], w, h)
            self._n_hidden = int(tri.shape[0] - cl.n_kept) if hidden[0] is not None else 0
        else:  # objects differ: keep each triangle by its own object's facing
            cl = self._clip_per_object(v, so, facings, w, h)
            self._n_hidden = int(tri.shape[0] - cl.n_kept)
        self._object_hidden = [
            int(np.count_nonzero(v.front[a:b] == side)) if side is not None else 0
            for side, a, b in zip(
                hidden, so.triangle_start[:-1], so.triangle_start[1:], strict=True
            )
        ]
        clip = np.concatenate([v.clip, cl.new_clip]) if cl.new_clip.size else v.clip
        P = extend(v.P, tri, cl)
        N = extend(v.N, tri, cl)
        extent = v.extent
        if cl.new_source.size:
            extent = max(extent, float(max_abs(P[v.P.shape[0] :])))
            if c.render.renormalize:
                N = np.concatenate([N[: v.N.shape[0]], normalize(N[v.N.shape[0] :])])
        gb, inv_w, screen, inv_w_top = rasterize_clip(
            clip, P, cl.triangles, v.parallel, w, h, self.count_writes
        )
        self._work.raster = Raster(
            cl, P, N, inv_w, cl.front, gb, _need(gb.visible, "raster"), screen, inv_w_top, extent,
            so,
        )  # fmt: skip

    @staticmethod
    def _clip_per_object(v: ViewGeometry, so: SceneObjects, facings, w: int, h: int) -> Clipped:
        """``clip_triangles`` where each object keeps its own facing (1, -1 or 0).

        The kept triangles are clipped as one list, and the result's triangle
        ids (``source``, ``new_source``) are mapped back to the whole list.
        """
        f = np.repeat(np.asarray(facings, np.int8), np.diff(so.triangle_start))
        keep = np.flatnonzero((f == 0) | (v.front == (f > 0))).astype(np.int32)
        cl = clip_triangles(v.clip, v.codes, v.triangles[keep], v.front[keep], 0, w, h)
        return replace(
            cl, source=keep[cl.source], new_source=keep[cl.new_source], n_kept=int(keep.size)
        )

    def hidden_side(self, index: int = 0) -> bool | None:
        """Which facing (``front`` True or False) of object ``index`` is certainly hidden,
        or None to draw both (also for an object that is not drawn).

        Lighting is two-sided, so back faces are drawn by default. But the
        inside of a closed solid cannot be seen from outside it: seen from
        any eye outside an embedded closed surface, a viewing ray crosses
        the surface first where it enters, through a face turned towards
        the eye, and that face is nearer than every face turned away behind
        it. Those back faces then lose every depth test they take; here
        they are not rasterized at all (a sphere from 4.5 radii away: 62% of
        its triangles). The image is unchanged (tested), except that where
        a front and a back face meet at the silhouette their depths can tie.

        It applies when:

        * the mesh is a solid (``Mesh.closed``: watertight, consistently
          oriented, wound outward; built-ins by construction, files when
          :func:`viewer.scene.mesh.is_solid` finds all three: along a ray
          from an eye outside, the first face is then an entry, a front
          face, unless the surface turns itself inside out somewhere while
          enclosing a positive volume, which is not checked);
        * the whole mesh lies beyond the near plane, so the eye is outside
          it and the clipped surface is still closed where it is seen;
        * the model transform is invertible; a mirroring one (negative
          determinant) turns the winding, so the hidden side is then the
          faces the winding calls front;
        * back faces are not being culled anyway.

        In a scene of several objects each object is judged on its own: the
        faces of a closed solid turned away from the eye are hidden by its
        own front faces, whatever else is in the scene.
        """
        c = self.scene.config
        obj = c.effective_objects[index]
        work = _need(self._objects[index] if index < len(self._objects) else None, "geometry")
        if not self.occlusion_culling or c.render.cull_backfaces or not work.mesh.closed:
            return None
        sx, sy, sz = obj.transform.scale
        det = sx * sy * sz  # of the model's linear part: rotations have determinant 1
        if not (det != 0.0 and math.isfinite(det)):
            return None
        view = work.view
        if view is None or view.clip.shape[0] == 0 or not view.near > 0.0:
            return None  # some vertex at or before the near plane
        return det < 0.0  # outward winding: back faces (front False) are hidden

    def _run_shade(self, shading) -> None:
        self._shaded = self._shade(shading or self.scene.config.render.shading, record=True)

    def _shade(self, shading: Shading, record: bool) -> _Shaded:
        """The shade stage's work, on the G-buffer in ``_work``, with ``shading``.

        ``record`` False (``shade_as``) leaves Phong's kept per-pixel geometry
        alone, so that the next ``render()`` keeps or reuses exactly as it
        would have.
        """
        c = self.scene.config
        r = c.render
        ras: Raster = _need(self._work.raster, "raster")
        view: ViewGeometry = _need(self._work.view, "transform")
        so: SceneObjects = _need(ras.objects, "transform")
        lights = view_lights(c.lights, c.camera, extent=ras.extent)
        # each object's material, packed (scene index i: row i); one: every drawn pixel's
        materials = tuple(o.material for o in c.effective_objects)
        names = tuple(o.name for o in c.effective_objects)
        mats = [material_vector(m, r.illumination) for m in materials]
        one = len({materials[i] for i in so.drawn}) == 1
        mats_one = (mats, one)
        blinn = r.illumination is Illumination.BLINN_PHONG
        bg = _background_bytes(tuple(r.background))
        persp = r.perspective_correct and not view.parallel
        light_args = (lights.kind, lights.vec, lights.color)
        if texstage.needed(c.effective_objects, so.drawn, shading):
            why = untextured_only(c, shading)
            if why is not None:  # (shade_as, or render() asked for another model)
                raise SceneError(why)
            img, counts, colors, tp = texstage.shade(
                self, shading, ras, view, lights, mats_one, blinn, bg, persp, record
            )
            vertex_colors = colors if shading is Shading.GOURAUD else None
            tri_colors = colors if shading is Shading.FLAT else None
            return _Shaded(shading, img, lights, counts, vertex_colors, tri_colors, names,
                           materials, texture=tp)  # fmt: skip
        if shading is Shading.PHONG:
            img, counts = self._shade_phong(ras, view, lights, mats_one, blinn, bg, persp, record)
            return _Shaded(shading, img, lights, counts, names=names, materials=materials)
        if shading is Shading.FLAT:
            img, counts, tri_colors = self._shade_flat(ras, view, light_args, mats_one, blinn, bg)
            return _Shaded(shading, img, lights, counts, None, tri_colors, names, materials)
        if shading is Shading.GOURAUD:
            img, counts, vertex_colors = self._shade_gouraud(
                ras, light_args, mats_one, blinn, bg, persp
            )
            return _Shaded(shading, img, lights, counts, vertex_colors, None, names, materials)
        if shading is Shading.HYBRID:
            img, counts, vertex_colors, bounds = self._shade_hybrid(
                ras, view, lights, light_args, mats_one, blinn, bg, persp, record
            )
            return _Shaded(shading, img, lights, counts, vertex_colors, None, names, materials,
                           bounds)  # fmt: skip
        if shading is Shading.FAST_PHONG:
            img, counts = self._shade_fast_phong(ras, lights, mats_one, blinn, bg)
            return _Shaded(shading, img, lights, counts, names=names, materials=materials)
        raise ValueError(f"no shade stage for the shading model {shading!r}")

    def _shade_phong(self, ras: Raster, view: ViewGeometry, lights: ViewLights, mats_one,
                     blinn, bg, persp, record: bool):  # fmt: skip
        # the per-pixel kernel: P and N interpolated (or reused) at every covered pixel
        r = self.scene.config.render
        gb = ras.gbuffer
        ray = ras.rays(persp, view.proj, r.size)
        planes = ras.planes(persp, positions=bool(ray[RAY_KX] == 0.0))
        key = (persp, r.renormalize)
        if record:
            geometry, *kept = ras.phong_geometry(key)
        else:  # interpolate, and remember nothing
            geometry, kept = INTERPOLATE, [_NO_STARTS, _NO_PIX, _NO_COLS]
        so: SceneObjects = _need(ras.objects, "transform")
        mat, n_int = mats_one[0][so.drawn[0]]
        table = self._material_table(ras, mats_one)
        img, n = shade_phong(
            gb.tri, gb.extent, planes, r.renormalize, ray,
            lights.kind, lights.vec, ras.unit, lights.color, mat, n_int, blinn, bg, geometry,
            *kept, *table,
        )  # fmt: skip
        if geometry == KEEP:
            ras.keep_phong_geometry(key, *kept)
        counts = {
            "specular_evaluations": int(n),
            "points_lit": gb.covered,
            "phong_geometry": GEOMETRY_NAMES[geometry],
        }
        return img, counts

    @staticmethod
    def _material_table(ras: Raster, mats_one) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The per-pixel kernels' material table: empty for one material, else each
        triangle's object (``tri_mat``), the objects' materials and their exponents."""
        mats, one = mats_one
        if one:
            return _NO_TRI_MAT, _NO_MATS, _NO_N_INTS
        return (  # read-only, as the empty table: one compiled type for one and several
            readonly_view(np.ascontiguousarray(ras.triangle_objects(), np.int32)),
            readonly_view(np.stack([m for m, _ in mats])),
            readonly_view(np.array([n for _, n in mats], np.int64)),
        )

    def object_meshes(self) -> list[Mesh]:
        """Each scene object's object-space mesh, as the geometry stage last made it."""
        return [o.mesh for o in self._objects]

    @staticmethod
    def _light_points(ras: Raster, owners, P, N, flip, light_args, mats_one, blinn,
                      kernel=shade_points):  # fmt: skip
        """``shade_points`` with each point's object's material: colours (n, 3), evaluations.

        ``owners`` is None when every point belongs to the one drawn object,
        else each point's scene object index: the points are lit object by
        object (flat and Gouraud light points, not pixels, so grouping is cheap).
        """
        so: SceneObjects = _need(ras.objects, "transform")
        mats, one = mats_one
        if owners is None or one:
            return kernel(P, N, flip, *light_args, *mats[so.drawn[0]], blinn)
        out = np.empty((P.shape[0], 3), np.float32)
        n = 0
        for i in np.unique(owners):
            sel = np.flatnonzero(owners == i)
            out[sel], k = kernel(P[sel], N[sel], flip[sel], *light_args, *mats[i], blinn)
            n += k
        return out, n

    def _shade_flat(self, ras: Raster, v: ViewGeometry, light_args, mats_one, blinn, bg):
        # one evaluation per visible original triangle: centroid and face normal
        src = ras.clipped.source
        so: SceneObjects = _need(ras.objects, "transform")
        orig, centroids, normals, flip = ras.flat_points(v)
        colors = np.zeros((v.front.shape[0], 3), np.float32)
        n = 0
        if orig.size:
            owners = None if so.single else so.triangle_object[orig]
            colors[orig], n = self._light_points(
                ras, owners, centroids, normals, flip, light_args, mats_one, blinn
            )
        tri_color = colors[src] if src.size else np.zeros((0, 3), np.float32)
        img = shade_colors(ras.gbuffer.tri, ras.gbuffer.extent, FLAT, tri_color, _NO_PLANES, bg)
        return img, _point_counts(n, orig.size), tri_color

    def _shade_gouraud(self, ras: Raster, light_args, mats_one, blinn, bg, persp):
        # light only the vertices of visible triangles, once per facing they are seen with
        gb = ras.gbuffer
        so: SceneObjects = _need(ras.objects, "transform")
        k = ras.P.shape[0]
        vc_front = np.zeros((k, 3), np.float32)
        vc_back = np.zeros((k, 3), np.float32)
        n_spec = n_lit = 0
        for facing, out in ((True, vc_front), (False, vc_back)):
            ids, P, N, flip = ras.gouraud_points(facing)
            if ids.size:
                owners = None if so.single else so.of_vertices(ids, ras.clipped.new_source)
                out[ids], n = self._light_points(
                    ras, owners, P, N, flip, light_args, mats_one, blinn
                )
                n_spec += n
                n_lit += ids.size
        colors = color_planes(
            readonly_view(ras.clipped.triangles), gb.planes, ras.inv_w, ras.inv_w_top, persp,
            ras.front, vc_front, vc_back,
        )  # fmt: skip
        img = shade_colors(gb.tri, gb.extent, GOURAUD, _NO_COLORS, colors, bg)
        return img, _point_counts(n_spec, n_lit), (vc_front, vc_back)

    def _shade_hybrid(self, ras: Raster, view: ViewGeometry, lights: ViewLights, light_args,
                      mats_one, blinn, bg, persp, record: bool):  # fmt: skip
        # the bound for the visible triangles; those under THRESHOLD interpolate the colours
        # of their corners, lit per vertex as Gouraud lights them, the rest go per pixel
        r = self.scene.config.render
        gb = ras.gbuffer
        so: SceneObjects = _need(ras.objects, "transform")
        mats, one = mats_one
        t = ras.front.shape[0]
        ids, P, N, corners = ras.bound_corners()
        levels = np.full(t, np.nan)
        reasons = np.full(t, -1, np.int64)
        if not r.renormalize:
            levels[ids], reasons[ids] = np.inf, NOT_RENORMALISED
        elif ids.size:
            # each triangle's bound with its own object's material
            owners = ras.triangle_objects()[ids] if not one else np.full(ids.size, so.drawn[0])
            for i in np.unique(owners):
                sel = np.flatnonzero(owners == i)
                part = (P, N, corners) if sel.size == ids.size else (P[sel], N[sel], corners[sel])
                levels[ids[sel]], reasons[ids[sel]] = light_bounds.sized(sel.size)(
                    *part, *light_args, *mats[i], blinn
                )
        interpolated = levels < THRESHOLD  # (NaN, not visible: False)
        ray = ras.rays(persp, view.proj, r.size)
        planes = ras.planes(persp, positions=bool(ray[RAY_KX] == 0.0))
        # Phong's per-pixel geometry, shared with Phong: kept over a light drag
        key = (persp, r.renormalize)
        if record:
            geometry, *kept = ras.phong_geometry(key)
        else:  # reuse what is kept, and remember nothing
            held = ras.kept_phong_geometry(key)
            geometry = INTERPOLATE if held is None else REUSE
            kept = list(held) if held is not None else [_NO_STARTS, _NO_PIX, _NO_COLS]
        k = ras.P.shape[0]
        vc_front = np.zeros((k, 3), np.float32)
        vc_back = np.zeros((k, 3), np.float32)
        table = self._material_table(ras, mats_one)
        if not interpolated.any():
            # every triangle per pixel: Phong's own kernel, the same bytes, without the
            # pass that splits each row between the methods (~2 ns a pixel)
            img, n = shade_phong(
                gb.tri, gb.extent, planes, r.renormalize, ray, lights.kind, lights.vec,
                ras.unit, lights.color, *mats[so.drawn[0]], blinn, bg, geometry, *kept, *table,
            )  # fmt: skip
            if geometry == KEEP:
                ras.keep_phong_geometry(key, *kept)
            counts = {
                "specular_evaluations": int(n),
                "points_lit": gb.covered,
                "phong_geometry": GEOMETRY_NAMES[geometry],
                "triangles_interpolated": 0,
                "pixels_interpolated": 0,
            }
            return img, counts, (vc_front, vc_back), (levels, reasons)
        n_spec = n_lit = 0
        for facing, out in ((True, vc_front), (False, vc_back)):
            sel = interpolated & (ras.front == facing)
            vid = np.flatnonzero(marks(ras.clipped.triangles[sel].ravel(), k))
            if vid.size:
                owners = None if so.single else so.of_vertices(vid, ras.clipped.new_source)
                flip = np.full(vid.size, not facing)
                out[vid], n = self._light_points(
                    ras,
                    owners,
                    ras.P[vid],
                    ras.N[vid],
                    flip,
                    light_args,
                    mats_one,
                    blinn,
                    shade_points.sized(vid.size),
                )
                n_spec += n
                n_lit += vid.size
        colors = color_planes.sized(t)(
            readonly_view(ras.clipped.triangles), gb.planes, ras.inv_w, ras.inv_w_top, persp,
            ras.front, vc_front, vc_back,
        )  # fmt: skip
        img, n, n_interpolated = shade_hybrid(
            gb.tri, gb.extent, planes, r.renormalize, ray, lights.kind, lights.vec, ras.unit,
            lights.color, *mats[so.drawn[0]], blinn, bg, geometry, *kept, *table,
            interpolated, colors,
        )  # fmt: skip
        if geometry == KEEP:
            ras.keep_phong_geometry(key, *kept)
        n_interpolated = int(n_interpolated)
        counts = {
            "specular_evaluations": int(n) + int(n_spec),
            "points_lit": gb.covered - n_interpolated + n_lit,
            "phong_geometry": GEOMETRY_NAMES[geometry],
            "triangles_interpolated": int(np.count_nonzero(interpolated)),
            "pixels_interpolated": n_interpolated,
        }
        return img, counts, (vc_front, vc_back), (levels, reasons)

    def _shade_fast_phong(self, ras: Raster, lights: ViewLights, mats_one, blinn, bg):
        # per triangle the quadratics of d and s for each light; per pixel two additions each
        gb = ras.gbuffer
        so: SceneObjects = _need(ras.objects, "transform")
        mats, one = mats_one
        jets = ras.jets(lights, blinn)
        if one:
            mat = mats[so.drawn[0]][0]
            img, n = shade_fast_phong(
                gb.tri, gb.extent, jets, lights.color, mat, power_table(float(mat[MAT_N])), bg
            )
        else:
            # objects of different materials: one pass per material over its own
            # triangles (the others hidden), each pass's pixels copied into the image
            owner = ras.triangle_objects()
            img = np.empty((*gb.tri.shape, 3), np.uint8)
            img[:] = bg
            n = 0
            for i in so.drawn:
                mine = owner == i
                if not mine.any():
                    continue
                mat = mats[i][0]
                tri = hide_triangles(gb.tri, gb.extent, ~mine)
                part, k = shade_fast_phong(
                    tri, gb.extent, jets, lights.color, mat, power_table(float(mat[MAT_N])), bg
                )
                pixels = tri >= 0
                img[pixels] = part[pixels]
                n += k
        return img, {"specular_evaluations": int(n), "points_lit": gb.covered,
                     "phong_geometry": None}  # fmt: skip

    # ----------------------------------------------------------- stats
    def _update_stats(self, run: list[str], ms: dict[str, float]) -> None:
        f = self._work
        c = self.scene.config
        m = f.normal_mesh.triangles.shape[0] if f.normal_mesh is not None else 0
        ras: Raster = _need(f.raster, "raster")
        view: ViewGeometry = _need(f.view, "transform")
        shaded: _Shaded = _need(self._shaded, "shade")
        culled_back = int(np.count_nonzero(~view.front)) if c.render.cull_backfaces else 0
        materials = [o.material for i, o in enumerate(c.effective_objects) if o.visible] or [
            c.effective_objects[0].material
        ]
        self.stats = {
            "stages_run": run,
            "stages_skipped": [s for s in STAGES if s not in run],
            "ms": ms,
            "triangles": m,
            "triangles_culled_backface": culled_back,
            "triangles_culled_hidden": self._n_hidden,
            "triangles_culled_frustum": ras.clipped.n_culled_frustum,
            "triangles_clipped": ras.clipped.n_clipped,
            "triangles_rasterized": int(ras.clipped.triangles.shape[0]),
            "triangles_visible": ras.gbuffer.n_visible,
            "covered_pixels": ras.gbuffer.covered,
            "terms": {
                "ambient": any(m.ambient > 0 for m in materials),
                "diffuse": any(m.diffuse > 0 for m in materials),
                "specular": any(m.specular > 0 for m in materials),
            },
            "shading": shaded.shading.value,
            **shaded.counts,
            "objects": self._object_stats(ras),
        }

    def _object_stats(self, ras: Raster) -> list[dict[str, Any]]:
        """Per scene object: its name, whether drawn, which of its own stages ran, counts.

        ``triangles`` counts the object's mesh (drawn or not); the others count
        what was drawn of it (0 when it is hidden).
        """
        c = self.scene.config
        so: SceneObjects = _need(ras.objects, "transform")
        n = len(c.effective_objects)
        visible = np.zeros(n, np.int64)
        covered = np.zeros(n, np.int64)
        if so.single:  # the totals are the one object's
            i = so.drawn[0]
            visible[i], covered[i] = ras.gbuffer.n_visible, ras.gbuffer.covered
        else:
            owners = ras.triangle_objects()
            visible = np.bincount(owners[ras.visible], minlength=n)
            pix = ras.pixel_objects()
            covered = np.bincount(pix[pix >= 0], minlength=n)
        hidden = dict(zip(so.drawn, self._object_hidden, strict=False))
        drawn = set(so.drawn) if c.effective_objects[so.drawn[0]].visible else set()
        return [
            {
                "name": obj.name,
                "drawn": i in drawn,
                "stages_run": list(runs),
                "triangles": int(work.mesh.n_triangles),
                "triangles_culled_hidden": hidden.get(i, 0) if i in drawn else 0,
                "triangles_visible": int(visible[i]) if i in drawn else 0,
                "covered_pixels": int(covered[i]) if i in drawn else 0,
            }
            for i, (obj, work, runs) in enumerate(
                zip(c.effective_objects, self._objects, self._object_runs, strict=True)
            )
        ]


def render(scene, shading: Shading | str | None = None) -> np.ndarray:
    """Render ``scene`` once with the software pipeline: (H, W, 3) uint8, row 0 at the top."""
    return Renderer(scene).render(shading)
