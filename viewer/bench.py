"""``python -m viewer.bench``: run time against error, beside VTK, in one run.

The lecture's law: the cost of computation grows with appearance. For each
shading model (flat, Gouraud, Phong, Phong shading with Blinn-Phong
illumination, and the two between Gouraud and Phong, hybrid and fast Phong),
tessellation (sphere and torus, ~24 to ~200k triangles) and viewport, the
benchmark measures

* the **full frame**: the camera moved, so transform, raster and shade run;
* the **relight**: a light moved, so only the shade stage runs;
* the **error** against the ideal surface (``render_analytic``): RMSE and
  max in 8-bit levels over interior pixels, and the coverage error;

(hybrid and fast Phong also against exact Phong, beside it: :mod:`viewer.benchmodels`)
and the same scenes drawn by VTK (pyvista off screen, anti-aliasing off,
render + read-back), whose Phong error is measured the same way. Times are
medians over repeated runs with their spread (min and max); the renderers
of one configuration are timed round-robin (``measure_group``), so they see
the same seconds of a shared machine whose speed drifts. The headline
ratios (Phong, ~20k triangles) are measured *paired*: each camera or light
move drawn by both renderers back to back, the median of 41 per-frame
ratios with its quartiles, so that both see the same machine.

The extras (``--no-extras`` skips them) add a ~1M-triangle frame, the
second launch (numba's cache warm) and the **first start**: the command
line's screenshot and the app, each on an empty numba cache (a fresh
``NUMBA_CACHE_DIR`` per run), timed from process start to the first line
of output (the app: its progress indicator painted) and to the image
written (the app: its first frame painted), then started once more on the
cache that run filled (:func:`first_start`), and how much faster the fast
path is than the textbook renderer (:func:`textbook_speedup`).

Output: a table on stdout, and in the ``--out`` folder (``bench-out/`` by
default) ``bench.json`` (with the machine described) and a log-log plot of
time against error (``cost_of_appearance.png``, or ``--plot PATH``), plus
the cheapest configuration of each model that reaches an RMSE of 1 level,
and the issue's targets, each with what this run measured and whether it
is met (``targets``). ``--quick`` runs a small subset of the sweep, and one
first start instead of three.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import benchmodels, benchtex
from .analysis.metrics import compare
from .render.analytic import render_analytic
from .render.geometry import world_mesh
from .render.memory import keep_freed_buffers
from .render.pipeline import Renderer
from .scene import Scene
from .threads import release_cores_after_frames

MODELS = {
    "flat": {"shading": "flat", "illumination": "phong"},
    "gouraud": {"shading": "gouraud", "illumination": "phong"},
    "phong": {"shading": "phong", "illumination": "phong"},
    "phong+blinn": {"shading": "phong", "illumination": "blinn-phong"},
}
# issue 20's models between Gouraud and Phong: timed in the same round robin, reported
# beside Phong in their own section (benchmodels)
FAST_MODELS = {
    "hybrid": {"shading": "hybrid", "illumination": "phong"},
    "fast-phong": {"shading": "fast-phong", "illumination": "phong"},
}
# resolution -> about res^2 triangles for both the UV sphere and the torus
FULL_RESOLUTIONS = (4, 6, 10, 16, 24, 40, 64, 100, 142, 200, 320)
QUICK_RESOLUTIONS = (10, 40, 142)
FULL_VIEWPORTS = ((512, 512), (1280, 720))
QUICK_VIEWPORTS = ((512, 512),)


@dataclass
class Point:
    """One measured configuration."""

    renderer: str  # "software" or "vtk"
    model: str
    source: str
    resolution: int
    triangles: int
    width: int
    height: int
    full_ms: float  # median
    full_ms_min: float
    full_ms_max: float
    relight_ms: float
    relight_ms_min: float
    relight_ms_max: float
    rmse: float  # interior, 8-bit levels, against the ideal surface
    max_error: float
    coverage_error: float  # fraction of the union of both masks
    # software only: against exact (per-pixel) Phong on the same G-buffer, covered pixels
    phong_rmse: float | None = None
    phong_max: float | None = None
    px_per_triangle: float | None = None  # covered pixels per visible triangle
    interpolated: float | None = None  # hybrid: the share of covered pixels interpolated


def bench_scene(source: str, resolution: int, size: tuple[int, int], model: str) -> Scene:
    """The benchmark's scene: a smooth object, a point and a directional light, a highlight."""
    return Scene(
        {
            "mesh": {"source": source, "resolution": resolution},
            "camera": {"position": [0.0, 1.5, 4.5], "view_angle": 30.0},
            "lights": [
                {"kind": "directional", "position": [1.0, 1.0, 1.0]},
                {"kind": "point", "position": [-2.0, 2.0, 3.0], "color": [0.4, 0.4, 0.5]},
            ],
            "material": {"specular": 0.5, "shininess": 32.0},
            "render": {"size": list(size), **{**MODELS, **FAST_MODELS}[model]},
        }
    )


