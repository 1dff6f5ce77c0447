r"""Shading with a texture: the texel replaces C in the ambient and diffuse terms.

With the texel T at a pixel, the contract's equation becomes

.. math:: I = T \underbrace{\Big(k_a + \sum_l k_d \max(N\cdot L_l, 0)\, I_l\Big)}_{A}
          + \underbrace{\sum_l k_s\, S_l\, C_s\, I_l}_{S},

so each model lights the same two parts, A (the equation with C = 1 and
no specular term) and S (only the specular term), where it lights, and
multiplies by the texel *per pixel*, where the texture varies:

* **Phong** (:func:`shade_phong_textured`) lights A and S at every pixel
  (the packed rows of :mod:`viewer.render.phong`, lit by :func:`_light_parts`:
  ``_light_row``'s arithmetic, the two sums kept apart) and writes
  round(255 clamp(T A + S)). With bump mapping
  each pixel's interpolated normal is first tilted by Blinn's perturbation
  (:func:`viewer.render.bumpkernels.perturb_at`) from the height field's
  slopes there and its triangle's tangents.
* **Gouraud** lights A and S at the vertices (each clamped to [0, 1], as
  Gouraud's colours are), interpolates both across the triangle, and
  combines them with the texel at each pixel; **flat** does the same with
  its one A and one S per face (:func:`shade_colors_textured`).

An object without a texture in a scene with textured ones has T = 1 and
its own colour in A. The untextured kernels (:mod:`viewer.render.phong`,
:mod:`viewer.render.shading`) are not touched: a scene without a texture
never runs this module.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .bumpkernels import perturb_at
from .jit import parallel
from .phong import _FAST, BAND, KEEP, REUSE, _byte, _gather_row
from .raster import ORIGIN_C, ORIGIN_R, PER_C, PER_R, PLANE
from .shading import (
    COLOR_R,
    COLOR_W,
    FLAT,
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
    _to_byte,
    fill_background,
    power_bits,
    row_span,
)


def split_material(mat: np.ndarray, textured: bool) -> tuple[np.ndarray, np.ndarray]:
    """The material vectors of A (C = 1 when textured, ks = 0) and S (ka = kd = 0)."""
    a = np.array(mat, dtype=np.float64)
    s = np.array(mat, dtype=np.float64)
    if textured:
        a[[MAT_CR, MAT_CG, MAT_CB]] = 1.0
    a[MAT_KS] = 0.0
    s[[MAT_KA, MAT_KD]] = 0.0
    a.flags.writeable = s.flags.writeable = False
    return a, s


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _light_parts(cnt, px, py, pz, nx, ny, nz, lk, lv, unit, lc, mat_a, mat_s, n_int, bits,
                 blinn, vx, vy, vz, s, pw, ar, ag, ab, sr, sg, sb):  # fmt: skip
    """A and S for ``cnt`` packed pixels in one pass over the lights; the specular evaluations.

    ``phong._light_row``'s arithmetic, pixel for pixel, with its two sums kept
    apart: the ambient and diffuse terms (colours from ``mat_a``) into A, the
    specular term (``mat_s``'s ks, Cs and n) into S. V and each light's L
    and N·L are computed once for both (lit as two materials, A and S cost
    twice: a relight of the bench's textured sphere took 2.2 ms on one
    thread in two passes, 1.1 ms in this one).

    Textbook: :func:`viewer.render.textbook.illuminate` with a texture (``textbook.phong``).
    Differs for speed: as ``_light_row``; float32, branch-free loops over a row's packed pixels.
    """
    f32 = np.float32
    cr, cg, cb = f32(mat_a[MAT_CR]), f32(mat_a[MAT_CG]), f32(mat_a[MAT_CB])
    ka, kd = f32(mat_a[MAT_KA]), f32(mat_a[MAT_KD])
    csr, csg, csb = f32(mat_s[MAT_SR]), f32(mat_s[MAT_SG]), f32(mat_s[MAT_SB])
    ks, n = f32(mat_s[MAT_KS]), mat_s[MAT_N]
    zero, one = f32(0.0), f32(1.0)
    for k in range(cnt):
        d = math.sqrt(px[k] * px[k] + py[k] * py[k] + pz[k] * pz[k])
        inv = one / d if d > zero else zero
        vx[k], vy[k], vz[k] = -px[k] * inv, -py[k] * inv, -pz[k] * inv
        ar[k], ag[k], ab[k] = ka * cr, ka * cg, ka * cb
        sr[k], sg[k], sb[k] = zero, zero, zero
    n_spec = 0
    spec = ks > zero  # ks = 0: no R (or H), no s, no power
    for j in range(lk.shape[0]):
        ir, ig, ib = f32(lc[j, 0]), f32(lc[j, 1]), f32(lc[j, 2])
        fr, fg, fb = kd * cr * ir, kd * cg * ig, kd * cb * ib
        point = lk[j] != 0
        qx, qy, qz = f32(lv[j, 0]), f32(lv[j, 1]), f32(lv[j, 2])
        if point:  # positions in the kernel's units (directions are unit vectors)
            qx, qy, qz = f32(lv[j, 0] / unit), f32(lv[j, 1] / unit), f32(lv[j, 2] / unit)
        lit = 0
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
                # S = 0 wherever N.L <= 0 (the contract), clamped to 1 as in _light_row
                s[k] = min(max(dot, zero), one) if nd > zero else zero
                lit += nd > zero
        if spec:
            n_spec += lit
            if n_int >= 0:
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
            gr, gg, gb = ks * csr * ir, ks * csg * ig, ks * csb * ib
            for k in range(cnt):
                sr[k] += pw[k] * gr
                sg[k] += pw[k] * gg
                sb[k] += pw[k] * gb
    return n_spec


@nb.njit(cache=True, error_model="numpy")
def _light_parts_runs(cnt, r, at, first, tri_buf, tri_mat, mats_a, mats_s, n_ints, px, py, pz,
                      nx, ny, nz, lk, lv, unit, lc, blinn, vx, vy, vz, s, pw,
                      ar, ag, ab, sr, sg, sb):  # fmt: skip
    """``_light_parts`` for a row of several objects' pixels: each run of one object's pixels
    with its own materials (as ``phong._light_runs`` does for ``_light_row``).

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
        n_spec += _light_parts(k1 - k0, px[k0:k1], py[k0:k1], pz[k0:k1], nx[k0:k1], ny[k0:k1],
                               nz[k0:k1], lk, lv, unit, lc, mats_a[m], mats_s[m], n_int, bits,
                               blinn, vx[k0:k1], vy[k0:k1], vz[k0:k1], s[k0:k1], pw[k0:k1],
                               ar[k0:k1], ag[k0:k1], ab[k0:k1], sr[k0:k1], sg[k0:k1],
                               sb[k0:k1])  # fmt: skip
        k0 = k1
    return n_spec


ALL_ONE = -2  # _one_material: the scene has one material


@nb.njit(cache=True)
def _one_material(cnt, r, at, first, tri_buf, tri_mat):
    """The material of all ``cnt`` packed pixels of row r, or -1 when they have several,
    or :data:`ALL_ONE` when the scene has one (``tri_mat`` empty).

    A row of one object's pixels is lit by ``_light_parts`` at once, not run by run
    (measured: a floor with a ball on it relit 1.6 times slower run by run, though
    most of its rows show the floor alone). Why runs cost more is not known: not the
    slices' layout, since copying each run to contiguous rows first was slower still
    (``docs/PERFORMANCE.md``, "Textures").
    """
    if tri_mat.shape[0] == 0:
        return ALL_ONE
    if cnt == 0:
        return -1
    m = tri_mat[tri_buf[r, at[first]]]
    for k in range(1, cnt):
        if tri_mat[tri_buf[r, at[first + k]]] != m:
            return -1
    return m


@nb.njit(cache=True, error_model="numpy")
def _bump_row(r, cnt, col, tri_buf, tri_src, tangents, slopes, nx, ny, nz):
    """Tilt the ``cnt`` packed normals of row r by Blinn's perturbation (Phong's bump).

    Textbook: :func:`viewer.render.textbook.bump`. Differs for speed: the slopes read from the
    per-pixel image of :func:`viewer.render.texturing.bump_slopes`, in float32 rows.
    """
    for k in range(cnt):
        c = col[k]
        o = tri_src[tri_buf[r, c]]
        x, y, z = perturb_at(
            float(nx[k]), float(ny[k]), float(nz[k]),
            tangents[o, 0], tangents[o, 1], tangents[o, 2],
            tangents[o, 3], tangents[o, 4], tangents[o, 5],
            float(slopes[r, c, 0]), float(slopes[r, c, 1]),
        )  # fmt: skip
        nx[k], ny[k], nz[k] = x, y, z


@parallel(error_model="numpy")
def shade_phong_textured(tri_buf, extent, planes, renorm, ray, lk, lv, unit, lc, mat_a, mat_s,
                         n_int, blinn, background, geometry, starts, pix, cols, tri_mat,
                         mats_a, mats_s, n_ints, texel, bump, tri_src, tangents,
                         slopes):  # fmt: skip
    """Textured (and bump-mapped) Phong: (H, W, 3) uint8 and the specular evaluations.

    The arguments of :func:`viewer.render.phong.shade_phong`, with the material
    split into A and S (``mat_a``, ``mat_s``; ``mats_a``, ``mats_s`` for the
    table of several objects, :func:`split_material`), then:

    texel : (H, W, 3) float32, T at each covered pixel (1 for untextured objects)
    bump : whether to perturb the normals; then ``tri_src`` (t,) the original
        triangle of each drawn one, ``tangents`` (m, 6) its view-space P_u, P_v,
        and ``slopes`` (H, W, 2) the height's (h_u, h_v) at each pixel.
        A KEEP shade keeps the perturbed normals, so REUSE needs no bump.

    Textbook: :func:`viewer.render.textbook.phong` with a texture. Differs for speed: as
    ``shade_phong``; A and S lit together by ``_light_parts`` over the packed row.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    n_bands = (h + BAND - 1) // BAND
    spec = np.zeros(n_bands, np.int64)
    bits = power_bits(n_int)
    for band in nb.prange(n_bands):
        col = np.empty(w, np.int32)
        work = np.empty((17, w), np.float32)
        rgb = np.empty((3, w), np.uint8)
        br, bg, bb = rgb[0], rgb[1], rgb[2]
        px, py, pz, nx, ny, nz = work[0], work[1], work[2], work[3], work[4], work[5]
        vx, vy, vz, s, pw = work[6], work[7], work[8], work[9], work[10]
        ar, ag, ab = work[11], work[12], work[13]
        sr, sg, sb = work[14], work[15], work[16]
        for r in range(band * BAND, min(band * BAND + BAND, h)):
            lo, hi = row_span(img, r, extent, background)
            if geometry == REUSE:
                fill_background(img, r, lo, hi + 1, background)
                a, b = starts[r], starts[r + 1]
                cnt = b - a
                qx, qy, qz = pix[0, a:b], pix[1, a:b], pix[2, a:b]
                mx, my, mz = pix[3, a:b], pix[4, a:b], pix[5, a:b]
                at, first = cols, a
            else:
                cnt = _gather_row(r, lo, hi, tri_buf, planes, renorm, ray, background, img,
                                  col, px, py, pz, nx, ny, nz, s)  # fmt: skip
                if bump:
                    _bump_row(r, cnt, col, tri_buf, tri_src, tangents, slopes, nx, ny, nz)
                if geometry == KEEP:
                    a = starts[r]
                    for k in range(cnt):
                        cols[a + k] = col[k]
                        pix[0, a + k], pix[1, a + k], pix[2, a + k] = px[k], py[k], pz[k]
                        pix[3, a + k], pix[4, a + k], pix[5, a + k] = nx[k], ny[k], nz[k]
                qx, qy, qz, mx, my, mz = px, py, pz, nx, ny, nz
                at, first = col, 0
            m = _one_material(cnt, r, at, first, tri_buf, tri_mat)
            if m == ALL_ONE:  # one material
                spec[band] += _light_parts(cnt, qx, qy, qz, mx, my, mz, lk, lv, unit, lc,
                                           mat_a, mat_s, n_int, bits, blinn, vx, vy, vz, s, pw,
                                           ar, ag, ab, sr, sg, sb)  # fmt: skip
            elif m >= 0:  # a row of one object's pixels in a scene of several: lit at once
                n_m = n_ints[m]
                spec[band] += _light_parts(cnt, qx, qy, qz, mx, my, mz, lk, lv, unit, lc,
                                           mats_a[m], mats_s[m], n_m, power_bits(n_m), blinn,
                                           vx, vy, vz, s, pw, ar, ag, ab, sr, sg,
                                           sb)  # fmt: skip
            else:
                spec[band] += _light_parts_runs(cnt, r, at, first, tri_buf, tri_mat, mats_a,
                                                mats_s, n_ints, qx, qy, qz, mx, my, mz, lk, lv,
                                                unit, lc, blinn, vx, vy, vz, s, pw,
                                                ar, ag, ab, sr, sg, sb)  # fmt: skip
            for k in range(cnt):  # I = T A + S at each pixel
                c = at[first + k]
                br[k] = _byte(texel[r, c, 0] * ar[k] + sr[k])
                bg[k] = _byte(texel[r, c, 1] * ag[k] + sg[k])
                bb[k] = _byte(texel[r, c, 2] * ab[k] + sb[k])
            for k in range(cnt):
                c = at[first + k]
                img[r, c, 0] = br[k]
                img[r, c, 1] = bg[k]
                img[r, c, 2] = bb[k]
    n_spec = 0
    for b in range(n_bands):
        n_spec += spec[b]
    return img, n_spec


@nb.njit(cache=True, inline="always")
def _plane_color(colors, t, r, c, k):
    """Channel k of a Gouraud colour plane (``color_planes``) at pixel (r, c)."""
    dc = c - colors[t, ORIGIN_C]
    dr = r - colors[t, ORIGIN_R]
    q = colors[t, COLOR_W] + colors[t, COLOR_W + PER_C] * dc + colors[t, COLOR_W + PER_R] * dr
    j = COLOR_R + PLANE * k
    return (colors[t, j] + colors[t, j + PER_C] * dc + colors[t, j + PER_R] * dr) / q


@parallel(error_model="numpy")
def shade_colors_textured(tri_buf, extent, mode, tri_a, tri_s, colors_a, colors_s, texel,
                          background):  # fmt: skip
    """Flat or Gouraud with a texture: (H, W, 3) uint8 of round(255 clamp(T A + S)).

    mode FLAT reads one A and one S per drawn triangle (``tri_a``, ``tri_s``,
    (t, 3)); GOURAUD interpolates the vertex A and S from their planes
    (``colors_a``, ``colors_s``: ``color_planes`` of each). ``texel`` (H, W, 3)
    is T per pixel.

    Textbook: :func:`viewer.render.textbook.gouraud` and ``flat`` with a texture. Differs for
    speed: one parallel pass over the G-buffer's rows, each pixel from its triangle's planes.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    for r in nb.prange(h):
        lo, hi = row_span(img, r, extent, background)
        for c in range(lo, hi + 1):
            t = tri_buf[r, c]
            if t < 0:
                fill_background(img, r, c, c + 1, background)
                continue
            for k in range(3):
                if mode == FLAT:
                    a, s = tri_a[t, k], tri_s[t, k]
                else:
                    a, s = _plane_color(colors_a, t, r, c, k), _plane_color(colors_s, t, r, c, k)
                img[r, c, k] = _to_byte(texel[r, c, k] * a + s)
    return img
