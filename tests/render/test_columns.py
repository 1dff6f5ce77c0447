"""The kernels' tables hold what their named columns say (raster, shading, phong, vertex)."""

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.render import phong, raster, shading, vertex
from viewer.render.pipeline import Renderer
from viewer.scene.schema import Illumination, MaterialConfig


@pytest.fixture(scope="module")
def frame():
    s = make_scene(mesh={"resolution": 10}, render={"size": [40, 32], "shading": "phong"})
    r = Renderer(s)
    r.render()
    return r.frame


def _plane_at(table, t, j, r, c):
    """A plane's value at pixel (r, c), read through the named columns."""
    dc = c - table[t, raster.ORIGIN_C]
    dr = r - table[t, raster.ORIGIN_R]
    value, per_c, per_r = (table[t, j + k] for k in (raster.VALUE, raster.PER_C, raster.PER_R))
    return value + dc * per_c + dr * per_r


def test_the_tables_are_as_wide_as_their_layouts(frame):
    ras = frame.raster
    assert ras.gbuffer.planes.shape[1] == raster.WEIGHT_COLUMNS
    assert ras.planes(True, positions=True).shape[1] == phong.PLANE_COLUMNS
    assert ras.planes(True, positions=False).shape[1] == phong.PLANE_COLUMNS_NO_P
    assert phong.N_AT + phong.INV_W + raster.PLANE == phong.PLANE_COLUMNS
    assert phong.N_AT_NO_P + phong.INV_W + raster.PLANE == phong.PLANE_COLUMNS_NO_P
    assert shading.COLOR_W + raster.PLANE == shading.COLOR_COLUMNS
    nm = frame.normal_mesh
    assert vertex.object_face_planes(nm.positions, nm.triangles).shape[1] == vertex.FACE_COLUMNS


def test_the_gbuffer_weight_planes_give_the_pixels_weights(frame):
    gb = frame.raster.gbuffer
    rows, cols = np.nonzero(gb.tri >= 0)
    for r, c in list(zip(rows, cols, strict=True))[::37]:
        t = gb.tri[r, c]
        assert np.float32(_plane_at(gb.planes, t, raster.B1, r, c)) == gb.b1[r, c]
        assert np.float32(_plane_at(gb.planes, t, raster.B2, r, c)) == gb.b2[r, c]


def test_phongs_table_gives_the_normal_and_gouraud_s_the_weight(frame):
    gb, ras = frame.raster.gbuffer, frame.raster
    table = ras.planes(False, positions=True)  # screen space: 1/w's plane is 1 everywhere
    r, c = (int(v[len(v) // 2]) for v in np.nonzero(gb.tri >= 0))
    t = gb.tri[r, c]
    w = _plane_at(table, t, phong.N_AT + phong.INV_W, r, c)
    assert w == pytest.approx(1.0, abs=1e-6)
    b1, b2 = gb.b1[r, c], gb.b2[r, c]
    ids = ras.clipped.triangles[t]
    sign = 1.0 if ras.front[t] else -1.0
    expect = sign * ((1 - b1 - b2) * ras.N[ids[0]] + b1 * ras.N[ids[1]] + b2 * ras.N[ids[2]])
    n = [_plane_at(table, t, phong.N_AT + q, r, c) for q in (phong.N_X, phong.N_Y, phong.N_Z)]
    assert np.allclose(n, expect, atol=1e-4)
    p_z = _plane_at(table, t, phong.P_Z, r, c) * ras.unit
    expect_z = (1 - b1 - b2) * ras.P[ids[0], 2] + b1 * ras.P[ids[1], 2] + b2 * ras.P[ids[2], 2]
    assert p_z == pytest.approx(expect_z, rel=1e-4)


def test_the_material_vector_in_its_named_order():
    m = MaterialConfig(color=(0.1, 0.2, 0.3), specular_color=(0.4, 0.5, 0.6), shininess=7.0)
    mat, n_int = shading.material_vector(m, Illumination.PHONG)
    s = shading
    assert tuple(mat[[s.MAT_CR, s.MAT_CG, s.MAT_CB]]) == m.color
    assert tuple(mat[[s.MAT_SR, s.MAT_SG, s.MAT_SB]]) == m.specular_color
    assert (mat[s.MAT_KA], mat[s.MAT_KD], mat[s.MAT_KS]) == (m.ambient, m.diffuse, m.specular)
    assert mat[s.MAT_N] == 7.0 and n_int == 7 and mat.size == s.MAT_N + 1


def test_the_face_planes_hold_each_triangles_corners(frame):
    nm = frame.normal_mesh
    planes = vertex.object_face_planes(nm.positions, nm.triangles)
    n = planes[:, [vertex.FACE_NX, vertex.FACE_NY, vertex.FACE_NZ]]
    for k in range(3):  # n . p = d at all three corners
        p = nm.positions[nm.triangles[:, k]]
        assert np.allclose(np.einsum("ij,ij->i", n, p), planes[:, vertex.FACE_D], atol=1e-9)


def test_the_kept_pixel_geometry_holds_p_and_n_in_its_named_rows():
    s = make_scene(mesh={"resolution": 10}, render={"size": [40, 32], "renormalize": True})
    r = Renderer(s)
    r.render()
    s.update({"lights": [{"position": [2.0, 1.0, 1.0]}]})
    r.render()
    assert r.stats["phong_geometry"] == "interpolated, kept"
    ras = r.frame.raster
    starts, pix, cols = ras._phong_kept[(True, True)]
    assert pix.shape == (phong.KEPT_ROWS, r.frame.raster.gbuffer.covered)
    n = pix[[phong.KEPT_NX, phong.KEPT_NY, phong.KEPT_NZ]]
    assert np.allclose(np.linalg.norm(n, axis=0), 1.0, atol=1e-5)  # renormalised normals
    assert (pix[phong.KEPT_PZ] < 0).all()  # positions in front of the eye (view z < 0)
    # the first kept pixel is the first covered pixel in row order, at its own column
    r0, c0 = (int(v[0]) for v in np.nonzero(ras.gbuffer.tri >= 0))
    assert cols[starts[r0]] == c0
