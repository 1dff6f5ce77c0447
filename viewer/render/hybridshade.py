"""Hybrid shading in the fast renderer: each pixel shaded once, by its triangle's method.

:mod:`viewer.render.hybrid` derives, per triangle, a bound of how far per-pixel
Phong can depart from interpolating the exact colours at its corners
(:mod:`viewer.render.boundkernel` computes it for the visible triangles).
The shade stage then draws a frame in three passes over the G-buffer:

1. :func:`hide_triangles`: a copy of the G-buffer's triangle ids in which
   the triangles to interpolate are background (-1);
2. the Phong kernel (:func:`viewer.render.phong.shade_phong`) on that copy:
   it lights only the pixels of the other triangles, and writes the
   background colour where the interpolated ones are;
3. :func:`fill_gouraud`: those pixels, resolved from Gouraud's colour planes
   (corner colours lit once per vertex, as Gouraud shading lights them).

No pixel is lit twice: the Phong kernel skips a hidden pixel as it skips
the background, and the last pass touches only hidden pixels.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .jit import parallel
from .shading import resolve_gouraud


@parallel()
def hide_triangles(tri_buf, extent, hidden):
    """A copy of ``tri_buf`` (H, W) int32 with -1 wherever the triangle is ``hidden`` (t,).

    Textbook: none; it serves :func:`viewer.render.hybrid.draw_hybrid` for speed: the
    per-pixel triangles only, so that the Phong kernel lights nothing else.
    """
    h, w = tri_buf.shape
    out = np.empty((h, w), np.int32)
    for r in nb.prange(h):
        for c in range(w):
            out[r, c] = -1
        for c in range(extent[r, 0], extent[r, 1] + 1):
            t = tri_buf[r, c]
            if t >= 0 and not hidden[t]:
                out[r, c] = t
    return out


@parallel()
def fill_gouraud(img, tri_buf, extent, chosen, colors):
    """Write the interpolated colour of every pixel whose triangle is ``chosen`` (t,) into
    ``img`` (H, W, 3) uint8, in place, from ``colors`` (``shading.color_planes``); returns
    how many pixels it wrote.

    Textbook: :func:`viewer.render.textbook.gouraud`. Differs for speed: the colour planes
    evaluated at the pixels of the chosen triangles only, in parallel rows.
    """
    h = tri_buf.shape[0]
    count = np.zeros(h, np.int64)
    for r in nb.prange(h):
        n = 0
        for c in range(extent[r, 0], extent[r, 1] + 1):
            t = tri_buf[r, c]
            if t >= 0 and chosen[t]:
                resolve_gouraud(img, r, c, t, colors)
                n += 1
        count[r] = n
    total = 0
    for r in range(h):  # not count.sum(): one function fewer to compile (raster.py)
        total += count[r]
    return total
