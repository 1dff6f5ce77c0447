"""Importing the library leaves the process's allocator alone; the programs set it."""

import subprocess
import sys

import pytest

from viewer import __main__ as cli
from viewer import bench

PROBE = """
import viewer, viewer.render.pipeline, viewer.analysis.inspector, viewer.bench
from viewer.render import memory
print(memory._done)
"""


def test_importing_the_renderer_does_not_change_malloc_settings():
    out = subprocess.run(
        [sys.executable, "-c", PROBE], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "False"


class _FirstFrame(Exception):
    pass


def test_the_app_and_the_benchmark_set_them_where_they_start(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr("viewer.render.memory.keep_freed_buffers", lambda: calls.append("cli"))
    # bad input: exit status 2, but the setting is made before anything else
    assert cli.main([str(tmp_path / "missing.toml"), "--screenshot", str(tmp_path / "x.png")]) == 2
    assert calls == ["cli"]

    def first_frame(*_args, **_kwargs):
        raise _FirstFrame

    monkeypatch.setattr(bench, "keep_freed_buffers", lambda: calls.append("bench"))
    monkeypatch.setattr(bench, "release_cores_after_frames", lambda: None)
    monkeypatch.setattr(bench, "Renderer", first_frame)
    with pytest.raises(_FirstFrame):
        bench.main(["--quick", "--no-vtk", "--no-extras"])
    assert calls == ["cli", "bench"]  # before the benchmark's first frame
