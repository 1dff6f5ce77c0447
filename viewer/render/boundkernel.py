"""Hybrid's departure bound as a numba kernel: the step towards hybrid in the fast renderer.

The arithmetic of :func:`viewer.render.hybrid.departure_bound` (the maths is
in that module's docstring), one triangle per loop iteration, in float64
scalars; :func:`viewer.render.bounds.departure_bounds` is the numpy version
it is tested equal to. It comes in two kernels: ``bound_geometry`` (what
the corners alone decide, once per G-buffer) and ``light_bounds`` (the
rest, on every light or material change), both parallel over triangles.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .bounds import (
    APART,
    BOUNDED,
    CLAMP,
    HALFWAY,
    LIGHT_CLOSE,
    MAY_SIGN,
    NOT_RENORMALISED,
    POWER,
    SIGN,
    ZERO_LENGTH,
)
from .jit import parallel
from .shading import MAT_CR, MAT_KA, MAT_KD, MAT_KS, MAT_N, MAT_SR, ipow


@nb.njit(cache=True, inline="always")
def _min_length(W):
    """A lower bound of |w| over a triangle with corner values W (3, 3): min_i w_i . c."""
    cx, cy, cz = (
        W[0, 0] + W[1, 0] + W[2, 0],
        W[0, 1] + W[1, 1] + W[2, 1],
        W[0, 2] + W[1, 2] + W[2, 2],
    )
    n = math.sqrt(cx * cx + cy * cy + cz * cz)
    if n == 0.0:
        return 0.0
    m = math.inf
    for i in range(3):
        m = min(m, (W[i, 0] * cx + W[i, 1] * cy + W[i, 2] * cz) / n)
    return m


@nb.njit(cache=True, inline="always")
def _u_floor(N, D):
    """A lower bound of |u| over a triangle of unit normals N (3, 3), as hybrid._u_floor:
    the larger of sqrt(1 - D^2/3) and the distance from the origin to the normals' plane."""
    rho = math.sqrt(max(1.0 - D * D / 3.0, 0.0))
    ax, ay, az = N[1, 0] - N[0, 0], N[1, 1] - N[0, 1], N[1, 2] - N[0, 2]
    bx, by, bz = N[2, 0] - N[0, 0], N[2, 1] - N[0, 1], N[2, 2] - N[0, 2]
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    area = math.sqrt(cx * cx + cy * cy + cz * cz)
    if area > 0.0:
        rho = max(rho, abs(N[0, 0] * cx + N[0, 1] * cy + N[0, 2] * cz) / area)
    return rho


@nb.njit(cache=True, inline="always")
def _rates(speed, accel, m):
    if m <= 0.0:
        return math.inf, math.inf
    return speed / m, accel / m + 2.0 * speed * speed / (m * m)


@nb.njit(cache=True, inline="always")
def _range(g0, g1v, g2v, g1, g2):
    top, bot = max(g0, g1v, g2v), min(g0, g1v, g2v)
    lo = max(top - g1, bot - 2.0 / 9.0 * g2)
    hi = min(bot + g1, top + 2.0 / 9.0 * g2)
    return lo, hi


@nb.njit(cache=True, inline="always")
def _pow(x, e, n_int, k):
    """x ** (e - k): by squaring when the exponent e is whole (n_int >= k), else pow."""
    if n_int >= k:
        return ipow(x, n_int - k)
    return x ** (e - k)


@nb.njit(cache=True, inline="always")
def _power(s, e, n_int):
    return _pow(min(s, 1.0), e, n_int, 0) if s > 0.0 else 0.0


@nb.njit(cache=True, inline="always")
def _power_rates(e, n_int, s_lo, s_hi, s1, s2):
    s_lo, s_hi = max(s_lo, 0.0), min(s_hi, 1.0)
    if s_hi <= 0.0:
        return 0.0
    if e == 0.0:
        return 0.0 if s_lo > 0.0 else math.inf
    if e < 2.0 and s_lo <= 0.0:
        return math.inf
    low = s_hi if e >= 2.0 else s_lo
    hi1 = s_hi if e >= 1.0 else s_lo
    return e * abs(e - 1.0) * _pow(low, e, n_int, 2) * s1 * s1 + e * _pow(hi1, e, n_int, 1) * s2


