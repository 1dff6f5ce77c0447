"""Decimation for large meshes: the threshold, the result, progress and cancelling (no Qt)."""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest

import viewer.decimate as dec
from viewer.decimate import (
    DecimationCancelled,
    decimate,
    decimate_file,
    needs_decimation,
    save_mesh,
    target_reduction,
)
from viewer.render.pipeline import Renderer
from viewer.scene import Scene, SceneError
from viewer.scene.sources import load_file, sphere, torus


@pytest.fixture(scope="module")
def big_sphere():
    return sphere(256)  # 65k triangles: big enough to show progress, quick to decimate


def test_the_threshold_is_a_setting(monkeypatch):
    assert needs_decimation(dec.LARGE_MESH_TRIANGLES + 1)
    assert not needs_decimation(dec.LARGE_MESH_TRIANGLES)
    assert needs_decimation(sphere(16), threshold=100) and not needs_decimation(sphere(16))
    monkeypatch.setattr(dec, "LARGE_MESH_TRIANGLES", 50)
    assert needs_decimation(sphere(16))  # read at call time


def test_target_reduction():
    assert target_reduction(1000, 250) == pytest.approx(0.75)
    assert target_reduction(100, 250) == 0.0
    with pytest.raises(SceneError, match="at least 1 triangle"):
        target_reduction(100, 0)


def test_decimate_keeps_the_shape_with_about_the_target_count(big_sphere):
    small = decimate(big_sphere, 4000)
    assert abs(small.n_triangles - 4000) <= 0.05 * 4000
    assert small.closed and small.triangles.min() >= 0
    assert small.triangles.max() < small.n_vertices
    assert np.isfinite(small.positions).all()
    radius = np.linalg.norm(small.positions, axis=1)
    assert np.abs(radius - 1.0).max() < 0.02  # still the unit sphere
    assert small.file_normals is None and small.corner_normals is None
    assert big_sphere.n_triangles == 65024  # the input is untouched


def test_progress_goes_from_0_to_1_and_never_back(big_sphere):
    seen: list[float] = []
    decimate(big_sphere, 4000, seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and len(seen) > 3
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert all(b >= a for a, b in itertools.pairwise(seen))


def test_cancelling_raises_and_reports_no_more(big_sphere):
    seen: list[float] = []

    def cancel_soon(fraction: float) -> bool:
        seen.append(fraction)
        return fraction < 0.2

    with pytest.raises(DecimationCancelled):
        decimate(big_sphere, 4000, cancel_soon)
    assert 1.0 not in seen and sum(f >= 0.2 for f in seen) == 1


def test_a_mesh_already_small_enough_comes_back_as_is():
    seen: list[float] = []
    m = torus(12)
    assert decimate(m, 10_000, seen.append) is m and seen == [0.0, 1.0]


def test_decimate_file_writes_a_mesh_the_scene_can_load(tmp_path, big_sphere):
    src = save_mesh(big_sphere, tmp_path / "big.ply")
    seen: list[float] = []
    out = decimate_file(src, tmp_path / "small.ply", 3000, seen.append)
    assert out == tmp_path / "small.ply"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.ply", "small.ply"]
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert all(b >= a for a, b in itertools.pairwise(seen))
    small = load_file(out)
    assert abs(small.n_triangles - 3000) <= 150 and small.closed
    scene = Scene({"mesh": {"source": str(out)}, "render": {"size": [48, 48]}})
    img = Renderer(scene).render()
    assert (img.sum(axis=2) > 0).sum() > 500


def textured(source, size=96) -> np.ndarray:
    """The uv-grid on ``source`` lit by ambient light alone: each pixel is its texel."""
    return Renderer(Scene({
        "mesh": {"source": str(source)},
        "material": {"texture": "uv-grid", "texture_filter": "nearest", "ambient": 1.0,
                     "diffuse": 0.0, "specular": 0.0},
        "camera": {"position": [0.0, 0.0, 3.2], "view_angle": 30.0},
        "render": {"size": [size, size], "shading": "phong"},
    })).render()  # fmt: skip


def test_a_textured_file_keeps_its_texture_coordinates_when_decimated(tmp_path):
    from dataclasses import replace

    from viewer.scene.uv import builtin_uv

    # a sphere whose file carries (u, v), seam included (the built-in's parametrisation)
    mesh = replace(sphere(128), file_corner_uv=builtin_uv("sphere", 128))
    src = save_mesh(mesh, tmp_path / "scan.ply")
    np.testing.assert_allclose(load_file(src).file_corner_uv, mesh.file_corner_uv, atol=1e-7)
    out = decimate_file(src, tmp_path / "small.ply", 4000)
    small = load_file(out)
    assert small.file_corner_uv is not None and abs(small.n_triangles - 4000) <= 200
    # no triangle spans the seam: every corner near its first (but at the poles, where the
    # azimuth u is singular and a pole's own triangles span all of it)
    p = small.positions[small.triangles]
    away = (np.abs(p[..., 1]) < 0.9 * np.linalg.norm(p, axis=-1)).all(axis=1)
    spread = np.abs(small.file_corner_uv - small.file_corner_uv[:, :1])[away].max()
    assert away.mean() > 0.8 and spread < 0.1
    before, after = textured(src), textured(out)
    covered = (before.sum(axis=2) > 0) & (after.sum(axis=2) > 0)
    diff = np.abs(before.astype(int) - after.astype(int)).max(axis=2)[covered]
    # the same texels, but at cell edges and digits (the surface moved by decimation)
    assert covered.sum() > 4000 and np.mean(diff > 12) < 0.02  # measured 0.003
    # without them (what the copy had before) the textured scene could not use it at all
    plain = save_mesh(replace(small, file_corner_uv=None), tmp_path / "plain.ply")
    with pytest.raises(SceneError, match="has no texture coordinates"):
        textured(plain)


def test_decimate_file_of_a_bad_file_writes_nothing(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("not a mesh\n")
    with pytest.raises(SceneError, match=r"mesh\.source"):
        decimate_file(bad, tmp_path / "out.ply")
    assert [p.name for p in tmp_path.iterdir()] == ["bad.obj"]


def test_save_mesh_into_a_missing_folder(tmp_path):
    with pytest.raises(SceneError, match="cannot write there"):
        save_mesh(torus(8), tmp_path / "nowhere" / "t.ply")


def test_importing_it_pulls_in_neither_qt_nor_vtk():
    code = (
        "import sys, viewer.decimate\n"
        "bad = [m for m in ('PySide6', 'pyvista', 'vtkmodules') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
