"""Texture filtering: exact texels, halfway means, mip levels, and numba equal to numpy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from viewer.render.texture import filtering, load_texture, mipmap, sampling
from viewer.render.texture.procedural import texel_centres

RNG = np.random.default_rng(19)
TEX = RNG.random((5, 7, 3)).astype(np.float32)  # non-square, non-power-of-two


def packed(texture):
    return mipmap.pack(mipmap.mip_levels(texture))


def numba_sample(texture, mode, u, v, lam=None):
    texels, dims = packed(texture)
    u = np.ascontiguousarray(u, dtype=np.float64).ravel()
    v = np.ascontiguousarray(v, dtype=np.float64).ravel()
    lam = np.zeros_like(u) if lam is None else np.broadcast_to(lam, u.shape).astype(np.float64)
    return sampling.sample_many(texels, dims, mode, u, v, np.ascontiguousarray(lam))


@pytest.mark.parametrize("mode", ["nearest", "bilinear"])
def test_a_texel_centre_returns_the_texel(mode):
    u, v = texel_centres(5, 7)
    # exact at the texture's precision: (c + 1/2) / w * w - 1/2 is c to within 1e-16
    np.testing.assert_array_equal(filtering.sample(TEX, u, v, mode).astype(np.float32), TEX)
    got = numba_sample(TEX, filtering.FILTERS[mode], u, v).reshape(5, 7, 3)
    np.testing.assert_array_equal(got, TEX)


def test_nearest_owns_the_lower_edge_of_each_texel():
    h, w = TEX.shape[:2]
    # texel (r, c) covers u in [c/w, (c+1)/w) and v in [1 - (r+1)/h, 1 - r/h):
    # u = c / w exactly is column c, v = 0 the bottom row, u = 1 the first column again
    col = np.arange(w)
    got = filtering.nearest(TEX, col / w, np.full(w, 0.0))
    np.testing.assert_array_equal(got, TEX[h - 1, col])
    np.testing.assert_array_equal(filtering.nearest(TEX, 1.0, 0.5), TEX[2, 0])


def test_bilinear_halfway_is_the_mean():
    h, w = TEX.shape[:2]
    t = TEX.astype(np.float64)
    # halfway between the centres of (1, 2) and (1, 3); of (1, 2) and (2, 2)
    v1 = 1.0 - 1.5 / h
    got = filtering.bilinear(TEX, 3.0 / w, v1)
    np.testing.assert_allclose(got, 0.5 * (t[1, 2] + t[1, 3]), rtol=1e-12)
    got = filtering.bilinear(TEX, 2.5 / w, 1.0 - 2.0 / h)
    np.testing.assert_allclose(got, 0.5 * (t[1, 2] + t[2, 2]), rtol=1e-12)
    # across the repeat: u = 0 is halfway between the last column and the first
    got = filtering.bilinear(TEX, 0.0, v1)
    np.testing.assert_allclose(got, 0.5 * (t[1, w - 1] + t[1, 0]), rtol=1e-12)
    # the middle of four centres: their mean
    got = filtering.bilinear(TEX, 3.0 / w, 1.0 - 2.0 / h)
    np.testing.assert_allclose(got, t[1:3, 2:4].mean(axis=(0, 1)), rtol=1e-12)
    np.testing.assert_allclose(
        numba_sample(TEX, filtering.BILINEAR, [3.0 / w, 0.0], [1.0 - 2.0 / h, v1]),
        [t[1:3, 2:4].mean(axis=(0, 1)), 0.5 * (t[1, w - 1] + t[1, 0])],
        rtol=1e-6,
    )


def test_repeat_addressing_and_texture_scale():
    u = RNG.uniform(-1, 1, 50)
    v = RNG.uniform(-1, 1, 50)
    for mode in ("nearest", "bilinear"):
        base = filtering.sample(TEX, u, v, mode)
        for shift in (1.0, -2.0, 5.0):
            np.testing.assert_allclose(filtering.sample(TEX, u + shift, v - shift, mode), base,
                                       atol=1e-12)  # fmt: skip
    # texture_scale (3, 2): three repeats across u, two across v
    su, sv = filtering.scaled(u, v, (3.0, 2.0))
    np.testing.assert_allclose(
        filtering.bilinear(TEX, su, sv), filtering.bilinear(TEX, su + 3.0, sv + 2.0), atol=1e-12
    )
    np.testing.assert_allclose(
        filtering.bilinear(TEX, *filtering.scaled(u + 1.0 / 3.0, v, (3.0, 2.0))),
        filtering.bilinear(TEX, su + 1.0, sv),
        atol=1e-12,
    )


@pytest.mark.parametrize(("h", "w"), [(5, 7), (3, 5), (1, 6), (16, 16), (12, 7), (1, 1)])
def test_mip_level_sizes_non_power_of_two(h, w):
    sizes = mipmap.level_sizes(h, w)
    want = [(h, w)]
    while want[-1] != (1, 1):
        want.append((max(1, want[-1][0] // 2), max(1, want[-1][1] // 2)))
    assert sizes == want
    assert len(sizes) == 1 + int(np.floor(np.log2(max(h, w))))
    levels = mipmap.mip_levels(RNG.random((h, w, 3)).astype(np.float32))
    assert [a.shape[:2] for a in levels] == sizes
    assert all(not a.flags.writeable for a in levels[1:])


def test_box_filter_keeps_the_mean_and_halves_power_of_two_by_2x2_means():
    tex = RNG.random((8, 16, 3)).astype(np.float32)
    levels = mipmap.mip_levels(tex)
    want = tex.astype(np.float64).reshape(4, 2, 8, 2, 3).mean(axis=(1, 3))
    np.testing.assert_allclose(levels[1], want, rtol=1e-6)
    odd = mipmap.mip_levels(TEX)
    for a in odd:
        np.testing.assert_allclose(a.mean(axis=(0, 1)), TEX.mean(axis=(0, 1)), rtol=1e-5)
    np.testing.assert_allclose(mipmap.box_weights(5, 2).sum(axis=1), 1.0)
    np.testing.assert_allclose(mipmap.box_weights(5, 2)[0], [0.4, 0.4, 0.2, 0.0, 0.0])


@pytest.mark.parametrize("lam", [-2.0, 0.0, 0.3, 1.0, 1.7, 2.0, 9.0])
def test_a_constant_texture_returns_the_constant_at_every_level(lam):
    const = np.broadcast_to(np.float32([0.2, 0.5, 0.7]), (5, 7, 3)).copy()
    u, v = RNG.uniform(-2, 2, 40), RNG.uniform(-2, 2, 40)
    levels = mipmap.mip_levels(const)
    np.testing.assert_allclose(filtering.trilinear(levels, u, v, lam),
                               np.broadcast_to(const[0, 0], (40, 3)), rtol=1e-6)  # fmt: skip
    got = numba_sample(const, filtering.MIPMAP, u, v, lam)
    np.testing.assert_allclose(got, np.broadcast_to(const[0, 0], (40, 3)), rtol=1e-6)


def test_lod_zero_is_bilinear_and_whole_levels_are_bilinear_on_that_level():
    tex = RNG.random((16, 8, 3)).astype(np.float32)
    levels = mipmap.mip_levels(tex)
    u, v = RNG.uniform(-1, 2, 60), RNG.uniform(-1, 2, 60)
    np.testing.assert_array_equal(filtering.trilinear(levels, u, v, 0.0),
                                  filtering.bilinear(tex, u, v))  # fmt: skip
    np.testing.assert_array_equal(filtering.trilinear(levels, u, v, -3.0),
                                  filtering.bilinear(tex, u, v))  # fmt: skip
    np.testing.assert_allclose(filtering.trilinear(levels, u, v, 2.0),
                               filtering.bilinear(levels[2], u, v))  # fmt: skip
    half = filtering.trilinear(levels, u, v, 1.5)
    mean = 0.5 * (filtering.bilinear(levels[1], u, v) + filtering.bilinear(levels[2], u, v))
    np.testing.assert_allclose(half, mean, rtol=1e-12)
    np.testing.assert_allclose(filtering.trilinear(levels, u, v, 99.0),
                               filtering.bilinear(levels[-1], u, v))  # fmt: skip
    texels, dims = mipmap.pack(levels)
    got = sampling.sample_many(texels, dims, filtering.MIPMAP, u, v, np.zeros(60))
    np.testing.assert_allclose(got, filtering.bilinear(tex, u, v), rtol=1e-6)


def test_lod_from_screen_space_derivatives():
    h, w = 64, 256
    # one texel per pixel along x: rho = 1, level 0; four: level 2; the larger axis decides
    assert filtering.lod(1.0 / w, 0.0, 0.0, 1.0 / h, h, w) == pytest.approx(0.0)
    assert filtering.lod(4.0 / w, 0.0, 0.0, 1.0 / h, h, w) == pytest.approx(2.0)
    assert filtering.lod(0.0, 0.0, 0.0, 8.0 / h, h, w) == pytest.approx(3.0)
    assert filtering.lod(3.0 / w, 4.0 / h, 0.0, 0.0, h, w) == pytest.approx(np.log2(5.0))
    assert filtering.lod(0.0, 0.0, 0.0, 0.0, h, w) == -np.inf
    for args in [(1.0 / w, 0.0, 0.0, 1.0 / h), (3.0 / w, 4.0 / h, 0.5 / w, 0.0), (0, 0, 0, 0)]:
        assert sampling.lod(*args, h, w) == filtering.lod(*args, h, w)


def test_perspective_derivatives_match_finite_differences():
    # A = P / Q with P, Q affine in (x, y)
    p0, px, py, q0, qx, qy = 0.3, 0.02, -0.01, 0.8, 0.003, 0.005

    def a(x, y):
        return (p0 + px * x + py * y) / (q0 + qx * x + qy * y)

    x, y, e = 3.0, 4.0, 1e-6
    val, ax, ay = sampling.perspective_derivatives(
        p0 + px * x + py * y, px, py, q0 + qx * x + qy * y, qx, qy
    )
    assert val == pytest.approx(a(x, y), rel=1e-14)
    assert ax == pytest.approx((a(x + e, y) - a(x - e, y)) / (2 * e), rel=1e-7)
    assert ay == pytest.approx((a(x, y + e) - a(x, y - e)) / (2 * e), rel=1e-7)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-4, 4), st.floats(-4, 4), st.floats(-2, 12, allow_nan=False)),
        min_size=1,
        max_size=30,
    ),
    st.sampled_from(["nearest", "bilinear", "mipmap"]),
)
def test_numba_samplers_equal_the_numpy_form(points, mode):
    u, v, lam = (np.array(c, dtype=np.float64) for c in zip(*points, strict=True))
    levels = mipmap.mip_levels(TEX)
    want = filtering.sample(levels, u, v, mode, lam)
    got = numba_sample(TEX, filtering.FILTERS[mode], u, v, lam)
    np.testing.assert_allclose(got, want, atol=2e-7)


def test_levels_are_built_once_per_texture():
    tex = load_texture("checker")
    assert tex.levels is tex.levels and tex.packed is tex.packed
    assert load_texture("checker").levels is tex.levels
    texels, dims = tex.packed
    assert dims[:, 1:].tolist() == [list(s) for s in mipmap.level_sizes(256, 256)]
    assert texels.shape == (sum(h * w for h, w in mipmap.level_sizes(256, 256)), 3)


def test_unknown_filter_and_missing_lod():
    with pytest.raises(ValueError, match="allowed: nearest, bilinear, mipmap"):
        filtering.sample(TEX, 0.5, 0.5, "anisotropic")
    with pytest.raises(ValueError, match="needs the level"):
        filtering.sample(TEX, 0.5, 0.5, "mipmap")


def test_the_numba_samplers_compute_in_float64():
    """Called one point at a time they return float64 equal to the numpy form to 1e-15
    (numba would keep float(float32) a float32: the texels are read as np.float64)."""
    texels, dims = packed(TEX)
    levels = mipmap.mip_levels(TEX)
    for u, v in RNG.uniform(-2, 2, (40, 2)):
        got = np.array(sampling.sample_bilinear(texels, dims, 0, u, v))
        np.testing.assert_allclose(got, filtering.bilinear(TEX, u, v), rtol=0, atol=1e-15)
        got = np.array(sampling.sample_trilinear(texels, dims, u, v, 1.3))
        np.testing.assert_allclose(got, filtering.trilinear(levels, u, v, 1.3), rtol=0, atol=1e-15)
