"""Mesh files from the wild: UV and normal seams, per-corner normals, polygons, strips.

Every file is written by the test (``tests/scene/meshfile_writers.py``)
with exactly known geometry. What must hold:

- the topology is the file's own: an OBJ's vertex count after reading is its
  count of ``v`` lines, however many ``vt``/``vn`` seams it has (VTK's
  reader splits them, which the tests check first so they cannot pass
  vacuously), and coincident vertices of other formats are welded;
- computed normals are smooth across those seams (the Phong image of a
  seamed file is the image of the same surface without seams) while
  ``mesh.crease_angle`` still splits real creases;
- ``normals = "file"`` honours the file's normals corner by corner;
- negative indices, quads and polygons read as their absolute, triangulated
  equivalents; triangle strips (ASCII, binary either endian, -1 restarts,
  degenerate joins) give the triangles of the equivalent face list, wound
  the same way.
"""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from tests.scene.meshfile_writers import (
    CUBE_V,
    canonical,
    cube_quads,
    grid,
    grid_strips,
    uv_sphere,
    write_cube_obj,
    write_ply,
    write_sphere_obj,
)
from viewer.render.pipeline import render as render_software
from viewer.scene import SceneError, sources
from viewer.scene.mesh import build_normals, face_normals, signed_volume
from viewer.scene.schema import MeshConfig
from viewer.scene.sources import load_file, load_mesh
from viewer.scene.weld import weld

pv = pytest.importorskip("pyvista")

N_SPHERE = len(uv_sphere()[0])  # 16 x 7 ring vertices + 2 poles = 114


def vtk_points(path) -> int:
    """How many points VTK's own reader makes of the file (the split it used to show)."""
    return pv.read(str(path)).n_points


def image(path, shading="phong", **mesh):
    scene = viewer.load_scene(
        {
            "mesh": {"source": str(path), **mesh},
            "render": {"size": [96, 96], "shading": shading, "background": [0.05, 0.05, 0.1]},
        }
    )
    return render_software(scene).astype(int)


# ------------------------------------------------------------- UV seams
@pytest.mark.parametrize("normals", [None, "corner", "vertex"])
def test_a_seamed_obj_keeps_the_files_vertex_count(tmp_path, normals):
    path = write_sphere_obj(tmp_path / "seamed.obj", uv=True, normals=normals)
    assert vtk_points(path) > 2 * N_SPHERE  # VTK cuts it open along every seam
    mesh = load_file(path)
    assert mesh.n_vertices == N_SPHERE and mesh.closed
    assert signed_volume(mesh.positions, mesh.triangles) > 0  # facing outward
    nm = build_normals(mesh)  # computed, crease 180
    assert len(nm.positions) == N_SPHERE
    # smooth: each vertex normal within 3 degrees of the sphere's own normal
    assert np.einsum("ij,ij->i", nm.normals, nm.positions).min() > np.cos(np.radians(3))


def test_computed_normals_of_a_seamed_file_are_those_of_the_seamless_surface(tmp_path):
    seamed = load_file(write_sphere_obj(tmp_path / "seamed.obj", uv=True, normals="corner"))
    plain = load_file(write_sphere_obj(tmp_path / "plain.obj", uv=False))
    np.testing.assert_array_equal(seamed.positions, plain.positions)
    np.testing.assert_array_equal(seamed.triangles, plain.triangles)
    for crease in (180.0, 60.0):
        a, b = build_normals(seamed, crease), build_normals(plain, crease)
        np.testing.assert_array_equal(a.normals, b.normals)


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_phong_and_gouraud_of_a_seamed_file_are_smooth(tmp_path, shading):
    seamed = write_sphere_obj(tmp_path / "seamed.obj", uv=True, normals="corner")
    plain = write_sphere_obj(tmp_path / "plain.obj", uv=False)
    smooth = image(seamed, shading)
    lit = smooth.sum(axis=-1) > 60
    assert lit.sum() > 2000
    assert np.abs(smooth - image(plain, shading)).max() <= 1
    # and clearly not flat shading: the facets of a 16-segment sphere show
    flat = image(seamed, "flat")
    diff = np.abs(smooth - flat).max(axis=-1)[lit]
    assert diff.max() >= 30 and np.mean(diff >= 4) > 0.5  # measured: 42-108 and 0.78-0.82


