r"""Height fields for bump mapping, with their exact derivatives, and Blinn's perturbed normal.

A height field is a function :math:`f(u, v) \in [0, 1]` of the texture
coordinates (:mod:`viewer.scene.uv`), repeating with period 1 in u and v
(so ``texture_scale`` repeats join smoothly). Each one here returns
:math:`(f, f_u, f_v)`, the value and its partial derivatives, computed
analytically (``tests/render/test_bumpfield.py`` holds them to finite
differences). The surface is imagined displaced along its normal by
:math:`h = b\,f(s_u u, s_v v)`, with b = ``material.bump_height`` in
object units and :math:`(s_u, s_v)` = ``texture_scale``, so
:math:`h_u = b\,s_u f_u` and :math:`h_v = b\,s_v f_v` (:func:`height`).

The fields (:data:`FIELDS`), on one tile:

* ``bumps``: BUMPS x BUMPS round domes, :math:`f = (1 - q)^2` for
  :math:`q = r^2 / R^2 < 1` (r the distance to the cell centre, R =
  BUMP_RADIUS of a cell), 0 between them: an orange's skin, or, with a
  negative bump height, a golf ball's dimples.
* ``ripples``: RINGS concentric waves about the tile's centre,
  :math:`f = \tfrac12 (1 + \cos 2\pi K r)\, (1 - 4 r^2)^2` for r < 1/2,
  fading to 0 before the tile's edge.
* ``bricks``: the running bond of the ``bricks`` texture
  (:func:`viewer.render.texture.procedural.brick_layout`): 1 on a brick,
  0 in the mortar, a smoothstep bevel between; texture and bumps line up.
* ``noise``: gradient noise of our own (Perlin's construction): a random
  unit gradient at each integer lattice point, the dot products with the
  offsets blended by the quintic fade :math:`6t^5 - 15t^4 + 10t^3`;
  three octaves (8, 16 and 32 cells a tile, amplitudes 1, 1/2, 1/4) on
  lattices that repeat every tile.
* a height image (``material.bump`` a file): its grey level, bilinearly
  interpolated (:mod:`viewer.render.texture.filtering`), whose derivative
  within each cell of four texel centres is exact.

Blinn's perturbation (Blinn 1978, "Simulation of wrinkled surfaces")
--------------------------------------------------------------------
Let the surface be :math:`P(u, v)` with tangents :math:`P_u, P_v`, normal
:math:`N = P_u \times P_v` and unit normal :math:`n = N / |N|`. Displaced,
:math:`P' = P + h\,n`, whose tangents are

.. math:: P'_u = P_u + h_u n + h\,n_u, \qquad P'_v = P_v + h_v n + h\,n_v .

The bumps are small (h much less than the radius of curvature), so the
terms :math:`h\,n_u, h\,n_v` are dropped; then

.. math:: N' = P'_u \times P'_v
             = P_u \times P_v + h_u\,(n \times P_v) + h_v\,(P_u \times n)
               + h_u h_v\,(n \times n)
             = N + h_u\,(n \times P_v) - h_v\,(n \times P_u)

(:math:`n \times n = 0`). Dividing by |N|, the perturbed unit normal is

.. math:: n' = \frac{n + D}{|n + D|}, \qquad
          D = \frac{h_u\,(n \times P_v) - h_v\,(n \times P_u)}{|P_u \times P_v|}

(:func:`perturb`). D lies in the tangent plane: a constant h (or none)
leaves n unchanged, and the size of the tilt depends on h's slope per unit
*length* of surface (:math:`h_u / |P_u|`), not per unit of u. On a plane
:math:`n_u = n_v = 0`, so there the formula is exact: the normal of the
truly displaced plane (``tests/render/test_bumpfield.py``). On a curved
surface the interpolated shading normal stands in for n, and
:func:`viewer.scene.uv.tangents` gives :math:`P_u, P_v` per triangle.

How it plugs in: ``material.bump`` names a field (:func:`field`), and
the shading stage evaluates :func:`height` at each pixel's (u, v) (Phong)
or each vertex's (Gouraud), then lights with :func:`perturb`'s normal
(inside a numba kernel: the same functions of one point in
:mod:`viewer.render.bumpkernels`); ``displace = true`` instead moves the
vertices by :func:`displace`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..scene import images
from ..scene.schema import SceneError
from .texture.procedural import BRICKS_PER_COURSE, COURSES, MORTAR, brick_layout

FIELDS: tuple[str, ...] = ("bumps", "ripples", "bricks", "noise")

BUMPS = 8  # domes per tile along u and v
BUMP_RADIUS = 0.4  # of a cell
RINGS = 6  # ripple wavelengths from the centre to the tile's edge (K = 2 RINGS)
BEVEL = 0.01  # width of a brick's rounded edge, texture units
OCTAVES = ((8, 1.0), (16, 0.5), (32, 0.25))  # (lattice cells per tile, amplitude)

Field = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _uv(u, v) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)


def bumps(u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Round domes (module docstring): (f, f_u, f_v)."""
    u, v = _uv(u, v)
    a = u * BUMPS - np.floor(u * BUMPS) - 0.5  # offset from the cell centre, in cells
    b = v * BUMPS - np.floor(v * BUMPS) - 0.5
    r2 = BUMP_RADIUS * BUMP_RADIUS
    q = (a * a + b * b) / r2
    inside = q < 1.0
    f = np.where(inside, (1.0 - q) ** 2, 0.0)
    # df/da = 2 (1 - q) (-2 a / R^2), and da/du = BUMPS
    slope = np.where(inside, -4.0 * (1.0 - q) / r2, 0.0) * BUMPS
    return f, slope * a, slope * b


