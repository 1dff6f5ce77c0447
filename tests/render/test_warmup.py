"""The first start's warm-up: it compiles what the first frame calls, and nothing is left over."""

import subprocess
import sys
import textwrap

import numba as nb
import pytest

from viewer.render import jit, warmup

# In a fresh process: run the warm-up's steps with the serial twins, count every kernel's
# compiled signatures, then draw the real first frame (and, for the app, a light drag) and
# count again: a kernel called with an argument type the steps did not compile would have
# one more. (The app's live error waits for its ray cast, which the helper after the first
# frame compiles first: test_the_rest_compiles_the_ideal_surface_first.)
COVERAGE = textwrap.dedent(
    """
    import sys
    from numba.core.registry import CPUDispatcher
    from viewer.render import analytic, clip, jit, phong, raster, shading, vertex, warmup
    from viewer.render.pipeline import Renderer
    from viewer.scene import Scene

    models, app = sys.argv[1].split(","), sys.argv[2] == "app"
    jit.use_serial_twins(True)

    def compiled():
        out = {}
        for m in (analytic, clip, phong, raster, shading, vertex):
            for name, k in vars(m).items():
                d = k.dispatcher(serial=True) if isinstance(k, jit.ParallelKernel) else k
                if isinstance(d, CPUDispatcher):
                    out[f"{m.__name__}.{name}"] = len(d.signatures)
        return out

    for part in warmup.parts(models, app):
        for step in part:
            step.run()
    before = compiled()
    scene = Scene({"view": {"mode": "triptych"}} if len(models) > 1 else {})
    r = Renderer(scene)
    for m in models:
        r.render(m)
    if app:
        for k in range(3):
            scene.update({"lights": [{"position": [1.0, 1.0 + 0.1 * k, 1.0]}]})
            r.render("phong")
    after = compiled()
    print({k: (before[k], after[k]) for k in after if after[k] != before[k]})
    """
)


@pytest.mark.parametrize(
    ("models", "app"),
    [("phong", "cli"), ("gouraud", "cli"), ("flat", "cli"), ("flat,gouraud,phong", "app")],
)
def test_the_first_frame_calls_only_what_the_warm_up_compiled(models, app):
    out = subprocess.run(
        [sys.executable, "-c", COVERAGE, models, app], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "{}"  # no kernel compiled anything more


def test_the_rest_compiles_the_ideal_surface_first(monkeypatch):
    """After the first frame the helper compiles the live error's ray cast before anything
    else (serial twins first, as the app draws with them on a first start)."""
    calls = []
    monkeypatch.setattr(warmup, "render_analytic", lambda config: calls.append("ideal"))
    monkeypatch.setattr(warmup, "_rest_frames", lambda: calls.append("frames") or [])
    monkeypatch.setattr(warmup, "use_serial_twins", lambda serial: calls.append(serial))
    warmup.compile_rest()
    assert calls[:3] == [True, "ideal", "frames"]


def test_a_kernel_that_is_not_cached_is_refused_then_compiles_as_usual():
    @nb.njit  # not cached on disk: from the cache only, it cannot load
    def plus_one(x):
        return x + 1

    with pytest.raises(warmup.NotCached, match="plus_one"), warmup.from_cache_only():
        plus_one(1)
    assert plus_one(1) == 2  # outside, numba compiles it
    with warmup.from_cache_only():
        assert plus_one(2) == 3  # compiled already: nothing to refuse


def test_a_fresh_process_loads_the_warm_up_from_the_cache_without_compiling():
    steps = [s for part in warmup.parts(["phong"], app=True) for s in part]
    try:
        jit.use_serial_twins(True)
        for step in steps:  # compiled here (into the cache) if no earlier run did
            step.run()
    finally:
        jit.use_serial_twins(False)
    code = (
        "from viewer.render import jit, warmup; jit.use_serial_twins(True); "
        "print(warmup.cached(s for p in warmup.parts(['phong'], app=True) for s in p))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr[-2000:]
