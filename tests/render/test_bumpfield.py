"""Height fields and Blinn's perturbed normal: exact derivatives, exact tilts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from viewer.render import bumpfield
from viewer.scene import SceneError, sources, uv

RNG = np.random.default_rng(1978)
FIELDS = {name: bumpfield.field(name) for name in bumpfield.FIELDS}


def central(f, u, v, e):
    du = (f(u + e, v)[0] - f(u - e, v)[0]) / (2 * e)
    dv = (f(u, v + e)[0] - f(u, v - e)[0]) / (2 * e)
    return du, dv


@pytest.mark.parametrize("name", bumpfield.FIELDS)
def test_derivatives_match_finite_differences(name):
    f = FIELDS[name]
    u, v = RNG.uniform(-1.5, 2.5, 2000), RNG.uniform(-1.5, 2.5, 2000)
    value, fu, fv = f(u, v)
    e = 1e-6
    du, dv = central(f, u, v, e)
    du2, dv2 = central(f, u, v, e / 8)
    # away from kinks (a dome's rim, a bevel's ends) both step sizes agree
    smooth = (np.abs(du - du2) < 1e-3 * (1 + np.abs(du))) & (
        np.abs(dv - dv2) < 1e-3 * (1 + np.abs(dv))
    )
    assert smooth.mean() > 0.95
    scale = 1.0 + np.abs(fu[smooth]) + np.abs(fv[smooth])
    assert np.max(np.abs(du[smooth] - fu[smooth]) / scale) < 1e-4
    assert np.max(np.abs(dv[smooth] - fv[smooth]) / scale) < 1e-4
    assert np.isfinite(value).all() and np.abs(fu).max() > 0 and np.abs(fv).max() > 0


@pytest.mark.parametrize("name", bumpfield.FIELDS)
def test_fields_repeat_every_tile_and_stay_in_range(name):
    f = FIELDS[name]
    u, v = RNG.uniform(0, 1, 500), RNG.uniform(0, 1, 500)
    a = f(u, v)
    for shift in ((1.0, 0.0), (0.0, -1.0), (3.0, 2.0)):
        b = f(u + shift[0], v + shift[1])
        for x, y in zip(a, b, strict=True):
            np.testing.assert_allclose(x, y, atol=1e-9)
    lo, hi = (-0.1, 1.1) if name == "noise" else (0.0, 1.0)
    assert lo <= a[0].min() and a[0].max() <= hi
    assert a[0].max() - a[0].min() > 0.5  # a visible relief


def test_bumps_and_bricks_profiles():
    # a dome's top at each cell centre, flat (0) between domes
    c = (np.arange(8) + 0.5) / 8
    f, fu, _ = bumpfield.bumps(c, c)
    np.testing.assert_array_equal(f, 1.0)
    np.testing.assert_array_equal(fu, 0.0)
    assert bumpfield.bumps(0.0, 0.0)[0] == 0.0
    # bricks: 1 in the middle of a brick, 0 on a joint
    assert bumpfield.bricks(0.125, 1.0 / 16)[0] == 1.0
    assert bumpfield.bricks(0.0, 1.0 / 16)[0] == 0.0


def test_a_height_image_is_bilinear_with_exact_slopes(tmp_path):
    grey = RNG.integers(0, 256, (6, 9), dtype=np.uint8)
    Image.fromarray(grey, "L").save(tmp_path / "h.png")
    f = bumpfield.field("h.png", tmp_path)
    h, w = grey.shape
    # at the texel centres, the texel
    r, c = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    value, _, _ = f((c + 0.5) / w, 1.0 - (r + 0.5) / h)
    np.testing.assert_allclose(value, grey.astype(np.float32) / np.float32(255), atol=1e-12)
    # inside a cell of four centres the slope is exact (the value is bilinear in u, v)
    u = (2.0 + 0.5 + 0.3) / w
    v = 1.0 - (1.0 + 0.5 + 0.6) / h
    _, fu, fv = f(u, v)
    e = 1e-7
    assert fu == pytest.approx((f(u + e, v)[0] - f(u - e, v)[0]) / (2 * e), rel=1e-6)
    assert fv == pytest.approx((f(u, v + e)[0] - f(u, v - e)[0]) / (2 * e), rel=1e-6)


def test_unknown_bump_is_a_scene_error(tmp_path):
    with pytest.raises(SceneError, match=r"^material.bump = 'bumpz': not a height field "
                       r"\(bumps, ripples, bricks, noise\) and no such file"):  # fmt: skip
        bumpfield.field("bumpz", tmp_path)
    assert bumpfield.field("") is None


# ------------------------------------------------------------------ Blinn
def plane_frame(n_points):
    n = np.broadcast_to([0.0, 0.0, 1.0], (n_points, 3))
    pu = np.broadcast_to([2.0, 0.0, 0.0], (n_points, 3))  # the built-in plane: x = 2u - 1
    pv = np.broadcast_to([0.0, 2.0, 0.0], (n_points, 3))
    return n, pu, pv


def test_a_flat_field_leaves_the_normal_unchanged():
    n = RNG.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    pu = np.cross(n, RNG.normal(size=(50, 3)))
    pv = np.cross(n, pu)
    np.testing.assert_array_equal(bumpfield.perturb(n, pu, pv, np.zeros(50), np.zeros(50)), n)


@pytest.mark.parametrize("slope", [0.1, 0.5, 2.0, -1.0])
def test_a_linear_ramp_tilts_the_normal_by_the_exact_angle(slope):
    """h = slope * u on the plane x = 2u - 1: dh/dx = slope / 2, a tilt of atan(slope / 2)."""
    n, pu, pv = plane_frame(1)
    tilted = bumpfield.perturb(n, pu, pv, np.array([slope]), np.array([0.0]))[0]
    angle = math.atan2(-tilted[0], tilted[2])
    assert angle == pytest.approx(math.atan(slope / 2.0), abs=1e-15)
    assert tilted[1] == 0.0
    # along v it tilts towards -y the same way
    tilted = bumpfield.perturb(n, pu, pv, np.array([0.0]), np.array([slope]))[0]
    assert math.atan2(-tilted[1], tilted[2]) == pytest.approx(math.atan(slope / 2.0), abs=1e-15)


@pytest.mark.parametrize("name", bumpfield.FIELDS)
def test_on_a_plane_blinn_is_the_normal_of_the_displaced_surface(name):
    """n_u = 0 on a plane, so the dropped terms vanish: perturb is exact there."""
    f = FIELDS[name]
    b = 0.03
    u, v = RNG.uniform(0, 1, 300), RNG.uniform(0, 1, 300)

    def surface(u, v):
        h, _, _ = bumpfield.height(f, u, v, b, (2.0, 3.0))
        return np.stack([2 * u - 1, 2 * v - 1, h], axis=-1)

    e = 1e-6
    su = (surface(u + e, v) - surface(u - e, v)) / (2 * e)
    sv = (surface(u, v + e) - surface(u, v - e)) / (2 * e)
    true = np.cross(su, sv)
    true /= np.linalg.norm(true, axis=1, keepdims=True)
    _, hu, hv = bumpfield.height(f, u, v, b, (2.0, 3.0))
    got = bumpfield.perturb(*plane_frame(300), hu, hv)
    close = np.linalg.norm(got - true, axis=1) < 1e-5
    assert close.mean() > 0.95  # all but the points a finite difference straddles a kink at


def test_on_a_sphere_blinn_approaches_the_displaced_normal_as_the_bumps_shrink():
    """The terms Blinn drops make an error that vanishes with the bump height."""
    mesh = sources.sphere(64)
    coords = uv.builtin_uv("sphere", 64)
    # one point inside each of a few triangles, exact sphere frame from the parametrisation
    u = RNG.uniform(0.1, 0.9, 200)
    v = RNG.uniform(0.2, 0.8, 200)

    def sphere(u, v):
        phi, theta = 2 * math.pi * u, math.pi * (1 - v)
        return np.stack(
            [np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)], -1
        )

    e = 1e-6
    n = sphere(u, v)
    pu = (sphere(u + e, v) - sphere(u - e, v)) / (2 * e)
    pv = (sphere(u, v + e) - sphere(u, v - e)) / (2 * e)
    errors = []
    for b in (0.02, 0.01, 0.005):

        def bumped(u, v, b=b):
            h, _, _ = bumpfield.height(bumpfield.ripples, u, v, b)
            return sphere(u, v) * (1.0 + h)[..., None]

        su = (bumped(u + e, v) - bumped(u - e, v)) / (2 * e)
        sv = (bumped(u, v + e) - bumped(u, v - e)) / (2 * e)
        true = np.cross(su, sv)
        true /= np.linalg.norm(true, axis=1, keepdims=True)
        _, hu, hv = bumpfield.height(bumpfield.ripples, u, v, b)
        errors.append(
            np.median(np.linalg.norm(bumpfield.perturb(n, pu, pv, hu, hv) - true, axis=1))
        )
    # on the unit sphere n_u = P_u: the dropped h n_u only scales the tangents by (1 + h),
    # so the error is D h, of order b^2: a quarter for each halving of the height
    assert errors[0] > errors[1] > errors[2]
    assert errors[1] / errors[0] == pytest.approx(0.25, abs=0.05)
    assert errors[2] / errors[1] == pytest.approx(0.25, abs=0.05)
    assert mesh.n_triangles == len(coords)


def test_displace_moves_vertices_along_their_normals_by_the_field():
    mesh = sources.plane(8)
    coords = uv.builtin_uv("plane", 8)
    normals = np.broadcast_to([0.0, 0.0, 1.0], mesh.positions.shape)
    moved = bumpfield.displace(
        mesh.positions, normals, mesh.triangles, coords, bumpfield.bumps, 0.1
    )
    np.testing.assert_array_equal(moved[:, :2], mesh.positions[:, :2])
    u = (mesh.positions[:, 0] + 1) / 2
    v = (mesh.positions[:, 1] + 1) / 2
    np.testing.assert_allclose(moved[:, 2], 0.1 * bumpfield.bumps(u, v)[0], atol=1e-15)
