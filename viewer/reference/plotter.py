"""The pyvista (VTK) reference: one off-screen Plotter per Scene, updated in place.

Everything that would make VTK's picture differ from ours for reasons that
have nothing to do with shading is switched off or set explicitly (see
``docs/VTK_REFERENCE.md``, "Settings that break a pixel comparison"):

- ``lighting='none'`` and exactly the scene's lights as *scene lights*
  (a point light is positional with a cone of 180 degrees, which disables
  the spot, and attenuation (1, 0, 0)); ``follow_camera`` lights are
  converted from view to world coordinates on every frame;
- anti-aliasing off (MSAA, FXAA, SSAA), the scene's background;
- the same world-space triangles and vertex normals as the software
  renderer (:func:`viewer.render.geometry.world_mesh`), the normals passed
  as active point normals so VTK never recomputes them; the normals are
  always mapped by the inverse transpose to unit length, as a real
  pipeline does, so the lessons that switch the software panel to a wrong
  normal matrix or to unnormalised normals see the right answer beside it;
- the material set on the vtkProperty with the *specular colour after the
  colour* (``SetColor`` also overwrites the specular colour);
- the camera set field by field with the clipping range *last* (setting
  the position resets it).

The mapping from our shading models to VTK's lives in :mod:`.mapping`.

A scene of several objects gets one actor (and its unlit twin, for our
Gouraud colours) per object, each with its own mesh in world space and its
own material; an object that is not visible has its actors hidden. Each
object's mesh is rebuilt only when its own ``mesh`` or ``transform`` changed.

The app asks for the reference image after every change VTK can see
(deferred until a drag settles), so the renderer keeps its Plotter, actors
and lights and only updates what changed; it rebuilds the mesh only when
the geometry changed, and returns the previous image (no render at all)
when nothing changed.
``ReferenceRenderer.stats`` counts both, for the tests.
"""

from __future__ import annotations

import time
import weakref
from dataclasses import replace
from typing import Any

import numpy as np
import pyvista as pv
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkLogger
from vtkmodules.vtkRenderingCore import vtkPolyDataMapper, vtkWindowToImageFilter

from ..render.transform import camera_basis
from ..scene.schema import (
    LightConfig,
    LightKind,
    MaterialConfig,
    ObjectConfig,
    Projection,
    SceneConfig,
)
from .mapping import MAPPING, RefModel, gouraud_vertex_colors, resolve_model
from .texture import split_corners, vtk_texture

# Off screen without a display VTK logs "bad X server connection" before it
# falls back to EGL/OSMesa; keep stderr for errors, so a command-line failure
# stays one line.
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)

COLORS = "gouraud_rgb"  # the point-data array of true-Gouraud vertex colours


