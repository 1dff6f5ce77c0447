"""The rasterizer's coverage rules, on tiny framebuffers, pixel by pixel."""

import numpy as np
import pytest

from viewer.render.raster import rasterize


def grid(nx, ny, width, height, jitter=0.0, seed=0):
    """Triangles tiling [0, width] x [0, height]; interior vertices optionally jittered."""
    xs, ys = np.linspace(0, width, nx + 1), np.linspace(0, height, ny + 1)
    X, Y = np.meshgrid(xs, ys)
    if jitter:
        rng = np.random.default_rng(seed)
        inner = (slice(1, -1), slice(1, -1))
        X[inner] += rng.uniform(-jitter, jitter, X[inner].shape)
        Y[inner] += rng.uniform(-jitter, jitter, Y[inner].shape)
    P = np.stack([X.ravel(), Y.ravel()], axis=1)
    tris = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            # alternate the diagonal, and the winding, to exercise both orientations
            if (i + j) % 2:
                tris += [[a, b, d], [a, c, d]]
            else:
                tris += [[a, b, c], [b, d, c]]
    return P, np.array(tris, np.int32)


@pytest.mark.parametrize(
    ("nx", "ny", "w", "h", "jitter"),
    [
        (1, 1, 5, 4, 0.0),
        (4, 3, 8, 6, 0.0),
        (7, 5, 7, 5, 0.0),
        (6, 6, 13, 11, 0.4),
        (9, 4, 17, 9, 0.9),
    ],
)
def test_a_tiling_covers_every_pixel_exactly_once(nx, ny, w, h, jitter):
    P, tris = grid(nx, ny, w, h, jitter)
    g = rasterize(P, np.ones(len(P)), tris, w, h, count_writes=True)
    assert (g.writes == 1).all(), g.writes


def test_edges_through_pixel_centres_are_owned_once():
    # a lattice whose vertices sit on pixel centres, one pixel beyond each border:
    # every grid line and every diagonal passes exactly through pixel centres
    w, h = 9, 7
    P, tris = grid(w + 1, h + 1, w + 1, h + 1)
    P = P - 0.5
    g = rasterize(P, np.ones(len(P)), tris, w, h, count_writes=True)
    assert (g.writes == 1).all(), g.writes


def test_diagonal_through_centres_splits_a_square_exactly():
    # two triangles share the diagonal of a 4x4 square; the diagonal hits 4 centres
    P = np.array([[0, 0], [4, 4], [4, 0], [0, 4]], float)
    tris = np.array([[0, 1, 2], [0, 3, 1]], np.int32)
    g = rasterize(P, np.ones(4), tris, 4, 4, count_writes=True)
    assert (g.writes == 1).all()
    owners = g.tri
    # centres on the diagonal x = y go to exactly one side, the same rule each time
    diag = [owners[i, i] for i in range(4)]
    assert len(set(diag)) == 1


def test_top_left_rule_for_a_vertex_on_a_pixel_centre():
    # four triangles meet at a vertex exactly on the centre of pixel (2, 2)
    c = np.array([2.5, 2.5])
    ring = np.array([[0.5, 0.5], [4.5, 0.5], [4.5, 4.5], [0.5, 4.5]])
    P = np.vstack([c, ring])
    tris = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]], np.int32)
    g = rasterize(P, np.ones(5), tris, 5, 5, count_writes=True)
    assert (g.writes[1:4, 1:4] == 1).all()
    # The centre lies on the two edges each triangle has at the vertex. The rule
    # owns left edges (running upwards, clockwise on a y-down screen) and bottom
    # edges; of the four, only the right triangle (c, r2, r3) has both of its
    # edges at the vertex as left edges, so it gets the centre.
    assert g.tri[2, 2] == 1
    # nudged by a sub-pixel step into each triangle, the vertex hands the centre to
    # whichever triangle then contains it, and still exactly once
    for d in [(0.01, -0.01), (0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01)]:
        Q = P.copy()
        Q[0] += d
        gq = rasterize(Q, np.ones(5), tris, 5, 5, count_writes=True)
        assert gq.writes[2, 2] == 1


