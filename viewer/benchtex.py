"""The benchmark's textured scenes: our textured Phong beside VTK's textured frame.

Part of ``python -m viewer.bench`` (issue 19's speed targets). Two scenes
at 512 x 512:

* **sphere**: the earth map, mipmapped, on a sphere of ~20k triangles
  (resolution 142, as the untextured headline), the bench's two lights;
* **floor**: a checker repeated 8 times, mipmapped, on the receding floor
  (resolution 16), a sphere above it untextured.

For each, frame for frame as :func:`viewer.bench.paired` does (ours drawn
first, then VTK, each move): the **full frame** (a camera move), the
**relight** (a light move: our shade stage alone) and, on the sphere, the
**bump-mapped relight** (the same sphere with ``bump = "bumps"``, its
normals perturbed per pixel). VTK draws the same textured geometry in one
pass, a ``pv.Texture`` with our filter's settings on a lit actor (its
points split by corner, ``reference/texture.py``), render plus read-back:
a plain VTK textured frame, which is what a user of VTK would pay (the
reference panel draws two passes to get our model's specular right,
``docs/VTK_TEXTURES.md``, so it costs about twice that; both are printed).
"""

from __future__ import annotations

import time

import numpy as np

from .render.pipeline import Renderer
from .scene import Scene

SIZE = (512, 512)
LIGHTS = [
    {"kind": "directional", "position": [1.0, 1.0, 1.0]},
    {"kind": "point", "position": [-2.0, 2.0, 3.0], "color": [0.4, 0.4, 0.5]},
]


def sphere_scene(bump: bool = False, size=SIZE) -> Scene:
    """The ~20k-triangle textured sphere (with the bump field when ``bump``)."""
    material = {"texture": "earth", "texture_filter": "mipmap", "specular": 0.5, "shininess": 32.0}
    if bump:
        material.update(bump="bumps", bump_height=0.02)
    return Scene(
        {
            "mesh": {"source": "sphere", "resolution": 142},
            "camera": {"position": [0.0, 1.5, 4.5], "view_angle": 30.0},
            "lights": LIGHTS,
            "material": material,
            "render": {"size": list(size)},
        }
    )


def floor_scene(size=SIZE) -> Scene:
    """The receding checkerboard floor, a sphere above it."""
    return Scene(
        {
            "objects": [
                {"mesh": {"source": "floor"}, "transform": {"translate": [0.0, -1.0, 0.0]},
                 "material": {"texture": "checker", "texture_filter": "mipmap",
                              "texture_scale": [8.0, 8.0], "specular": 0.3}},
                {"mesh": {"source": "sphere", "resolution": 32}},
            ],
            "camera": {"position": [0.0, 1.5, 6.0], "view_angle": 40.0},
            "lights": LIGHTS,
            "render": {"size": list(size)},
        }
    )  # fmt: skip


class VtkTextured:
    """VTK's plain textured frame of a scene: one lit, textured actor per object, one pass."""

    def __init__(self, scene: Scene):
        import pyvista as pv
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        from .reference.plotter import _light_world
        from .reference.texture import split_corners, vtk_texture
        from .render import geometry as geo
        from .render.texture import load_texture
        from .scene.uv import corner_uv

        cfg = scene.config
        w, h = cfg.render.size
        self.scene = scene
        pl = self.plotter = pv.Plotter(off_screen=True, lighting="none", window_size=(w, h))
        pl.disable_anti_aliasing()
        pl.render_window.SetMultiSamples(0)
        for obj in cfg.effective_objects:
            mesh = geo.object_mesh(obj, scene.base_dir)
            nm = geo.normals(mesh, obj.mesh)
            p, n = geo.to_world(nm, obj.transform)
            m = obj.material
            uv = corner_uv(mesh, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value)
            uv = np.zeros((len(nm.triangles), 3, 2)) if uv is None else uv
            poly = split_corners(p, nm.triangles, np.asarray(uv) * m.texture_scale, n)
            texture = None
            if m.textured:
                image = load_texture(m.texture, scene.base_dir).image
                texture = vtk_texture(image, m.texture_filter.value)
            actor = pl.add_mesh(poly, texture=texture, smooth_shading=True, ambient=m.ambient,
                                diffuse=m.diffuse, specular=m.specular,
                                specular_power=m.shininess, color=m.color)  # fmt: skip
            actor.prop.SetInterpolationToPhong()
        self.lights = []
        for lc in cfg.lights:
            pos, foc = _light_world(lc, cfg)
            light = pv.Light(position=tuple(pos), focal_point=tuple(foc), light_type="scene light")
            light.positional = lc.kind.value == "point"
            light.cone_angle = 180.0
            light.SetColor(*map(float, lc.color))
            pl.add_light(light)
            self.lights.append(light)
        self.grab = vtkWindowToImageFilter()
        self.grab.SetInput(pl.render_window)
        self.grab.SetInputBufferTypeToRGB()
        self.grab.ReadFrontBufferOn()
        self.grab.ShouldRerenderOff()
        self.sync()

    def sync(self) -> None:
        """The scene's camera and its first light's position, as they are now."""
        from .reference.plotter import _light_world

        c = self.scene.config.camera
        cam = self.plotter.camera
        cam.position, cam.focal_point, cam.up = c.position, c.focal_point, c.view_up
        cam.view_angle = c.view_angle
        cam.clipping_range = c.clipping_range
        pos, foc = _light_world(self.scene.config.lights[0], self.scene.config)
        self.lights[0].SetPosition(*pos)
        self.lights[0].SetFocalPoint(*foc)

    def draw(self) -> np.ndarray:
        """Render and read back, as the reference does."""
        from vtkmodules.util.numpy_support import vtk_to_numpy

        self.sync()
        self.plotter.render_window.Render()
        self.grab.Modified()
        self.grab.Update()
        out = self.grab.GetOutput()
        return vtk_to_numpy(out.GetPointData().GetScalars())

    def close(self) -> None:
        self.plotter.close()


