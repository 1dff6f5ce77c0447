"""Triangle edges from the G-buffer, and the silhouette: plain numpy, no window."""

import numpy as np

import viewer
from tests.conftest import make_scene
from viewer.analysis.edges import (
    EdgeTopology,
    mask_rgba,
    silhouette_segments,
    source_image,
    thicken,
    wire_mask,
)


def _frame(**render):
    scene = make_scene(
        mesh={"source": "sphere", "resolution": 12}, render={"size": [64, 48], **render}
    )
    r = viewer.Renderer(scene)
    r.render()
    return r.frame


def test_edges_are_found_by_position_and_open_meshes_keep_their_border():
    # two triangles of a square, the shared corners duplicated (a seam): one inner edge
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]], float)
    topo = EdgeTopology(pos, np.array([[0, 1, 2], [3, 4, 5]]))
    assert sorted(topo.count.tolist()) == [1, 1, 1, 1, 2]
    # both facing the eye: only the border is silhouette (an open mesh's outline)
    sil = topo.silhouette(np.array([True, True]))
    assert sil.sum() == 4 and not sil[topo.count == 2].any()
    # one folded away: the shared edge joins a front and a back face
    assert topo.silhouette(np.array([True, False]))[topo.count == 2].all()
    # a degenerate triangle (two corners at one place) makes no edge
    assert len(EdgeTopology(pos, np.array([[0, 1, 5]])).count) == 0


def test_the_wire_is_where_the_original_triangle_changes():
    f = _frame()
    src = source_image(f)
    cov = f.raster.gbuffer.mask
    assert np.array_equal(src >= 0, cov)  # -1 exactly on the background
    wire = wire_mask(f, src)
    h, w = src.shape
    expected = np.zeros((h, w), dtype=bool)
    for y in range(h):  # a pixel is on the wire where it differs from its left or upper neighbour
        for x in range(w):
            left = x > 0 and src[y, x - 1] != src[y, x]
            above = y > 0 and src[y - 1, x] != src[y, x]
            expected[y, x] = left or above
    assert np.array_equal(wire, expected)
    assert wire[cov].any() and not wire[1:, 1:][~cov[1:, 1:] & ~cov[:-1, 1:] & ~cov[1:, :-1]].any()


def test_thicken_grows_right_and_down_and_mask_rgba_paints_only_the_mask():
    m = np.zeros((5, 5), dtype=bool)
    m[1, 1] = True
    assert np.array_equal(thicken(m, 1), m)
    t = thicken(m, 3)
    assert t.sum() == 5 and t[1, 1:4].all() and t[1:4, 1].all()
    rgba = mask_rgba(t, (1, 2, 3, 4))
    assert rgba.dtype == np.uint8 and rgba.shape == (5, 5, 4)
    assert (rgba[t] == (1, 2, 3, 4)).all() and not rgba[~t].any()


def test_a_spheres_silhouette_runs_along_its_outline():
    f = _frame()
    topo = EdgeTopology(f.mesh.positions[f.normal_mesh.source_vertex], f.view.triangles)
    segs = silhouette_segments(f, topo)
    assert len(segs) >= 8
    cov = f.raster.gbuffer.mask
    edge = np.zeros_like(cov)
    edge[:, 1:] |= cov[:, 1:] != cov[:, :-1]
    edge[1:, :] |= cov[1:, :] != cov[:-1, :]
    rows, cols = np.nonzero(edge)
    mid = 0.5 * (segs[:, :2] + segs[:, 2:])
    d = np.hypot(mid[:, None, 0] - cols[None] - 0.5, mid[:, None, 1] - rows[None] - 0.5)
    assert d.min(axis=1).max() <= 2.0  # every piece within 2 px of the outline