def test_crease_angle_still_splits_a_real_crease_under_uv_seams(tmp_path):
    path = write_cube_obj(tmp_path / "cube.obj", uv=True)
    assert vtk_points(path) == 24  # VTK: one point per corner, whatever the crease
    mesh = load_file(path)
    assert mesh.n_vertices == 8 and mesh.n_triangles == 12 and mesh.closed
    split = build_normals(mesh, crease_angle=60.0)
    assert len(split.positions) == 24  # three normals per corner: the faces'
    fn = split.face_normals
    for k in range(3):
        np.testing.assert_allclose(split.normals[split.triangles[:, k]], fn, atol=1e-12)
    rounded = build_normals(mesh, crease_angle=180.0)
    assert len(rounded.positions) == 8
    np.testing.assert_allclose(np.abs(rounded.normals), np.full((8, 3), 1 / np.sqrt(3)), atol=1e-12)


# ----------------------------------------------------- per-corner normals
def test_file_normals_are_honoured_per_corner(tmp_path):
    path = write_cube_obj(tmp_path / "hard.obj", uv=False, face_normals=True)
    mesh = load_mesh(MeshConfig(source=str(path), normals="file"))
    assert mesh.n_vertices == 8 and mesh.has_file_normals
    nm = build_normals(mesh, mode="file")
    assert len(nm.positions) == 24  # the file's hard edges: one vertex per (corner, vn)
    for k in range(3):
        np.testing.assert_allclose(nm.normals[nm.triangles[:, k]], nm.face_normals, atol=1e-12)
    # while computed normals ignore the file's normal seams
    assert len(build_normals(mesh, 180.0).positions) == 8


def test_equal_file_normals_at_a_vertex_share_one_vertex(tmp_path):
    # one vn per face corner (normal-index seams everywhere), all equal to the sphere's
    mesh = load_file(write_sphere_obj(tmp_path / "vn.obj", uv=True, normals="corner"))
    nm = build_normals(mesh, mode="file")
    assert len(nm.positions) == N_SPHERE
    np.testing.assert_allclose(nm.normals, nm.positions, atol=1e-12)


def test_file_normals_are_available_only_when_every_corner_has_one(tmp_path):
    path = tmp_path / "some.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\n")
    mesh = load_file(path)
    assert not mesh.has_file_normals and mesh.n_triangles == 2
    with pytest.raises(SceneError, match="no normals stored in the file"):
        load_mesh(MeshConfig(source=str(path), normals="file"))


# ------------------------------------------------ indices, quads, polygons
def test_negative_indices_read_as_their_absolute_equivalents(tmp_path):
    for normals in (None, "corner", "vertex"):
        rel = load_file(write_sphere_obj(tmp_path / "rel.obj", normals=normals, negative=True))
        ab = load_file(write_sphere_obj(tmp_path / "abs.obj", normals=normals, negative=False))
        np.testing.assert_array_equal(rel.triangles, ab.triangles)
        np.testing.assert_array_equal(rel.positions, ab.positions)
        if normals:
            np.testing.assert_array_equal(rel.file_corner_normals, ab.file_corner_normals)
        sources.clear_cache()


def test_negative_indices_count_back_from_the_face_not_the_file(tmp_path):
    # each face refers to the three vertices written just before it
    path = tmp_path / "interleaved.obj"
    path.write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nv 2 1 0\nv 1 2 0\nf -3 -2 -1\nf 2 -3 3\n"
    )
    np.testing.assert_array_equal(load_file(path).triangles, [[0, 1, 2], [3, 4, 5], [1, 3, 2]])


def test_quads_and_polygons_are_fanned_keeping_their_winding(tmp_path):
    sphere = load_file(write_sphere_obj(tmp_path / "quads.obj", quads=True))
    split = load_file(write_sphere_obj(tmp_path / "tris.obj", quads=False))
    np.testing.assert_array_equal(sphere.triangles, split.triangles)  # c0 c1 c2, c0 c2 c3
    assert sphere.closed and sphere.n_triangles == 2 * 16 * 7

    # a planar pentagon, a hexagon and a quad, counter-clockwise seen from +z
    path = tmp_path / "polygons.obj"
    ring = [(np.cos(a), np.sin(a), 0.0) for a in np.linspace(0, 2 * np.pi, 6)[:-1]]
    hexagon = [(3 + np.cos(a), np.sin(a), 0.0) for a in np.linspace(0, 2 * np.pi, 7)[:-1]]
    quad = [(6, 0, 0), (7, 0, 0), (7, 1, 0), (6, 1, 0)]
    verts = ring + hexagon + quad
    text = "".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in verts)
    text += "f 1 2 3 4 5\nf 6 7 8 9 10 11\nf\t12 13 14 \\\n 15\n"  # a tab, a continued line
    path.write_text(text)
    mesh = load_file(path)
    assert mesh.n_triangles == 3 + 4 + 2
    fn, area = face_normals(mesh.positions, mesh.triangles)
    np.testing.assert_allclose(fn, np.tile([0.0, 0.0, 1.0], (9, 1)), atol=1e-12)
    pentagon, hex_area = 5 / 2 * np.sin(2 * np.pi / 5), 6 / 2 * np.sin(2 * np.pi / 6)
    np.testing.assert_allclose(area.sum(), pentagon + hex_area + 1.0, rtol=1e-12)
    assert mesh.triangles[:3, 0].tolist() == [0, 0, 0]  # fanned from the first corner


