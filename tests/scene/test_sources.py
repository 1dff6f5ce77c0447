"""Mesh sources: the built-in surfaces' geometry, and mesh files good and bad."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from viewer.scene import Scene, sources
from viewer.scene.mesh import build_normals, face_normals, is_closed, signed_volume
from viewer.scene.schema import MeshConfig, SceneError
from viewer.scene.sources import (
    ANALYTIC,
    BUILTINS,
    PARAMETRIC,
    TORUS_R,
    TORUS_r,
    load_file,
    load_mesh,
)

pv = pytest.importorskip("pyvista")


def config(source, **kw):
    return MeshConfig(source=source, **kw)


def directed_edges_unique(triangles):
    t = np.asarray(triangles, np.int64)
    n = int(t.max()) + 1
    keys = t.ravel() * n + t[:, [1, 2, 0]].ravel()
    return len(np.unique(keys)) == len(keys)


# ---------------------------------------------------------------- built-ins
def test_the_names():
    assert set(PARAMETRIC) <= set(BUILTINS) and set(ANALYTIC) <= set(BUILTINS)
    assert {"sphere", "icosphere", "cylinder", "cone", "torus", "plane", "cube"} <= set(ANALYTIC)
    assert "corrugated" in ANALYTIC


@pytest.mark.parametrize("name", BUILTINS)
def test_every_builtin_loads_clean(name):
    mesh = load_mesh(config(name, resolution=12))
    assert mesh.n_triangles > 0 and mesh.name == name
    assert np.all(np.isfinite(mesh.positions))
    assert mesh.triangles.dtype == np.int32 and not mesh.triangles.flags.writeable
    assert not mesh.positions.flags.writeable
    assert mesh.triangles.min() >= 0 and mesh.triangles.max() < mesh.n_vertices
    radius = np.linalg.norm(mesh.positions, axis=1).max()
    if name == "floor":  # large by design: objects stand on it
        assert radius == pytest.approx(sources.FLOOR_HALF * 2**0.5)
    else:
        assert 0.9 < radius < 1.75  # about the unit sphere (the cube: sqrt 3)
    assert (mesh.corner_normals is not None) == (name in ANALYTIC)
    if mesh.corner_normals is not None:
        lengths = np.linalg.norm(mesh.corner_normals, axis=-1)
        np.testing.assert_allclose(lengths, 1.0, atol=1e-9)
    nm = build_normals(mesh, 60.0)
    assert np.all(np.isfinite(nm.normals))


@pytest.mark.parametrize("name", ["sphere", "icosphere", "cylinder", "cone", "torus", "cube"])
def test_solids_are_closed_and_face_outward(name):
    mesh = load_mesh(config(name, resolution=12))
    assert mesh.closed and is_closed(mesh.triangles)
    assert signed_volume(mesh.positions, mesh.triangles) > 0
    if mesh.corner_normals is not None:  # the analytic normals agree with the winding
        fn, _ = face_normals(mesh.positions, mesh.triangles)
        assert np.all(np.einsum("mk,mck->mc", fn, mesh.corner_normals) > 0)


def test_resolution_is_for_parametric_sources_only():
    assert load_mesh(config("sphere", resolution=8)) is load_mesh(config("sphere", resolution=8))
    assert load_mesh(config("sphere", resolution=8)) is not load_mesh(
        config("sphere", resolution=9)
    )
    assert load_mesh(config("cube", resolution=3)) is load_mesh(config("cube", resolution=50))
    assert "cube" not in PARAMETRIC and "airplane" not in PARAMETRIC


def test_sphere_geometry():
    mesh = sources.sphere(32)
    np.testing.assert_allclose(np.linalg.norm(mesh.positions, axis=1), 1.0, atol=1e-12)
    assert mesh.n_vertices == 2 + 15 * 32 and mesh.n_triangles == 2 * 32 * 15
    poles = np.flatnonzero(np.abs(mesh.positions[:, 1]) == 1.0)
    assert len(poles) == 2  # single pole vertices
    nm = build_normals(mesh)
    assert np.all(np.einsum("ij,ij->i", nm.normals, nm.positions) > 0.99)  # outward
    fn, _ = face_normals(mesh.positions, mesh.triangles)
    centroid = mesh.positions[mesh.triangles].mean(1)
    assert np.all(np.einsum("ij,ij->i", fn, centroid) > 0)
    np.testing.assert_allclose(mesh.corner_normals, mesh.positions[mesh.triangles])


@pytest.mark.parametrize(("resolution", "triangles"), [(3, 20), (4, 20), (8, 80), (16, 320)])
def test_icosphere_level_rule(resolution, triangles):
    mesh = sources.icosphere(resolution)
    assert mesh.n_triangles == triangles
    np.testing.assert_allclose(np.linalg.norm(mesh.positions, axis=1), 1.0, atol=1e-12)


def test_torus_satisfies_its_equation():
    assert (TORUS_R, TORUS_r) == (1.0, 0.4)
    mesh = sources.torus(24)
    x, y, z = mesh.positions.T
    np.testing.assert_allclose((np.hypot(x, z) - TORUS_R) ** 2 + y**2, TORUS_r**2, atol=1e-12)
    assert mesh.n_vertices == 24 * 12
    # analytic normal = from the tube's centre circle out to the point
    ring = mesh.positions * [1, 0, 1]
    ring *= TORUS_R / np.linalg.norm(ring, axis=1, keepdims=True)
    expected = (mesh.positions - ring) / TORUS_r
    np.testing.assert_allclose(mesh.corner_normals, expected[mesh.triangles], atol=1e-12)


def test_cylinder_and_cone_geometry():
    cyl = sources.cylinder(10)
    x, y, z = cyl.positions.T
    rim = np.hypot(x, z) > 0.5
    np.testing.assert_allclose(np.hypot(x, z)[rim], 1.0, atol=1e-12)
    assert set(np.round(y, 12)) == {-1.0, 1.0}
    cone = sources.cone(10)
    apex = np.flatnonzero(cone.positions[:, 1] == 1.0)
    assert len(apex) == 1 and np.all(cone.positions[apex, [0, 2]] == 0.0)
    base = cone.positions[:, 1] == -1.0
    assert np.count_nonzero(base) == 11  # the rim and the cap's centre


def test_cube_and_plane():
    cube = sources.cube()
    assert (cube.n_vertices, cube.n_triangles) == (8, 12)
    np.testing.assert_array_equal(np.abs(cube.positions), 1.0)
    plane = sources.plane(5)
    assert plane.n_triangles == 50 and not plane.closed
    np.testing.assert_array_equal(plane.positions[:, 2], 0.0)
    assert plane.positions[:, :2].min() == -1.0 and plane.positions[:, :2].max() == 1.0
    fn, _ = face_normals(plane.positions, plane.triangles)
    np.testing.assert_allclose(fn, np.broadcast_to([0, 0, 1.0], fn.shape))


def test_corrugated_vertex_normals_hide_the_ridges():
    mesh = sources.corrugated(12)
    fn, _ = face_normals(mesh.positions, mesh.triangles)
    assert np.abs(fn[:, 0]).min() > 0.4  # every facet is tilted
    x = mesh.positions[:, 0]
    interior = np.abs(np.abs(x) - 1.0) > 1e-9  # the end columns have facets on one side only
    assert np.count_nonzero(~interior) == 2 * (len(np.unique(mesh.positions[:, 2])))
    crest = np.isclose(mesh.positions[:, 1], mesh.positions[:, 1].max())
    assert crest.any() and (~crest).any()
    for weighting in ("uniform", "area", "angle"):
        nm = build_normals(mesh, 180.0, weighting)
        n = nm.normals[interior]
        np.testing.assert_allclose(n[:, [0, 2]], 0.0, atol=1e-12)
        np.testing.assert_allclose(n[:, 1], 1.0, atol=1e-12)
    # the analytic normals are the facets': what flat shading shows
    np.testing.assert_allclose(mesh.corner_normals[:, 0], fn, atol=1e-12)


# ------------------------------------------------------------------- teapot
@pytest.mark.parametrize("resolution", [3, 6, 16])
def test_teapot_is_whole_and_outward(resolution):
    mesh = sources.teapot(resolution)
    assert mesh.n_triangles > 32 * resolution**2  # minus the dropped pole slivers
    assert np.all(np.isfinite(mesh.positions))
    assert directed_edges_unique(mesh.triangles)  # consistently oriented where it joins
    assert signed_volume(mesh.positions, mesh.triangles) > 0
    # merged: only the lid's rim, the pot's rim and the tubes' ends stay open
    t = mesh.triangles.astype(np.int64)
    n = mesh.n_vertices
    edges = np.sort(np.stack([t.ravel(), t[:, [1, 2, 0]].ravel()], 1), 1)
    _, counts = np.unique(edges[:, 0] * n + edges[:, 1], return_counts=True)
    assert set(counts) == {1, 2} and np.count_nonzero(counts == 1) == 16 * resolution
    nm = build_normals(mesh, 180.0)
    assert np.all(np.isfinite(nm.normals))
    # most normals point away from the centre; the rest are honest: the inner
    # half of the rim's lip, of the handle and spout tubes, the knob's underside
    outward = np.einsum("ij,ij->i", nm.normals, nm.positions) > 0
    assert outward.mean() > 0.75
    np.testing.assert_allclose(np.linalg.norm(mesh.positions, axis=1).max(), 1.25)


def test_teapot_is_y_up_with_the_lid_on_top():
    mesh = sources.teapot(8)
    lo, hi = mesh.positions.min(0), mesh.positions.max(0)
    np.testing.assert_allclose((lo + hi) / 2, 0.0, atol=1e-12)
    assert hi[0] - lo[0] > hi[1] - lo[1]  # wider (spout to handle) than tall
    top = int(np.argmax(mesh.positions[:, 1]))
    assert abs(mesh.positions[top, 0]) < 0.2 and abs(mesh.positions[top, 2]) < 1e-9  # the knob
    nm = build_normals(mesh, 180.0)
    assert nm.normals[top, 1] > 0.99


def test_teapot_analytic_normals_agree_with_computed():
    mesh = sources.teapot(12)
    fn, _ = face_normals(mesh.positions, mesh.triangles)
    agree = np.einsum("mk,mck->mc", fn, mesh.corner_normals)
    assert np.mean(agree > 0.9) > 0.97 and agree.min() > 0.0
    nm = build_normals(mesh, mode="analytic")
    assert np.all(np.isfinite(nm.normals))


# --------------------------------------------------------- pyvista examples
@pytest.mark.parametrize("name", ["airplane", "ant", "nut"])
def test_bundled_examples_are_centred_and_scaled(name):
    mesh = load_mesh(config(name))
    lo, hi = mesh.positions.min(0), mesh.positions.max(0)
    np.testing.assert_allclose((lo + hi) / 2, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(mesh.positions, axis=1).max(), 1.0)
    assert mesh.corner_normals is None


# -------------------------------------------------------------------- files
def triangulated_sphere():
    return pv.Sphere(theta_resolution=10, phi_resolution=8).triangulate()


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl", ".vtp", ".vtk"])
def test_file_round_trip(tmp_path, suffix):
    surface = triangulated_sphere()
    path = tmp_path / f"ball{suffix}"
    surface.save(path)
    mesh = load_file(path)
    assert mesh.n_triangles == surface.n_cells
    assert mesh.name == path.name and mesh.closed
    lo, hi = np.array(surface.bounds).reshape(3, 2).T
    np.testing.assert_allclose(mesh.positions.min(0), lo, atol=1e-6)  # not rescaled
    np.testing.assert_allclose(mesh.positions.max(0), hi, atol=1e-6)


def test_file_normals_and_mode_file(tmp_path):
    surface = triangulated_sphere()
    assert "Normals" in surface.point_data
    surface.save(tmp_path / "ball.ply")
    mesh = load_mesh(config("ball.ply", normals="file"), tmp_path)
    assert mesh.file_normals is not None
    nm = build_normals(mesh, mode="file")
    np.testing.assert_allclose(np.linalg.norm(nm.normals, axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(nm.normals, nm.positions / 0.5, atol=1e-4)
    # STL stores no vertex normals: asking for them names the key and the choices
    surface.save(tmp_path / "ball.stl")
    with pytest.raises(SceneError, match=r"^mesh.normals = 'file': ball.stl has no normals"):
        load_mesh(config("ball.stl", normals="file"), tmp_path)
    with pytest.raises(SceneError, match=r"^mesh.normals = 'analytic'"):
        load_mesh(config("ball.stl", normals="analytic"), tmp_path)


def test_polygons_are_fan_triangulated(tmp_path):
    quads = pv.Plane(i_resolution=3, j_resolution=2)  # 6 quads
    mixed = quads.merge(pv.Triangle()).clean()
    assert mixed.n_cells == 7 and set(mixed.faces[[0, 5 * 6]]) == {4, 3}
    for binary in (True, False):
        path = tmp_path / f"mixed{binary}.ply"
        mixed.save(path, binary=binary)
        assert load_file(path).n_triangles == 6 * 2 + 1
    obj = tmp_path / "quad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nf 1 2 3 5 4\n")
    mesh = load_file(obj)
    np.testing.assert_array_equal(mesh.triangles, [[0, 1, 2], [0, 2, 4], [0, 4, 3]])


def test_relative_paths_resolve_against_base_dir_and_reload_when_changed(tmp_path):
    sub = tmp_path / "scenes"
    sub.mkdir()
    triangulated_sphere().save(tmp_path / "ball.obj")
    first = load_mesh(config("../ball.obj"), sub)
    assert load_mesh(config(str(tmp_path / "ball.obj"))) is first  # same file, same cache entry
    pv.Cube().triangulate().save(tmp_path / "ball.obj")
    stat = (tmp_path / "ball.obj").stat()
    os.utime(tmp_path / "ball.obj", ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    second = load_mesh(config("../ball.obj"), sub)
    assert second is not first and second.n_triangles == 12


# --------------------------------------------------------------- bad input
def ply_header(n_vertices, n_faces, fmt="ascii"):
    return (
        f"ply\nformat {fmt} 1.0\nelement vertex {n_vertices}\nproperty float x\n"
        f"property float y\nproperty float z\nelement face {n_faces}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )


def write_bad(tmp_path, case):
    """A bad file for each case; returns its name."""
    good = triangulated_sphere()
    if case == "garbage.ply":
        (tmp_path / case).write_bytes(bytes(range(256)) * 4)
    elif case == "garbage.obj":
        (tmp_path / case).write_text("this is not\na mesh at all\n")
    elif case == "garbage.stl":
        (tmp_path / case).write_bytes(b"\x00\x01garbage" * 50)
    elif case == "empty.obj":
        (tmp_path / case).write_text("")
    elif case in ("truncated.ply", "truncated_faces.ply", "truncated_ascii.ply", "truncated.stl"):
        full = tmp_path / ("full" + Path(case).suffix)
        good.save(full, binary=case != "truncated_ascii.ply")
        data = full.read_bytes()
        cut = {"truncated.ply": 0.5, "truncated_faces.ply": 0.97}.get(case, 0.6)
        (tmp_path / case).write_bytes(data[: int(len(data) * cut)])
    elif case == "truncated.vtp":
        good.save(tmp_path / "full.vtp")
        data = (tmp_path / "full.vtp").read_bytes()
        (tmp_path / case).write_bytes(data[: len(data) // 2])
    elif case == "points.obj":
        (tmp_path / case).write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    elif case == "lines.obj":
        (tmp_path / case).write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n")
    elif case == "lines.vtp":
        pv.Line((0, 0, 0), (1, 0, 0), resolution=4).save(tmp_path / case)
    elif case == "index.obj":
        (tmp_path / case).write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n")
    elif case == "index.ply":
        (tmp_path / case).write_text(ply_header(3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    elif case == "nan.obj":
        (tmp_path / case).write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    elif case == "inf.ply":
        (tmp_path / case).write_text(ply_header(3, 1) + "0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n")
    elif case == "mesh.xyz":
        (tmp_path / case).write_text("0 0 0\n")
    elif case == "folder":
        (tmp_path / case).mkdir()
    return case


BAD = [
    "garbage.ply",
    "garbage.obj",
    "garbage.stl",
    "empty.obj",
    "truncated.ply",
    "truncated_faces.ply",
    "truncated_ascii.ply",
    "truncated.stl",
    "truncated.vtp",
    "points.obj",
    "lines.obj",
    "lines.vtp",
    "index.obj",
    "index.ply",
    "nan.obj",
    "inf.ply",
    "mesh.xyz",
    "folder",
]


@pytest.mark.parametrize("case", BAD)
def test_bad_files_are_one_line_scene_errors(tmp_path, case, capfd):
    name = write_bad(tmp_path, case)
    with pytest.raises(SceneError) as info:
        load_mesh(config(name), tmp_path)
    message = str(info.value)
    assert message.startswith(f"mesh.source = {name!r}: ")
    assert "allowed" in message and "\n" not in message
    out, err = capfd.readouterr()
    assert "ERR" not in err and "Error" not in err and "rror" not in out  # VTK kept quiet


@pytest.mark.parametrize("case", ["index.obj", "nan.obj", "points.obj", "truncated.ply"])
def test_bad_files_say_what_is_wrong(tmp_path, case):
    expect = {
        "index.obj": "index 8",
        "nan.obj": "NaN or infinite",
        "points.obj": "no faces",
        "truncated.ply": "truncated",
    }[case]
    with pytest.raises(SceneError, match=expect):
        load_mesh(config(write_bad(tmp_path, case)), tmp_path)


def test_unknown_name_lists_the_builtins(tmp_path):
    with pytest.raises(SceneError) as info:
        load_mesh(config("foo"), tmp_path)
    message = str(info.value)
    assert message.startswith("mesh.source = 'foo': not a built-in (sphere, icosphere, ")
    assert "no such file" in message and all(b in message for b in BUILTINS)


def test_scene_rejects_bad_meshes_and_unavailable_normals(tmp_path):
    with pytest.raises(SceneError, match=r"mesh\.source = 'nope\.obj'"):
        Scene({"mesh": {"source": "nope.obj"}}, base_dir=tmp_path)
    with pytest.raises(SceneError, match=r"mesh\.normals = 'file': sphere has no normals"):
        Scene({"mesh": {"source": "sphere", "normals": "file"}})
    with pytest.raises(SceneError, match=r"mesh\.normals = 'analytic': airplane"):
        Scene({"mesh": {"source": "airplane", "normals": "analytic"}})
    Scene({"mesh": {"source": "torus", "normals": "analytic"}})


def test_import_scene_and_builtins_do_not_load_vtk():
    code = (
        "import sys; import viewer.scene; from viewer.scene.sources import load_mesh; "
        "from viewer.scene.mesh import build_normals; from viewer.scene.schema import MeshConfig; "
        "[build_normals(load_mesh(MeshConfig(source=s)), 60.0) for s in "
        "('sphere', 'teapot', 'cylinder', 'corrugated')]; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('pyvista', 'vtk', 'vtkmodules')]; "
        "assert not bad, bad"
    )
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root, timeout=120)


def test_resolution_is_clamped_not_exploding():
    assert sources.icosphere_level(4096) == sources.ICOSPHERE_MAX_LEVEL == 8
    assert [sources.icosphere_level(r) for r in (3, 5, 6, 8, 11, 12, 16, 32)] == [
        0,
        0,
        1,
        1,
        1,
        2,
        2,
        3,
    ]
    assert sources.MAX_RESOLUTION["teapot"] == 128
    assert sources._clamp("plane", 4096) == 1024


def test_the_floor_is_a_large_plane_at_y_0_facing_up():
    mesh = load_mesh(config("floor", resolution=6))
    p, t = mesh.positions, mesh.triangles
    assert mesh.n_triangles == 2 * 6 * 6 and not mesh.closed
    assert np.all(p[:, 1] == 0.0)
    assert p[:, 0].min() == p[:, 2].min() == -sources.FLOOR_HALF
    assert p[:, 0].max() == p[:, 2].max() == sources.FLOOR_HALF
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    assert np.all(n[:, 1] > 0.0) and np.all(n[:, [0, 2]] == 0.0)  # counter-clockwise from above
    np.testing.assert_array_equal(mesh.corner_normals, np.broadcast_to([0, 1, 0], (72, 3, 3)))