# bound_geometry, (t, 19) float64: what the bound of a triangle takes from its corners
# alone, kept per G-buffer so that a light drag redoes only the light's part
#   column  0  1   2   3   4   5   6-14                 15-17                  18
#           D  DP  n1  n2  v1  v2  V of corner 0, 1, 2  N.V at corner 0, 1, 2  rho <= |u|
G_D, G_DP, G_N1, G_N2, G_V1, G_V2, G_V, G_NV, G_RHO = 0, 1, 2, 3, 4, 5, 6, 15, 18
GEOMETRY_COLUMNS = 19
CHUNK = 256  # triangles per parallel task: one scratch array each
# the rows of _one's scratch (15, 3): per corner (x, y, z) V, L and a point light's offset
# W (three rows each, from R_V, R_L, R_W), then per corner N.L (R_A), R.V or N.H (R_S) and
# L.V (R_C), then per channel (r, g, b) the bound G (R_G) and the colour's range (R_HI, R_LO)
R_V, R_L, R_W, R_A, R_S, R_C, R_G, R_HI, R_LO = 0, 3, 6, 9, 10, 11, 12, 13, 14


@nb.njit(cache=True)
def _geometry(P, N, g):
    """Fill g (19,) with triangle (P, N)'s corner-only quantities (the table above)."""
    D, DP = 0.0, 0.0
    for i in range(3):
        j = (i + 1) % 3
        dn = math.sqrt(
            (N[i, 0] - N[j, 0]) ** 2 + (N[i, 1] - N[j, 1]) ** 2 + (N[i, 2] - N[j, 2]) ** 2
        )
        dp = math.sqrt(
            (P[i, 0] - P[j, 0]) ** 2 + (P[i, 1] - P[j, 1]) ** 2 + (P[i, 2] - P[j, 2]) ** 2
        )
        D, DP = max(D, dn), max(DP, dp)
    g[G_D], g[G_DP] = D, DP
    g[G_N1], g[G_N2] = _rates(D, 0.0, _min_length(N))
    g[G_V1], g[G_V2] = _rates(DP, 0.0, _min_length(-P))
    for i in range(3):
        d = math.sqrt(P[i, 0] ** 2 + P[i, 1] ** 2 + P[i, 2] ** 2)
        nv = 0.0
        for k in range(3):
            v = -P[i, k] / d if d > 0.0 else 0.0
            g[G_V + 3 * i + k] = v
            nv += N[i, k] * v
        g[G_NV + i] = nv
    g[G_RHO] = _u_floor(N, D)


@parallel()
def bound_geometry(P, N):
    """(t, 19) float64: the light-independent part of the bound of triangles P, N (t, 3, 3).

    Textbook: :func:`viewer.render.hybrid.departure_bound`. Differs for speed: the lengths
    (D, D_P), the turning rates of n and V and the corners' V and N.V, worked out once per
    G-buffer.
    """
    t = P.shape[0]
    out = np.empty((t, 19))  # GEOMETRY_COLUMNS (a literal: see raster.py)
    for i in nb.prange(t):
        _geometry(P[i], N[i], out[i])
    return out


