"""The first start on a computer: the first frame's kernels compiled first, two at a time.

numba compiles a kernel on its first call and keeps the code in its
on-disk cache (:mod:`viewer.render.jit`), so a fresh install would spend
its first frame compiling, silently. The app and the command line instead:

1. load the first frame's kernels from the cache, compiling nothing
   (:func:`choose_kernels`): on a warm start that is all (it is what the
   first frame would load anyway), and the parallel kernels draw;
2. on a cold cache, say so, and have the first frame's kernels compiled
   two at a time, one per core (:class:`Warmup`: half the steps in a
   thread, half in a helper process, ``python -m viewer.render.warmup
   --part 1``), as their serial twins, which compile in about half the time
   of the parallel kernels; the first frame is drawn with the twins;
3. after the first frame, the app compiles the rest in one more helper at
   low priority (:class:`Background`, ``--rest``): the twins the first
   frame did not need (other shading models, light drags, near clipping)
   and then every parallel kernel, which the next start uses.

A :class:`Step` prepares one part of the frame by running its code on a
tiny input whose arrays have the types the real frame's have (numba
compiles once per argument type; ``memo.readonly_view``): the vertex stage
on a coarse sphere, clipping and the rasterizer on one triangle's clip
coordinates, a shading model on a stand-in G-buffer with one covered
pixel. What they compute is thrown away. Only the shading steps need
another step's output (the vertex stage's), so the steps form two parts
of about equal compile time (:func:`parts`) that run side by side; a test
(``tests/render/test_warmup.py``) checks that the real first frame then
compiles nothing more.
"""

from __future__ import annotations

import argparse
import functools
import os
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np
from numba.core import event

from ..scene import Scene, load_scene
from ..scene.schema import Shading
from .analytic import SOURCES, render_analytic
from .clip import Clipped, clip_triangles
from .jit import serial_twins_in_use, use_serial_twins
from .phong import PLANE_COLUMNS
from .pipeline import Raster, Renderer
from .raster import GBuffer, rasterize_clip

SIZE = (8, 8)  # the tiny frame's pixels: types, not sizes, decide what is compiled
MODELS = tuple(s.value for s in Shading)


class NotCached(Exception):
    """A step would have to compile: its kernel is not in numba's cache."""


@dataclass(frozen=True)
class Step:
    """One part of the first frame, prepared by running it on the tiny frame."""

    label: str  # what it prepares, for the progress report
    run: Callable[[], None]


class _TinyFrame:
    """The tiny frame the steps draw: a coarse default sphere, one frame's stages."""

    def __init__(self):
        scene = Scene({"mesh": {"resolution": 4}, "render": {"size": list(SIZE)}})
        self.renderer = Renderer(scene)

    def transform(self) -> None:
        """The geometry, normals and transform stages (the vertex kernels)."""
        r = self.renderer
        for stage in (r._run_geometry, r._run_normals, r._run_transform):
            stage(None)

    def shade(self, model: str, times: int = 1) -> None:
        """The shade stage in ``model``, ``times`` times, on a stand-in G-buffer (the
        second Phong shade of a G-buffer is a light drag's first frame: its own kernel).

        Phong's interpolation table is another step's (:func:`_phong_table`): here
        it is a stand-in of the type its kernel returns.
        """
        r = self.renderer
        v = r._work.view
        assert v is not None  # transform() ran first
        raster = _standin_raster(v.P, v.N, v.triangles)
        raster.objects = r._work.objects  # the one object owns the stand-in's triangle
        for key in ((True, True), (True, False), (False, True), (False, False)):
            raster._planes[key] = np.zeros((1, PLANE_COLUMNS), np.float32)
        r._work.raster = raster
        for _ in range(times):
            r._run_shade(Shading.parse("shading", model))


def _standin_raster(P: np.ndarray, N: np.ndarray, triangles: np.ndarray) -> Raster:
    """What the raster stage hands the shade stage, for one covered pixel: arrays of the
    kinds the raster kernels return (fresh and writable), values that are merely valid."""
    w, h = SIZE
    k = P.shape[0]
    tris = triangles[:1].copy()
    clipped = Clipped(
        tris, np.zeros(1, np.int32), np.empty(0, np.int32), np.empty((0, 3)),
        np.empty((0, 4)), np.ones(1, bool), 1, 0, 0,
    )  # fmt: skip
    tri = np.full((h, w), -1, np.int32)
    tri[0, 0] = 0
    extent = np.empty((h, 2), np.int32)
    extent[:, 0], extent[:, 1] = w, -1
    extent[0] = 0
    visible = np.ones(1, bool)
    gbuffer = GBuffer(tri, np.zeros((1, 3)), np.zeros((1, 8)), None, visible, 1, extent, 1)
    return Raster(
        clipped, P, N, np.ones(k), clipped.front, gbuffer, visible, np.zeros((k, 2)), 1.0, 1.0
    )


