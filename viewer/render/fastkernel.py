r"""Fast Phong shading (Bishop and Weimer, 1986) in the fast renderer: numba kernels.

The maths is :mod:`viewer.render.fastphong`'s (its module docstring), which
is the textbook version these kernels are tested against: per triangle,
the diffuse dot d and the specular dot s of each light as quadratics in the
screen position about the triangle's centroid on the screen
(:func:`triangle_jets`), then per row a span walk that steps each
quadratic by forward differences, two additions a pixel, with the
exponent from a table (:func:`shade_fast_phong`).

The expansion is in screen space, as in the 1986 paper:
``render.perspective_correct`` does not apply to fast Phong.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .jit import parallel
from .memo import by_value, readonly
from .shading import (
    MAT_CR,
    MAT_KA,
    MAT_KD,
    MAT_KS,
    MAT_SR,
    fill_background,
    row_span,
)

TABLE_SIZE = 1024  # the power table's entries over s in [0, 1] (as fastphong.TABLE_SIZE)

# triangle_jets, (t, 2 + 12 k) float64 for k lights: the expansion point (the screen
# centroid, pixels), then per light the jets of d and of s, six coefficients each:
#   c0 + c1 x + c2 y + c3 x^2 + c4 x y + c5 y^2, (x, y) the offsets from the centroid
#   column  0   1   2-7        8-13       14-19 ...
#           cx  cy  d light 0  s light 0  d light 1 ...
JET_CX, JET_CY, JET_AT, JET = 0, 1, 2, 6  # (literals in the parallel loops: raster.py)


@by_value()
def power_table(n: float) -> np.ndarray:
    """(TABLE_SIZE,) float64: s^n at s = 0, 1/(TABLE_SIZE - 1), ..., 1 (read-only)."""
    table = np.linspace(0.0, 1.0, TABLE_SIZE) ** n
    readonly(table)
    return table


@nb.njit(cache=True, inline="always")
def _mul(a, b, out):
    """out = a b, two jets (6,), truncated at second order."""
    out[0] = a[0] * b[0]
    out[1] = a[0] * b[1] + a[1] * b[0]
    out[2] = a[0] * b[2] + a[2] * b[0]
    out[3] = a[0] * b[3] + a[3] * b[0] + a[1] * b[1]
    out[4] = a[0] * b[4] + a[4] * b[0] + a[1] * b[2] + a[2] * b[1]
    out[5] = a[0] * b[5] + a[5] * b[0] + a[2] * b[2]


@nb.njit(cache=True, inline="always")
def _power(a, k, out):
    """out = a^k to second order: c0^k (1 + k e + k (k - 1)/2 e^2), e = (a - c0) / c0."""
    c0 = a[0]
    scale = c0**k
    e1, e2, e3, e4, e5 = a[1] / c0, a[2] / c0, a[3] / c0, a[4] / c0, a[5] / c0
    h = k * (k - 1.0) / 2.0  # e^2 has no constant or linear part: (e1 x + e2 y)^2
    out[0] = scale
    out[1] = scale * k * e1
    out[2] = scale * k * e2
    out[3] = scale * (k * e3 + h * e1 * e1)
    out[4] = scale * (k * e4 + h * 2.0 * e1 * e2)
    out[5] = scale * (k * e5 + h * e2 * e2)


@nb.njit(cache=True, inline="always")
def _dot_jets(u, w0, w1, w2, out):
    """out = u . w: u (3, 6) three jets (linear ones here), w a constant vector."""
    for q in range(6):
        out[q] = u[0, q] * w0 + u[1, q] * w1 + u[2, q] * w2


@nb.njit(cache=True, inline="always")
def _unit(x, y, z):
    d = math.sqrt(x * x + y * y + z * z)
    if d > 0.0:
        return x / d, y / d, z / d
    return 0.0, 0.0, 0.0


CHUNK = 256  # triangles per parallel task of triangle_jets: one scratch array each


@nb.njit(cache=True, inline="always", error_model="numpy")
def _jets(tris, screen, P, N, front, lk, lv, blinn, i, out, w):
    """Row i of ``triangle_jets``' table into ``out``; ``w`` (10, 6) is scratch: rows
    0-2 the jets of u's x, y, z, then u.u, a product, 1/|u|, 1/u.u, u.L, u.V (or u.H)
    and 2 (u.L)(u.V)."""
    v0, v1, v2 = tris[i, 0], tris[i, 1], tris[i, 2]
    ex1, ey1 = screen[v1, 0] - screen[v0, 0], screen[v1, 1] - screen[v0, 1]
    ex2, ey2 = screen[v2, 0] - screen[v0, 0], screen[v2, 1] - screen[v0, 1]
    det = ex1 * ey2 - ey1 * ex2
    if det == 0.0:
        return
    out[i, 0] = (screen[v0, 0] + screen[v1, 0] + screen[v2, 0]) / 3.0
    out[i, 1] = (screen[v0, 1] + screen[v1, 1] + screen[v2, 1]) / 3.0
    sign = 1.0 if front[i] else -1.0
    u, uu, tmp, inv_len, inv_sq, uL, uV, prod = w[0:3], w[3], w[4], w[5], w[6], w[7], w[8], w[9]
    # u = u0 + ux x + uy y: the screen-space interpolated normal, from its corners
    for q in range(3):
        n0, n1, n2 = sign * N[v0, q], sign * N[v1, q], sign * N[v2, q]
        u[q, 0] = (n0 + n1 + n2) / 3.0
        u[q, 1] = ((n1 - n0) * ey2 - (n2 - n0) * ey1) / det
        u[q, 2] = (ex1 * (n2 - n0) - ex2 * (n1 - n0)) / det
        u[q, 3] = u[q, 4] = u[q, 5] = 0.0
    uu[:] = 0.0
    for q in range(3):
        _mul(u[q], u[q], tmp)
        uu += tmp
    if not uu[0] > 0.0:
        out[i, 0] = out[i, 1] = 0.0
        return
    _power(uu, -0.5, inv_len)
    _power(uu, -1.0, inv_sq)
    cx = (P[v0, 0] + P[v1, 0] + P[v2, 0]) / 3.0
    cy = (P[v0, 1] + P[v1, 1] + P[v2, 1]) / 3.0
    cz = (P[v0, 2] + P[v1, 2] + P[v2, 2]) / 3.0
    vx, vy, vz = _unit(-cx, -cy, -cz)
    for j in range(lk.shape[0]):
        if lk[j] == 0:
            lx, ly, lz = lv[j, 0], lv[j, 1], lv[j, 2]
        else:
            lx, ly, lz = _unit(lv[j, 0] - cx, lv[j, 1] - cy, lv[j, 2] - cz)
        at = JET_AT + 2 * JET * j
        _dot_jets(u, lx, ly, lz, uL)
        _mul(uL, inv_len, out[i, at : at + JET])
        if blinn:
            hx, hy, hz = _unit(lx + vx, ly + vy, lz + vz)
            _dot_jets(u, hx, hy, hz, uV)
            _mul(uV, inv_len, out[i, at + JET : at + 2 * JET])
        else:
            _dot_jets(u, vx, vy, vz, uV)
            _mul(uL, uV, prod)
            for q in range(6):
                prod[q] *= 2.0
            _mul(prod, inv_sq, out[i, at + JET : at + 2 * JET])
            out[i, at + JET] -= lx * vx + ly * vy + lz * vz


@parallel(error_model="numpy")
def triangle_jets(tris, screen, P, N, front, visible, lk, lv, blinn):
    """(t, 2 + 12 k) float64: each visible triangle's expansion (the table above).

    ``screen`` (v, 2): the corners in pixels (y down); N flipped on back faces;
    lights as :class:`viewer.render.illumination.ViewLights` (kind, vec). A
    triangle that is not visible, or has no area on the screen, gets zero jets.

    Textbook: :func:`viewer.render.fastphong.triangle_jets`. Differs for speed: float64
    scalars in one parallel loop over the visible triangles, the jets as rows of a table.
    """
    t = tris.shape[0]
    out = np.zeros((t, 2 + 12 * lk.shape[0]))
    n_chunks = (t + CHUNK - 1) // CHUNK
    for chunk in nb.prange(n_chunks):
        w = np.empty((10, 6))
        for i in range(chunk * CHUNK, min(chunk * CHUNK + CHUNK, t)):
            if visible[i]:
                _jets(tris, screen, P, N, front, lk, lv, blinn, i, out, w)
    return out


@nb.njit(cache=True, inline="always")
def _table(table, s):
    """s^n from the power table, linearly interpolated; s clipped to [0, 1]."""
    x = min(max(s, 0.0), 1.0) * (table.shape[0] - 1)
    i = min(int(x), table.shape[0] - 2)
    return table[i] + (x - i) * (table[i + 1] - table[i])


@nb.njit(cache=True, inline="always")
def _to_byte(x):
    return np.uint8(np.int32(min(max(x, 0.0), 1.0) * 255.0 + 0.5))


@parallel(error_model="numpy")
def shade_fast_phong(tri_buf, extent, jets, lc, mat, table, background):
    """Fast-Phong shading of the G-buffer: (H, W, 3) uint8 and the specular evaluations.

    ``jets``: :func:`triangle_jets`; ``lc``: the lights' colours; ``mat`` as
    :func:`viewer.render.shading.material_vector`; ``table``: :func:`power_table`
    of its exponent. Along a row each run of one triangle's pixels starts its
    quadratics at the run's first pixel centre and steps them by forward
    differences: on the row the quadratic is A + B x + C x^2, from one pixel
    to the next it changes by B + C (2x + 1), and that by 2C.

    Textbook: :func:`viewer.render.fastphong.shade_triangle`. Differs for speed: one pass
    over the G-buffer's rows in parallel, the runs of a triangle along a row instead of its
    spans, scalar float64.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    k = lc.shape[0]
    spec = np.zeros(h, np.int64)
    ka, kd, ks = mat[MAT_KA], mat[MAT_KD], mat[MAT_KS]
    cr, cg, cb = mat[MAT_CR], mat[MAT_CR + 1], mat[MAT_CR + 2]
    sr, sg, sb = mat[MAT_SR], mat[MAT_SR + 1], mat[MAT_SR + 2]
    for r in nb.prange(h):
        value = np.empty(2 * k)  # per light, d then s: the value at this pixel
        step = np.empty(2 * k)  # and its first forward difference
        step2 = np.empty(2 * k)  # and the second, constant along the row
        lo, hi = row_span(img, r, extent, background)
        current = -1
        n = 0
        for c in range(lo, hi + 1):
            t = tri_buf[r, c]
            if t < 0:
                fill_background(img, r, c, c + 1, background)
                current = -1
                continue
            if t != current:  # a run of triangle t starts here: its quadratics on this row
                current = t
                x0, y = c + 0.5 - jets[t, 0], r + 0.5 - jets[t, 1]
                for q in range(2 * k):
                    at = 2 + 6 * q
                    A = jets[t, at] + jets[t, at + 2] * y + jets[t, at + 5] * y * y
                    B = jets[t, at + 1] + jets[t, at + 4] * y
                    C = jets[t, at + 3]
                    value[q] = A + B * x0 + C * x0 * x0
                    step[q] = B + C * (2.0 * x0 + 1.0)
                    step2[q] = 2.0 * C
            out_r, out_g, out_b = ka * cr, ka * cg, ka * cb
            for j in range(k):
                d, s = value[2 * j], value[2 * j + 1]
                if d > 0.0:  # the unlit side: no diffuse, and S = 0 by the contract
                    S = _table(table, s)
                    n += 1
                    # the textbook's order: the diffuse term, then the specular
                    out_r += kd * d * cr * lc[j, 0]
                    out_g += kd * d * cg * lc[j, 1]
                    out_b += kd * d * cb * lc[j, 2]
                    out_r += ks * S * sr * lc[j, 0]
                    out_g += ks * S * sg * lc[j, 1]
                    out_b += ks * S * sb * lc[j, 2]
            img[r, c, 0] = _to_byte(out_r)
            img[r, c, 1] = _to_byte(out_g)
            img[r, c, 2] = _to_byte(out_b)
            for q in range(2 * k):  # forward differences: two additions per quantity
                value[q] += step[q]
                step[q] += step2[q]
        spec[r] = n
    n_spec = 0
    for r in range(h):  # not spec.sum(): one function fewer to compile (raster.py)
        n_spec += spec[r]
    return img, n_spec