def test_single_triangle_centre_rule():
    # a right triangle with legs along pixel boundaries covers exactly the centres inside
    P = np.array([[0, 0], [6, 0], [0, 6]], float)
    g = rasterize(P, np.ones(3), np.array([[0, 1, 2]], np.int32), 6, 6)
    cx, cy = np.meshgrid(np.arange(6) + 0.5, np.arange(6) + 0.5)
    inside = cx + cy < 6  # centres strictly inside; none lie on the hypotenuse
    assert (g.mask == inside).all()


def test_horizontal_edges_on_centres_bottom_rule():
    # a rectangle [0,4] x [0.5, 2.5]: its top edge y=0.5 passes through row 0 centres,
    # its bottom edge y=2.5 through row 2 centres. As GL (rows counted from the bottom)
    # and VTK do, the bottom edge is owned and the top edge is not.
    P = np.array([[0, 0.5], [4, 0.5], [4, 2.5], [0, 2.5]])
    tris = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    g = rasterize(P, np.ones(4), tris, 4, 4)
    assert not g.mask[0].any() and g.mask[1].all() and g.mask[2].all() and not g.mask[3].any()


def test_vertical_edge_on_centres_left_rule():
    P = np.array([[0.5, 0], [2.5, 0], [2.5, 4], [0.5, 4]])
    tris = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    g = rasterize(P, np.ones(4), tris, 4, 4)
    assert g.mask[:, 0].all() and g.mask[:, 1].all() and not g.mask[:, 2:].any()


def test_degenerate_and_offscreen_triangles_draw_nothing():
    P = np.array([[1, 1], [3, 3], [5, 5], [-10, -10], [-5, -10], [-5, -5]], float)
    tris = np.array([[0, 1, 2], [0, 0, 1], [3, 4, 5]], np.int32)
    g = rasterize(P, np.ones(6), tris, 6, 6, count_writes=True)
    assert not g.mask.any() and g.writes.sum() == 0


def test_sliver_costs_nothing_and_never_breaks():
    # a sliver a millionth of a pixel wide covers at most the centres it passes through
    P = np.array([[0, 0.5], [100, 0.5], [100, 0.500001]])
    g = rasterize(P, np.ones(3), np.array([[0, 1, 2]], np.int32), 100, 2, count_writes=True)
    assert g.writes.sum() <= 100


def test_depth_test_keeps_the_nearest_and_barycentrics_reconstruct_positions():
    P = np.array([[0, 0], [8, 0], [0, 8], [0, 0], [8, 0], [0, 8]], float)
    key = np.array([1, 1, 1, 2, 2, 2], float)  # larger key is closer
    tris = np.array([[3, 4, 5], [0, 1, 2]], np.int32)  # near first, far second
    g = rasterize(P, key, tris, 8, 8)
    assert set(np.unique(g.tri[g.mask])) == {0}
    r, c = np.nonzero(g.mask)
    b1, b2 = g.b1[r, c], g.b2[r, c]
    x = b1 * 8.0
    y = b2 * 8.0
    np.testing.assert_allclose(x, c + 0.5, atol=1e-5)
    np.testing.assert_allclose(y, r + 0.5, atol=1e-5)


def test_depth_is_the_nearer_of_two_crossing_planes_and_is_built_only_when_asked():
    # two triangles over the same square, one nearer on the left, the other on the right:
    # each pixel keeps the larger key, and ``depth`` is that key at the pixel's centre
    P = np.array([[0, 0], [16, 0], [0, 16], [16, 16]], float)
    tris = np.array([[0, 1, 2], [1, 3, 2]], np.int32)  # the square's two halves
    twice = np.concatenate([tris, tris + 4])
    P2 = np.concatenate([P, P])
    key = np.array([1.0, 2.0, 1.0, 2.0, 2.5, 0.5, 2.5, 0.5])  # first rises with x, then falls
    g = rasterize(P2, key, twice, 16, 16)
    assert "depth" not in g.__dict__  # the depth test ran without a frame-sized buffer
    x = np.arange(16) + 0.5  # pixel centres; the keys vary along x only
    rising, falling = [np.broadcast_to(k, (16, 16)) for k in (1 + x / 16, 2.5 - x / 8)]
    want = np.maximum(rising, falling)
    np.testing.assert_allclose(g.depth, want, rtol=1e-6)
    clear = np.abs(rising - falling) > 1e-3
    assert np.array_equal((g.tri >= 2)[clear], (falling > rising)[clear])
    assert (g.tri[:, :5] >= 2).all() and (g.tri[:, -5:] < 2).all()  # both win somewhere


