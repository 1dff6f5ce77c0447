r"""The height fields and Blinn's normal as numba functions of one point, for the kernels.

The same arithmetic as :mod:`viewer.render.bumpfield` (whose docstring
derives it), one (u, v) at a time in float64, so the Phong kernel can
bump each pixel and the Gouraud kernel each vertex: ``@njit`` functions
called from ``@njit`` code are compiled into it. Each field returns
``(f, f_u, f_v)`` for (u, v) already multiplied by ``texture_scale``; the
caller multiplies f by ``bump_height`` and the slopes by ``bump_height``
times the scale (:func:`viewer.render.bumpfield.height` does it in numpy).

Which field is a small integer (:data:`KINDS`) so that one kernel serves
them all (:func:`field_at`); the noise's gradient lattices and a height
image are arrays the kernel is given (:func:`noise_tables`, and the
packed texels of :mod:`viewer.render.texture.mipmap`, level 0).

How it plugs in (the Phong kernel, per pixel, after interpolating n, u, v)::

    f, fu, fv = field_at(kind, su * u, sv * v, tables, texels, dims)
    nx, ny, nz = perturb_at(nx, ny, nz, pu..., pv..., b * su * fu, b * sv * fv)

Textbook: :mod:`viewer.render.bumpfield`, the same numbers for arrays
(``tests/render/test_bumpkernels.py``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from . import bumpfield
from .texture.mipmap import pack
from .texture.procedural import BRICKS_PER_COURSE, COURSES, MORTAR

BUMPS, RIPPLES, BRICKS, NOISE, IMAGE = 0, 1, 2, 3, 4
KINDS = {"bumps": BUMPS, "ripples": RIPPLES, "bricks": BRICKS, "noise": NOISE}

_N_BUMPS = float(bumpfield.BUMPS)
_R2 = bumpfield.BUMP_RADIUS * bumpfield.BUMP_RADIUS
_K = 2.0 * bumpfield.RINGS
_BEVEL = bumpfield.BEVEL
_COURSES = float(COURSES)
_PER_COURSE = float(BRICKS_PER_COURSE)
_MORTAR = MORTAR
_OCTAVES = tuple(c for c, _ in bumpfield.OCTAVES)
_AMPS = tuple(a for _, a in bumpfield.OCTAVES)
_NORM = 1.4 * sum(_AMPS)


def noise_tables() -> np.ndarray:
    """(3, 32, 32, 2) the noise's gradient lattices, octave by octave (smaller ones padded)."""
    size = max(_OCTAVES)
    out = np.zeros((len(_OCTAVES), size, size, 2))
    for k, cells in enumerate(_OCTAVES):
        out[k, :cells, :cells] = bumpfield._gradients(cells)
    out.flags.writeable = False
    return out