@nb.njit(cache=True, inline="always", error_model="numpy")
def _one(P, N, g, t, lk, lv, lc, mat, n_int, blinn, out):
    """The bound (levels) and reason of triangle t of P, N from its geometry g[t, t]
    (``bound_geometry``); ``out`` (15, 3) is scratch (one allocation for many triangles,
    not seven per triangle)."""
    e = mat[MAT_N]
    D, DP = g[t, G_D], g[t, G_DP]
    n1, n2, v1, v2 = g[t, G_N1], g[t, G_N2], g[t, G_V1], g[t, G_V2]
    if not math.isfinite(n2 + v2):
        return math.inf, ZERO_LENGTH
    # out's rows (R_* above) are indexed directly: a view of each would cost more than
    # the arithmetic (numba counts references to every view)
    for i in range(3):
        for k in range(3):
            out[R_V + i, k] = g[t, G_V + 3 * i + k]
    for k in range(3):
        out[R_G, k] = 0.0
        out[R_HI, k] = out[R_LO, k] = mat[MAT_KA] * mat[MAT_CR + k]
    kd, ks = mat[MAT_KD], mat[MAT_KS]
    for j in range(lk.shape[0]):
        if not (lc[j, 0] > 0.0 or lc[j, 1] > 0.0 or lc[j, 2] > 0.0):
            continue
        if lk[j] == 0:
            for i in range(3):
                out[R_L + i, 0], out[R_L + i, 1], out[R_L + i, 2] = lv[j, 0], lv[j, 1], lv[j, 2]
            l1 = l2 = 0.0
        else:
            for i in range(3):
                for k in range(3):
                    out[R_W + i, k] = lv[j, k] - P[t, i, k]
                d = math.sqrt(out[R_W + i, 0] ** 2 + out[R_W + i, 1] ** 2 + out[R_W + i, 2] ** 2)
                for k in range(3):
                    out[R_L + i, k] = out[R_W + i, k] / d if d > 0.0 else 0.0
            l1, l2 = _rates(DP, 0.0, _min_length(out[R_W : R_W + 3]))
            if not math.isfinite(l2):
                return math.inf, LIGHT_CLOSE
        for i in range(3):
            out[R_A, i] = (
                N[t, i, 0] * out[R_L + i, 0]
                + N[t, i, 1] * out[R_L + i, 1]
                + N[t, i, 2] * out[R_L + i, 2]
            )
            out[R_C, i] = (
                out[R_L + i, 0] * out[R_V + i, 0]
                + out[R_L + i, 1] * out[R_V + i, 1]
                + out[R_L + i, 2] * out[R_V + i, 2]
            )
        a1, a2 = n1 + l1, n2 + 2.0 * n1 * l1 + l2
        a_lo, a_hi = _range(out[R_A, 0], out[R_A, 1], out[R_A, 2], a1, a2)
        if lk[j] == 0:
            if out[R_A, 0] <= 0.0 and out[R_A, 1] <= 0.0 and out[R_A, 2] <= 0.0:
                continue
            if not (out[R_A, 0] > 0.0 and out[R_A, 1] > 0.0 and out[R_A, 2] > 0.0):
                return math.inf, SIGN
        elif a_hi <= 0.0:
            continue
        elif a_lo <= 0.0:
            return math.inf, MAY_SIGN
        a_lo, a_hi = max(a_lo, 0.0), min(a_hi, 1.0)
        if blinn:
            c_lo, _ = _range(
                out[R_C, 0], out[R_C, 1], out[R_C, 2], l1 + v1, l2 + 2.0 * l1 * v1 + v2
            )
            h1, h2 = _rates(l1 + v1, l2 + v2, math.sqrt(max(2.0 + 2.0 * c_lo, 0.0)))
            if not math.isfinite(h2):
                return math.inf, HALFWAY
            for i in range(3):
                hx, hy, hz = (
                    out[R_L + i, 0] + out[R_V + i, 0],
                    out[R_L + i, 1] + out[R_V + i, 1],
                    out[R_L + i, 2] + out[R_V + i, 2],
                )
                h = math.sqrt(hx * hx + hy * hy + hz * hz)
                out[R_S, i] = (
                    (N[t, i, 0] * hx + N[t, i, 1] * hy + N[t, i, 2] * hz) / h if h > 0.0 else 0.0
                )
            s1, s2 = n1 + h1, n2 + 2.0 * n1 * h1 + h2
        else:
            R1, R2 = 2.0 * n1 + l1, 4.0 * n2 + 4.0 * n1 * n1 + 4.0 * n1 * l1 + l2
            for i in range(3):
                out[R_S, i] = 2.0 * out[R_A, i] * g[t, G_NV + i] - out[R_C, i]
            s1, s2 = R1 + v1, R2 + 2.0 * R1 * v1 + v2
        s_lo, s_hi = _range(out[R_S, 0], out[R_S, 1], out[R_S, 2], s1, s2)
        S2 = _power_rates(e, n_int, s_lo, s_hi, s1, s2) if ks > 0.0 else 0.0
        if not math.isfinite(S2):
            return math.inf, POWER
        if lk[j] == 0:
            if D * D >= 3.0:
                return math.inf, APART
            diffuse = max(out[R_A, 0], out[R_A, 1], out[R_A, 2]) * (1.0 / g[t, G_RHO] - 1.0)
        else:  # a (1 - |u|), then u.L's departure (hybrid's module docstring)
            diffuse = a_hi * (1.0 - g[t, G_RHO]) + 2.0 / 9.0 * (2.0 * D * l1 + l2)
        p_hi, p_lo = _power(s_hi, e, n_int), _power(s_lo, e, n_int)
        for k in range(3):
            C, Cs, Il = mat[MAT_CR + k], mat[MAT_SR + k], lc[j, k]
            out[R_G, k] += Il * (kd * C * diffuse + ks * Cs * 2.0 / 9.0 * S2)
            out[R_HI, k] += Il * (kd * C * a_hi + ks * Cs * p_hi)
            out[R_LO, k] += Il * (kd * C * a_lo + ks * Cs * p_lo)
    worst = 0.0
    for k in range(3):
        if out[R_HI, k] > 1.0 and out[R_LO, k] < 1.0:
            return math.inf, CLAMP
        if out[R_LO, k] < 1.0:  # white throughout: interpolation is exact
            worst = max(worst, out[R_G, k])
    return 255.0 * worst, BOUNDED


