"""Texture coordinates per corner: the built-ins' parametrisations, projections, files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.scene.meshfile_writers import uv_sphere, write_ply, write_sphere_obj
from viewer.scene import SceneError, sources, uv
from viewer.scene.mesh import face_normals
from viewer.scene.sources import TORUS_R, TORUS_r, load_file

BUILTINS = list(uv._BUILTIN)
RESOLUTIONS = (3, 8, 17)


def built(source: str, resolution: int):
    mesh = sources._builtin(source, resolution if source in sources.PARAMETRIC else 0)
    return mesh, uv.builtin_uv(source, resolution)


@pytest.mark.parametrize("source", BUILTINS)
@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_one_pair_per_corner_read_only(source, resolution):
    mesh, coords = built(source, resolution)
    assert coords.shape == (mesh.n_triangles, 3, 2)
    assert coords.dtype == np.float64 and not coords.flags.writeable
    assert np.isfinite(coords).all()
    assert coords.min() >= 0.0 and coords.max() < 1.5  # past 1 only across a seam


@pytest.mark.parametrize("source", BUILTINS)
@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_seen_from_outside_not_mirrored(source, resolution):
    """(P_u x P_v) . N > 0 on every triangle whose (u, v) does not collapse."""
    if source == "icosphere" and resolution < 8:
        pytest.skip("the icosahedron's polar faces contain the axis: no corner u can be right")
    mesh, coords = built(source, resolution)
    pu, pv = uv.tangents(mesh.positions, mesh.triangles, coords)
    n, area = face_normals(mesh.positions, mesh.triangles)
    frame = np.einsum("ij,ij->i", np.cross(pu, pv), n)
    defined = (np.linalg.norm(pu, axis=1) > 0) & (area > 1e-12)
    assert defined.mean() > 0.9
    assert (frame[defined] > 0).all()


# the triangles of a closed parametrisation (the caps map a disc, without seam)
PERIODIC = {"sphere": None, "icosphere": None, "torus": None, "cylinder": 32, "prism": 32,
            "cone": 16}  # fmt: skip


@pytest.mark.parametrize("source", list(PERIODIC))
def test_no_triangle_jumps_across_a_seam(source):
    """Each triangle spans a small patch of (u, v): a seam is never interpolated the long way."""
    _, coords = built(source, 16)
    span = coords.max(axis=1) - coords.min(axis=1)
    assert span[: PERIODIC[source], 0].max() <= 0.26  # u: v may run pole to pole


def corners_of(source: str, resolution: int):
    mesh, coords = built(source, resolution)
    return mesh.positions[mesh.triangles], coords, mesh


@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_sphere_longitude_latitude_exact(resolution):
    p, c, _ = corners_of("sphere", resolution)
    phi, theta = 2.0 * math.pi * c[..., 0], math.pi * (1.0 - c[..., 1])
    want = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)], -1)
    np.testing.assert_allclose(p, want, atol=1e-14)
    ns = max(3, resolution)
    # exact fractions j / ns: the u at a vertex (not a pole) is what its index says
    assert np.allclose(c[..., 0] * ns * 2, np.round(c[..., 0] * ns * 2), atol=1e-12)


@pytest.mark.parametrize("source", ["cylinder", "prism"])
@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_cylinder_side_and_caps_exact(source, resolution):
    p, c, _ = corners_of(source, resolution)
    side = p[..., 1].max(axis=1) - p[..., 1].min(axis=1) > 1.0  # spans y
    phi = 2.0 * math.pi * c[side][..., 0]
    want = np.stack([np.sin(phi), 2.0 * c[side][..., 1] - 1.0, np.cos(phi)], -1)
    np.testing.assert_allclose(p[side], want, atol=1e-14)
    top = ~side & (p[..., 1] > 0).all(axis=1)
    bottom = ~side & (p[..., 1] < 0).all(axis=1)
    assert top.sum() + bottom.sum() + side.sum() == len(p)
    np.testing.assert_allclose(p[top][..., 0], 2.0 * c[top][..., 0] - 1.0, atol=1e-14)
    np.testing.assert_allclose(p[top][..., 2], 1.0 - 2.0 * c[top][..., 1], atol=1e-14)
    np.testing.assert_allclose(p[bottom][..., 2], 2.0 * c[bottom][..., 1] - 1.0, atol=1e-14)


@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_cone_side_exact(resolution):
    p, c, _ = corners_of("cone", resolution)
    ns = max(3, resolution)
    side_p, side_c = p[:ns], c[:ns]
    y = 2.0 * side_c[..., 1] - 1.0
    r = (1.0 - y) / 2.0
    phi = 2.0 * math.pi * side_c[..., 0]
    want = np.stack([r * np.sin(phi), y, r * np.cos(phi)], -1)
    np.testing.assert_allclose(side_p, want, atol=1e-14)
    # the apex corner sits in the middle of its face's u range
    np.testing.assert_allclose(side_c[:, 0, 0], 0.5 * (side_c[:, 1, 0] + side_c[:, 2, 0]))


@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_torus_exact(resolution):
    p, c, _ = corners_of("torus", resolution)
    a, b = 2.0 * math.pi * c[..., 0], 2.0 * math.pi * c[..., 1]
    ring = TORUS_R + TORUS_r * np.cos(b)
    want = np.stack([ring * np.sin(a), TORUS_r * np.sin(b), ring * np.cos(a)], -1)
    np.testing.assert_allclose(p, want, atol=1e-14)


@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_plane_and_corrugated_exact(resolution):
    p, c, _ = corners_of("plane", resolution)
    np.testing.assert_allclose(p[..., :2], 2.0 * c - 1.0, atol=1e-14)
    p, c, _ = corners_of("corrugated", resolution)
    np.testing.assert_allclose(p[..., 0], 2.0 * c[..., 0] - 1.0, atol=1e-14)
    np.testing.assert_allclose(p[..., 2], 1.0 - 2.0 * c[..., 1], atol=1e-14)


def test_cube_faces_each_the_whole_square_sides_upright():
    p, c, _ = corners_of("cube", 0)
    assert set(np.unique(c)) == {0.0, 1.0}
    n, _ = face_normals(p.reshape(-1, 3), np.arange(36).reshape(12, 3))
    side = np.abs(n[:, 1]) < 0.5
    np.testing.assert_array_equal(c[side][..., 1], (p[side][..., 1] + 1.0) / 2.0)


@pytest.mark.parametrize("resolution", (4, 9))
def test_teapot_patch_parameters_give_the_vertices(resolution):
    """Each corner's (s, t) evaluated on its patch is its vertex (up to the builder's frame)."""
    p, c, _ = corners_of("teapot", resolution)
    patch, a, b = uv.teapot_patches(resolution)
    n = resolution
    flips = sources._teapot_flips()[patch]
    np.testing.assert_allclose(c[..., 1], 1.0 - a / n, atol=0)
    np.testing.assert_allclose(c[..., 0], np.where(flips, 1.0 - b / n, b / n), atol=0)
    control = sources._teapot_control()
    up, vp = a.ravel() / n, b.ravel() / n
    bu, bv = sources._bernstein(up, 1.0 - up), sources._bernstein(vp, 1.0 - vp)
    q = np.einsum("ci,cj,cijk->ck", bu, bv, control[patch.ravel()])
    q = np.stack([q[:, 0], q[:, 2], -q[:, 1]], -1)  # the builder's z up -> y up
    # p = (q - centre) * k: fit the centre and scale, then nothing may be left over
    k = np.std(p.reshape(-1, 3), axis=0).sum() / np.std(q, axis=0).sum()
    centre = (q - p.reshape(-1, 3) / k).mean(axis=0)
    np.testing.assert_allclose((q - centre) * k, p.reshape(-1, 3), atol=1e-12)


def test_spherical_projection_of_the_sphere_is_its_parametrisation():
    mesh, own = built("sphere", 12)
    np.testing.assert_allclose(uv.spherical(mesh.positions, mesh.triangles), own, atol=1e-12)


def test_cylindrical_projection_of_the_cylinder_side_is_its_parametrisation():
    mesh, own = built("cylinder", 12)
    proj = uv.cylindrical(mesh.positions, mesh.triangles)
    np.testing.assert_allclose(proj[: 2 * 12], own[: 2 * 12], atol=1e-12)


def test_planar_projection_picks_the_thin_axis():
    mesh, own = built("plane", 5)
    np.testing.assert_allclose(uv.planar(mesh.positions, mesh.triangles), own, atol=1e-15)
    flat = mesh.positions[:, [0, 2, 1]] * [1.0, 1.0, -1.0]  # the plane laid down, facing +y
    coords = uv.planar(flat, mesh.triangles)
    np.testing.assert_allclose(coords, own, atol=1e-15)
    assert uv.corner_uv(sources.Mesh(flat, mesh.triangles), "floor").tolist() == coords.tolist()


def test_projection_seam_and_pole_on_an_off_centre_icosphere():
    mesh = sources.icosphere(16)
    moved = mesh.positions + np.array([5.0, -2.0, 1.0])
    coords = uv.spherical(moved, mesh.triangles)
    np.testing.assert_allclose(coords, uv.builtin_uv("icosphere", 16), atol=1e-12)
    span = coords[..., 0].max(axis=1) - coords[..., 0].min(axis=1)
    assert span.max() < 0.3
    assert (coords[..., 0] > 1.0).any()  # the triangles across the seam run past u = 1


def test_corner_uv_dispatch():
    mesh = sources.sphere(8)
    assert uv.corner_uv(mesh, "sphere", 8) is uv.builtin_uv("sphere", 8)
    assert uv.corner_uv(mesh, "sphere", 8, "none") is None
    assert uv.corner_uv(sources._builtin("airplane", 0), "airplane") is None
    for mapping in ("spherical", "cylindrical", "planar"):
        assert uv.corner_uv(mesh, "sphere", 8, mapping).shape == (mesh.n_triangles, 3, 2)
    with pytest.raises(SceneError, match=r"mesh.uv = 'cubic': allowed: 'auto', 'spherical'"):
        uv.corner_uv(mesh, "sphere", 8, "cubic")


def test_tangents_of_the_plane():
    mesh, coords = built("plane", 3)
    pu, pv = uv.tangents(mesh.positions, mesh.triangles, coords)
    np.testing.assert_allclose(pu, np.broadcast_to([2.0, 0.0, 0.0], pu.shape), atol=1e-14)
    np.testing.assert_allclose(pv, np.broadcast_to([0.0, 2.0, 0.0], pv.shape), atol=1e-14)


def test_a_triangle_whose_uv_collapses_has_no_tangents():
    # two corners 1e-17 apart in (u, v), as a planar mapping gives a triangle seen edge-on:
    # 1/d would give tangents of ~1e16 that rounding alone decides (the textbook and the
    # float32 kernel then bumped one pixel 3 levels apart, hypothesis seed 15247)
    p = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
    t = np.array([[0, 1, 2], [1, 3, 2]])
    coords = np.array([[[0.3, 0.6], [0.25, 0.5], [0.3 + 1e-17, 0.6]],
                       [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])  # fmt: skip
    pu, pv = uv.tangents(p, t, coords)
    assert np.array_equal(pu[0], [0.0, 0.0, 0.0]) and np.array_equal(pv[0], [0.0, 0.0, 0.0])
    assert np.all(np.isfinite(pu[1])) and np.linalg.norm(np.cross(pu[1], pv[1])) > 0.5


# ---------------------------------------------------------------- files
def expected_sphere_corner_uv(ns: int, nb: int, quads_split: bool = True) -> np.ndarray:
    """The writer's vt per triangle corner, fanned like the reader fans polygons."""
    _, _, cells, _ = uv_sphere(ns, nb)
    out = []
    for cell in cells:
        pairs = [(j / ns, 1 - i / nb) for i, j in cell]
        for k in range(1, len(pairs) - 1):
            out.append([pairs[0], pairs[k], pairs[k + 1]])
    return np.array(out)