def height_texels(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(texels, dims) for :func:`image_at`: the grey level (the mean of the channels) as
    level 0 of a packed texture, as :func:`viewer.render.bumpfield.field` reads an image."""
    grey = np.asarray(image, dtype=np.float64).mean(axis=2)
    return pack([np.repeat(grey[:, :, None], 3, axis=2).astype(np.float32)])


@nb.njit(cache=True)
def bumps_at(u, v):
    """Round domes: (f, f_u, f_v)."""
    a = u * _N_BUMPS - math.floor(u * _N_BUMPS) - 0.5
    b = v * _N_BUMPS - math.floor(v * _N_BUMPS) - 0.5
    q = (a * a + b * b) / _R2
    if q >= 1.0:
        return 0.0, 0.0, 0.0
    slope = -4.0 * (1.0 - q) / _R2 * _N_BUMPS
    return (1.0 - q) * (1.0 - q), slope * a, slope * b


@nb.njit(cache=True)
def ripples_at(u, v):
    """Concentric waves fading out before the tile's edge: (f, f_u, f_v)."""
    x = u - math.floor(u) - 0.5
    y = v - math.floor(v) - 0.5
    r2 = x * x + y * y
    if r2 >= 0.25:
        return 0.0, 0.0, 0.0
    r = math.sqrt(r2)
    arg = 2.0 * math.pi * _K * r
    wave = 0.5 * (1.0 + math.cos(arg))
    # sin(arg) / r, finite at r = 0 (np.sinc's limit, as in bumpfield)
    sin_over_r = 2.0 * math.pi * _K if r == 0.0 else math.sin(arg) / r
    dwave = -math.pi * _K * sin_over_r
    fade = (1.0 - 4.0 * r2) * (1.0 - 4.0 * r2)
    dfade = -16.0 * (1.0 - 4.0 * r2)
    g = dwave * fade + wave * dfade
    return wave * fade, g * x, g * y


@nb.njit(cache=True)
def bricks_at(u, v):
    """1 on a brick, 0 in the mortar, a smoothstep bevel: (f, f_u, f_v)."""
    t = v * _COURSES
    course = math.floor(t)
    y = t - course
    s = u * _PER_COURSE + 0.5 * (course % 2.0)
    x = s - math.floor(s)
    along = min(x, 1.0 - x) / _PER_COURSE
    up = min(y, 1.0 - y) / _COURSES
    d = min(along, up)
    tt = (d - 0.5 * _MORTAR) / _BEVEL
    if tt <= 0.0:
        return 0.0, 0.0, 0.0
    if tt >= 1.0:
        return 1.0, 0.0, 0.0
    f = tt * tt * (3.0 - 2.0 * tt)
    df = 6.0 * tt * (1.0 - tt) / _BEVEL
    if along <= up:
        return f, df * (1.0 if x < 0.5 else -1.0), 0.0
    return f, 0.0, df * (1.0 if y < 0.5 else -1.0)


@nb.njit(cache=True)
def _octave(tables, k, cells, x, y):
    i0 = math.floor(x)
    j0 = math.floor(y)
    fx, fy = x - i0, y - j0
    sx = fx * fx * fx * (fx * (6.0 * fx - 15.0) + 10.0)
    sy = fy * fy * fy * (fy * (6.0 * fy - 15.0) + 10.0)
    dsx = 30.0 * fx * fx * (fx - 1.0) * (fx - 1.0)
    dsy = 30.0 * fy * fy * (fy - 1.0) * (fy - 1.0)
    total, dx, dy = 0.0, 0.0, 0.0
    for ci in range(2):
        for cj in range(2):
            gx = tables[k, (i0 + ci) % cells, (j0 + cj) % cells, 0]
            gy = tables[k, (i0 + ci) % cells, (j0 + cj) % cells, 1]
            ox, oy = fx - ci, fy - cj
            dot = gx * ox + gy * oy
            wx = sx if ci else 1.0 - sx
            wy = sy if cj else 1.0 - sy
            dwx = dsx if ci else -dsx
            dwy = dsy if cj else -dsy
            total += wx * wy * dot
            dx += dwx * wy * dot + wx * wy * gx
            dy += wx * dwy * dot + wx * wy * gy
    return total, dx, dy


@nb.njit(cache=True)
def noise_at(tables, u, v):
    """Three octaves of gradient noise about 1/2: (f, f_u, f_v); ``tables`` of noise_tables()."""
    f, fu, fv = 0.0, 0.0, 0.0
    for k in range(len(_OCTAVES)):
        cells = _OCTAVES[k]
        n, nx, ny = _octave(tables, k, cells, u * cells, v * cells)
        f += _AMPS[k] * n
        fu += _AMPS[k] * cells * nx
        fv += _AMPS[k] * cells * ny
    return 0.5 + f / _NORM, fu / _NORM, fv / _NORM


@nb.njit(cache=True)
def image_at(texels, dims, u, v):
    """A height image (level 0 of packed grey texels, channel 0), bilinear: (f, f_u, f_v)."""
    start, rows, cols = dims[0, 0], dims[0, 1], dims[0, 2]
    x = (u - math.floor(u)) * cols - 0.5
    y = (1.0 - (v - math.floor(v))) * rows - 0.5
    x0 = math.floor(x)
    y0 = math.floor(y)
    fx, fy = x - x0, y - y0
    c0, r0 = x0 % cols, y0 % rows
    c1, r1 = (c0 + 1) % cols, (r0 + 1) % rows
    # np.float64, not float(): numba keeps float(float32) a float32
    t00 = np.float64(texels[start + r0 * cols + c0, 0])
    t01 = np.float64(texels[start + r0 * cols + c1, 0])
    t10 = np.float64(texels[start + r1 * cols + c0, 0])
    t11 = np.float64(texels[start + r1 * cols + c1, 0])
    top = (1.0 - fx) * t00 + fx * t01
    bottom = (1.0 - fx) * t10 + fx * t11
    f = (1.0 - fy) * top + fy * bottom
    fu = ((1.0 - fy) * (t01 - t00) + fy * (t11 - t10)) * cols
    return f, fu, (bottom - top) * -rows


@nb.njit(cache=True)
def field_at(kind, u, v, tables, texels, dims):
    """The field ``kind`` (BUMPS ... IMAGE) at (u, v): (f, f_u, f_v)."""
    if kind == BUMPS:
        return bumps_at(u, v)
    if kind == RIPPLES:
        return ripples_at(u, v)
    if kind == BRICKS:
        return bricks_at(u, v)
    if kind == NOISE:
        return noise_at(tables, u, v)
    return image_at(texels, dims, u, v)


@nb.njit(cache=True)
def perturb_at(nx, ny, nz, pux, puy, puz, pvx, pvy, pvz, hu, hv):
    """Blinn's unit normal n' = (n + D) / |n + D|, D = (h_u n x P_v - h_v n x P_u) / |P_u x P_v|.

    n itself where the slopes are 0 or the tangents degenerate (as bumpfield.perturb).
    """
    cx = puy * pvz - puz * pvy
    cy = puz * pvx - pux * pvz
    cz = pux * pvy - puy * pvx
    area = math.sqrt(cx * cx + cy * cy + cz * cz)
    if area == 0.0 or (hu == 0.0 and hv == 0.0):
        return nx, ny, nz
    # n x Pv and n x Pu
    avx, avy, avz = ny * pvz - nz * pvy, nz * pvx - nx * pvz, nx * pvy - ny * pvx
    aux, auy, auz = ny * puz - nz * puy, nz * pux - nx * puz, nx * puy - ny * pux
    mx = nx + (hu * avx - hv * aux) / area
    my = ny + (hu * avy - hv * auy) / area
    mz = nz + (hu * avz - hv * auz) / area
    m = math.sqrt(mx * mx + my * my + mz * mz)
    return mx / m, my / m, mz / m


@nb.njit(cache=True)
def fields_many(kind, u, v, tables, texels, dims):
    """(n, 3): field_at at each (u[i], v[i]) (tests)."""
    out = np.empty((u.shape[0], 3))
    for i in range(u.shape[0]):
        f, fu, fv = field_at(kind, u[i], v[i], tables, texels, dims)
        out[i, 0], out[i, 1], out[i, 2] = f, fu, fv
    return out