def _timed(fn, repeats: int) -> np.ndarray:
    out = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn()
        out[i] = (time.perf_counter() - t0) * 1e3
    return out


def _camera_moves(scene: Scene):
    """Alternate between two nearby cameras, so every call is a real camera change."""
    positions = ([0.0, 1.5, 4.5], [0.05, 1.5, 4.5])
    state = {"k": 0}

    def move() -> None:
        state["k"] ^= 1
        scene.update({"camera": {"position": positions[state["k"]]}})

    return move


def _light_moves(scene: Scene):
    positions = ([1.0, 1.0, 1.0], [1.0, 1.05, 1.0])
    state = {"k": 0}

    def move() -> None:
        state["k"] ^= 1
        scene.update({"lights": [{"position": positions[state["k"]]}]})

    return move


def _error(
    image: np.ndarray, ideal: np.ndarray, mask: np.ndarray, bg
) -> tuple[float, float, float]:
    c = compare(image, ideal, mask_b=mask, background=bg)
    return c.inside.rmse, c.inside.max, c.coverage_fraction_of_object


@dataclass
class _Contender:
    """One renderer of one configuration, set up to be timed."""

    model: str  # a key of MODELS, or "vtk"
    scene: Scene
    triangles: int
    error: tuple[float, float, float]  # RMSE, max, coverage error against the ideal
    extra: tuple = (None, None, None, None)  # Point's phong_rmse ... interpolated
    software: Renderer | None = None
    reference: object = None  # the VTK reference renderer

    def draw(self) -> None:
        if self.software is not None:
            self.software.render()
        else:
            self.reference.render("phong")


def _contender(source: str, resolution: int, size, model: str) -> _Contender:
    """Build the renderer (``model`` "vtk" for the reference) and measure its error."""
    scene = bench_scene(source, resolution, size, "phong" if model == "vtk" else model)
    ideal, mask = render_analytic(scene)
    bg = scene.config.render.background
    if model == "vtk":
        from .reference import reference_renderer

        ref = reference_renderer(scene)
        error = _error(ref.render("phong").copy(), ideal, mask, bg)
        return _Contender(model, scene, int(world_mesh(scene)[1].shape[0]), error, reference=ref)
    r = Renderer(scene)
    image = r.render().copy()
    error = _error(image, ideal, mask, bg)
    extra = benchmodels.against_phong(r, image)
    return _Contender(model, scene, r.stats["triangles"], error, extra, software=r)


def measure_group(source, resolution, size, models, repeats) -> list[Point]:
    """Every model (and "vtk") of one scene, timed round-robin: one Point each.

    Each repeat moves the camera of every contender and draws it, one after
    the other, then the same for a light move. So the models of one
    configuration are timed in the same seconds, and a drift in the
    machine's speed shows in all of them alike instead of bending one
    model's curve; and no contender is timed with its data still in cache
    from a frame drawn just before, as in the app, where frames are apart.
    """
    cs = [_contender(source, resolution, size, m) for m in models]
    moves = [(_camera_moves(c.scene), _light_moves(c.scene)) for c in cs]
    times = {kind: np.empty((len(cs), repeats)) for kind in ("full", "relight")}
    for kind, which in (("full", 0), ("relight", 1)):
        for i in range(repeats):
            for k, c in enumerate(cs):
                moves[k][which]()
                t0 = time.perf_counter()
                c.draw()
                times[kind][k, i] = (time.perf_counter() - t0) * 1e3
    points = []
    for k, c in enumerate(cs):
        if c.software is not None:  # its last frame was a relight
            assert c.software.stats["stages_run"] == ["shade"]  # no re-rasterizing
        else:
            c.reference.close()
        full, relight = times["full"][k], times["relight"][k]
        kind, model = ("vtk", "phong") if c.software is None else ("software", c.model)
        point = Point(
            kind, model, source, resolution, c.triangles, *size,
            float(np.median(full)), float(full.min()), float(full.max()),
            float(np.median(relight)), float(relight.min()), float(relight.max()),
            *c.error, *c.extra,
        )  # fmt: skip
        points.append(point)
    return points