# three vertices of one triangle in clip space, for the steps that need no real mesh: the
# functions they call hand their kernels read-only C arrays of one dtype, whatever they get
_CLIP = np.array([[0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0, 1.0], [0.0, 0.5, 0.0, 1.0]])
_POSITIONS = np.ascontiguousarray(_CLIP[:, :3])
_TRIANGLE = np.array([[0, 1, 2]], np.int32)


def _clip() -> None:
    clip_triangles(_CLIP, np.zeros(3, np.int32), _TRIANGLE, np.ones(1, bool), 1, *SIZE)


def _rasterize() -> None:
    rasterize_clip(_CLIP, _POSITIONS, _TRIANGLE, False, *SIZE)


def _phong_table() -> None:
    _standin_raster(_POSITIONS, _POSITIONS, _TRIANGLE).planes(True, False)


def _ideal_surface() -> None:
    render_analytic(Scene({"render": {"size": list(SIZE)}}).config)


def parts(models: Iterable[str] = ("phong",), app: bool = False) -> list[list[Step]]:
    """The first frame's steps in two parts of about equal compile time, each in call order.

    ``models``: the shading models the first frame draws. ``app``: also what the
    app's first seconds need, a light drag.
    The split follows the seconds each step took in the benchmark's first starts
    (``python -m viewer.bench``, ``first_start.steps``).
    """
    frame = _TinyFrame()
    vertex = Step("the vertex stage", frame.transform)
    clipping = Step("clipping", _clip)
    shading = [
        Step(f"{m} shading", functools.partial(frame.shade, m, 2 if app and m == "phong" else 1))
        for m in _models(models)
    ]
    rasterizer = Step("the rasterizer", _rasterize)
    table = [Step("the Phong table", _phong_table)] if "phong" in _models(models) else []
    # the app's ideal surface (the live error) is not on the first frame's path: the
    # helper after the first frame compiles it first (compile_rest), and the live
    # error waits for it (ideal_surface_cached)
    return [[vertex, *shading], [clipping, rasterizer, *table]]


def _models(models: Iterable[str]) -> list[str]:
    """The known shading models among ``models``, in the schema's order (Phong if none)."""
    chosen = set(models)
    return [m for m in MODELS if m in chosen] or ["phong"]


# ------------------------------------------------------------------ the cache
class _RefuseToCompile(event.Listener):
    def on_start(self, ev) -> None:
        raise NotCached(ev.data["dispatcher"].py_func.__qualname__)

    def on_end(self, ev) -> None:
        pass


@contextmanager
def from_cache_only():
    """Inside, a kernel that is not in numba's cache raises NotCached instead of compiling.

    numba announces a compile (the ``numba:compile`` event) only after it has
    looked in its cache, so everything cached still loads.
    """
    with event.install_listener("numba:compile", _RefuseToCompile()):
        yield


_IDEAL_CACHED: dict[bool, bool] = {}  # serial twins in use -> the ideal surface loads


def ideal_surface_cached() -> bool:
    """Whether the ideal surface's kernel (the app's live error) is loaded or loads from
    the cache without compiling: the app waits for it while the helper compiles it."""
    serial = serial_twins_in_use()
    if not _IDEAL_CACHED.get(serial):
        _IDEAL_CACHED[serial] = cached([Step("the ideal surface", _ideal_surface)])
    return _IDEAL_CACHED[serial]


def cached(steps: Iterable[Step]) -> bool:
    """Run the steps from the cache only (loading their kernels); False at the first
    one that would compile."""
    try:
        with from_cache_only():
            for step in steps:
                step.run()
    except NotCached:
        return False
    return True


def choose_kernels(models: Iterable[str] = ("phong",), app: bool = False) -> bool:
    """Load the first frame's kernels; True if they must be compiled first (a cold start).

    The parallel kernels when all of them are cached, else the serial twins
    (``jit.use_serial_twins``), which a cold start then compiles (:class:`Warmup`).
    """
    if nothing_cached():  # known at once, before numba sets itself up to load code
        use_serial_twins(True)
        return True
    steps = [s for part in parts(models, app) for s in part]
    for serial in (False, True):
        use_serial_twins(serial)
        if cached(steps):
            return False
    return True