@pytest.mark.parametrize("negative", [False, True])
@pytest.mark.parametrize("normals", [None, "corner"])
def test_obj_vt_per_corner_and_the_mesh_is_unchanged(tmp_path, negative, normals):
    with_uv = load_file(write_sphere_obj(tmp_path / "a.obj", True, normals, negative))
    without = load_file(write_sphere_obj(tmp_path / "b.obj", False, normals, negative))
    np.testing.assert_allclose(with_uv.file_corner_uv, expected_sphere_corner_uv(16, 8))
    np.testing.assert_array_equal(with_uv.positions, without.positions)
    np.testing.assert_array_equal(with_uv.triangles, without.triangles)
    assert with_uv.closed == without.closed
    if normals:
        np.testing.assert_array_equal(with_uv.file_corner_normals, without.file_corner_normals)
    assert without.file_corner_uv is None
    # the seam: the welded vertices at longitude 0 have u = 0 at some corners, u = 1 at others
    p = with_uv.positions[with_uv.triangles]
    seam = (np.abs(p[..., 0]) < 1e-12) & (p[..., 2] > 0)
    assert set(with_uv.file_corner_uv[..., 0][seam].tolist()) == {0.0, 1.0}
    assert repr(with_uv) == repr(without).replace("b.obj", "a.obj")