def paired(source: str, resolution: int, size: tuple[int, int], repeats: int = 41) -> dict:
    """Phong software against VTK, frame for frame, on one scene.

    The sweep takes each renderer's median on its own, and on a shared
    machine the speed drifts by tens of percent from one second to the
    next. Here each camera move (then each light move) is drawn by both
    renderers back to back, so both see the same conditions; the ratio is
    the median of the per-pair ratios, with its spread. Ours is drawn
    first, so each of our frames follows a VTK frame several times longer
    (our second thread asleep, our data out of cache) and each VTK frame
    follows a short one of ours: the harder order for us.
    """
    from .reference import reference_renderer

    scene = bench_scene(source, resolution, size, "phong")
    sw = Renderer(scene)
    ref = reference_renderer(scene)
    sw.render()
    ref.render("phong")
    cam, light = _camera_moves(scene), _light_moves(scene)
    out = {"triangles": 0, "pairs": repeats}
    for name, move in (("full", cam), ("relight", light)):
        t_sw, t_vtk = np.empty(repeats), np.empty(repeats)
        for i in range(repeats):
            move()
            t0 = time.perf_counter()
            sw.render()
            t1 = time.perf_counter()
            ref.render("phong")
            t2 = time.perf_counter()
            t_sw[i], t_vtk[i] = (t1 - t0) * 1e3, (t2 - t1) * 1e3
        out[name] = benchtex.pair_ratios(t_sw, t_vtk, "software_ms", "vtk_ms")
    out["triangles"] = sw.stats["triangles"]
    ref.close()
    return out


def paired_with_phong(source: str, resolution: int, size, model: str, repeats: int = 21) -> dict:
    """``model`` (hybrid or fast Phong) against our Phong, frame for frame, on one scene.

    As :func:`paired` does for VTK: each camera move (then each light move)
    drawn by both renderers back to back, the median of the per-frame ratios
    with its quartiles, so that a drift of the machine's speed cancels.
    """
    scenes = [bench_scene(source, resolution, size, m) for m in (model, "phong")]
    rs = [Renderer(s) for s in scenes]
    for r in rs:
        r.render()
    moves = [(_camera_moves(s), _light_moves(s)) for s in scenes]
    out: dict = {"triangles": rs[0].stats["triangles"], "pairs": repeats}
    for kind, which in (("full", 0), ("relight", 1)):
        t = np.empty((2, repeats))
        for i in range(repeats):
            for k, r in enumerate(rs):
                moves[k][which]()
                t0 = time.perf_counter()
                r.render()
                t[k, i] = (time.perf_counter() - t0) * 1e3
        out[kind] = benchtex.pair_ratios(t[0], t[1], "model_ms", "phong_ms")
    covered = rs[0].stats["covered_pixels"]
    out["px_per_triangle"] = covered / max(rs[0].stats["triangles_visible"], 1)
    if model == "hybrid":
        out["interpolated"] = rs[0].stats["pixels_interpolated"] / max(covered, 1)
    return out


#: the configurations hybrid and fast Phong are paired with Phong on (resolution, size)
PAIRED_MODELS = ((10, (512, 512)), (24, (512, 512)), (64, (512, 512)), (142, (512, 512)),
                 (320, (512, 512)), (142, (1280, 720)))  # fmt: skip


# ------------------------------------------------------------------ extras
def big_mesh_frame(size=(1280, 720), resolution=1000, repeats=5) -> dict:
    """A ~1M-triangle sphere (resolution 1000) at 1280x720: full-frame time and memory."""
    scene = bench_scene("sphere", resolution, size, "phong")
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    r = Renderer(scene)
    t0 = time.perf_counter()
    r.render()
    first = (time.perf_counter() - t0) * 1e3
    cam = _camera_moves(scene)
    full = _timed(lambda: (cam(), r.render()), repeats)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {
        "triangles": r.stats["triangles"],
        "size": list(size),
        "first_frame_ms": first,
        "full_ms": float(np.median(full)),
        "full_ms_min": float(full.min()),
        "peak_rss_mb": rss1 / 1024.0,
        "rss_growth_mb": (rss1 - rss0) / 1024.0,
    }


def second_launch_first_frame() -> dict:
    """Seconds from interpreter start to the first software frame, numba cache warm."""
    code = (
        "import time; t0 = time.perf_counter(); import viewer; "
        "s = viewer.Scene({'render': {'size': [800, 600]}}); viewer.render(s); "
        "print(time.perf_counter() - t0)"
    )
    runs = []
    for _ in range(3):  # the first run may fill the cache
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if out.returncode == 0:
            runs.append((wall, float(out.stdout.strip().splitlines()[-1])))
    # the app: process start to its first painted frame (off screen without a display)
    env = dict(os.environ)
    if not env.get("DISPLAY"):
        env["QT_QPA_PLATFORM"] = "offscreen"
    app_runs = []
    for _ in range(2):
        out = subprocess.run(
            [sys.executable, "-m", "viewer.qt.bench", "--first-frame"],
            capture_output=True, text=True, env=env,
        )  # fmt: skip
        if out.returncode == 0 and out.stdout.strip():
            app_runs.append(float(out.stdout.split()[2]))
    return {
        "wall_s": [w for w, _ in runs],
        "in_process_s": [t for _, t in runs],
        "warm_wall_s": min(w for w, _ in runs[1:]) if len(runs) > 1 else None,
        "app_first_frame_s": app_runs,
    }


