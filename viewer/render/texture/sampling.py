r"""Texture samplers as numba functions of one pixel, for the shading kernels.

The same arithmetic as :mod:`.filtering` (whose docstring states it), one
(u, v) at a time, in float64, so a Phong or Gouraud kernel can call them
inside its pixel loop: ``@njit`` functions called from ``@njit`` code are
compiled into it. The texture is the packed mip chain of
:func:`.mipmap.pack`: ``texels`` (N, 3) float32 and ``dims`` (L, 3) int64
(start row, height, width per level). Every sampler returns the colour as
three floats.

u and v are the interpolated texture coordinates already multiplied by
``texture_scale`` (and so are the derivatives given to :func:`lod`).

How it plugs in (a shading kernel, per pixel)::

    u, ux, uy = perspective_derivatives(...)   # from the G-buffer planes
    v, vx, vy = perspective_derivatives(...)
    lam = lod(su * ux, sv * vx, su * uy, sv * vy, dims[0, 1], dims[0, 2])
    r, g, b = sample(texels, dims, mode, su * u, sv * v, lam)
    # the texel replaces the material colour C in the ambient and diffuse terms

Textbook: :func:`viewer.render.texture.filtering.sample`; the same
numbers one pixel at a time (``tests/render/test_texture.py``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .filtering import BILINEAR, NEAREST


@nb.njit(cache=True, inline="always")
def wrap(i, n):
    """i modulo n (repeat addressing), without a division where it can: a bilinear
    lookup's index is at most one texel past an edge, and an integer division per
    texel was most of a mipmapped lookup's cost."""
    if i >= n:
        i -= n
    elif i < 0:
        i += n
    if 0 <= i < n:
        return i
    return i % n  # far outside (a huge or garbage coordinate): numba's % is never negative


@nb.njit(cache=True, inline="always")
def _rgb(texels, k):
    """Packed texel k as three float64 (np.float64: numba keeps float(float32) a float32)."""
    return np.float64(texels[k, 0]), np.float64(texels[k, 1]), np.float64(texels[k, 2])


@nb.njit(cache=True, inline="always")
def texel(texels, dims, level, row, col):
    """Texel (row, col) of ``level``, both wrapped (repeat addressing); three floats."""
    start, h, w = dims[level, 0], dims[level, 1], dims[level, 2]
    return _rgb(texels, start + wrap(row, h) * w + wrap(col, w))


@nb.njit(cache=True, inline="always")
def sample_nearest(texels, dims, level, u, v):
    """The texel of ``level`` that contains (u, v)."""
    h, w = dims[level, 1], dims[level, 2]
    row = h - 1 - math.floor((v - math.floor(v)) * h)
    col = math.floor((u - math.floor(u)) * w)
    return texel(texels, dims, level, row, col)


@nb.njit(cache=True, inline="always")
def sample_bilinear(texels, dims, level, u, v):
    """The four texels of ``level`` around (u, v), bilinearly weighted."""
    start, h, w = dims[level, 0], dims[level, 1], dims[level, 2]
    x = (u - math.floor(u)) * w - 0.5
    y = (1.0 - (v - math.floor(v))) * h - 0.5
    fx0, fy0 = math.floor(x), math.floor(y)
    fx, fy = x - fx0, y - fy0
    c, r = int(fx0), int(fy0)
    # the two rows and two columns, wrapped once (not once per texel)
    top, bottom = start + wrap(r, h) * w, start + wrap(r + 1, h) * w
    left, right = wrap(c, w), wrap(c + 1, w)
    a0, a1, a2 = _rgb(texels, top + left)
    b0, b1, b2 = _rgb(texels, top + right)
    c0, c1, c2 = _rgb(texels, bottom + left)
    d0, d1, d2 = _rgb(texels, bottom + right)
    gx = 1.0 - fx
    top0, top1, top2 = gx * a0 + fx * b0, gx * a1 + fx * b1, gx * a2 + fx * b2
    bot0, bot1, bot2 = gx * c0 + fx * d0, gx * c1 + fx * d1, gx * c2 + fx * d2
    gy = 1.0 - fy
    return gy * top0 + fy * bot0, gy * top1 + fy * bot1, gy * top2 + fy * bot2


@nb.njit(cache=True, inline="always")
def sample_trilinear(texels, dims, u, v, lam):
    """Bilinear on the mip levels floor(lam) and floor(lam) + 1, mixed by the fraction."""
    top = dims.shape[0] - 1
    if not lam > 0.0:  # magnified (or -inf, or NaN): level 0
        return sample_bilinear(texels, dims, 0, u, v)
    if lam >= top:
        return sample_bilinear(texels, dims, top, u, v)
    k = math.floor(lam)
    f = lam - k
    a0, a1, a2 = sample_bilinear(texels, dims, k, u, v)
    b0, b1, b2 = sample_bilinear(texels, dims, k + 1, u, v)
    g = 1.0 - f
    return g * a0 + f * b0, g * a1 + f * b1, g * a2 + f * b2


@nb.njit(cache=True, inline="always")
def lod(dudx, dvdx, dudy, dvdy, h, w):
    """log2 of the pixel's footprint in level-0 texels (``filtering`` docstring); -inf if 0.

    Half the log2 of the larger squared step: the same number as log2 of the
    larger hypot, without two square roots (``filtering.lod`` computes it so too).
    """
    a, b, c, d = w * dudx, h * dvdx, w * dudy, h * dvdy
    rho2 = max(a * a + b * b, c * c + d * d)
    if rho2 > 0.0:
        return 0.5 * math.log2(rho2)
    return -math.inf


@nb.njit(cache=True, inline="always")
def sample(texels, dims, mode, u, v, lam):
    """NEAREST, BILINEAR (both on level 0, ``lam`` unused) or MIPMAP (trilinear at ``lam``)."""
    if mode == NEAREST:
        return sample_nearest(texels, dims, 0, u, v)
    if mode == BILINEAR:
        return sample_bilinear(texels, dims, 0, u, v)
    return sample_trilinear(texels, dims, u, v, lam)


@nb.njit(cache=True, inline="always")
def perspective_derivatives(p, px, py, q, qx, qy):
    r"""An attribute interpolated perspective-correctly, and its screen-space derivatives.

    Across a triangle, A/w and 1/w are affine in the pixel (x, y): the
    G-buffer gives :math:`P = A/w` and :math:`Q = 1/w` at the pixel with
    their steps per column and per row (:math:`P_x, P_y, Q_x, Q_y`). Then
    :math:`A = P / Q` and, by the quotient rule,

    .. math:: A_x = \frac{P_x Q - P Q_x}{Q^2} = \frac{P_x - A\,Q_x}{Q}, \qquad
              A_y = \frac{P_y - A\,Q_y}{Q}.

    With ``render.perspective_correct = false`` A itself is affine: pass
    Q = 1, :math:`Q_x = Q_y = 0` and A's own steps.

    Returns
    -------
    a, ax, ay : float
    """
    r = 1.0 / q  # one division, not three (a kernel calls this twice per pixel)
    a = p * r
    return a, (px - a * qx) * r, (py - a * qy) * r


@nb.njit(cache=True)
def sample_many(texels, dims, mode, u, v, lam):
    """(n, 3) float32: :func:`sample` at each (u[i], v[i], lam[i]) (tests, whole images)."""
    n = u.shape[0]
    out = np.empty((n, 3), dtype=np.float32)
    for i in range(n):
        r, g, b = sample(texels, dims, mode, u[i], v[i], lam[i])
        out[i, 0], out[i, 1], out[i, 2] = r, g, b
    return out
