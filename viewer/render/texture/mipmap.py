r"""Mip levels: the texture at half, quarter, ... resolution, down to 1 x 1, box filtered.

Level 0 is the texture itself, (h, w). Level k + 1 has
:math:`\max(1, \lfloor h_k / 2 \rfloor) \times \max(1, \lfloor w_k / 2 \rfloor)`
texels (OpenGL's sizes, so a non-power-of-two texture has levels too:
5 x 3 -> 2 x 1 -> 1 x 1). Each texel of the smaller level is the mean of
the part of the larger level it covers: the box filter. With a factor 2
that is the mean of a 2 x 2 block; with an odd size a texel covers
2 h_k / h_{k+1} > 2 texels, part of some, and each counts by the fraction
it covers. Along one axis of n texels shrunk to m, output texel i covers
:math:`[i\,n/m, (i+1)\,n/m)`, and

.. math:: L_{k+1} = W_y\, L_k\, W_x^T, \qquad
          (W)_{ij} = \frac{|[i\,n/m, (i+1)\,n/m) \cap [j, j+1)|}{n/m}

(rows of W sum to 1: a constant texture stays that constant at every
level, and every level keeps the texture's mean).

The levels are built once per texture (``Texture.levels`` is a cached
property of the cached texture) and packed for the numba samplers into one
array (:func:`pack`).
"""

from __future__ import annotations

import numpy as np


def level_sizes(h: int, w: int) -> list[tuple[int, int]]:
    """[(h, w), ..., (1, 1)]: every mip level's size (module docstring)."""
    sizes = [(h, w)]
    while sizes[-1] != (1, 1):
        a, b = sizes[-1]
        sizes.append((max(1, a // 2), max(1, b // 2)))
    return sizes


def box_weights(n: int, m: int) -> np.ndarray:
    """(m, n) the box filter shrinking n texels to m: overlaps of the covered intervals."""
    step = n / m
    lo = np.arange(m)[:, None] * step
    hi = lo + step
    j = np.arange(n)[None, :]
    overlap = np.clip(np.minimum(hi, j + 1) - np.maximum(lo, j), 0.0, None)
    return overlap / step


def shrink(level: np.ndarray, h: int, w: int) -> np.ndarray:
    """The box-filtered (h, w, 3) level below ``level`` (float64 sums, float32 result)."""
    wy = box_weights(level.shape[0], h)
    wx = box_weights(level.shape[1], w)
    out = np.einsum("ij,jkc,lk->ilc", wy, level.astype(np.float64), wx, optimize=True)
    return np.ascontiguousarray(out, dtype=np.float32)


def mip_levels(texture: np.ndarray) -> tuple[np.ndarray, ...]:
    """Every mip level of an (h, w, 3) texture, level 0 first, each read-only.

    Each level is made from the one before it (the classic chain: what a
    GPU's ``glGenerateMipmap`` does, and what VTK asks of it).
    """
    base = np.ascontiguousarray(texture, dtype=np.float32)
    levels = [base]
    for h, w in level_sizes(*base.shape[:2])[1:]:
        levels.append(shrink(levels[-1], h, w))
    for a in levels[1:]:
        a.flags.writeable = False
    return tuple(levels)


def pack(levels) -> tuple[np.ndarray, np.ndarray]:
    """All levels in one array, for the numba samplers.

    Returns
    -------
    texels : (N, 3) float32
        Level after level, each row by row (row 0 at the top).
    dims : (L, 3) int64
        Per level: the row of ``texels`` where it starts, its height, its width.
    """
    dims = np.zeros((len(levels), 3), dtype=np.int64)
    start = 0
    for k, a in enumerate(levels):
        dims[k] = start, a.shape[0], a.shape[1]
        start += a.shape[0] * a.shape[1]
    texels = np.concatenate([a.reshape(-1, 3) for a in levels]).astype(np.float32)
    texels.flags.writeable = False
    dims.flags.writeable = False
    return texels, dims