def test_depth_is_minus_infinity_where_nothing_is_drawn():
    P = np.array([[2, 2], [10, 2], [2, 10]], float)
    g = rasterize(P, np.array([0.5, 0.25, 0.75]), np.array([[0, 1, 2]], np.int32), 12, 12)
    assert g.mask.any() and (~g.mask).any()
    assert np.isneginf(g.depth[~g.mask]).all() and np.isfinite(g.depth[g.mask]).all()
    assert g.depth.dtype == np.float32 and not g.depth.flags.writeable


def test_triangles_that_draw_nothing_have_zero_planes():
    P = np.array([[2, 2], [10, 2], [2, 10], [4, 4], [6, 6], [40, 40], [44, 40], [40, 44]], float)
    tris = np.array([[0, 1, 2], [3, 4, 3], [5, 6, 7]], np.int32)  # drawn, degenerate, off screen
    g = rasterize(P, np.ones(8), tris, 12, 12)
    assert np.isfinite(g.depth_planes[0]).all() and g.depth_planes[0, 0] == 1.0
    assert (g.depth_planes[1:] == 0.0).all() and (g.planes[1:] == 0.0).all()


def test_coplanar_tie_goes_to_the_later_triangle():
    P = np.array([[0, 0], [4, 0], [0, 4]], float)
    tris = np.array([[0, 1, 2], [0, 2, 1]], np.int32)
    g = rasterize(P, np.ones(3), tris, 4, 4)
    assert set(np.unique(g.tri[g.mask])) == {1}


def test_large_coordinates_within_the_guard_band():
    # a huge triangle (vertices a million pixels out) covers the whole screen
    P = np.array([[-1e6, -1e6], [1e6, -1e6], [0, 1e6]])
    g = rasterize(P, np.ones(3), np.array([[0, 1, 2]], np.int32), 16, 8)
    assert g.mask.all()


@pytest.mark.parametrize("threads", [1, 2])
def test_many_coplanar_triangles_the_last_wins_whatever_the_threads(threads):
    # the band lists are built in parallel runs of triangles; the order must survive,
    # or an equally near earlier triangle would win pixels in some bands
    import numba

    if threads > numba.config.NUMBA_NUM_THREADS:
        pytest.skip("not enough threads")
    P = np.array([[-2, -2], [200, -2], [-2, 200], [40, 40]], float)
    tris = np.array([[0, 1, 2] if k % 2 else [0, 2, 1] for k in range(101)], np.int32)
    tris[::7] = [0, 1, 3]  # some cover fewer bands
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        g = rasterize(P, np.ones(4), tris, 64, 64)
    finally:
        numba.set_num_threads(before)
    assert g.mask.all()
    assert (g.tri == 100).all()  # the last triangle covers everything, and ties go to it


def test_the_g_buffer_is_the_same_on_one_thread_and_on_all():
    import numba

    rng = np.random.default_rng(7)
    P = rng.uniform(-10, 110, (300, 2))
    key = rng.uniform(0.1, 1.0, 300)
    tris = rng.integers(0, 300, (500, 3)).astype(np.int32)
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = rasterize(P, key, tris, 100, 90)
    finally:
        numba.set_num_threads(before)
    full = rasterize(P, key, tris, 100, 90)
    assert np.array_equal(one.tri, full.tri) and np.array_equal(one.depth, full.depth)
    assert np.array_equal(one.visible, full.visible) and one.covered == full.covered
