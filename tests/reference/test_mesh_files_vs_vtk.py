"""Mesh files from the wild against the VTK reference, drawn from the same welded normals.

The reference never computes normals: it is handed the software
renderer's normal mesh (``viewer.render.geometry.world_mesh``). For a file
with UV or normal seams that mesh must be the *welded* one, smooth across
the seams; these tests check that the reference gets it (one vertex per
file position) and that the two images agree within the tolerances of
``test_vs_software.py``: interior pixels within 1 level, mean <= 0.05,
object masks differing on <= 0.05 % of the pixels.
"""

from __future__ import annotations

import numpy as np
import pytest

import viewer
import viewer.reference.plotter as ref_plotter
from tests.scene.meshfile_writers import (
    sphere_strips,
    uv_sphere,
    write_cube_obj,
    write_ply,
    write_sphere_obj,
)
from viewer.analysis import compare
from viewer.render.pipeline import render as render_software

SIZE = [160, 120]
BG = [0.05, 0.05, 0.1]
N_SPHERE = len(uv_sphere()[0])


def _uv_seams(d):
    return write_sphere_obj(d / "uv.obj", uv=True)


def _corner_normals(d):
    return write_sphere_obj(d / "vn.obj", uv=True, normals="corner")


def _quads_negative(d):
    return write_sphere_obj(d / "quads.obj", uv=True, normals="vertex", negative=True)


def _strips(d):
    pos, records = sphere_strips()
    return write_ply(d / "strips.ply", "binary_little_endian", pos, strips=records)


FILES = {
    "obj-uv-seams": (_uv_seams, N_SPHERE),
    "obj-per-corner-vn": (_corner_normals, N_SPHERE),
    "obj-quads-negative-indices": (_quads_negative, N_SPHERE),
    "ply-tristrips": (_strips, N_SPHERE),
}


@pytest.fixture
def fed(monkeypatch):
    """What the reference was given: [(positions, triangles, normals)] per geometry build."""
    seen = []
    real = ref_plotter._world_mesh

    def spy(scene):
        out = real(scene)
        seen.append(out)
        return out

    monkeypatch.setattr(ref_plotter, "_world_mesh", spy)
    return seen


def _scene(path, **render):
    return viewer.load_scene(
        {
            "mesh": {"source": str(path)},
            "camera": {"position": [1.5, 2.0, 4.0]},
            "render": {"size": SIZE, "background": BG, **render},
        }
    )


@pytest.mark.parametrize("name", FILES)
def test_phong_of_a_mesh_file_matches_vtk_from_the_welded_normals(name, tmp_path, fed):
    write, n_vertices = FILES[name]
    s = _scene(write(tmp_path), shading="phong", illumination="phong")
    ours = render_software(s)
    ref = viewer.render_reference(s, "phong")
    positions, _, normals = fed[-1]
    assert len(positions) == n_vertices  # welded: one vertex per position of the file
    # smooth normals: the sphere's own, within 3 degrees (face normals would be 8+ off)
    radial = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", normals, radial).min() > np.cos(np.radians(3))
    c = compare(ours, ref, background=BG)
    print(f"{name}: {c.summary()}")
    assert c.inside.pixels > 1000
    assert c.inside.max <= 1 and c.inside.mean <= 0.05, c.summary()
    assert c.coverage_fraction <= 0.0005, c.summary()


@pytest.mark.parametrize("name", ["obj-uv-seams", "ply-tristrips"])
def test_gouraud_of_a_mesh_file_matches_true_gouraud(name, tmp_path):
    s = _scene(FILES[name][0](tmp_path), shading="gouraud")
    c = compare(render_software(s), viewer.render_reference(s, "true-gouraud"), background=BG)
    print(f"{name}: {c.summary()}")
    assert c.inside.pixels > 1000
    assert c.inside.max <= 1, c.summary()
    assert c.coverage_fraction <= 0.0005, c.summary()


def test_the_reference_splits_a_seamed_cube_only_at_its_creases(tmp_path, fed):
    path = write_cube_obj(tmp_path / "cube.obj", uv=True)
    for crease, vertices in ((60.0, 24), (180.0, 8)):
        s = viewer.load_scene(
            {
                "mesh": {"source": str(path), "crease_angle": crease},
                "camera": {"position": [3.0, 4.0, 5.0]},
                "render": {"size": SIZE, "background": BG, "shading": "phong"},
            }
        )
        c = compare(render_software(s), viewer.render_reference(s, "phong"), background=BG)
        assert len(fed[-1][0]) == vertices
        assert c.inside.pixels > 1000 and c.inside.max <= 1, c.summary()