def test_obj_with_unreadable_vt_loads_as_before_without_coordinates(tmp_path):
    good = write_sphere_obj(tmp_path / "s.obj", True)
    text = good.read_text()
    broken = tmp_path / "broken.obj"
    broken.write_text(text.replace("vt 0 1\n", "vt zero one\n", 1))
    assert "vt zero one" in broken.read_text()
    mesh = load_file(broken)
    assert mesh.file_corner_uv is None
    np.testing.assert_array_equal(mesh.triangles, load_file(good).triangles)
    past = tmp_path / "past.obj"
    past.write_text(text.replace("f 1/1 ", "f 1/9999 ", 1))
    assert load_file(past).file_corner_uv is None


def test_obj_vt_with_one_or_three_numbers(tmp_path):
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.25\nvt 0.5 0.75 0\nvt 1 1\nf 1/1 2/2 3/3\n")
    np.testing.assert_array_equal(
        load_file(path).file_corner_uv, [[[0.25, 0.0], [0.5, 0.75], [1.0, 1.0]]]
    )


@pytest.mark.parametrize("names", [("u", "v"), ("s", "t"), ("texture_u", "texture_v")])
def test_ply_texture_coordinates(tmp_path, names):
    path = tmp_path / "quad.ply"
    pos = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    tc = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    write_ply(path, "ascii", pos, faces=[[0, 1, 2, 3]])
    text = path.read_text().splitlines()
    head_end = text.index("end_header")
    z_line = text.index("property float z")
    text[z_line + 1 : z_line + 1] = [f"property float {n}" for n in names]
    for k in range(4):
        text[head_end + 3 + k] += f" {tc[k][0]} {tc[k][1]}"
    path.write_text("\n".join(text) + "\n")
    mesh = load_file(path)
    np.testing.assert_allclose(mesh.file_corner_uv, np.array(tc)[mesh.triangles])
    plain = load_file(write_ply(tmp_path / "plain.ply", "ascii", pos, faces=[[0, 1, 2, 3]]))
    np.testing.assert_array_equal(mesh.triangles, plain.triangles)
    assert plain.file_corner_uv is None


def test_vtp_tcoords(tmp_path):
    pv = pytest.importorskip("pyvista")
    grid = pv.Plane(i_resolution=3, j_resolution=2).triangulate()
    assert grid.active_texture_coordinates is not None
    path = tmp_path / "plane.vtp"
    grid.save(path)
    mesh = load_file(path)
    tc = np.asarray(grid.active_texture_coordinates)
    # welding keeps positions in order of first appearance: compare through the positions
    corners = mesh.positions[mesh.triangles]
    lookup = {tuple(np.asarray(grid.points)[k]): tc[k] for k in range(grid.n_points)}
    want = np.array([[lookup[tuple(q)] for q in tri] for tri in corners])
    np.testing.assert_allclose(mesh.file_corner_uv, want)
