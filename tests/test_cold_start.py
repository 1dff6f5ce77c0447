"""The first start on a computer: it says what it prepares before compiling, and only once.

Two of these start the program on an empty numba cache, so they compile the
first frame's kernels (the serial twins) in their helper processes: each
takes as long as a real first start on this machine. No time is asserted.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import viewer
from viewer.render import jit, warmup
from viewer.render.pipeline import Renderer
from viewer.scene import Scene
from viewer.startup import ANNOUNCEMENT

PACKAGE = Path(viewer.__file__).resolve().parent


def _read_only_install(tmp_path: Path, read_only: bool = True) -> dict:
    """A copy of the package whose folders cannot be written (as a system-wide install:
    here a file stands where numba would make its ``__pycache__``), and the environment
    that runs it, with its own user cache folder; no NUMBA_CACHE_DIR. (Run it from
    ``tmp_path``: from the checkout, ``python -m`` would find the checkout's package.)"""
    site = tmp_path / "site"
    shutil.copytree(PACKAGE, site / "viewer", ignore=shutil.ignore_patterns("__pycache__"))
    if read_only:
        (site / "viewer" / "render" / "__pycache__").write_text("not a folder\n")
    env = dict(os.environ, PYTHONPATH=str(site), XDG_CACHE_HOME=str(tmp_path / "cache"))
    env.pop("NUMBA_CACHE_DIR", None)
    return env


@pytest.mark.parametrize("where", ["beside the sources", "read-only sources", "NUMBA_CACHE_DIR"])
def test_the_cache_folder_found_without_numba_is_the_one_numba_uses(tmp_path, where):
    env = _read_only_install(tmp_path, read_only=where == "read-only sources")
    if where == "NUMBA_CACHE_DIR":
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    code = (
        "import sys; from viewer import startup; guess = startup.kernel_cache_folder(); "
        "assert 'numba' not in sys.modules; from viewer.render import warmup; "
        "print(guess); print(warmup.cache_folder()); print(startup.surely_cold())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr[-2000:]
    guess, numbas, cold = out.stdout.split()
    assert guess == numbas and cold == "True"  # nothing compiled there yet
    expected = {
        "beside the sources": tmp_path / "site" / "viewer" / "render" / "__pycache__",
        "read-only sources": tmp_path / "cache" / "numba",
        "NUMBA_CACHE_DIR": tmp_path / "numba",
    }[where]
    assert Path(guess).is_relative_to(expected)


def test_a_first_start_says_so_before_compiling_and_a_second_one_is_silent(tmp_path):
    env = _read_only_install(tmp_path)
    cache = tmp_path / "cache"
    first, second = tmp_path / "first.png", tmp_path / "second.png"
    cmd = [sys.executable, "-m", "viewer", "--size", "64x48", "--screenshot"]
    proc = subprocess.Popen(
        [*cmd, str(first)], env=env, cwd=tmp_path, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        line = proc.stderr.readline()
        compiled_by_then = list(cache.rglob("*.nbc"))
        out, err = proc.communicate(timeout=1200)
    finally:
        proc.kill()
    # the first line says what is being prepared and that it happens once, and it came
    # before any kernel was compiled
    assert line.startswith("python -m viewer: first start on this computer: compiling")
    assert "happens once" in line
    assert compiled_by_then == []
    assert proc.returncode == 0, err
    assert out == ""
    # each part reported as done, and where numba keeps the code: the user's cache folder
    # (the package's own folder cannot be written), which the next start reads
    lines = err.strip().splitlines()
    assert sum("] " in ln for ln in lines) == sum(len(p) for p in warmup.parts(["phong"]))
    kept = lines[-1].split("kept in ", 1)[1]
    assert Path(kept).is_relative_to(cache / "numba") and list(Path(kept).glob("*.nbc"))
    # the second start compiles nothing and says nothing
    again = subprocess.run(
        [*cmd, str(second)], env=env, cwd=tmp_path, capture_output=True, text=True
    )
    assert (again.returncode, again.stdout, again.stderr) == (0, "", "")
    # and both drew what the parallel kernels draw
    expected = Renderer(Scene({"render": {"size": [64, 48]}})).render()
    for png in (first, second):
        np.testing.assert_array_equal(np.asarray(Image.open(png)), expected)


def test_the_app_shows_its_progress_indicator_before_its_first_frame(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    env["XDG_CONFIG_HOME"] = str(tmp_path / "config")  # the default scene, not the user's
    env.setdefault("QT_QPA_PLATFORM", "offscreen")
    out = subprocess.run(
        [sys.executable, "-m", "viewer", "--bench-launch"],
        env=env, capture_output=True, text=True, timeout=1200,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    lines = [ln for ln in out.stdout.splitlines() if "painted" in ln]
    assert [ln.split(" painted")[0] for ln in lines] == ["progress indicator", "first frame"]
    indicator, frame = (float(ln.split()[-4]) for ln in lines)
    assert 0.0 < indicator < frame


@pytest.fixture
def parallel_kernels_after():
    yield
    jit.use_serial_twins(False)


def test_the_splash_says_what_it_prepares_and_shows_what_is_ready(qtbot, parallel_kernels_after):
    from PySide6.QtWidgets import QLabel

    from viewer.qt.app import FirstStartSplash

    splash = FirstStartSplash(ANNOUNCEMENT)
    qtbot.addWidget(splash)
    splash.show()
    qtbot.waitExposed(splash)
    qtbot.waitUntil(lambda: splash.first_paint_s is not None)
    texts = " ".join(label.text() for label in splash.findChildren(QLabel))
    assert "compiling the renderer's kernels" in texts and "This happens once" in texts
    assert splash.bar.maximum() == 0  # a busy bar: it moves, the window is not frozen
    job = warmup.Warmup(["phong"], app=True)  # a real compile; on this cache it mostly loads
    splash.follow(job)

    def done() -> bool:
        job.poll()
        splash.refresh()
        return job.finished

    qtbot.waitUntil(done, timeout=1_200_000)
    job.poll()
    splash.refresh()
    assert job.failed is None
    assert f"{job.total} of {job.total} parts ready" in splash.status.text()
    for label, _ in job.done:
        assert label in splash.status.text()


def test_a_warm_start_shows_no_splash(qapp, parallel_kernels_after):
    from viewer.qt.app import FirstStartSplash, prepare_kernels

    jit.use_serial_twins(True)
    for part in warmup.parts(["phong"], app=True):  # cached here if no earlier test did
        for step in part:
            step.run()
    assert prepare_kernels(qapp, ["phong"]) is None
    assert not [w for w in qapp.topLevelWidgets() if isinstance(w, FirstStartSplash)]