def ripples(u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concentric waves fading out before the tile's edge (module docstring)."""
    u, v = _uv(u, v)
    x = u - np.floor(u) - 0.5
    y = v - np.floor(v) - 0.5
    r2 = x * x + y * y
    r = np.sqrt(r2)
    k = 2.0 * RINGS
    wave = 0.5 * (1.0 + np.cos(2.0 * math.pi * k * r))
    inside = r2 < 0.25
    fade = np.where(inside, (1.0 - 4.0 * r2) ** 2, 0.0)
    # d wave / dx = -pi k sin(2 pi k r) x / r; sin(2 pi k r) / r = 2 pi k sinc(2 k r) (finite at 0)
    dwave = -math.pi * k * (2.0 * math.pi * k * np.sinc(2.0 * k * r))
    dfade = np.where(inside, -16.0 * (1.0 - 4.0 * r2), 0.0)  # d fade / dx = dfade * x
    f = wave * fade
    g = dwave * fade + wave * dfade
    return f, g * x, g * y


def _smoothstep(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S(t) = 3t^2 - 2t^3 on [0, 1] (clamped outside) and its derivative."""
    c = np.clip(t, 0.0, 1.0)
    inside = (t > 0.0) & (t < 1.0)
    return c * c * (3.0 - 2.0 * c), np.where(inside, 6.0 * c * (1.0 - c), 0.0)


def bricks(u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """1 on a brick, 0 in the mortar, a smoothstep bevel of width BEVEL (module docstring)."""
    u, v = _uv(u, v)
    _, _, x, y = brick_layout(u, v)
    # the distance to the nearest joint is the smaller of two; its derivative is that one's
    along = np.minimum(x, 1.0 - x) / BRICKS_PER_COURSE  # d/du = +-1 (x runs with u)
    up = np.minimum(y, 1.0 - y) / COURSES  # d/dv = +-1
    s, ds = _smoothstep((np.minimum(along, up) - 0.5 * MORTAR) / BEVEL)
    horizontal = along <= up
    du = np.where(horizontal, np.where(x < 0.5, 1.0, -1.0), 0.0)
    dv = np.where(horizontal, 0.0, np.where(y < 0.5, 1.0, -1.0))
    return s, ds * du / BEVEL, ds * dv / BEVEL


@functools.cache
def _gradients(cells: int) -> np.ndarray:
    """(cells, cells, 2) unit gradients on a lattice that repeats every ``cells``; fixed seed."""
    angle = np.random.default_rng(1978 + cells).uniform(0.0, 2.0 * math.pi, (cells, cells))
    g = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    g.flags.writeable = False
    return g


def _gradient_noise(x: np.ndarray, y: np.ndarray, cells: int):
    """One octave in [-1, 1] (about), lattice period ``cells``: (n, n_x, n_y)."""
    g = _gradients(cells)
    i0, j0 = np.floor(x), np.floor(y)
    fx, fy = x - i0, y - j0
    i0 = i0.astype(np.int64)
    j0 = j0.astype(np.int64)

    def fade(t):
        return t * t * t * (t * (6.0 * t - 15.0) + 10.0), 30.0 * t * t * (t - 1.0) ** 2

    sx, dsx = fade(fx)
    sy, dsy = fade(fy)
    total = np.zeros_like(x)
    dx = np.zeros_like(x)
    dy = np.zeros_like(x)
    for ci in (0, 1):
        for cj in (0, 1):
            grad = g[(i0 + ci) % cells, (j0 + cj) % cells]
            ox, oy = fx - ci, fy - cj
            dot = grad[..., 0] * ox + grad[..., 1] * oy
            wx = sx if ci else 1.0 - sx
            wy = sy if cj else 1.0 - sy
            dwx = dsx if ci else -dsx
            dwy = dsy if cj else -dsy
            total += wx * wy * dot
            dx += dwx * wy * dot + wx * wy * grad[..., 0]
            dy += wx * dwy * dot + wx * wy * grad[..., 1]
    return total, dx, dy


def noise(u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three octaves of gradient noise, mapped to about [0, 1] (module docstring)."""
    u, v = _uv(u, v)
    f = np.zeros_like(u)
    fu = np.zeros_like(u)
    fv = np.zeros_like(u)
    norm = sum(a for _, a in OCTAVES)
    for cells, amp in OCTAVES:
        n, nx, ny = _gradient_noise(u * cells, v * cells, cells)
        f += amp * n
        fu += amp * cells * nx
        fv += amp * cells * ny
    # gradient noise stays within about +-0.7 per octave: centre it at 1/2
    return 0.5 + f / (1.4 * norm), fu / (1.4 * norm), fv / (1.4 * norm)


def height_image(grey: np.ndarray) -> Field:
    """A height field from an (h, w) grey image in [0, 1], bilinear with exact derivatives.

    In texel space :math:`x = u w - 1/2`, :math:`y = (1 - v) h - 1/2`, so
    :math:`\\partial x / \\partial u = w` and :math:`\\partial y / \\partial v
    = -h`; within a cell of four texel centres the bilinear value is
    :math:`(1-f_y)[(1-f_x) T_{00} + f_x T_{01}] + f_y[(1-f_x) T_{10} + f_x T_{11}]`.
    """
    img = np.ascontiguousarray(grey, dtype=np.float64)
    rows, cols = img.shape

    def field(u, v):
        u, v = _uv(u, v)
        x = (u - np.floor(u)) * cols - 0.5
        y = (1.0 - (v - np.floor(v))) * rows - 0.5
        x0, y0 = np.floor(x), np.floor(y)
        fx, fy = x - x0, y - y0
        c0, r0 = x0.astype(np.int64) % cols, y0.astype(np.int64) % rows
        c1, r1 = (c0 + 1) % cols, (r0 + 1) % rows
        t00, t01, t10, t11 = img[r0, c0], img[r0, c1], img[r1, c0], img[r1, c1]
        top = (1.0 - fx) * t00 + fx * t01
        bottom = (1.0 - fx) * t10 + fx * t11
        f = (1.0 - fy) * top + fy * bottom
        fu = ((1.0 - fy) * (t01 - t00) + fy * (t11 - t10)) * cols
        fv = (bottom - top) * -rows
        return f, fu, fv

    return field


_NAMED: dict[str, Field] = {"bumps": bumps, "ripples": ripples, "bricks": bricks, "noise": noise}


def field(value: str, base_dir: Path | str = ".") -> Field | None:
    """The height field ``material.bump`` names (None for ""): a name or a height image.

    An image's grey level is the mean of its three channels.

    Raises
    ------
    SceneError
        Not a field name and no such file; an unreadable image.
    """
    if value == "":
        return None
    if value in _NAMED:
        return _NAMED[value]
    path = images.resolve(value, base_dir)
    if not path.exists():
        raise SceneError(
            f"material.bump = {value!r}: not a height field ({', '.join(FIELDS)}) and no such "
            f"file ({path}); allowed: {images.ALLOWED}, or one of the names"
        )
    return height_image(images.read_image(path, "material.bump", value).mean(axis=2))


def height(f: Field, u, v, bump_height: float, scale=(1.0, 1.0)):
    """(h, h_u, h_v): the displacement b f(s_u u, s_v v) in object units, and its slopes."""
    u, v = _uv(u, v)
    value, fu, fv = f(u * scale[0], v * scale[1])
    return bump_height * value, bump_height * scale[0] * fu, bump_height * scale[1] * fv


def perturb(n, pu, pv, hu, hv) -> np.ndarray:
    """Blinn's perturbed unit normal n' = (n + D) / |n + D| (module docstring).

    Parameters
    ----------
    n : (..., 3) unit normals
    pu, pv : (..., 3) the surface tangents dP/du, dP/dv
    hu, hv : (...) the slopes of the displacement, object units per unit of u, v

    Returns
    -------
    (..., 3) unit normals; n itself (bit for bit) where the slopes are 0 or the
    tangents degenerate.
    """
    n = np.asarray(n, dtype=np.float64)
    pu = np.asarray(pu, dtype=np.float64)
    pv = np.asarray(pv, dtype=np.float64)
    area = np.linalg.norm(np.cross(pu, pv), axis=-1)
    ok = area > 0.0
    d = np.asarray(hu)[..., None] * np.cross(n, pv) - np.asarray(hv)[..., None] * np.cross(n, pu)
    d = np.where(ok[..., None], d / np.where(ok, area, 1.0)[..., None], 0.0)
    m = n + d
    tilted = np.any(d != 0.0, axis=-1, keepdims=True)  # where nothing tilts, n exactly
    return np.where(tilted, m / np.linalg.norm(m, axis=-1, keepdims=True), n)


def displace(positions, normals, triangles, corner_uv, f: Field, bump_height: float,
             scale=(1.0, 1.0)) -> np.ndarray:  # fmt: skip
    """(n, 3) the vertices moved along their unit normals by h (``displace = true``).

    A vertex takes the (u, v) of the first corner that uses it: the fields
    repeat with period 1, so the copies u and u + 1 a seam gives agree
    whenever ``texture_scale`` is a whole number (with a fractional scale a
    seam opens a crack, as it would on a GPU). Vertices no triangle uses
    stay where they are.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles).ravel()
    uv = np.asarray(corner_uv, dtype=np.float64).reshape(-1, 2)
    first = np.full(len(p), len(t), dtype=np.int64)
    np.minimum.at(first, t, np.arange(len(t)))  # each vertex's first corner
    used = first < len(t)
    h = np.zeros(len(p))
    h[used], _, _ = height(f, uv[first[used], 0], uv[first[used], 1], bump_height, scale)
    return p + h[:, None] * np.asarray(normals, dtype=np.float64)
