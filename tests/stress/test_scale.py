"""Scale: a 2M-triangle mesh loads and renders within 2 GB; big frames; thread counts.

Memory is measured in a fresh subprocess, as the peak RSS of its own
address space (``VmHWM``; ``resource.getrusage`` would add this test
process's own peak, which Linux carries into children), so nothing the
test session holds is counted. Each run takes a few seconds (measured on two cores: about 3 s
for the built-in sphere, 4 s for the PLY file, peak about 1.1-1.2 GB).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numba
import numpy as np
import pytest

from tests.stress._support import look_at, render_checked
from viewer.decimate import save_mesh
from viewer.render.pipeline import Renderer
from viewer.scene import Scene
from viewer.scene.sources import sphere

LIMIT = 2 * 2**30  # bytes
SPHERE_2M = 1448  # segments: 2,093,808 triangles

_MEASURE = """
import json, resource, sys, time

def peak_rss():
    # VmHWM: the peak RSS of this process's own address space. getrusage's ru_maxrss
    # also counts the parent's peak (Linux keeps it across fork/vfork and exec), so
    # after a big test session it reports the session, not the child.
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

t0 = time.perf_counter()
from viewer.render.pipeline import Renderer
from viewer.scene import Scene
scene = Scene({"mesh": {"source": sys.argv[1], "resolution": int(sys.argv[2])},
               "render": {"size": [640, 480]}})
t1 = time.perf_counter()
r = Renderer(scene)
img = r.render()
for shading in ("flat", "gouraud"):
    r.render(shading)
scene.update({"camera": {"position": [1.0, 1.0, 4.8]}})
r.render()
t2 = time.perf_counter()
print(json.dumps({
    "triangles": r.stats["triangles"],
    "covered": int((img.sum(axis=2) > 0).sum()),
    "load_s": t1 - t0,
    "render_s": t2 - t1,
    "peak_rss": peak_rss(),
    "ru_maxrss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
}))
"""


def _measure(source: str, resolution: int = 16) -> dict:
    p = subprocess.run(
        [sys.executable, "-c", _MEASURE, source, str(resolution)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def _report(what: str, m: dict) -> None:
    print(
        f"\n{what}: {m['triangles']:,} triangles, peak RSS {m['peak_rss'] / 2**20:.0f} MB, "
        f"load {m['load_s']:.1f} s, four renders {m['render_s']:.1f} s"
    )


def test_a_2m_triangle_builtin_mesh_renders_within_2_gb():
    m = _measure("sphere", SPHERE_2M)
    _report("sphere", m)
    assert m["triangles"] >= 2_000_000
    assert m["covered"] > 50_000  # the sphere fills about 40% of the frame
    assert m["peak_rss"] < LIMIT, f"peak RSS {m['peak_rss'] / 2**30:.2f} GB"


def test_a_2m_triangle_mesh_file_loads_and_renders_within_2_gb(tmp_path):
    path = save_mesh(sphere(SPHERE_2M), tmp_path / "sphere_2m.ply")
    m = _measure(str(path))
    _report("PLY file", m)
    assert m["triangles"] >= 2_000_000 and m["covered"] > 0
    assert m["peak_rss"] < LIMIT, f"peak RSS {m['peak_rss'] / 2**30:.2f} GB"


def test_threads_do_not_change_the_image():
    """The suite runs the kernels on one thread (conftest); the app runs them on all."""
    scenes = [
        {"mesh": {"source": "teapot", "resolution": 10}},
        {"mesh": {"source": "torus"}, "camera": look_at([0.3, 2.0, 3.0])},
        {"mesh": {"source": "sphere"}, "camera": look_at([0.0, 0.0, 0.5])},  # inside
    ]
    many = min(4, numba.config.NUMBA_NUM_THREADS)
    for data in scenes:
        data["render"] = {"size": [97, 61]}
        one = render_checked(Scene(data))
        numba.set_num_threads(many)
        try:
            for shading, img in one.items():
                assert np.array_equal(Renderer(Scene(data)).render(shading), img), shading
        finally:
            numba.set_num_threads(1)


@pytest.mark.slow
def test_a_16384_square_export_fits_and_is_written(tmp_path):
    """The schema's largest frame, end to end (about 17 s and 5.4 GB peak on two cores)."""
    out = tmp_path / "huge.png"
    code = (
        "import sys\n"
        "from viewer.__main__ import main\n"
        "status = main(['--screenshot', sys.argv[1], '--size', '16384x16384'])\n"
        "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')]\n"
        "print(status, int(hwm[0].split()[1]) * 1024)\n"
    )
    p = subprocess.run(
        [sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=600
    )
    status, peak = p.stdout.split()
    print(f"\n16384 x 16384 export: status {status}, peak RSS {int(peak) / 2**30:.2f} GB")
    if status == "2":  # refused by the memory guard: one clear line, nothing written
        assert "render.size" in p.stderr and not out.exists()
    else:
        assert status == "0" and out.stat().st_size > 0