def _world_mesh(scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # imported late: the software geometry stage pulls in the mesh sources
    from ..render.geometry import world_mesh

    return world_mesh(scene, true_normals=True)  # VTK maps normals by the inverse transpose


# the tessellation the reference displaces a bump-mapped built-in at (~65k-150k triangles):
# true geometry resolves the height field only where the triangles are smaller than its
# features, and a lesson's sphere of 48 segments is not
DISPLACED_RESOLUTION = {"sphere": 384, "torus": 384, "plane": 256, "floor": 256,
                        "corrugated": 256, "teapot": 32, "icosphere": 256}  # fmt: skip


def reference_object(obj: ObjectConfig, per_pixel: bool = True) -> ObjectConfig:
    """The object as the reference draws it: a bump-mapped one displaced instead.

    VTK has no bump mapping of ours; the surface it imitates is the one the
    same height field displaces (``material.displace``), true geometry, so
    that is the reference (``mapping.describe`` says so in the caption).
    Lit per pixel (``per_pixel``: VTK's Phong) a built-in is displaced at
    :data:`DISPLACED_RESOLUTION` (or the scene's, if finer): the same
    surface, finely enough tessellated to follow the bumps. Flat and Gouraud
    are pictures of the mesh's faces and vertices, so their reference keeps
    the scene's tessellation, and so does a file.
    """
    if not obj.material.bumped:
        return obj
    mesh = obj.mesh
    fine = DISPLACED_RESOLUTION.get(mesh.source)
    if per_pixel and fine is not None and mesh.resolution < fine:
        mesh = replace(mesh, resolution=fine)
    return replace(obj, mesh=mesh, material=replace(obj.material, displace=True))


def _object_world_mesh(
    scene, index: int, per_pixel: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_world_mesh` of object ``index`` in a scene of several objects."""
    obj = scene.config.effective_objects[index]
    ref = reference_object(obj, per_pixel)
    if not scene.config.objects and ref is obj:
        return _world_mesh(scene)  # the one object: the hook tests replace
    from ..render import geometry as geo

    nm = geo.normals(geo.object_mesh(ref, scene.base_dir), ref.mesh,
                     geo.displacement_key(ref) is not None)  # fmt: skip
    p, n = geo.to_world(nm, ref.transform)
    return p, nm.triangles, n


def _corner_uv(scene, index: int, per_pixel: bool = True) -> np.ndarray:
    """(m, 3, 2) object ``index``'s texture coordinates times ``texture_scale``."""
    from ..render import geometry as geo
    from ..scene.uv import corner_uv

    obj = reference_object(scene.config.effective_objects[index], per_pixel)
    mesh = geo.object_mesh(obj, scene.base_dir)
    uv = corner_uv(mesh, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value)
    return np.asarray(uv) * np.asarray(obj.material.texture_scale)


def _geometry_key(scene, index: int = 0, per_pixel: bool = True) -> tuple:
    """Everything an object's world mesh reads: a change of any of it rebuilds the mesh."""
    from ..render.geometry import displacement_key

    obj = scene.config.effective_objects[index]
    m = obj.material
    ref = reference_object(obj, per_pixel)
    # a textured object's points are split by corner and carry its (scaled) tcoords
    tcoords = (obj.mesh.uv, m.texture_scale) if m.textured else None
    return (ref.mesh, obj.transform, str(scene.base_dir), displacement_key(ref), tcoords)


class _ObjectActors:
    """One object's VTK mesh and its two actors (lit by VTK; our vertex colours)."""

    def __init__(self, mesh: pv.PolyData, lit: pv.Actor, unlit: pv.Actor):
        self.mesh = mesh
        self.lit = lit
        self.unlit = unlit
        self.geometry_key: tuple | None = None
        self.colors_key: tuple | None = None
        # a textured object's tcoords, attached only while its texture is: VTK draws
        # point colours differently (measured: up to 72 levels) when tcoords are present
        self.tcoords = mesh.GetPointData().GetTCoords()


def _light_world(light: LightConfig, config: SceneConfig) -> tuple[np.ndarray, np.ndarray]:
    """A light's position and focal point in world coordinates.

    ``follow_camera`` lights are given in view coordinates (eye at the
    origin, looking down -z, y up): world = eye + R^T v, with R the camera
    basis whose rows are the view axes.
    """
    pos = np.asarray(light.position, dtype=np.float64)
    foc = np.asarray(light.focal_point, dtype=np.float64)
    if light.follow_camera:
        rot, eye = camera_basis(config.camera)
        pos, foc = eye + rot.T @ pos, eye + rot.T @ foc
    if light.kind is LightKind.POINT and np.array_equal(pos, foc):
        # the spot direction is unused with a 180 degree cone; keep it finite anyway
        foc = pos - np.array([0.0, 0.0, 1.0])
    return pos, foc


class ReferenceRenderer:
    """An off-screen pyvista Plotter kept in step with one :class:`~viewer.scene.Scene`.

    Parameters
    ----------
    scene
        The scene to draw; read again on every :meth:`render`.
    weak
        Hold the scene by a weak reference (used by the per-Scene cache of
        :func:`render_reference`, so that the cache does not keep scenes
        alive).

    Attributes
    ----------
    plotter
        The ``pv.Plotter``; kept for the whole life of the renderer.
    stats
        ``renders``: frames VTK drew; ``rebuilds``: times the mesh was
        (re)built from the scene; ``cache_hits``: calls answered with the
        previous image; ``ms``: milliseconds of the last call.
    """

    def __init__(self, scene, *, weak: bool = False):
        self._scene = weakref.ref(scene) if weak else (lambda: scene)
        w, h = scene.config.render.size
        self.plotter = pv.Plotter(off_screen=True, lighting="none", window_size=(w, h))
        self.plotter.disable_anti_aliasing()  # MSAA must go before the first render
        self.plotter.render_window.SetMultiSamples(0)
        self._renderer = self.plotter.renderer
        self._renderer.GradientBackgroundOff()
        self._grab = vtkWindowToImageFilter()
        self._grab.SetInput(self.plotter.render_window)
        self._grab.SetInputBufferTypeToRGB()
        self._grab.ReadFrontBufferOn()  # as pyvista's screenshot(): the displayed frame
        self._grab.ShouldRerenderOff()  # we render explicitly; the grab only reads
        # per scene object: its mesh, the actor lit by VTK (phong, flat, vtk-gouraud)
        # and the unlit one showing our vertex colours (true-gouraud)
        self._objects: list[_ObjectActors] = []
        self._lights: list[pv.Light] = []
        self._textures: dict[tuple, pv.Texture] = {}  # by (texture, filter, folder)
        self._image_key: tuple | None = None
        self._image: np.ndarray | None = None
        self.stats: dict[str, Any] = {"renders": 0, "rebuilds": 0, "cache_hits": 0, "ms": 0.0}
        # close the GL context when this renderer goes away (the plotter, not self, is held)
        self._finalizer = weakref.finalize(self, self.plotter.close)
        self._finalizer.atexit = False  # pyvista closes its plotters at exit itself

    # ------------------------------------------------------------------ API
    @property
    def scene(self):
        s = self._scene()
        if s is None:
            raise RuntimeError("the scene of this ReferenceRenderer no longer exists")
        return s

    @property
    def last_image(self) -> np.ndarray | None:
        """The image the last :meth:`render` returned (at the size it drew); None before it."""
        return self._image

    def render(
        self, model: str | RefModel | None = None, size: tuple[int, int] | None = None
    ) -> np.ndarray:
        """The reference image, (H, W, 3) uint8, row 0 at the top (read-only).

        ``model``: None follows ``scene.render.shading`` (gouraud ->
        ``true-gouraud``), or one of ``phong``, ``flat``, ``vtk-gouraud``,
        ``true-gouraud`` (see :mod:`viewer.reference.mapping`). ``size``
        (W, H) draws the same view at another resolution instead of
        ``render.size``: the app's preview during a drag draws at half the
        size or less, which costs VTK a half to a third of a full frame
        (the render window is resized, a cheap reallocation, and read back
        smaller). The image of the previous call is returned as is when
        neither the scene, the model nor the size changed.
        """
        t0 = time.perf_counter()
        scene = self.scene
        cfg = scene.config
        m = resolve_model(cfg, model)
        size = tuple(cfg.render.size) if size is None else (int(size[0]), int(size[1]))
        if size[0] < 1 or size[1] < 1:
            raise ValueError(f"reference size must be positive, got {size}")
        # what the picture depends on: not the title, the description or the app's
        # [view] settings, so toggling an overlay never makes VTK draw again
        key = (
            cfg.effective_objects, cfg.camera, cfg.lights, cfg.render, str(scene.base_dir), m,
            size,
        )  # fmt: skip
        if self._image is not None and key == self._image_key:
            self.stats["cache_hits"] += 1
            self.stats["ms"] = 1e3 * (time.perf_counter() - t0)
            return self._image
        self._sync_geometry(scene, m is RefModel.PHONG)
        self._sync_lights(cfg)
        self._sync_camera(cfg)
        if any(o.visible and o.material.textured for o in cfg.effective_objects):
            image = self._draw_textured(scene, cfg, m, size)
        else:
            self._sync_model(cfg, m)
            self._sync_window(cfg, size)
            image = self._draw()
        self._image, self._image_key = image, key
        self.stats["ms"] = 1e3 * (time.perf_counter() - t0)
        return image

    def close(self) -> None:
        """Release the Plotter (and its GL context) now."""
        self._finalizer()

    # --------------------------------------------------------------- stages
    def _sync_geometry(self, scene, per_pixel: bool) -> None:
        objects = scene.config.effective_objects
        while len(self._objects) > len(objects):  # objects removed: their actors go
            gone = self._objects.pop()
            for actor in (gone.lit, gone.unlit):
                self.plotter.remove_actor(actor, render=False)
        for i in range(len(objects)):
            key = _geometry_key(scene, i, per_pixel)
            if i < len(self._objects) and key == self._objects[i].geometry_key:
                continue
            positions, triangles, normals = _object_world_mesh(scene, i, per_pixel)
            if objects[i].material.textured:  # one point per corner, with its tcoords
                uv = _corner_uv(scene, i, per_pixel)
                mesh = split_corners(positions, triangles, uv, normals)
            else:
                mesh = pv.PolyData.from_regular_faces(
                    np.asarray(positions, dtype=np.float64), np.asarray(triangles, dtype=np.int64)
                )
                mesh.point_data["Normals"] = np.asarray(normals, dtype=np.float64)
                mesh.point_data.active_normals_name = "Normals"
            mesh.point_data[COLORS] = np.zeros((mesh.n_points, 3), dtype=np.uint8)
            if i == len(self._objects):
                self._objects.append(_ObjectActors(mesh, *self._make_actors(mesh)))
            else:
                o = self._objects[i]
                o.mesh = mesh
                o.tcoords = mesh.GetPointData().GetTCoords()
                o.lit.mapper.SetInputData(mesh)
                o.unlit.mapper.SetInputData(mesh)
            self._objects[i].geometry_key = key
            self._objects[i].colors_key = None  # new vertices: the colours are recomputed
            self.stats["rebuilds"] += 1

    def _make_actors(self, mesh: pv.PolyData) -> tuple[pv.Actor, pv.Actor]:
        lit_mapper = vtkPolyDataMapper()  # polydata straight in: no surface filter
        lit_mapper.SetInputData(mesh)
        lit_mapper.SetScalarVisibility(False)  # the material colour, never a data array
        lit = pv.Actor(mapper=lit_mapper)

        unlit_mapper = vtkPolyDataMapper()
        unlit_mapper.SetInputData(mesh)
        unlit_mapper.SetScalarVisibility(True)
        unlit_mapper.SetScalarModeToUsePointFieldData()
        unlit_mapper.SelectColorArray(COLORS)
        unlit_mapper.SetColorModeToDirectScalars()  # bytes are colours, no lookup table
        unlit = pv.Actor(mapper=unlit_mapper)
        prop = unlit.prop
        prop.SetLighting(False)
        # unlit, VTK writes ambient*colour + diffuse*colour: make that the colour itself
        prop.SetAmbient(0.0)
        prop.SetDiffuse(1.0)
        prop.SetSpecular(0.0)
        prop.SetInterpolationToGouraud()
        for actor in (lit, unlit):
            self.plotter.add_actor(actor, reset_camera=False, render=False)
        return lit, unlit

    def _sync_model(self, cfg: SceneConfig, m: RefModel, textured_pass: int = 0) -> None:
        for obj, actors in zip(cfg.effective_objects, self._objects, strict=True):
            mat, texture = obj.material, None
            if textured_pass:
                mat, texture = _pass_material(obj.material, textured_pass)
            self._sync_object(cfg, m, obj, actors, mat)
            self._sync_texture(actors, texture, obj.material)

    def _sync_texture(self, actors: _ObjectActors, on: bool | None, mat) -> None:
        """The object's texture on its two actors (pass 1 of a textured scene), or none."""
        tex = None
        if on:
            key = (mat.texture, mat.texture_filter, str(self.scene.base_dir))
            tex = self._textures.get(key)
            if tex is None:
                from ..render.texture import load_texture

                image = load_texture(mat.texture, self.scene.base_dir).image
                tex = self._textures[key] = vtk_texture(image, mat.texture_filter.value)
        for actor in (actors.lit, actors.unlit):
            actor.SetTexture(tex)
        data = actors.mesh.GetPointData()
        want = actors.tcoords if tex is not None else None
        if data.GetTCoords() is not want:
            data.SetTCoords(want)
            actors.mesh.Modified()

    def _draw_textured(self, scene, cfg: SceneConfig, m: RefModel, size) -> np.ndarray:
        """Our textured model in two VTK passes, summed (``docs/VTK_TEXTURES.md``).

        VTK multiplies its whole lit colour by the texel; ours replaces C in
        the ambient and diffuse terms only. Pass 1 draws T (ka + kd sum df)
        (the textured objects white, without specular; the others as they
        are), pass 2 the specular term alone on a black background (the
        textured objects untextured with ka = kd = 0, the others black, still
        hiding what they hide); the image is the clamped sum.
        """
        self._sync_window(cfg, size)
        self._sync_model(cfg, m, textured_pass=1)
        first = self._draw().astype(np.int16)
        bg = cfg.render.background
        self._renderer.SetBackground(0.0, 0.0, 0.0)
        self._sync_model(cfg, m, textured_pass=2)
        second = self._draw()
        self._renderer.SetBackground(*map(float, bg))
        image = np.minimum(first + second, 255).astype(np.uint8)
        image.flags.writeable = False
        return image

    def _sync_object(self, cfg: SceneConfig, m: RefModel, obj, actors: _ObjectActors,
                     mat=None) -> None:  # fmt: skip
        """One object's actors: which is shown, and its material (or our vertex colours)."""
        setup = MAPPING[m]
        actors.lit.SetVisibility(obj.visible and setup.lit)
        actors.unlit.SetVisibility(obj.visible and not setup.lit)
        for actor in (actors.lit, actors.unlit):
            # GL's rule, as ours: counter-clockwise on screen is the front
            actor.prop.SetBackfaceCulling(cfg.render.cull_backfaces)
        mat = obj.material if mat is None else mat
        if setup.vertex_colors:
            ckey = (
                actors.geometry_key,
                cfg.camera,
                cfg.lights,
                mat,
                cfg.render.illumination,
            )
            if ckey != actors.colors_key:
                mesh = actors.mesh
                colors = gouraud_vertex_colors(
                    mesh.points, mesh.point_data["Normals"], cfg, material=mat
                )
                mesh.point_data[COLORS][:] = colors
                mesh.point_data.GetArray(COLORS).Modified()
                mesh.Modified()
                actors.colors_key = ckey
            return
        prop = actors.lit.prop
        {
            "flat": prop.SetInterpolationToFlat,
            "gouraud": prop.SetInterpolationToGouraud,
            "phong": prop.SetInterpolationToPhong,
        }[setup.interpolation]()
        prop.SetAmbient(mat.ambient)
        prop.SetDiffuse(mat.diffuse)
        prop.SetSpecular(mat.specular)
        prop.SetSpecularPower(mat.shininess)  # VTK clamps to [0, 128]
        prop.SetColor(*map(float, mat.color))  # also sets ambient and specular colours
        prop.SetSpecularColor(*map(float, mat.specular_color))  # so: after SetColor

    def _sync_lights(self, cfg: SceneConfig) -> None:
        lights = cfg.lights
        if len(self._lights) != len(lights):
            self.plotter.remove_all_lights()
            self._lights = [pv.Light(light_type="scene light") for _ in lights]
            for light in self._lights:
                self.plotter.add_light(light)
        for vl, lc in zip(self._lights, lights, strict=True):
            pos, foc = _light_world(lc, cfg)
            vl.SetLightTypeToSceneLight()
            vl.SetPosition(*pos)
            vl.SetFocalPoint(*foc)
            vl.SetColor(*map(float, lc.color))  # VTK uses diffuse colour x intensity
            vl.SetIntensity(lc.intensity)
            vl.SetPositional(lc.kind is LightKind.POINT)
            vl.SetConeAngle(180.0)  # >= 90: no spot
            vl.SetAttenuationValues(1.0, 0.0, 0.0)

    def _sync_camera(self, cfg: SceneConfig) -> None:
        c = cfg.camera
        cam = self.plotter.camera
        cam.position = c.position  # (pyvista resets the clipping range here)
        cam.focal_point = c.focal_point
        cam.up = c.view_up
        cam.view_angle = c.view_angle
        cam.parallel_projection = c.projection is Projection.PARALLEL
        cam.parallel_scale = c.parallel_scale
        cam.clipping_range = c.clipping_range  # last: the setters above reset it

    def _sync_window(self, cfg: SceneConfig, size: tuple[int, int]) -> None:
        # the camera's view angle is vertical, so any size shows the same view; a size
        # of another aspect ratio than render.size would show more or less at the sides
        w, h = size
        rw = self.plotter.render_window
        if tuple(rw.GetSize()) != (w, h):
            rw.SetSize(w, h)
        self._renderer.SetBackground(*map(float, cfg.render.background))

    def _draw(self) -> np.ndarray:
        rw = self.plotter.render_window
        rw.Render()
        self.stats["renders"] += 1
        self._grab.Modified()
        self._grab.Update()
        out = self._grab.GetOutput()
        w, h, _ = out.GetDimensions()
        rgb = vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, 3)
        image = np.ascontiguousarray(rgb[::-1])  # VTK's rows start at the bottom
        image.flags.writeable = False
        return image


def _pass_material(mat: MaterialConfig, which: int) -> tuple[MaterialConfig, bool]:
    """An object's material in pass ``which`` (1 or 2) of a textured draw, and its texture.

    Pass 1: a textured object white without specular, textured (VTK's T x lit colour
    is then our T (ka + kd sum df)); an untextured one as it is. Pass 2: the specular
    term alone (ka = kd = 0, untextured); an untextured object black.
    """
    if which == 1:
        if mat.textured:
            return replace(mat, color=(1.0, 1.0, 1.0), specular=0.0), True
        return mat, False
    if mat.textured:
        return replace(mat, ambient=0.0, diffuse=0.0), False
    return replace(mat, ambient=0.0, diffuse=0.0, specular=0.0), False


_RENDERERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def reference_renderer(scene) -> ReferenceRenderer:
    """The one :class:`ReferenceRenderer` of ``scene`` (made on first use, dropped with it)."""
    r = _RENDERERS.get(scene)
    if r is None:
        r = ReferenceRenderer(scene, weak=True)
        _RENDERERS[scene] = r
    return r


def render_reference(scene, model: str | RefModel | None = None) -> np.ndarray:
    """The pyvista reference image of ``scene``: (H, W, 3) uint8, row 0 at the top.

    W, H = ``scene.render.size``. ``model`` picks the VTK rendering
    (:class:`~viewer.reference.mapping.RefModel`); None follows the scene's
    shading, with gouraud drawn as ``true-gouraud``. Repeated calls on one
    Scene reuse one Plotter and return the previous image (read-only) when
    nothing changed.
    """
    return reference_renderer(scene).render(model)
