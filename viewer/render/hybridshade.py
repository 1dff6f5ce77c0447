"""Hybrid shading in the fast renderer: each pixel shaded once, by its triangle's method.

:mod:`viewer.render.hybrid` derives, per triangle, a bound of how far per-pixel
Phong can depart from interpolating the exact colours at its corners
(:mod:`viewer.render.boundkernel` computes it for the visible triangles).
:func:`shade_hybrid` then draws the frame in one parallel pass over the
G-buffer's rows. Each row is split, in one scalar pass, between the triangles
to interpolate (their pixels resolved from Gouraud's colour planes, corner
colours lit once per vertex as Gouraud shading lights them) and the others,
lit per pixel with the Phong kernel's own helpers (:mod:`viewer.render.phong`).
Over a light drag the per-pixel P and N are kept and read back as Phong keeps
them (the same arrays), so a light move neither interpolates nor renormalises
them again, whichever triangles it interpolates.

No pixel is lit twice, and each is Gouraud's or Phong's bit for bit.
:func:`hide_triangles` serves fast Phong's scenes of several materials.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .jit import parallel
from .phong import (
    _FAST,
    BAND,
    INTERPOLATE,
    KEEP,
    REUSE,
    _byte,
    _gather_row,
    _light_row,
    _light_runs,
)
from .raster import ORIGIN_C, ORIGIN_R, PER_C, PER_R, PLANE
from .shading import COLOR_R, COLOR_W, _to_byte, fill_background, power_bits, row_span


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


# Gouraud's pixels of a row are resolved in two steps: _pack, in the scalar pass that
# splits the row between the methods, evaluates each one's colour / w and 1 / w planes
# into the scratch q (4, W) float64; _resolve then divides and writes the bytes in SIMD
# loops. The arithmetic is shading.resolve_gouraud's, in the same order and without
# fast-math (these helpers are compiled on their own, whatever kernel calls them), so
# each such pixel is Gouraud's bit for bit.


@nb.njit(cache=True, inline="always")
def _pack(r, c, t, colors, n, at, q):
    """Put pixel (r, c) of triangle t at place n of Gouraud's packed row (``at``, ``q``)."""
    dc = c - colors[t, ORIGIN_C]
    dr = r - colors[t, ORIGIN_R]
    at[n] = c
    for k in range(4):  # R, G, B (times 1 / w), then 1 / w
        j = COLOR_W if k == 3 else COLOR_R + PLANE * k
        q[k, n] = colors[t, j] + colors[t, j + PER_C] * dc + colors[t, j + PER_R] * dr


@nb.njit(cache=True)
def _resolve(img, r, n, at, q):
    """img[r, at[:n]] = the packed colours q[:3, :n] / q[3, :n] as bytes.

    Textbook: :func:`viewer.render.textbook.gouraud`. Differs for speed: only the
    interpolated triangles' pixels of a row, packed; the ratio and the bytes vectorised.
    """
    qr, qg, qb, qw = q[0], q[1], q[2], q[3]
    for k in range(n):  # SIMD: the perspective-correct ratio
        inv = 1.0 / qw[k]
        qr[k] *= inv
        qg[k] *= inv
        qb[k] *= inv
    for k in range(n):
        c = at[k]
        img[r, c, 0] = _to_byte(qr[k])
        img[r, c, 1] = _to_byte(qg[k])
        img[r, c, 2] = _to_byte(qb[k])


@nb.njit(cache=True)
def _hide_row(r, lo, hi, tri_buf, chosen, out, colors, at, q):
    """out[r, lo:hi + 1] = row r of ``tri_buf`` with -1 (background) for the chosen
    triangles, what the Phong pass may light; their pixels packed for ``_resolve``.
    Returns how many."""
    n = 0
    for c in range(lo, hi + 1):
        t = tri_buf[r, c]
        if t >= 0 and chosen[t]:
            out[r, c] = -1
            _pack(r, c, t, colors, n, at, q)
            n += 1
        else:
            out[r, c] = t
    return n


@nb.njit(cache=True)
def _compact(cnt, r, tri_buf, chosen, col, px, py, pz, nx, ny, nz, colors, at, q):
    """Split a packed row (col, P, N)[:cnt]: the chosen triangles' pixels to Gouraud's
    packed row (``at``, ``q``), the others kept in place, in order. Returns both counts."""
    m = n = 0
    for k in range(cnt):
        c = col[k]
        t = tri_buf[r, c]
        if chosen[t]:
            _pack(r, c, t, colors, n, at, q)
            n += 1
        else:
            col[m] = c
            px[m], py[m], pz[m] = px[k], py[k], pz[k]
            nx[m], ny[m], nz[m] = nx[k], ny[k], nz[k]
            m += 1
    return m, n


@nb.njit(cache=True)
def _unpack(r, a, b, tri_buf, chosen, pix, cols, col, px, py, pz, nx, ny, nz, colors, at, q):
    """Split row r's kept pixels (``pix``, ``cols`` from ``a`` to ``b``): P and N of the
    per-pixel triangles packed into (col, P, N), the chosen ones' to Gouraud's packed row.
    Returns both counts."""
    m = n = 0
    for k in range(a, b):
        c = cols[k]
        t = tri_buf[r, c]
        if chosen[t]:
            _pack(r, c, t, colors, n, at, q)
            n += 1
        else:
            col[m] = c
            # rows KEPT_PX .. KEPT_NZ (literals: see phong.shade_phong)
            px[m], py[m], pz[m] = pix[0, k], pix[1, k], pix[2, k]
            nx[m], ny[m], nz[m] = pix[3, k], pix[4, k], pix[5, k]
            m += 1
    return m, n