def _moves(scene: Scene, kind: str):
    if kind == "full":
        values = ([0.0, 1.5, scene.config.camera.position[2]],
                  [0.05, 1.5, scene.config.camera.position[2]])  # fmt: skip
        key = "camera"
    else:
        values = ([1.0, 1.0, 1.0], [1.0, 1.05, 1.0])
        key = "lights"
    state = {"k": 0}

    def move() -> None:
        state["k"] ^= 1
        table = {"position": values[state["k"]]}
        scene.update({key: table if key == "camera" else [table]})

    return move


def pair_ratios(ours, theirs, ours_key: str, theirs_key: str) -> dict:
    """Frames drawn in pairs (ms): each side's median, and the median of the per-pair
    ratios ours / theirs with its quartiles. The benchmark's paired runs all report this."""
    ours, theirs = np.asarray(ours, float), np.asarray(theirs, float)
    ratio = ours / theirs
    return {
        ours_key: float(np.median(ours)),
        theirs_key: float(np.median(theirs)),
        "ratio": float(np.median(ratio)),
        "ratio_q1": float(np.percentile(ratio, 25)),
        "ratio_q3": float(np.percentile(ratio, 75)),
    }


def paired_textured(scene: Scene, kinds=("full", "relight"), repeats: int = 41) -> dict:
    """Our textured frame against VTK's, move by move: per kind the medians and the ratio."""
    from .reference import reference_renderer

    sw = Renderer(scene)
    vtk = VtkTextured(scene)
    ref = reference_renderer(scene)
    sw.render()
    vtk.draw()
    ref.render("phong")
    out: dict = {"triangles": 0, "pairs": repeats}
    for kind in kinds:
        move = _moves(scene, kind)
        t_sw, t_vtk, t_ref = np.empty(repeats), np.empty(repeats), np.empty(repeats)
        for i in range(repeats):
            move()
            t0 = time.perf_counter()
            sw.render()
            t1 = time.perf_counter()
            vtk.draw()
            t2 = time.perf_counter()
            ref.render("phong")
            t3 = time.perf_counter()
            t_sw[i], t_vtk[i], t_ref[i] = (t1 - t0) * 1e3, (t2 - t1) * 1e3, (t3 - t2) * 1e3
        if kind != "full":
            assert sw.stats["stages_run"] == ["shade"]  # a relight runs the shade stage only
        out[kind] = pair_ratios(t_sw, t_vtk, "software_ms", "vtk_ms")
        out[kind]["reference_two_pass_ms"] = float(np.median(t_ref))
    out["triangles"] = sw.stats["triangles"]
    vtk.close()
    ref.close()
    return out


def textured(repeats: int = 41, size=SIZE) -> dict:
    """The three textured measurements of the module docstring."""
    return {
        "sphere": paired_textured(sphere_scene(size=size), repeats=repeats),
        "floor": paired_textured(floor_scene(size), repeats=repeats),
        "sphere bump-mapped": paired_textured(sphere_scene(True, size), ("relight",), repeats),
    }


def lines(report: dict) -> list[str]:
    """The textured figures, one line per scene and kind."""
    out = []
    for name, r in report.items():
        for kind in ("full", "relight"):
            if kind not in r:
                continue
            k = r[kind]
            out.append(
                f"textured {name} ({r['triangles']} tris) {kind}: {k['software_ms']:.2f} ms vs "
                f"VTK {k['vtk_ms']:.2f} ms = {k['ratio']:.3f}x ({k['ratio_q1']:.3f}-"
                f"{k['ratio_q3']:.3f}); the reference's two passes {k['reference_two_pass_ms']:.2f}"
                " ms"
            )
    return out


def worst(report: dict, kind: str, bumped: bool) -> float | None:
    """The worse ratio over the scenes for a target (None when not measured)."""
    values = [
        r[kind]["ratio"]
        for name, r in report.items()
        if kind in r and (name.endswith("bump-mapped") == bumped)
    ]
    return max(values) if values else None