@parallel(error_model="numpy")
def light_bounds(P, N, geometry, lk, lv, lc, mat, n_int, blinn):
    """Levels (t,) and reason codes (t,) of triangles P, N (t, 3, 3) with their
    ``bound_geometry``, N facing the viewer: the part a light or material change redoes.

    Lights as :class:`viewer.render.illumination.ViewLights` holds them (kind,
    vec, colour); ``mat`` and ``n_int`` (>= 0: the whole exponent, powers by
    squaring) as :func:`viewer.render.shading.material_vector`.

    Textbook: :func:`viewer.render.hybrid.departure_bound`. Differs for speed: float64
    scalars, one triangle per iteration, chunks of triangles in parallel, powers by squaring.
    """
    t = P.shape[0]
    levels = np.empty(t)
    reasons = np.empty(t, np.int64)
    n_chunks = (t + CHUNK - 1) // CHUNK
    for chunk in nb.prange(n_chunks):
        scratch = np.empty((15, 3))
        for i in range(chunk * CHUNK, min(chunk * CHUNK + CHUNK, t)):
            levels[i], reasons[i] = _one(P, N, geometry, i, lk, lv, lc, mat, n_int, blinn, scratch)
    return levels, reasons


def departure_bounds_kernel(P, N, lk, lv, lc, mat, blinn, renormalize):
    """Levels (t,) and reason codes (t,) for triangles P, N (t, 3, 3), N facing the viewer:
    ``bound_geometry`` then ``light_bounds`` (what ``bounds.departure_bounds`` computes)."""
    t = P.shape[0]
    if not renormalize:
        return np.full(t, math.inf), np.full(t, NOT_RENORMALISED, np.int64)
    e = float(mat[MAT_N])
    n_int = int(e) if e.is_integer() and 0.0 <= e < 2**31 else -1
    return light_bounds(P, N, bound_geometry(P, N), lk, lv, lc, mat, n_int, blinn)
