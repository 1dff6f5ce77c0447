"""Per-pixel Phong shading, written so the compiler can vectorise it.

The straightforward loop (for each pixel: fetch the triangle, interpolate,
light, write) is branchy scalar code. Here each band of rows runs three
passes over flat float32 work arrays instead:

1. **gather**: for every covered pixel of a row, evaluate N/w and 1/w
   (and P/w, unless the pixel's ray gives P) from its triangle's row of
   ``triangle_planes``: planes over the screen, built once per G-buffer,
   the normal already flipped on back faces for two-sided lighting; pack
   them densely (background pixels are written directly and skipped), then
   divide by 1/w and renormalise N in a SIMD loop;
2. **light**: for each light, a branch-free loop over the packed pixels
   evaluates the contract's equation (``max`` and selects instead of
   ``if``); the specular power is built by repeated squaring with the
   *same* bit pattern for every pixel, one simple loop per bit, so every
   inner loop is a straight SIMD loop;
3. **write**: clamp and round to bytes in a SIMD loop, then store them at
   their pixels.

The arithmetic is float32 (as a GPU's), with the accumulation order of the
float64 reference; the result agrees with it within one 8-bit level.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .jit import parallel
from .raster import ORIGIN_C, ORIGIN_R, PER_C, PER_R, PLANE
from .shading import (
    MAT_CB,
    MAT_CG,
    MAT_CR,
    MAT_KA,
    MAT_KD,
    MAT_KS,
    MAT_N,
    MAT_SB,
    MAT_SG,
    MAT_SR,
    fill_background,
    power_bits,
    relative_inv_w,
    row_span,
    write_plane,
)

BAND = 8  # rows per task: the work arrays are allocated once per band
_FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}  # never assumes "no NaN / inf"


# triangle_planes, (t, 23) float32: the triangle's pixel origin (c0, r0), then for each of
# the 7 quantities q (P x, y, z and N x, y, z divided by w, then 1/w itself) a plane (see
# raster.py: q at the centre of pixel (c0, r0), its steps per column and per row)
#   column  0   1   2-4   5-7   8-10  11-13  14-16  17-19  20-22
#           c0  r0  Px/w  Py/w  Pz/w  Nx/w   Ny/w   Nz/w   1/w
# A table without positions, (t, 14) (the kernel follows the pixel rays), leaves out P:
#   column  0   1   2-4   5-7   8-10  11-13
#           c0  r0  Nx/w  Ny/w  Nz/w  1/w
P_X, P_Y, P_Z = 2, 5, 8  # the planes of P/w
N_AT, N_AT_NO_P = 11, 2  # the first column of N/w, with and without P: n0 below
# the planes from n0 on, whichever the table
N_X, N_Y, N_Z, INV_W = 0, PLANE, 2 * PLANE, 3 * PLANE
PLANE_COLUMNS = 23
PLANE_COLUMNS_NO_P = 14

# pixel_rays, (5,) float32: P/w along a pixel's ray, (x k_x, y k_y, k_z) at NDC (x, y),
# and the map from a pixel centre to NDC; k_x = 0 means "no rays: interpolate P"
#   index  0    1    2    3     4
#          k_x  k_y  k_z  2/W   2/H
RAY_KX, RAY_KY, RAY_KZ, RAY_NDC_X, RAY_NDC_Y = range(5)
RAY_SIZE = 5

# the pixel geometry shade_phong keeps for the next light move, (6, n) float32, one
# column per covered pixel, row after row: its view position and normal
#   row  0   1   2   3   4   5
#        Px  Py  Pz  Nx  Ny  Nz
KEPT_PX, KEPT_PY, KEPT_PZ, KEPT_NX, KEPT_NY, KEPT_NZ = range(6)
KEPT_ROWS = 6


@parallel(error_model="numpy")
def triangle_planes(tris, weights, inv_w, inv_w_top, persp, front, P, p_scale, N, positions):
    """(t, 23) float32 ((t, 14) without positions): each triangle's attributes as planes.

    In perspective-correct mode the interpolated quantities are P/w, N/w and
    1/w, which are affine in screen space; P and N at a pixel are the ratios.
    In screen-space mode they are P, N and 1. Each is affine in the corner
    weights, which are affine over the screen (``weights``: the G-buffer's
    ``planes``), so each is a plane over pixel rows and columns. Back faces
    carry -N (two-sided lighting), so the pixel loop never branches on
    facing; it reads one contiguous row per triangle and no weights at all.
    The table is built once per G-buffer, not per light move.

    P (k, 3), N (k, 3), inv_w (k,) are float64; P is scaled by ``p_scale``
    and 1/w divided by ``inv_w_top`` (then capped at 1), so that every
    entry fits float32 whatever the scene's scale (see ``Raster``). Without
    ``positions`` the table has no P columns, (t, 14) (``shade_phong``
    follows each pixel's ray instead).

    Textbook: :func:`viewer.render.textbook.phong`. Differs for speed: the interpolated (P/w,
    N/w, 1/w) of ``varyings`` as float32 planes over the screen, built once per G-buffer, N
    already flipped on back faces.
    """
    t = tris.shape[0]
    out = np.empty((t, PLANE_COLUMNS if positions else PLANE_COLUMNS_NO_P), np.float32)
    n0 = N_AT if positions else N_AT_NO_P
    for i in nb.prange(t):
        sign = 1.0 if front[i] else -1.0
        v0, v1, v2 = tris[i, 0], tris[i, 1], tris[i, 2]
        w0 = relative_inv_w(inv_w[v0], inv_w_top, persp)
        w1 = relative_inv_w(inv_w[v1], inv_w_top, persp)
        w2 = relative_inv_w(inv_w[v2], inv_w_top, persp)
        out[i, ORIGIN_C], out[i, ORIGIN_R] = weights[i, ORIGIN_C], weights[i, ORIGIN_R]
        if positions:
            for q in range(3):
                a0 = np.float32(P[v0, q] * p_scale) * w0
                a1 = np.float32(P[v1, q] * p_scale) * w1
                a2 = np.float32(P[v2, q] * p_scale) * w2
                write_plane(out, i, P_X + PLANE * q, weights, a0, a1, a2)
        for q in range(3):
            a0 = np.float32(sign * N[v0, q]) * w0
            a1 = np.float32(sign * N[v1, q]) * w1
            a2 = np.float32(sign * N[v2, q]) * w2
            write_plane(out, i, n0 + N_X + PLANE * q, weights, a0, a1, a2)
        write_plane(out, i, n0 + INV_W, weights, w0, w1, w2)
    return out


def pixel_rays(p00: float, p11: float, unit: float, inv_w_top: float, width: int, height: int):
    """(5,) float32 for ``shade_phong``: how a pixel's view position follows from its ray.

    With the symmetric perspective of ``projection_matrix``, the point seen at
    NDC (x, y) with clip w is P = w (x / p00, y / p11, -1). The kernel's P is
    in units of ``unit`` and its interpolated 1/w in units of ``inv_w_top``, so
    P / w = (x kx, y ky, kz) with k = 1 / (p unit inv_w_top): nine fewer loads
    per pixel than interpolating P. The last two entries map a pixel centre to
    NDC: x = (c + 0.5) 2 / W - 1 and y = 1 - (r + 0.5) 2 / H.
    """
    s = unit * inv_w_top
    return np.array(
        [1.0 / (p00 * s), 1.0 / (p11 * s), -1.0 / s, 2.0 / width, 2.0 / height], np.float32
    )


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _gather_row(r, lo, hi, tri_buf, planes, renorm, ray, background, img, col,
                px, py, pz, nx, ny, nz, den):  # fmt: skip
    """Textbook: :func:`viewer.render.textbook.scanline`. Differs for speed: each pixel evaluates
    its triangle's planes (no edge and span stepping), the results packed densely for SIMD; in
    perspective P follows from the pixel's ray instead of being interpolated.
    """
    # pass 1 (scalar: it reads each pixel's triangle row): the interpolated N/w, 1/w
    # and (without rays) P/w, packed densely; the background is written here
    cnt = 0
    fr = np.float32(r)
    use_ray = ray[RAY_KX] != 0.0
    n0 = N_AT_NO_P if use_ray else N_AT  # the table has no P columns with rays
    nx_at, ny_at, nz_at, w_at = n0 + N_X, n0 + N_Y, n0 + N_Z, n0 + INV_W
    ray_y = (np.float32(1.0) - (fr + np.float32(0.5)) * ray[RAY_NDC_Y]) * ray[RAY_KY]
    for c in range(lo, hi + 1):
        t = tri_buf[r, c]
        if t < 0:
            fill_background(img, r, c, c + 1, background)
            continue
        dc = np.float32(c) - planes[t, ORIGIN_C]
        dr = fr - planes[t, ORIGIN_R]
        col[cnt] = c
        # each quantity q: q0 + dc qc + dr qr, from its plane's three columns
        if not use_ray:  # with rays, P/w follows from the column, in pass 2
            px[cnt] = planes[t, P_X] + dc * planes[t, P_X + PER_C] + dr * planes[t, P_X + PER_R]
            py[cnt] = planes[t, P_Y] + dc * planes[t, P_Y + PER_C] + dr * planes[t, P_Y + PER_R]
            pz[cnt] = planes[t, P_Z] + dc * planes[t, P_Z + PER_C] + dr * planes[t, P_Z + PER_R]
        nx[cnt] = planes[t, nx_at] + dc * planes[t, nx_at + PER_C] + dr * planes[t, nx_at + PER_R]
        ny[cnt] = planes[t, ny_at] + dc * planes[t, ny_at + PER_C] + dr * planes[t, ny_at + PER_R]
        nz[cnt] = planes[t, nz_at] + dc * planes[t, nz_at + PER_C] + dr * planes[t, nz_at + PER_R]
        den[cnt] = planes[t, w_at] + dc * planes[t, w_at + PER_C] + dr * planes[t, w_at + PER_R]
        cnt += 1
    # pass 2 (SIMD): divide by the interpolated 1/w (1 in screen-space mode), renormalise
    one, zero = np.float32(1.0), np.float32(0.0)
    if use_ray:  # P/w is the pixel's ray: P = w (ndc x / p00, ndc y / p11, -1)
        half = np.float32(0.5)
        for k in range(cnt):
            inv = one / den[k]
            px[k] = ((np.float32(col[k]) + half) * ray[RAY_NDC_X] - one) * ray[RAY_KX] * inv
            py[k] = ray_y * inv
            pz[k] = ray[RAY_KZ] * inv
    else:
        _divide(cnt, den, px, py, pz)
    if renorm:
        for k in range(cnt):  # the scale of N/w drops out
            length = math.sqrt(nx[k] * nx[k] + ny[k] * ny[k] + nz[k] * nz[k])
            d = one / length if length > zero else zero
            nx[k] *= d
            ny[k] *= d
            nz[k] *= d
    else:
        _divide(cnt, den, nx, ny, nz)
    return cnt


@nb.njit(cache=True, inline="always", error_model="numpy", fastmath=_FAST)
def _divide(cnt, den, x, y, z):
    """x, y, z[:cnt] /= den[:cnt]: an interpolated q/w back to q.

    Textbook: :func:`viewer.render.textbook.varyings`. Differs for speed: the ratio A[:-1] /
    A[-1] for a packed row, in a SIMD loop.
    """
    one = np.float32(1.0)
    for k in range(cnt):
        inv = one / den[k]
        x[k] *= inv
        y[k] *= inv
        z[k] *= inv


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _light_row(cnt, px, py, pz, nx, ny, nz, lk, lv, unit, lc, mat, n_int, bits, blinn,
               vx, vy, vz, s, pw, ar, ag, ab):  # fmt: skip
    """Accumulate I for ``cnt`` packed pixels; returns the specular evaluations.

    Textbook: :func:`viewer.render.textbook.illuminate`. Differs for speed: float32, branch-free
    loops over a row's packed pixels, one light at a time; the power by squaring, bit by bit of
    n, for all pixels at once.
    """
    f32 = np.float32
    cr, cg, cb = f32(mat[MAT_CR]), f32(mat[MAT_CG]), f32(mat[MAT_CB])
    sr, sg, sb = f32(mat[MAT_SR]), f32(mat[MAT_SG]), f32(mat[MAT_SB])
    ka, kd, ks, n = f32(mat[MAT_KA]), f32(mat[MAT_KD]), f32(mat[MAT_KS]), mat[MAT_N]
    zero, one = f32(0.0), f32(1.0)
    for k in range(cnt):
        d = math.sqrt(px[k] * px[k] + py[k] * py[k] + pz[k] * pz[k])
        inv = one / d if d > zero else zero
        vx[k], vy[k], vz[k] = -px[k] * inv, -py[k] * inv, -pz[k] * inv
        ar[k], ag[k], ab[k] = ka * cr, ka * cg, ka * cb
    n_spec = 0
    for j in range(lk.shape[0]):
        ir, ig, ib = f32(lc[j, 0]), f32(lc[j, 1]), f32(lc[j, 2])
        fr, fg, fb = kd * cr * ir, kd * cg * ig, kd * cb * ib
        point = lk[j] != 0
        qx, qy, qz = f32(lv[j, 0]), f32(lv[j, 1]), f32(lv[j, 2])
        if point:  # positions in the kernel's units (directions are unit vectors)
            qx, qy, qz = f32(lv[j, 0] / unit), f32(lv[j, 1] / unit), f32(lv[j, 2] / unit)
        lit = 0
        spec = ks > zero  # ks = 0: no R (or H), no s, no power
        # one pass: L, N.L, the diffuse term and the specular base s (0 where N.L <= 0)
        for k in range(cnt):
            if point:  # L = normalize(position - P)
                ex, ey, ez = qx - px[k], qy - py[k], qz - pz[k]
                d = math.sqrt(ex * ex + ey * ey + ez * ez)
                inv = one / d if d > zero else zero
                ux, uy, uz = ex * inv, ey * inv, ez * inv
            else:
                ux, uy, uz = qx, qy, qz
            nd = nx[k] * ux + ny[k] * uy + nz[k] * uz
            dd = max(nd, zero)
            ar[k] += dd * fr
            ag[k] += dd * fg
            ab[k] += dd * fb
            if spec:
                if blinn:
                    hx, hy, hz = ux + vx[k], uy + vy[k], uz + vz[k]
                    d = math.sqrt(hx * hx + hy * hy + hz * hz)
                    dot = (nx[k] * hx + ny[k] * hy + nz[k] * hz) / d if d > zero else zero
                else:
                    two = f32(2.0) * nd
                    rx, ry, rz = two * nx[k] - ux, two * ny[k] - uy, two * nz[k] - uz
                    dot = rx * vx[k] + ry * vy[k] + rz * vz[k]
                # S = 0 wherever N.L <= 0 (the contract); <= 1 exactly for unit
                # vectors, and clamped so rounding past 1 cannot overflow s^n
                s[k] = min(max(dot, zero), one) if nd > zero else zero
                lit += nd > zero
        if spec:
            n_spec += lit
            if n_int >= 0:
                # s^n by repeated squaring, bit by bit of n, for all pixels at once
                for k in range(cnt):
                    pw[k] = one
                for b in range(bits):
                    if (n_int >> b) & 1:
                        for k in range(cnt):
                            pw[k] *= s[k]
                    for k in range(cnt):
                        s[k] *= s[k]
            else:
                for k in range(cnt):
                    pw[k] = f32(math.pow(s[k], n))
            gr, gg, gb = ks * sr * ir, ks * sg * ig, ks * sb * ib
            for k in range(cnt):
                ar[k] += pw[k] * gr
                ag[k] += pw[k] * gg
                ab[k] += pw[k] * gb
    return n_spec


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _light_runs(cnt, r, at, first, tri_buf, tri_mat, mats, n_ints, px, py, pz, nx, ny, nz,
                lk, lv, unit, lc, blinn, vx, vy, vz, s, pw, ar, ag, ab):  # fmt: skip
    """``_light_row`` for a row whose pixels belong to objects of different materials.

    The packed pixels are in column order, so each object's pixels form runs
    (a few per row); each run is lit with its own material, row ``tri_mat[t]``
    of ``mats`` for the pixel's triangle t (and its exponent in ``n_ints``).
    The arithmetic per pixel is ``_light_row``'s.

    Textbook: :func:`viewer.render.textbook.shade`. Differs for speed: the material is looked
    up once per run of pixels of one object, not once per triangle.
    """
    n_spec = 0
    k0 = 0
    while k0 < cnt:
        m = tri_mat[tri_buf[r, at[first + k0]]]
        k1 = k0 + 1
        while k1 < cnt and tri_mat[tri_buf[r, at[first + k1]]] == m:
            k1 += 1
        n_int = n_ints[m]
        bits = power_bits(n_int)
        n_spec += _light_row(k1 - k0, px[k0:k1], py[k0:k1], pz[k0:k1], nx[k0:k1], ny[k0:k1],
                             nz[k0:k1], lk, lv, unit, lc, mats[m], n_int, bits, blinn,
                             vx[k0:k1], vy[k0:k1], vz[k0:k1], s[k0:k1], pw[k0:k1],
                             ar[k0:k1], ag[k0:k1], ab[k0:k1])  # fmt: skip
        k0 = k1
    return n_spec


@nb.njit(cache=True, inline="always")
def _byte(x):
    """Textbook: :func:`viewer.render.textbook.to_8bit`. Differs for speed: float32, branch-free,
    NaN to 0.
    """
    # clamp to [0, 1], then round(255 x), halves up
    y = min(max(x, np.float32(0.0)), np.float32(1.0))  # branch-free (and NaN -> 0)
    return np.uint8(np.int32(y * np.float32(255.0) + np.float32(0.5)))


# what shade_phong does with each row's pixel geometry (the packed P and N of pass 1)
INTERPOLATE, KEEP, REUSE = 0, 1, 2


@parallel()
def row_starts(tri_buf, extent):
    """(H + 1,) int64: where each row's covered pixels start in a packed per-pixel array.

    Textbook: none; it serves :func:`viewer.render.textbook.phong` for speed: where each row's
    pixels go when their P and N are kept for the next light move.
    """
    h = tri_buf.shape[0]
    count = np.zeros(h + 1, np.int64)
    for r in nb.prange(h):
        n = 0
        for c in range(extent[r, 0], extent[r, 1] + 1):
            n += tri_buf[r, c] >= 0
        count[r + 1] = n
    for r in range(h):
        count[r + 1] += count[r]
    return count


@parallel(error_model="numpy", fastmath=_FAST)
def shade_phong(tri_buf, extent, planes, renorm, ray, lk, lv, unit, lc, mat, n_int,
                blinn, background, geometry, starts, pix, cols, tri_mat, mats, n_ints):  # fmt: skip
    """Phong shading of the G-buffer: (H, W, 3) uint8 and the specular evaluations.

    planes: the float32 table of ``triangle_planes``, (t, 23), or (t, 14)
    without positions when rays are given; extent: the G-buffer's (H, 2)
    covered column range per row (the rest is background).
    ray: (5,) float32 ``pixel_rays`` in perspective-correct perspective, where a
    pixel's view position follows from its ray and its 1/w alone; zeros otherwise.
    lk, lv, lc: the lights' kinds, vectors and colours (``ViewLights``); point
    light positions are divided by ``unit``, the table's unit of length.
    mat, n_int: the material (``material_vector``) of every pixel, when
    ``tri_mat`` is empty; in a scene of several objects ``tri_mat`` (t,) gives
    each triangle's row of the table ``mats`` (n, 10) and ``n_ints`` (n,)
    (``_light_runs``).

    ``geometry`` says what happens to the per-pixel P and N of pass 1, which a
    light, material or shading change leaves as they are:

    * INTERPOLATE: computed from the table and used (``starts``, ``pix``,
      ``cols`` are not read);
    * KEEP: also stored, packed row after row from ``starts`` (``row_starts``),
      P and N in ``pix`` (6, n) float32 and each pixel's column in ``cols``;
    * REUSE: read back from them instead of interpolated (``planes`` and
      ``tri_buf`` are not read). The same float32 values as interpolating
      them again, so the image is the same, bit for bit.

    Textbook: :func:`viewer.render.textbook.phong`. Differs for speed: bands of rows in
    parallel, three passes per row (gather, light, write) in float32, and each pixel's P and N
    kept and reused while only the lights or the material change.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    n_bands = (h + BAND - 1) // BAND
    spec = np.zeros(n_bands, np.int64)
    bits = power_bits(n_int)
    for band in nb.prange(n_bands):
        col = np.empty(w, np.int32)
        work = np.empty((14, w), np.float32)
        rgb = np.empty((3, w), np.uint8)
        br, bg, bb = rgb[0], rgb[1], rgb[2]
        px, py, pz, nx, ny, nz = work[0], work[1], work[2], work[3], work[4], work[5]
        vx, vy, vz, s, pw = work[6], work[7], work[8], work[9], work[10]
        ar, ag, ab = work[11], work[12], work[13]
        for r in range(band * BAND, min(band * BAND + BAND, h)):
            lo, hi = row_span(img, r, extent, background)
            if geometry == REUSE:
                # the background first, the covered pixels over it
                fill_background(img, r, lo, hi + 1, background)
                a, b = starts[r], starts[r + 1]
                cnt = b - a
                # rows KEPT_PX .. KEPT_NZ; literals here: in this parallel loop a named row
                # changes numba's machine code (see raster.py, "Named columns")
                qx, qy, qz = pix[0, a:b], pix[1, a:b], pix[2, a:b]
                mx, my, mz = pix[3, a:b], pix[4, a:b], pix[5, a:b]
                at, first = cols, a
            else:
                cnt = _gather_row(r, lo, hi, tri_buf, planes, renorm, ray, background, img,
                                  col, px, py, pz, nx, ny, nz, s)  # fmt: skip
                if geometry == KEEP:
                    a = starts[r]
                    for k in range(cnt):
                        cols[a + k] = col[k]
                        # rows KEPT_PX .. KEPT_NZ (literals: see REUSE above)
                        pix[0, a + k], pix[1, a + k], pix[2, a + k] = px[k], py[k], pz[k]
                        pix[3, a + k], pix[4, a + k], pix[5, a + k] = nx[k], ny[k], nz[k]
                qx, qy, qz, mx, my, mz = px, py, pz, nx, ny, nz
                at, first = col, 0
            if tri_mat.shape[0] == 0:  # one material
                spec[band] += _light_row(cnt, qx, qy, qz, mx, my, mz, lk, lv, unit, lc,
                                         mat, n_int, bits, blinn, vx, vy, vz, s, pw,
                                         ar, ag, ab)  # fmt: skip
            else:
                spec[band] += _light_runs(cnt, r, at, first, tri_buf, tri_mat, mats, n_ints,
                                          qx, qy, qz, mx, my, mz, lk, lv, unit, lc, blinn,
                                          vx, vy, vz, s, pw, ar, ag, ab)  # fmt: skip
            for k in range(cnt):  # pass 3: the bytes in a SIMD loop, then stored in place
                br[k] = _byte(ar[k])
                bg[k] = _byte(ag[k])
                bb[k] = _byte(ab[k])
            for k in range(cnt):
                c = at[first + k]
                img[r, c, 0] = br[k]
                img[r, c, 1] = bg[k]
                img[r, c, 2] = bb[k]
    n_spec = 0
    for b in range(n_bands):  # not spec.sum(): one function fewer to compile (raster.py)
        n_spec += spec[b]
    return img, n_spec