def _timed_lines(cmd: list[str], env: dict, timeout: float = 600.0) -> tuple[float, list]:
    """Run ``cmd``; its seconds from start to exit, and each stdout/stderr line with the
    seconds after the start at which it arrived."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True
    )
    lines = []
    for line in proc.stdout:
        lines.append((time.perf_counter() - t0, line.rstrip("\n")))
    proc.wait(timeout=timeout)
    return time.perf_counter() - t0, lines


def _app_launch(env: dict) -> dict:
    """The app's ``--bench-launch`` figures: seconds after its start to the progress
    indicator painted (None when none was shown) and to the first frame painted."""
    _, lines = _timed_lines([sys.executable, "-m", "viewer", "--bench-launch"], env)
    out = {"indicator_s": None, "first_frame_s": None}
    for _, line in lines:
        words = line.split()
        if line.startswith("progress indicator painted"):
            out["indicator_s"] = float(words[3])
        elif line.startswith("first frame painted"):
            out["first_frame_s"] = float(words[3])
    return out


def first_start(runs: int = 3) -> dict:
    """The first start on an empty numba cache, and the second start on the cache it filled.

    Each run gets a fresh cache folder (``NUMBA_CACHE_DIR``, removed after)
    and a fresh settings folder (the app opens the default scene). Headless:
    ``python -m viewer --screenshot``, seconds from process start to its
    first line of output and to its exit (the image written). The app:
    ``python -m viewer --bench-launch``, which reports the seconds from its
    own start to the progress indicator painted and to the first frame
    painted. Medians over ``runs`` and every run's figures.
    """
    import shutil
    import statistics
    import tempfile

    base = dict(os.environ)
    base.pop("NUMBA_CACHE_DIR", None)
    if not base.get("DISPLAY"):
        base["QT_QPA_PLATFORM"] = "offscreen"
    rows = []
    for _ in range(runs):
        tmp = tempfile.mkdtemp(prefix="viewer-first-start-")
        try:
            row = {}
            for kind in ("headless", "app"):
                env = dict(base, NUMBA_CACHE_DIR=os.path.join(tmp, f"numba-{kind}"))
                env["XDG_CONFIG_HOME"] = os.path.join(tmp, "config")
                for start in ("cold", "warm"):  # warm: the cache the cold run filled
                    if kind == "app":
                        row[f"{kind}_{start}"] = _app_launch(env)
                        continue
                    png = os.path.join(tmp, "first.png")
                    cmd = [sys.executable, "-m", "viewer", "--screenshot", png]
                    wall, lines = _timed_lines(cmd, env)
                    row[f"{kind}_{start}"] = {
                        "first_line_s": lines[0][0] if lines else None,
                        "first_line": lines[0][1] if lines else None,
                        "image_s": wall if os.path.exists(png) else None,
                        "steps": _step_seconds(line for _, line in lines),
                    }
                    if os.path.exists(png):
                        os.remove(png)
            rows.append(row)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def median(kind: str, key: str):
        values = [r[kind][key] for r in rows if r[kind][key] is not None]
        return statistics.median(values) if values else None

    summary = {
        f"{kind}_{key}": median(kind, key)
        for kind, keys in (
            ("headless_cold", ("first_line_s", "image_s")),
            ("headless_warm", ("image_s",)),
            ("app_cold", ("indicator_s", "first_frame_s")),
            ("app_warm", ("first_frame_s",)),
        )
        for key in keys
    }
    labels = {label for r in rows for label in r["headless_cold"]["steps"]}
    steps = {
        label: statistics.median(
            r["headless_cold"]["steps"][label] for r in rows if label in r["headless_cold"]["steps"]
        )
        for label in sorted(labels)
    }
    return {"runs": runs, **summary, "steps": steps, "each": rows}


def _step_seconds(lines) -> dict[str, float]:
    """The first start's progress lines, "[k/n] what (s s)": seconds per step."""
    out = {}
    for line in lines:
        if "] " in line and line.endswith(" s)"):
            what, seconds = line.split("] ", 1)[1].rsplit(" (", 1)
            out[what] = float(seconds[: -len(" s)")])
    return out


def machine() -> dict:
    import numba
    import pyvista
    import vtk

    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "numba_threads": numba.config.NUMBA_NUM_THREADS,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "pyvista": pyvista.__version__,
        "vtk": vtk.vtkVersion.GetVTKVersion(),
        "platform": platform.platform(),
    }


