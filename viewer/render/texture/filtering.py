r"""Texture filtering in plain numpy: the specification the numba samplers are held to.

Vectorised over any shape of (u, v); float64 arithmetic; the result has
the shape of u with a last axis of 3. The textbook and the tests use this
form; the renderer's kernels use :mod:`.sampling`, which computes the same
numbers one pixel at a time (``tests/render/test_texture.py`` compares
them).

Addressing (repeat). ``texture_scale = (s_u, s_v)`` multiplies the
coordinates first, :math:`u' = s_u u`, :math:`v' = s_v v`: s repeats
across the surface. The texture then repeats: only the fractional part
:math:`u' - \lfloor u' \rfloor` matters, and a texel index past an edge
wraps round to the other side (``% w``).

Texel space. On a level of h x w texels (row 0 at the top, v = 1):

.. math:: x = u\,w - \tfrac12, \qquad y = (1 - v)\,h - \tfrac12

so the centre of texel (r, c) is at (x, y) = (c, r).

* **nearest**: the texel that contains (u, v): row
  :math:`h - 1 - \lfloor v h \rfloor`, column :math:`\lfloor u w \rfloor`,
  wrapped (texel (r, c) covers :math:`u \in [c/w, (c+1)/w)`,
  :math:`v \in [1 - (r+1)/h, 1 - r/h)`).
* **bilinear**: the four texels around (x, y), weighted by the
  fractional parts :math:`f_x = x - \lfloor x \rfloor`, :math:`f_y`:
  :math:`(1-f_x)(1-f_y) T_{00} + f_x (1-f_y) T_{01} + (1-f_x) f_y T_{10}
  + f_x f_y T_{11}`. At a texel centre it is that texel; halfway between
  two it is their mean.
* **mipmap** (trilinear): the level of detail is the base-2 logarithm of
  the pixel's footprint in level-0 texels. From the screen-space
  derivatives of u and v (already multiplied by texture_scale),

  .. math:: \rho = \max\Big(\sqrt{(w\,u_x)^2 + (h\,v_x)^2},\;
            \sqrt{(w\,u_y)^2 + (h\,v_y)^2}\Big), \qquad \lambda = \log_2 \rho

  (the OpenGL specification's scale factor; :func:`lod`). Below
  :math:`\lambda = 0` (magnified) it is bilinear on level 0; above the
  last level, bilinear on the 1 x 1 level; between, bilinear on levels
  :math:`\lfloor\lambda\rfloor` and :math:`\lfloor\lambda\rfloor + 1`,
  mixed by :math:`\lambda - \lfloor\lambda\rfloor`.
"""

from __future__ import annotations

import numpy as np

NEAREST, BILINEAR, MIPMAP = 0, 1, 2
FILTERS = {"nearest": NEAREST, "bilinear": BILINEAR, "mipmap": MIPMAP}


def scaled(u, v, scale=(1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(s_u u, s_v v): ``texture_scale`` repeats."""
    return np.asarray(u, dtype=np.float64) * scale[0], np.asarray(v, dtype=np.float64) * scale[1]


def _texels(level: np.ndarray, row: np.ndarray, col: np.ndarray) -> np.ndarray:
    h, w = level.shape[:2]
    return level[row.astype(np.int64) % h, col.astype(np.int64) % w].astype(np.float64)


def nearest(level: np.ndarray, u, v) -> np.ndarray:
    """The texel containing (u, v), repeat addressing."""
    h, w = level.shape[:2]
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    # row h - 1 - floor(v h): v in [0, 1/h) is the bottom row, as texel_centres says
    return _texels(level, h - 1 - np.floor((v - np.floor(v)) * h), np.floor((u - np.floor(u)) * w))


def bilinear(level: np.ndarray, u, v) -> np.ndarray:
    """The four texels around (u, v), bilinearly weighted, repeat addressing."""
    h, w = level.shape[:2]
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    x = (u - np.floor(u)) * w - 0.5
    y = (1.0 - (v - np.floor(v))) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    top = (1.0 - fx) * _texels(level, y0, x0) + fx * _texels(level, y0, x0 + 1)
    bottom = (1.0 - fx) * _texels(level, y0 + 1, x0) + fx * _texels(level, y0 + 1, x0 + 1)
    return (1.0 - fy) * top + fy * bottom


def lod(dudx, dvdx, dudy, dvdy, h: int, w: int) -> np.ndarray:
    """The level of detail log2(rho) (module docstring); -inf where the footprint is 0.

    Computed as half the log2 of the larger squared step (no square roots),
    the arithmetic of the kernels' ``sampling.lod``.
    """
    a, b = w * np.asarray(dudx, dtype=np.float64), h * np.asarray(dvdx, dtype=np.float64)
    c, d = w * np.asarray(dudy, dtype=np.float64), h * np.asarray(dvdy, dtype=np.float64)
    rho2 = np.maximum(a * a + b * b, c * c + d * d)
    with np.errstate(divide="ignore"):
        return 0.5 * np.log2(rho2)


def trilinear(levels, u, v, lam) -> np.ndarray:
    """Bilinear on the two mip levels around ``lam``, mixed (module docstring)."""
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    lam = np.broadcast_to(np.asarray(lam, dtype=np.float64), u.shape)
    top = len(levels) - 1
    clamped = np.clip(lam, 0.0, float(top))
    l0 = np.minimum(np.floor(clamped).astype(np.int64), top)
    f = (clamped - l0)[..., None]
    out = np.zeros((*u.shape, 3))
    for k in np.unique(l0):
        pick = l0 == k
        a = bilinear(levels[k], u[pick], v[pick])
        if k < top:
            b = bilinear(levels[k + 1], u[pick], v[pick])
            a = (1.0 - f[pick]) * a + f[pick] * b
        out[pick] = a
    return out


def sample(levels, u, v, filter: str = "mipmap", lam=None) -> np.ndarray:
    """Filter ``filter`` (:data:`FILTERS`) at (u, v); ``lam`` the level for "mipmap".

    ``levels``: the mip levels (:func:`viewer.render.texture.mipmap.mip_levels`),
    or one texture for "nearest" and "bilinear".
    """
    if isinstance(levels, np.ndarray):
        levels = (levels,)
    if filter == "nearest":
        return nearest(levels[0], u, v)
    if filter == "bilinear":
        return bilinear(levels[0], u, v)
    if filter == "mipmap":
        if lam is None:
            raise ValueError("filter 'mipmap' needs the level of detail lam")
        return trilinear(levels, u, v, lam)
    raise ValueError(f"filter {filter!r}: allowed: {', '.join(FILTERS)}")