def test_a_file_may_mix_corner_forms(tmp_path):
    path = tmp_path / "mixed.obj"
    path.write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n"
        "f 1 2 3\nf 1/1 3/1 4/1\nf 1//1 4//1 5//1\nf 1/1/1 5/1/1 2/1/1\n"
    )
    mesh = load_file(path)
    np.testing.assert_array_equal(mesh.triangles, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    assert not mesh.has_file_normals  # the first two faces name none


def test_the_text_may_be_written_loosely(tmp_path):
    # CRLF, tabs, runs of blanks, leading and trailing blanks, comments at the end of a
    # line, a w and r g b colours after the coordinates, vn written as "vn\tx y z"
    path = tmp_path / "loose.obj"
    path.write_bytes(
        b"# exported by hand\r\n  v 0 0 0 1\r\nv\t1  0 0   # the second\r\n"
        b"v 0 1 0 0.5 0.5 0.5\r\nvn\t0 0 1\r\n\r\nf  1//1   2//1 3//1  \r\n"
    )
    mesh = load_file(path)
    np.testing.assert_array_equal(mesh.positions, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.triangles, [[0, 1, 2]])
    np.testing.assert_array_equal(mesh.file_corner_normals, np.tile([0.0, 0, 1], (1, 3, 1)))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("v 0 0 0\nv 1 0 0\nv\nf 1 2 3\n", "line 3: a vertex needs three numbers, got 'v'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "line 4: a face needs at least 3 corners"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "line 4: vertex index -4 counts back past"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "line 4: vertex index 0"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n", "normal index 1 (2 in"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "line 4: cannot read the face corner 'x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n", "line 3: a vertex needs three numbers"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/2/3/4 2 3\n", "cannot read the face corner"),
    ],
)
def test_bad_obj_lines_are_named_in_one_line(tmp_path, text, needle):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(SceneError) as info:
        load_mesh(MeshConfig(source="bad.obj"), tmp_path)
    message = str(info.value)
    assert message.startswith("mesh.source = 'bad.obj': bad.obj, ") and needle in message
    assert "allowed: " in message and "\n" not in message


# ------------------------------------------------------------ welding
def test_coincident_vertices_of_other_formats_are_welded(tmp_path):
    # the sphere written as a PLY whose every face has its own three vertices
    pos, corners, _, _ = uv_sphere()
    tris = [t for f in corners for t in ([f] if len(f) == 3 else [f[:3], [f[0], f[2], f[3]]])]
    soup = np.array([pos[v] for t in tris for v in t])
    faces = np.arange(len(soup)).reshape(-1, 3).tolist()
    path = write_ply(tmp_path / "soup.ply", "binary_little_endian", soup, faces=faces)
    assert vtk_points(path) == 3 * len(tris)
    mesh = load_file(path)
    assert mesh.n_vertices == N_SPHERE and mesh.closed
    nm = build_normals(mesh)
    assert len(nm.positions) == N_SPHERE
    assert np.einsum("ij,ij->i", nm.normals, nm.positions / np.linalg.norm(nm.positions, axis=1,
                     keepdims=True)).min() > np.cos(np.radians(3))  # fmt: skip


def test_welding_keeps_per_vertex_normals_that_agree_and_corners_that_do_not(tmp_path):
    quads = cube_quads()
    # 24 vertices, one per (face, corner), each with its face's normal: a hard-edged cube
    pos = np.array([CUBE_V[v] for q in quads for v in q], float)
    normals = np.repeat(np.array([np.sign(np.sum(pos[4 * f : 4 * f + 4], 0)) / 1.0
                                  for f in range(6)]), 4, axis=0)  # fmt: skip
    faces = [[4 * f + k for k in range(4)] for f in range(6)]
    hard = load_file(write_ply(tmp_path / "hard.ply", "ascii", pos, faces=faces, normals=normals))
    assert hard.n_vertices == 8 and hard.file_normals is None
    assert hard.file_corner_normals is not None
    assert len(build_normals(hard, mode="file").positions) == 24
    # the same cube with smooth normals (one per position) keeps them per vertex
    smooth_n = pos / np.sqrt(3)
    smooth = load_file(write_ply(tmp_path / "smooth.ply", "ascii", pos, faces=faces,
                                 normals=smooth_n))  # fmt: skip
    assert smooth.n_vertices == 8 and smooth.file_normals is not None
    np.testing.assert_allclose(build_normals(smooth, mode="file").normals,
                               smooth.positions / np.sqrt(3), atol=1e-6)  # fmt: skip