def textbook_speedup(size=(128, 128), resolution=142, repeats=11) -> dict:
    """How many times faster the fast path draws the ~20k-triangle Phong sphere than the
    textbook renderer (``viewer.render_textbook``, plain numpy and Python), and prints it.

    The fast path's full frame as everywhere here (a camera move: transform, raster,
    shade; the median of ``repeats``, and the best beside it, which a busy machine
    disturbs less) against one textbook frame, which runs every stage. At 128 x 128
    by default, where the textbook takes seconds.
    """
    from .render.textbook import render_textbook

    scene = bench_scene("sphere", resolution, size, "phong")
    r = Renderer(scene)
    r.render()  # the kernels loaded and the normals built: not timed
    move = _camera_moves(scene)
    times = _timed(lambda: (move(), r.render()), repeats)
    fast, best = float(np.median(times)), float(times.min())
    textbook = float(_timed(lambda: render_textbook(scene), 1)[0])
    out = {"size": list(size), "resolution": resolution, "fast_ms": fast, "fast_ms_min": best}
    out.update(textbook_ms=textbook, speedup=textbook / fast, speedup_best=textbook / best)
    print(textbook_line(out))
    return out


def textbook_line(t: dict) -> str:
    """One line for :func:`textbook_speedup`'s figures."""
    return (
        f"textbook: a full frame of the sphere (res {t['resolution']}, phong) at "
        f"{t['size'][0]}x{t['size'][1]} takes the fast path {t['fast_ms']:.2f} ms (best "
        f"{t['fast_ms_min']:.2f}), the textbook {t['textbook_ms'] / 1e3:.2f} s: "
        f"{t['speedup']:.0f}x faster ({t['speedup_best']:.0f}x)"
    )


# ------------------------------------------------------------------ report
def _progress(done: int, total: int, label: str) -> None:
    if not sys.stderr.isatty() and done not in (0, total) and done % 5:
        return
    width = 30
    filled = int(width * done / max(total, 1))
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label:<40}")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def table(points: list[Point]) -> str:
    head = (
        f"{'renderer':<9}{'model':<12}{'source':<7}{'tris':>8}{'size':>10}"
        f"{'full ms':>9}{'(min-max)':>14}{'relight':>9}{'RMSE':>7}{'max':>5}{'cov%':>7}"
    )
    rows = [head, "-" * len(head)]
    for p in points:
        rows.append(
            f"{p.renderer:<9}{p.model:<12}{p.source:<7}{p.triangles:>8}"
            f"{f'{p.width}x{p.height}':>10}{p.full_ms:>9.2f}"
            f"{f'({p.full_ms_min:.1f}-{p.full_ms_max:.1f})':>14}{p.relight_ms:>9.2f}"
            f"{p.rmse:>7.2f}{p.max_error:>5.0f}{100 * p.coverage_error:>7.3f}"
        )
    return "\n".join(rows)


def ratios(points: list[Point]) -> dict:
    """Software / VTK time ratios for Phong at ~20k triangles, per viewport."""
    out = {}
    for sw in points:
        if sw.renderer != "software" or sw.model != "phong" or sw.resolution != 142:
            continue
        for vt in points:
            if (vt.renderer, vt.source, vt.resolution, vt.width, vt.height) == (
                "vtk",
                sw.source,
                sw.resolution,
                sw.width,
                sw.height,
            ):
                key = f"{sw.source} {sw.triangles} tris {sw.width}x{sw.height}"
                out[key] = {
                    "full_ratio": sw.full_ms / vt.full_ms,
                    "relight_ratio": sw.relight_ms / vt.full_ms,
                    "software_full_ms": sw.full_ms,
                    "software_relight_ms": sw.relight_ms,
                    "vtk_full_ms": vt.full_ms,
                }
    return out


def cheapest(points: list[Point], level: float = 1.0) -> dict:
    """Per model (and VTK), the fastest configuration whose RMSE is <= ``level``."""
    best: dict[str, dict] = {}
    for p in points:
        key = p.model if p.renderer == "software" else "vtk"
        if p.rmse <= level and (key not in best or p.full_ms < best[key]["full_ms"]):
            best[key] = asdict(p)
    return best


STYLES = {"flat": "o-", "gouraud": "s-", "phong": "^-", "phong+blinn": "v--", "hybrid": "D-",
          "fast-phong": "P-", "vtk": "kx:"}  # fmt: skip


