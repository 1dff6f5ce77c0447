"""The numba height fields and perturbed normal equal bumpfield's numpy ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewer.render import bumpfield, bumpkernels

RNG = np.random.default_rng(78)
TABLES = bumpkernels.noise_tables()
GREY = RNG.random((5, 7, 3)).astype(np.float32)
TEXELS, DIMS = bumpkernels.height_texels(GREY)


def numba_fields(kind, u, v):
    u = np.ascontiguousarray(u, dtype=np.float64)
    v = np.ascontiguousarray(v, dtype=np.float64)
    return bumpkernels.fields_many(kind, u, v, TABLES, TEXELS, DIMS)


def numpy_field(kind):
    if kind == bumpkernels.IMAGE:
        # the kernel's texels are float32, like every packed texture
        return bumpfield.height_image(TEXELS[: GREY.shape[0] * GREY.shape[1], 0].reshape(5, 7))
    name = {v: k for k, v in bumpkernels.KINDS.items()}[kind]
    return bumpfield.field(name)


KINDS = [*bumpkernels.KINDS.values(), bumpkernels.IMAGE]


@pytest.mark.parametrize("kind", KINDS)
def test_every_field_equals_the_numpy_form(kind):
    u, v = RNG.uniform(-3, 3, 3000), RNG.uniform(-3, 3, 3000)
    # and the special points: cell and tile centres, joints, texel centres
    u = np.r_[u, 0.5, 0.0, 1.0, 1 / 16, 0.125, 2.5 / 7]
    v = np.r_[v, 0.5, 0.0, 1.0, 1 / 16, 0.0625, 1 - 1.5 / 5]
    got = numba_fields(kind, u, v)
    want = np.stack(numpy_field(kind)(u, v), axis=-1)
    scale = 1.0 + np.abs(want).max(axis=0)
    np.testing.assert_allclose(got / scale, want / scale, atol=1e-12)


@settings(max_examples=80, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.sampled_from(KINDS))
@example(1.5, 0.25, bumpkernels.IMAGE)  # a texel centre: once off by float32 rounding
def test_any_point(u, v, kind):
    got = numba_fields(kind, [u], [v])[0]
    want = np.array([a[()] for a in numpy_field(kind)(np.float64(u), np.float64(v))])
    assert np.allclose(got, want, rtol=1e-9, atol=1e-9)


def test_perturb_at_equals_bumpfield_perturb():
    n = RNG.normal(size=(200, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    pu = np.cross(n, RNG.normal(size=(200, 3))) * RNG.uniform(0.1, 3, (200, 1))
    pv = np.cross(n, pu) * RNG.uniform(0.1, 3, (200, 1)) + 0.3 * pu
    hu, hv = RNG.normal(size=200), RNG.normal(size=200)
    hu[:10] = hv[:10] = 0.0  # flat: n itself
    want = bumpfield.perturb(n, pu, pv, hu, hv)
    for k in range(200):
        got = bumpkernels.perturb_at(*n[k], *pu[k], *pv[k], hu[k], hv[k])
        np.testing.assert_allclose(got, want[k], atol=1e-14)
    assert bumpkernels.perturb_at(*n[0], *pu[0], *pv[0], 0.0, 0.0) == tuple(n[0])
    assert bumpkernels.perturb_at(0.0, 0.0, 1.0, 1.0, 0, 0, 2.0, 0, 0, 0.5, 0.5) == (0, 0, 1)