def test_weld_merges_exact_copies_only_and_keeps_the_order():
    p = [[0.0, 0, 0], [-0.0, 0, 0], [1, 2, 3], [1, 2, 3 + 1e-15], [1, 2, 3], [5, 5, 5]]
    w = weld(p, [[0, 2, 5], [1, 3, 4]])
    np.testing.assert_array_equal(w.positions, [[0, 0, 0], [1, 2, 3], [1, 2, 3 + 1e-15], [5, 5, 5]])
    np.testing.assert_array_equal(w.vertex, [0, 0, 1, 2, 1, 3])
    np.testing.assert_array_equal(w.triangles, [[0, 1, 3], [0, 2, 1]])
    assert w.merged == 2
    same = weld(np.eye(3), [[0, 1, 2]])
    assert same.merged == 0 and same.positions.shape == (3, 3)


# ---------------------------------------------------------------- strips
@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("join", ["restart", "records", "degenerate"])
@pytest.mark.parametrize("types", [("int", "int"), ("uint", "uint"), ("ushort", "uint")])
def test_triangle_strips_give_the_triangles_of_the_face_list(tmp_path, fmt, join, types):
    rows, cols = 4, 6
    pos, tris = grid(rows, cols)
    strips = grid_strips(rows, cols, join)
    a = load_file(write_ply(tmp_path / "strips.ply", fmt, pos, strips=strips, list_types=types))
    b = load_file(write_ply(tmp_path / "faces.ply", fmt, pos, faces=tris.tolist()))
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(canonical(a.triangles), canonical(b.triangles))
    assert a.n_triangles == 2 * (rows - 1) * (cols - 1)  # degenerate joins dropped
    fn, _ = face_normals(a.positions, a.triangles)
    assert np.all(fn[:, 2] > 0)  # all wound the same way: facing +z


def test_strips_are_wound_as_vtk_winds_them(tmp_path):
    pos, _ = grid(5, 5)
    strip = grid_strips(5, 5, "degenerate")[0]
    cells = np.array([len(strip), *strip])
    vtk = pv.PolyData(pos, strips=cells).triangulate()
    theirs = vtk.faces.reshape(-1, 4)[:, 1:]
    theirs = theirs[(theirs[:, 0] != theirs[:, 1]) & (theirs[:, 1] != theirs[:, 2])
                    & (theirs[:, 0] != theirs[:, 2])]  # fmt: skip
    ours = load_file(write_ply(tmp_path / "s.ply", "binary_little_endian", pos, strips=[strip]))
    np.testing.assert_array_equal(canonical(ours.triangles), canonical(theirs))


def test_a_ply_with_faces_and_strips_has_both(tmp_path):
    pos, tris = grid(4, 4)
    first, rest = tris[:6].tolist(), grid_strips(4, 4, "records")[1:]
    mesh = load_file(write_ply(tmp_path / "both.ply", "ascii", pos, faces=first, strips=rest))
    assert mesh.n_triangles == 6 + 2 * 2 * 3
    np.testing.assert_array_equal(canonical(mesh.triangles), canonical(tris))


@pytest.mark.parametrize(
    ("case", "needle"),
    [
        ("index", "a face uses point index 99, but the file has 16 points"),
        ("negative", "a face uses point index -5"),
        ("truncated", "truncated"),
        ("empty", "no faces (16 points"),
    ],
)
def test_bad_strips_are_one_line_errors(tmp_path, case, needle):
    pos, _ = grid(4, 4)
    strips = {"index": [[0, 4, 1, 99]], "negative": [[0, 4, -5, 1]], "empty": []}.get(
        case, grid_strips(4, 4, "restart")
    )
    path = write_ply(tmp_path / "bad.ply", "binary_little_endian", pos, strips=strips)
    if case == "truncated":
        path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(SceneError) as info:
        load_mesh(MeshConfig(source="bad.ply"), tmp_path)
    message = str(info.value)
    assert message.startswith("mesh.source = 'bad.ply': ") and needle in message
    assert "\n" not in message