def plot(points: list[Point], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, source in zip(axes, ("sphere", "torus"), strict=True):
        size = max((p.width, p.height) for p in points)
        plotted = False
        for key, style in STYLES.items():
            sel = [
                p for p in points
                if p.source == source and (p.width, p.height) == size
                and (p.model if p.renderer == "software" else "vtk") == key
            ]  # fmt: skip
            sel.sort(key=lambda p: p.triangles)
            if sel:
                ax.loglog(
                    [p.full_ms for p in sel],
                    [max(p.rmse, 1e-2) for p in sel],
                    style,
                    label=f"{key} (VTK phong)" if key == "vtk" else key,
                )
                plotted = True
        ax.axhline(1.0, color="grey", lw=0.8)
        ax.set_title(f"{source}, {size[0]}x{size[1]}: cost of appearance")
        ax.set_xlabel("full frame (ms, median)")
        # plain numbers at 1, 2, 5, 10, ... ms: the default labels every minor tick,
        # and on a short decade those labels run into each other
        if plotted:  # an empty axis (a quick run has no torus) keeps its defaults
            ax.xaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("RMSE against the ideal surface (8-bit levels)")
    axes[0].legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _worst(values) -> float | None:
    values = [v for v in values if v is not None]
    return max(values) if values else None


def _ratio(report: dict, kind: str, size: str) -> tuple[float | None, float | None]:
    """A Phong ratio at one viewport: the paired one and the sweep's, each the worse of
    the sources measured."""
    sweep_key = "full_ratio" if kind == "full" else "relight_ratio"
    paired = report.get("paired_phong_20k", {}).items()
    sweep = report.get("ratios_phong_20k", {}).items()
    return (
        _worst(r[kind]["ratio"] for key, r in paired if key.endswith(size)),
        _worst(r[sweep_key] for key, r in sweep if key.endswith(size)),
    )


def _first(report: dict, headless: str, app: str) -> tuple[float | None, None]:
    """A first-start figure: the slower of the headless and the app's medians."""
    first = report.get("first_start", {})
    return _worst([first.get(headless), first.get(app)]), None


def _launch(report: dict) -> tuple[float | None, None]:
    """The slower of the headless second launch and the app's best one."""
    launch = report.get("second_launch", {})
    app = min(launch.get("app_first_frame_s", []), default=None)
    return _worst([launch.get("warm_wall_s"), app]), None


# the targets, each an upper limit: what, the limit, its unit, and how a report
# measures it (the value, and the sweep's ratio beside a paired one)
TARGETS = (
    ("full frame, Phong ~20k triangles, 512x512", 0.2, "x VTK",
     lambda rep: _ratio(rep, "full", "512x512")),
    ("relight, Phong ~20k triangles, 512x512", 0.1, "x VTK",
     lambda rep: _ratio(rep, "relight", "512x512")),
    ("full frame, Phong ~20k triangles, 1280x720", 0.25, "x VTK",
     lambda rep: _ratio(rep, "full", "1280x720")),
    ("full frame, 1M triangles, 1280x720", 150.0, "ms",
     lambda rep: (rep.get("big_mesh", {}).get("full_ms"), None)),
    ("second launch to first frame", 1.5, "s", _launch),
    ("first start: first output (empty cache)", 1.0, "s",
     lambda rep: _first(rep, "headless_cold_first_line_s", "app_cold_indicator_s")),
    ("first start: first image (empty cache)", 15.0, "s",
     lambda rep: _first(rep, "headless_cold_image_s", "app_cold_first_frame_s")),
    # issue 19: the textured scenes of viewer/benchtex.py, worse of sphere and floor
    ("textured full frame, Phong, 512x512", 0.25, "x VTK",
     lambda rep: (benchtex.worst(rep.get("textured", {}), "full", False), None)),
    ("textured relight, Phong, 512x512", 0.1, "x VTK",
     lambda rep: (benchtex.worst(rep.get("textured", {}), "relight", False), None)),
    ("bump-mapped relight, Phong, 512x512", 0.15, "x VTK",
     lambda rep: (benchtex.worst(rep.get("textured", {}), "relight", True), None)),
)  # fmt: skip


def targets(report: dict) -> list[dict]:
    """Each target with the value this run measured and whether it is met.

    The ratios are judged by the paired measure (each of our frames right
    after a VTK frame, the harder order for us), the worse of sphere and
    torus; ``sweep`` gives the same ratio from the sweep's separate medians
    beside it. The launch is the slower of headless and the app. A target
    this run did not measure (``--quick``, ``--no-vtk``, ``--no-extras``)
    has ``measured`` and ``met`` None. The first start's figures are medians,
    the slower of headless and the app.
    """
    out = []
    for what, limit, unit, measure in TARGETS:
        value, by_sweep = measure(report)
        met = None if value is None else bool(value <= limit)
        out.append(
            {"target": what, "limit": limit, "unit": unit, "measured": value, "sweep": by_sweep,
             "met": met}
        )  # fmt: skip
    return out


def first_start_table(first: dict) -> str:
    """The first start's medians: empty cache, then the cache that run filled."""

    def s(key: str) -> str:
        value = first.get(key)
        return "-" if value is None else f"{value:.2f} s"

    return "\n".join(
        [
            f"first start, empty numba cache (median of {first['runs']}, from process start):",
            f"  headless --screenshot: first output {s('headless_cold_first_line_s')}, image "
            f"written {s('headless_cold_image_s')}; second start {s('headless_warm_image_s')}",
            f"  the app: progress indicator painted {s('app_cold_indicator_s')}, first frame "
            f"painted {s('app_cold_first_frame_s')}; second start {s('app_warm_first_frame_s')}",
            "  each step (headless, seconds in its part): "
            + ", ".join(f"{k} {v:.1f}" for k, v in first.get("steps", {}).items()),
        ]
    )


def targets_table(rows: list[dict]) -> str:
    lines = ["targets (ratios: paired, worse of sphere and torus; the sweep's beside them):"]
    for t in rows:
        limit = f"<= {t['limit']:g} {t['unit']}"
        places = 3 if t["unit"].startswith("x") else 2
        if t["measured"] is None:
            got, verdict = "not measured in this run", ""
        else:
            # more places where a missed value would otherwise print as its limit
            while (
                not t["met"] and places < 6 and float(f"{t['measured']:.{places}f}") == t["limit"]
            ):
                places += 1
            got = f"{t['measured']:.{places}f}"
            if t["sweep"] is not None:
                got += f" (sweep {t['sweep']:.{places}f})"
            verdict = "met" if t["met"] else "MISSED"
        lines.append(f"  {t['target']:<44} {limit:<14} {got:<26} {verdict}".rstrip())
    lines.append("  (the app's drag and orbit rates: python -m viewer --bench-drag)")
    return "\n".join(lines)


DESCRIPTION = (
    "The software renderer's run time against its error, beside VTK: a sweep of shading "
    "models, tessellations and viewports, the headline ratios measured frame for frame, and "
    "the start-up times. Prints a table; writes bench.json and a plot."
)


def summary(report: dict) -> str:
    """The run's headline figures and its targets, as printed after the table (and kept
    in ``summary.txt``: docs/PERFORMANCE.md quotes it)."""
    out: list[str] = []
    m = report["machine"]
    out.append(f"machine: {m['cpu']}, {m['cores']} cores, numba {m['numba']}, vtk {m['vtk']}")
    for key, r in report["ratios_phong_20k"].items():
        out.append(
            f"phong {key}: full {r['software_full_ms']:.2f} ms = {r['full_ratio']:.2f}x VTK "
            f"({r['vtk_full_ms']:.2f} ms); relight {r['software_relight_ms']:.2f} ms = "
            f"{r['relight_ratio']:.2f}x"
        )
    for key, r in report.get("paired_phong_20k", {}).items():
        f, rl = r["full"], r["relight"]
        out.append(
            f"paired, phong {key} ({r['triangles']} tris), {r['pairs']} frames each, median "
            f"(quartiles): full {f['software_ms']:.2f} ms vs VTK {f['vtk_ms']:.2f} ms = "
            f"{f['ratio']:.2f}x ({f['ratio_q1']:.2f}-{f['ratio_q3']:.2f}); relight "
            f"{rl['software_ms']:.2f} ms = {rl['ratio']:.2f}x ({rl['ratio_q1']:.2f}-"
            f"{rl['ratio_q3']:.2f})"
        )
    if "textbook_speedup" in report:
        out.append(textbook_line(report["textbook_speedup"]))
    if "fast_models" in report:
        out += benchmodels.summary(report["fast_models"])
    out.extend(benchtex.lines(report.get("textured", {})))
    for key, c in report["cheapest_at_1_level"].items():
        out.append(
            f"cheapest {key} at RMSE <= 1: {c['source']} res {c['resolution']} "
            f"({c['triangles']} tris) {c['width']}x{c['height']}: {c['full_ms']:.2f} ms"
        )
    if "big_mesh" in report:
        b = report["big_mesh"]
        out.append(
            f"big mesh: {b['triangles']} tris at {b['size'][0]}x{b['size'][1]}: full frame "
            f"{b['full_ms']:.0f} ms (first {b['first_frame_ms']:.0f} ms), peak RSS "
            f"{b['peak_rss_mb']:.0f} MB"
        )
        s = report["second_launch"]
        out.append(
            f"second launch to first frame: headless {s['warm_wall_s']:.2f} s (wall, warm "
            f"numba cache); the app {min(s['app_first_frame_s'], default=float('nan')):.2f} s"
        )
        out.append(first_start_table(report["first_start"]))
    out.append("")
    out.append(targets_table(report["targets"]))
    return "\n".join(out)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m viewer.bench", description=DESCRIPTION)
    p.add_argument(
        "--quick", action="store_true", help="a small subset, and one first start instead of three"
    )
    p.add_argument(
        "--out", default="bench-out", metavar="DIR",
        help="the folder for everything written: bench.json and the plot (default: bench-out)",
    )  # fmt: skip
    p.add_argument(
        "--plot", default=None, metavar="PATH",
        help="write the plot here instead (default: DIR/cost_of_appearance.png)",
    )  # fmt: skip
    p.add_argument(
        "--repeats", type=int, default=None, metavar="N",
        help="frames timed per configuration (default: 11, 5 with --quick)",
    )  # fmt: skip
    p.add_argument("--no-vtk", action="store_true", help="time the software renderer alone")
    p.add_argument(
        "--no-extras", action="store_true",
        help="skip the 1M-triangle frame, the second launch, the first start and the "
        "textbook renderer's speed-up",
    )  # fmt: skip
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    # before the first kernel starts numba's threads: spinning on after our frame, they
    # would take a core from the VTK frame timed next (see viewer.threads)
    release_cores_after_frames()
    keep_freed_buffers()  # as the app does: frame buffers are reused pages (render/memory.py)

    resolutions = QUICK_RESOLUTIONS if args.quick else FULL_RESOLUTIONS
    viewports = QUICK_VIEWPORTS if args.quick else FULL_VIEWPORTS
    repeats = args.repeats or (5 if args.quick else 11)
    sources = ("sphere",) if args.quick else ("sphere", "torus")
    models = (*MODELS, *FAST_MODELS, *(() if args.no_vtk else ("vtk",)))
    jobs = [(src, res, size) for size in viewports for src in sources for res in resolutions]
    # warm the numba kernels so the first point does not pay for compilation
    for model in (*MODELS, *FAST_MODELS):
        Renderer(bench_scene("sphere", 8, (64, 64), model)).render()
    points: list[Point] = []
    between: list[Point] = []  # issue 20's models
    for i, (src, res, size) in enumerate(jobs):
        _progress(i, len(jobs), f"{src} res {res} {size[0]}x{size[1]}, {len(models)} renderers")
        for p in measure_group(src, res, size, models, repeats):
            (between if p.model in FAST_MODELS else points).append(p)
    _progress(len(jobs), len(jobs), "done")

    report = {
        "machine": machine(),
        "quick": args.quick,
        "repeats": repeats,
        "points": [asdict(p) for p in points],
        "ratios_phong_20k": ratios(points),
        "cheapest_at_1_level": cheapest(points),
        "fast_models": benchmodels.report(points, between),
    }
    if not args.no_extras:  # seconds of plain Python
        report["textbook_speedup"] = textbook_speedup()
    if not args.no_vtk:
        cases = [(src, size) for size in viewports for src in sources]
        report["paired_phong_20k"] = {}
        for i, (src, size) in enumerate(cases):
            _progress(i, len(cases), f"paired with VTK: {src} {size[0]}x{size[1]}")
            report["paired_phong_20k"][f"{src} {size[0]}x{size[1]}"] = paired(src, 142, size)
        _progress(len(cases), len(cases), "done")
    if not args.no_vtk and not args.no_extras:  # issue 19's textured scenes, at 512x512
        _progress(0, 1, "textured sphere and floor, paired with VTK's textured frame")
        report["textured"] = benchtex.textured(repeats=9 if args.quick else 41)
        _progress(1, 1, "done")
    if not args.no_extras:
        _progress(0, 3, "1M triangles at 1280x720")
        report["big_mesh"] = big_mesh_frame(resolution=300 if args.quick else 1000)
        _progress(1, 3, "second launch")
        report["second_launch"] = second_launch_first_frame()
        _progress(2, 3, "first start, empty numba cache")
        report["first_start"] = first_start(runs=1 if args.quick else 3)
        _progress(3, 3, "done")
    cases = PAIRED_MODELS[:1] if args.quick else PAIRED_MODELS
    paired_models = {}
    for i, (res, size) in enumerate(cases):
        _progress(i, len(cases), f"paired with Phong: res {res} {size[0]}x{size[1]}")
        for model in FAST_MODELS:
            for src in sources:
                key = f"{model} {src} res {res} {size[0]}x{size[1]}"
                paired_models[key] = paired_with_phong(src, res, size, model)
    _progress(len(cases), len(cases), "done")
    report["fast_models"]["paired"] = paired_models
    report["targets"] = targets(report)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(report, indent=2))
    plot_path = Path(args.plot) if args.plot else out / "cost_of_appearance.png"
    plot(points + between, plot_path)

    print(table(points))
    print()
    print(benchmodels.table(report["fast_models"]))
    print()
    text = summary(report)
    print(text)
    (out / "summary.txt").write_text(text + "\n")
    print(f"wrote {out / 'bench.json'}, {out / 'summary.txt'} and {plot_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