@parallel(error_model="numpy", fastmath=_FAST)
def shade_hybrid(tri_buf, extent, planes, renorm, ray, lk, lv, unit, lc, mat, n_int,
                 blinn, background, geometry, starts, pix, cols, tri_mat, mats, n_ints,
                 chosen, colors):  # fmt: skip
    """Hybrid shading of the G-buffer in one pass: (H, W, 3) uint8, the specular
    evaluations and the pixels interpolated.

    The pixels of the triangles ``chosen`` (t,) bool are resolved from Gouraud's
    ``colors`` (``shading.color_planes``), the others lit per pixel exactly as
    :func:`viewer.render.phong.shade_phong` lights them (its arguments, the same
    meaning; the same helpers, so each pixel is Gouraud's or Phong's bit for bit).
    ``geometry`` is Phong's: INTERPOLATE gathers P and N of the per-pixel triangles
    only; KEEP gathers them at every covered pixel and keeps them (a light drag's
    next frames then interpolate other triangles, or fewer); REUSE reads them back.

    Textbook: :func:`viewer.render.hybrid.draw_hybrid`. Differs for speed: both methods in
    one parallel pass over the rows; the per-pixel P and N kept over a light drag, as
    Phong keeps them.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    # INTERPOLATE: the G-buffer with the chosen triangles hidden, row by row
    hid = np.empty((h if geometry == INTERPOLATE else 0, w), np.int32)
    n_bands = (h + BAND - 1) // BAND
    spec = np.zeros(n_bands, np.int64)
    interpolated = np.zeros(n_bands, np.int64)
    bits = power_bits(n_int)
    for band in nb.prange(n_bands):
        col = np.empty(w, np.int32)
        work = np.empty((14, w), np.float32)
        rgb = np.empty((3, w), np.uint8)
        at = np.empty(w, np.int32)
        q = np.empty((4, w))  # Gouraud's pixels: colour / w and 1 / w
        br, bg, bb = rgb[0], rgb[1], rgb[2]
        px, py, pz, nx, ny, nz = work[0], work[1], work[2], work[3], work[4], work[5]
        vx, vy, vz, s, pw = work[6], work[7], work[8], work[9], work[10]
        ar, ag, ab = work[11], work[12], work[13]
        for r in range(band * BAND, min(band * BAND + BAND, h)):
            lo, hi = row_span(img, r, extent, background)
            if geometry == REUSE:
                fill_background(img, r, lo, hi + 1, background)
                cnt, n = _unpack(r, starts[r], starts[r + 1], tri_buf, chosen, pix, cols, col,
                                 px, py, pz, nx, ny, nz, colors, at, q)  # fmt: skip
            elif geometry == KEEP:
                cnt = _gather_row(r, lo, hi, tri_buf, planes, renorm, ray, background, img,
                                  col, px, py, pz, nx, ny, nz, s)  # fmt: skip
                a = starts[r]
                for k in range(cnt):
                    cols[a + k] = col[k]
                    # rows KEPT_PX .. KEPT_NZ (literals: see phong.shade_phong)
                    pix[0, a + k], pix[1, a + k], pix[2, a + k] = px[k], py[k], pz[k]
                    pix[3, a + k], pix[4, a + k], pix[5, a + k] = nx[k], ny[k], nz[k]
                cnt, n = _compact(cnt, r, tri_buf, chosen, col, px, py, pz, nx, ny, nz,
                                  colors, at, q)  # fmt: skip
            else:
                n = _hide_row(r, lo, hi, tri_buf, chosen, hid, colors, at, q)
                cnt = _gather_row(r, lo, hi, hid, planes, renorm, ray, background, img,
                                  col, px, py, pz, nx, ny, nz, s)  # fmt: skip
            _resolve(img, r, n, at, q)
            interpolated[band] += n
            if tri_mat.shape[0] == 0:  # one material
                spec[band] += _light_row(cnt, px, py, pz, nx, ny, nz, lk, lv, unit, lc,
                                         mat, n_int, bits, blinn, vx, vy, vz, s, pw,
                                         ar, ag, ab)  # fmt: skip
            else:
                spec[band] += _light_runs(cnt, r, col, 0, tri_buf, tri_mat, mats, n_ints,
                                          px, py, pz, nx, ny, nz, lk, lv, unit, lc, blinn,
                                          vx, vy, vz, s, pw, ar, ag, ab)  # fmt: skip
            for k in range(cnt):  # the bytes as phong.shade_phong makes them
                br[k] = _byte(ar[k])
                bg[k] = _byte(ag[k])
                bb[k] = _byte(ab[k])
            for k in range(cnt):
                c = col[k]
                img[r, c, 0] = br[k]
                img[r, c, 1] = bg[k]
                img[r, c, 2] = bb[k]
    n_spec = n_interpolated = 0
    for b in range(n_bands):  # not .sum(): one function fewer to compile (raster.py)
        n_spec += spec[b]
        n_interpolated += interpolated[b]
    return img, n_spec, n_interpolated