def nothing_cached() -> bool:
    """True when numba's cache holds no kernel of this renderer at all (a fresh install,
    or a fresh cache folder): a first start for certain. Known in a millisecond, where
    loading the first kernel would first cost numba's own set-up (about a second)."""
    folder = cache_folder()
    return folder is None or not any(Path(folder).glob("*.nbi"))  # numba's index files


def cache_folder() -> str | None:
    """Where numba keeps this renderer's compiled kernels (None: not cached)."""
    from . import raster

    return raster._draw.dispatcher(serial_twins_in_use()).stats.cache_path


# ------------------------------------------------------------------ helpers
def _pipe(proc: subprocess.Popen) -> int:
    """The file descriptor of a helper's stdout (always a pipe, see ``_helper``)."""
    assert proc.stdout is not None
    return proc.stdout.fileno()


def _helper(args: list[str], nice: int = 0) -> tuple[subprocess.Popen, IO[bytes]]:
    """Start ``python -m viewer.render.warmup ARGS``; its stdout is a pipe, stderr a file."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")  # it compiles; one thread runs the tiny frame
    err = tempfile.TemporaryFile()
    proc = subprocess.Popen(
        [sys.executable, "-m", "viewer.render.warmup", *args, "--parent", str(os.getpid())],
        stdout=subprocess.PIPE, stderr=err, env=env,
        preexec_fn=(lambda: os.nice(nice)) if nice else None,
    )  # fmt: skip
    os.set_blocking(_pipe(proc), False)
    return proc, err


def _read_available(fd: int) -> str:
    """What a non-blocking pipe holds now ("" when nothing)."""
    try:
        return os.read(fd, 1 << 16).decode()
    except BlockingIOError:
        return ""


class Warmup:
    """The first frame's steps compiled two at a time (as serial twins); poll for progress.

    The first part runs in a thread of this process (numba releases the GIL
    while LLVM works, and a window's event loop keeps running beside it),
    the second in a helper process: one per core, and what the thread
    compiles needs no loading afterwards. ``done`` lists (label, seconds) as
    steps finish, ``cpu`` their CPU seconds; ``finished`` is True when both
    have ended, and ``failed`` then holds the error of one that did not
    succeed (the first frame then compiles what is missing itself).
    """

    def __init__(self, models: Iterable[str] = ("phong",), app: bool = False):
        self.models = _models(models)
        self.parts = parts(self.models, app)
        self.total = sum(len(p) for p in self.parts)
        self.done: list[tuple[str, float]] = []
        self.cpu: dict[str, float] = {}
        self.failed: str | None = None
        self.started = time.perf_counter()
        flags = ["--models", ",".join(self.models), *(["--app"] if app else [])]
        self._helpers = [_helper(["--part", str(i), *flags]) for i in range(1, len(self.parts))]
        self._buffers = ["" for _ in self._helpers]
        self._here: list[tuple[str, float, float]] = []  # appended by the thread
        self._seen_here = 0
        self._thread = threading.Thread(target=self._run, args=(self.parts[0],), daemon=True)
        self._thread.start()

    def _run(self, steps: list[Step]) -> None:
        try:
            for step in steps:
                t0, c0 = time.perf_counter(), time.thread_time()
                step.run()
                self._here.append((step.label, time.perf_counter() - t0, time.thread_time() - c0))
        except Exception as e:  # reported by poll; the first frame compiles what is missing
            self.failed = f"{type(e).__name__}: {e}"

    def poll(self) -> list[tuple[str, float]]:
        """The steps finished since the last poll, as (label, seconds)."""
        finished = [*self._here[self._seen_here :]]
        self._seen_here += len(finished)
        for i, (proc, err) in enumerate(self._helpers):
            self._buffers[i] += _read_available(_pipe(proc))
            *lines, self._buffers[i] = self._buffers[i].split("\n")
            for line in lines:  # "index wall-seconds cpu-seconds"
                index, seconds, cpu = line.split()
                finished.append((self.parts[i + 1][int(index)].label, float(seconds), float(cpu)))
            if proc.poll() not in (None, 0) and self.failed is None:
                err.seek(0)
                tail = err.read().decode(errors="replace").strip().splitlines()
                self.failed = tail[-1] if tail else f"exit status {proc.returncode}"
        new = [(label, seconds) for label, seconds, _ in finished]
        self.cpu.update((label, cpu) for label, _, cpu in finished)
        self.done.extend(new)
        return new

    @property
    def finished(self) -> bool:
        helpers = all(proc.poll() is not None for proc, _ in self._helpers)
        return helpers and not self._thread.is_alive()

    def wait(self, report: Callable[[str, float], None] = lambda label, s: None) -> None:
        """Block until both parts are done, calling ``report(label, seconds)`` per step."""
        try:
            while True:
                finished = self.finished  # before the last poll: nothing is missed
                for label, seconds in self.poll():
                    report(label, seconds)
                if finished:
                    return
                time.sleep(0.05)
        except BaseException:  # Ctrl+C: no helper left behind
            self.stop()
            raise

    def load(self) -> bool:
        """Load what the helper compiled, into this process; False if some step still
        had to compile (a part failed): the first frame then compiles it here."""
        return cached(s for part in self.parts for s in part)

    def stop(self) -> None:
        """Stop the helper (the thread ends with its current step)."""
        for proc, _ in self._helpers:
            if proc.poll() is None:
                proc.terminate()
                proc.wait()


class Background:
    """One low-priority helper compiling the rest (``--rest``), for later frames and the
    next start; it ends when done, when :meth:`stop` is called or when its parent dies."""

    def __init__(self, nice: int = 10):
        self._proc, self._err = _helper(["--rest"], nice=nice)

    @property
    def running(self) -> bool:
        return self._proc.poll() is None

    def stop(self) -> None:
        if self.running:
            self._proc.terminate()
            self._proc.wait()


def _rest_frames() -> list[tuple[Scene, tuple[str, ...]]]:
    """What the app may draw after the first frame, with the shading models to draw it in."""
    from ..assets import SCENES

    every = ("phong", "gouraud", "flat")
    return [
        (Scene(), every),
        (load_scene(SCENES / "14_near_clipping.toml"), every),  # the near plane cuts it
        (Scene({"mesh": {"source": "torus"}}), ("phong",)),
        # a texture and a bump map (the texture pass, the textured kernels), and a
        # textured object beside an untextured one (their material table)
        (Scene({"material": {"texture": "checker", "bump": "bumps"}}), every),
        (
            Scene(
                {"objects": [{"material": {"texture": "uv-grid"}}, {"mesh": {"source": "floor"}}]}
            ),
            every,
        ),
        # several objects, several materials: Phong's per-object material runs
        (load_scene(SCENES / "cornell-box.toml"), every),
    ]


def compile_rest(alive: Callable[[], bool] = lambda: True) -> None:
    """Draw what the app may draw next, with the twins and then the parallel kernels: the
    light drags (three shades of one G-buffer), each shading model, near clipping, the
    pixel inspector's depth and weights, the ideal surface."""
    for serial in (True, False):
        use_serial_twins(serial)
        render_analytic(Scene({"render": {"size": list(SIZE)}}).config)  # the live error's
        for scene, models in _rest_frames():
            r = Renderer(scene)
            for m in models:
                for k in range(3):
                    scene.update({"lights": [{"position": [1.0, 1.0 + 0.1 * k, 1.0]}]})
                    r.render(m)
                if not alive():
                    return
            assert r.frame.raster is not None  # rendered above
            gb = r.frame.raster.gbuffer
            gb.depth, gb.b1  # noqa: B018 (computed on first use)
            if not scene.config.objects and scene.config.mesh.source in SOURCES:
                render_analytic(scene.config)  # (it draws one object: not a scene of them)


# ------------------------------------------------------------------ the helper
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m viewer.render.warmup",
        description="Compile the renderer's kernels into numba's cache (a helper of the "
        "first start; the app and python -m viewer start it).",
    )
    p.add_argument("--part", type=int, help="compile this part of the first frame's steps")
    p.add_argument("--models", default="phong", help="the first frame's shading models")
    p.add_argument("--app", action="store_true", help="also what the app's first seconds need")
    p.add_argument("--rest", action="store_true", help="compile everything else, then exit")
    p.add_argument("--parent", type=int, help="stop when this process has ended")
    args = p.parse_args(argv)

    def alive() -> bool:
        return args.parent is None or os.getppid() == args.parent

    if args.rest:
        compile_rest(alive)
        return 0
    use_serial_twins(True)
    steps = parts(args.models.split(","), args.app)[args.part]
    for i, step in enumerate(steps):
        t0, c0 = time.perf_counter(), time.process_time()
        step.run()
        print(i, f"{time.perf_counter() - t0:.2f} {time.process_time() - c0:.2f}", flush=True)
        if not alive():
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
