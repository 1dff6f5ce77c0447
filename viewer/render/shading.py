r"""Flat, Gouraud and Phong shading on top of the G-buffer (numba kernels).

The three algorithms of the lecture differ in *where* the illumination
model of :mod:`viewer.render.illumination` is evaluated:

* **flat**: once per triangle, at its centroid, with the face normal;
* **Gouraud**: once per vertex with the vertex normal; the clamped
  colours are interpolated across the triangle;
* **Phong**: the normal and the view-space position are interpolated,
  the normal renormalised, and the model evaluated at every pixel
  (the vectorised kernel in :mod:`viewer.render.phong`).

Interpolation weights come from the G-buffer's screen-space barycentrics
:math:`(b_0, b_1, b_2)`. Perspective-correct interpolation divides by each
vertex's clip w and renormalises,
:math:`\lambda_i = (b_i / w_i) / \sum_j b_j / w_j`, which is linear in
*view* space; screen-space interpolation (the lecture's scanline
algorithm) uses :math:`b_i` directly.

This module's kernels (flat's and Gouraud's lighting, and resolving
their colours into the image) compute in float64 scalars (numba does not
vectorise this branchy loop, so float32 would gain nothing) and keep the
lit colours as float32; only per-pixel Phong, in :mod:`viewer.render.phong`,
computes in float32. They skip what the material does not need: no
diffuse work when kd = 0, no specular power when ks = 0.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..scene.schema import Illumination
from .jit import parallel
from .memo import by_value, readonly
from .raster import B1, B2, ORIGIN_C, ORIGIN_R, PER_C, PER_R, PLANE, VALUE

FLAT, GOURAUD, PHONG = 0, 1, 2

# material_vector, (10,) float64: the material as the kernels read it
#   index  0   1   2   3    4    5    6   7   8   9
#          Cr  Cg  Cb  Csr  Csg  Csb  ka  kd  ks  n
#   (C: the diffuse colour, Cs: the specular colour, n: the exponent illumination uses)
MAT_CR, MAT_CG, MAT_CB, MAT_SR, MAT_SG, MAT_SB, MAT_KA, MAT_KD, MAT_KS, MAT_N = range(10)

# color_planes, (t, 14) float64: Gouraud's colour over each triangle, as planes (raster.py)
#   column  0   1   2-4   5-7   8-10  11-13
#           c0  r0  R w   G w   B w   w        (w: 1/w of clip space, or 1 in screen space)
COLOR_R, COLOR_W = 2, 11  # the first plane of the colour (G and B follow), and w's
COLOR_COLUMNS = 14


@nb.njit(cache=True, inline="always", error_model="numpy")
def _spec_pow(x, n, n_int):
    """x ** n; by repeated squaring when n is a whole number (n_int >= 0).

    Textbook: :func:`viewer.render.textbook.specular`. Differs for speed: a whole exponent by
    repeated squaring, not a general power.
    """
    if n_int < 0:
        return math.pow(x, n)
    return ipow(x, n_int)


@nb.njit(cache=True, inline="always")
def power_bits(n_int):
    """How many bits the whole exponent n_int has (0 for n_int <= 0, or when it is not
    whole, n_int < 0): the squarings a row's vectorised power loop runs."""
    bits = 0
    while n_int >= 0 and (n_int >> bits) > 0:
        bits += 1
    return bits


@nb.njit(cache=True, inline="always", error_model="numpy")
def ipow(x, k):
    """x ** k for a whole k >= 0, by repeated squaring: about log2(k) multiplications.

    Shared by the lighting kernels (:func:`_spec_pow`) and hybrid's bound
    (``boundkernel``), so both raise to a power with the same operations.
    """
    result = 1.0
    base = x
    while k > 0:
        if k & 1:
            result *= base
        base *= base
        k >>= 1
    return result


@nb.njit(cache=True, error_model="numpy")
def _illuminate(px, py, pz, nx, ny, nz, lk, lv, lc, mat, n_int, blinn, out):
    """The contract's equation at one point; writes unclamped (r, g, b) into ``out``.

    mat = (Cr, Cg, Cb, Csr, Csg, Csb, ka, kd, ks, n). Returns how many times
    the specular power was evaluated (for ``Renderer.stats``).

    Textbook: :func:`viewer.render.textbook.illuminate`. Differs for speed: scalar arithmetic,
    no arrays; no diffuse work when kd = 0 and no power when ks = 0.
    """
    cr, cg, cb = mat[MAT_CR], mat[MAT_CG], mat[MAT_CB]
    ka, kd, ks, n = mat[MAT_KA], mat[MAT_KD], mat[MAT_KS], mat[MAT_N]
    r = ka * cr
    g = ka * cg
    b = ka * cb
    n_spec = 0
    # V = normalize(-P): a local viewer, in parallel projection too (as VTK)
    inv = math.sqrt(px * px + py * py + pz * pz)
    inv = 1.0 / inv if inv > 0.0 else 0.0
    vx, vy, vz = -px * inv, -py * inv, -pz * inv
    for j in range(lk.shape[0]):
        if lk[j] == 0:  # directional: L is stored
            lx, ly, lz = lv[j, 0], lv[j, 1], lv[j, 2]
        else:  # point: L = normalize(position - P)
            lx, ly, lz = lv[j, 0] - px, lv[j, 1] - py, lv[j, 2] - pz
            d = math.sqrt(lx * lx + ly * ly + lz * lz)
            d = 1.0 / d if d > 0.0 else 0.0
            lx, ly, lz = lx * d, ly * d, lz * d
        ndl = nx * lx + ny * ly + nz * lz
        if ndl <= 0.0:
            continue  # unlit side: no diffuse, and S = 0 by the contract
        if kd > 0.0:
            f = kd * ndl
            r += f * cr * lc[j, 0]
            g += f * cg * lc[j, 1]
            b += f * cb * lc[j, 2]
        if ks > 0.0:
            if blinn:
                hx, hy, hz = lx + vx, ly + vy, lz + vz
                h = math.sqrt(hx * hx + hy * hy + hz * hz)
                s = (nx * hx + ny * hy + nz * hz) / h if h > 0.0 else 0.0
            else:
                rx = 2.0 * ndl * nx - lx
                ry = 2.0 * ndl * ny - ly
                rz = 2.0 * ndl * nz - lz
                s = rx * vx + ry * vy + rz * vz
            # clamp to [0, 1]: exact for unit vectors, and rounding to 1 + 2^-52 at the
            # mirror direction would overflow s^n for a huge exponent (then inf * 0 = NaN)
            s = min(max(s, 0.0), 1.0)
            sp = ks * _spec_pow(s, n, n_int)
            n_spec += 1
            r += sp * mat[MAT_SR] * lc[j, 0]
            g += sp * mat[MAT_SG] * lc[j, 1]
            b += sp * mat[MAT_SB] * lc[j, 2]
    out[0], out[1], out[2] = r, g, b
    return n_spec


@parallel(error_model="numpy")
def shade_points(P, N, flip, lk, lv, lc, mat, n_int, blinn):
    """Clamped colours (n, 3) float32 at points P (n, 3) with normals N (n, 3),
    and the number of specular power evaluations.

    ``flip`` (n,) bool negates the normal (back faces, two-sided lighting).

    Textbook: :func:`viewer.render.textbook.illuminate`. Differs for speed: all the points flat
    or Gouraud shading needs, lit in one parallel call: a Gouraud vertex once per facing it is
    seen with, not once per triangle.
    """
    m = P.shape[0]
    out = np.empty((m, 3), np.float32)
    spec = np.zeros(m, np.int64)
    scratch = np.empty((m, 3))  # one allocation, not one per point
    for i in nb.prange(m):
        s = -1.0 if flip[i] else 1.0
        rgb = scratch[i]
        spec[i] = _illuminate(
            P[i, 0], P[i, 1], P[i, 2], s * N[i, 0], s * N[i, 1], s * N[i, 2],
            lk, lv, lc, mat, n_int, blinn, rgb,
        )  # fmt: skip
        for c in range(3):
            out[i, c] = min(max(rgb[c], 0.0), 1.0)
    n_spec = 0
    for i in range(m):  # not spec.sum(): one function fewer to compile (raster.py)
        n_spec += spec[i]
    return out, n_spec


@nb.njit(cache=True, inline="always")
def fill_background(img, r, c0, c1, background):
    """img[r, c0:c1] = background.

    Textbook: none; it serves :func:`viewer.render.textbook.shade` for speed: writes the
    background colour.
    """
    for c in range(c0, c1):
        img[r, c, 0] = background[0]
        img[r, c, 1] = background[1]
        img[r, c, 2] = background[2]


@nb.njit(cache=True, inline="always")
def relative_inv_w(iw, top, persp):
    """float32 1/w of a vertex in units of the largest drawn 1/w (capped at 1), or 1
    without perspective correction: the weight interpolation gives each corner.

    Textbook: :func:`viewer.render.textbook.varyings`. Differs for speed: 1/w in units of the
    largest drawn 1/w, in float32 (the ratio q/w : 1/w does not change).
    """
    if not persp:
        return np.float32(1.0)
    if top > 0.0:
        return np.float32(min(iw / top, 1.0))
    return np.float32(0.0)


@nb.njit(cache=True, inline="always")
def write_plane(out, i, col, weights, a0, a1, a2):
    """out[i, col:col + 3] = the plane over the screen of a quantity whose values at
    triangle i's corners 0, 1 and 2 are a0, a1 and a2.

    The quantity is a0 + b1 (a1 - a0) + b2 (a2 - a0), and the weights b1, b2 are
    planes themselves (``weights``: the G-buffer's ``planes``), so it is one: its
    value at the centre of pixel (c0, r0) and its steps per column and per row.

    Textbook: :func:`viewer.render.textbook.scanline`. Differs for speed: a quantity linear on
    the screen as its value at one pixel and its steps per column and per row, evaluated at each
    pixel directly: the same linear function the scanline's edge and span increments step along.
    """
    e1, e2 = float(a1) - float(a0), float(a2) - float(a0)
    out[i, col + VALUE] = a0 + weights[i, B1] * e1 + weights[i, B2] * e2
    out[i, col + PER_C] = weights[i, B1 + PER_C] * e1 + weights[i, B2 + PER_C] * e2
    out[i, col + PER_R] = weights[i, B1 + PER_R] * e1 + weights[i, B2 + PER_R] * e2


@nb.njit(cache=True, inline="always")
def row_span(img, r, extent, background):
    """Row r's covered columns (lo, hi) from the G-buffer's ``extent``, with the
    background written outside them (lo > hi: the row is all background).

    Textbook: none; it serves :func:`viewer.render.textbook.scanline` for speed: the columns of
    a row that any triangle covers, from the G-buffer.
    """
    w = img.shape[1]
    lo, hi = extent[r, 0], extent[r, 1]
    if hi < lo:
        lo, hi = w, w - 1
    fill_background(img, r, 0, lo, background)
    fill_background(img, r, hi + 1, w, background)
    return lo, hi


@parallel()
def color_planes(tris, weights, inv_w, inv_w_top, persp, front, vcol_front, vcol_back):
    """(t, 14) float64: each triangle's Gouraud colour as planes over the screen.

    Columns: the pixel origin (c0, r0), then for R w, G w, B w and w (w = 1/w of
    clip space in perspective-correct mode, 1 otherwise) the value at the centre
    of pixel (c0, r0) and the steps per column and per row: the colour at a pixel
    is the ratio, perspective-correct interpolation of the vertex colours. A
    triangle takes the colours its facing was lit with (two-sided lighting).

    Textbook: :func:`viewer.render.textbook.gouraud`. Differs for speed: the colour/w and 1/w of
    each triangle as planes (``write_plane``), built once per G-buffer from colours lit once per
    vertex.
    """
    t = tris.shape[0]
    out = np.empty((t, 14))  # COLOR_COLUMNS (a literal: see raster.py)
    for i in nb.prange(t):
        out[i, ORIGIN_C], out[i, ORIGIN_R] = weights[i, ORIGIN_C], weights[i, ORIGIN_R]
        v0, v1, v2 = tris[i, 0], tris[i, 1], tris[i, 2]
        w0 = float(relative_inv_w(inv_w[v0], inv_w_top, persp))
        w1 = float(relative_inv_w(inv_w[v1], inv_w_top, persp))
        w2 = float(relative_inv_w(inv_w[v2], inv_w_top, persp))
        for q in range(4):
            if q == 3:
                a0, a1, a2 = w0, w1, w2
            elif front[i]:
                a0, a1, a2 = vcol_front[v0, q] * w0, vcol_front[v1, q] * w1, vcol_front[v2, q] * w2
            else:
                a0, a1, a2 = vcol_back[v0, q] * w0, vcol_back[v1, q] * w1, vcol_back[v2, q] * w2
            write_plane(out, i, COLOR_R + PLANE * q, weights, a0, a1, a2)  # R, G, B w, then w
    return out


@nb.njit(cache=True, inline="always")
def _to_byte(x):
    """Textbook: :func:`viewer.render.textbook.to_8bit`. Differs for speed: branch-free."""
    # clamp to [0, 1], then round(255 x), halves up; branch-free (and NaN -> 0)
    return np.uint8(np.int32(min(max(x, 0.0), 1.0) * 255.0 + 0.5))


@parallel(error_model="numpy")
def shade_colors(tri_buf, extent, mode, tri_color, colors, background):
    """Resolve the G-buffer into an (H, W, 3) uint8 image from precomputed colours.

    mode FLAT reads ``tri_color`` (t, 3), one colour per triangle; GOURAUD
    interpolates the vertex colours with ``colors``, the (t, 14) planes of
    ``color_planes``. (Phong lights every pixel: see :mod:`viewer.render.phong`.)
    ``extent`` is the G-buffer's covered column range per row.

    Textbook: :func:`viewer.render.textbook.gouraud`. Differs for speed: one parallel pass over
    the G-buffer's rows (flat: ``flat``'s colour per triangle, precomputed); each pixel
    evaluates its triangle's planes instead of stepping along the edges and spans.
    """
    h, w = tri_buf.shape
    img = np.empty((h, w, 3), np.uint8)
    # flat: each triangle's colour as bytes, once, not once per pixel
    n_flat = tri_color.shape[0] if mode == FLAT else 0
    flat = np.empty((n_flat, 3), np.uint8)
    for t in nb.prange(n_flat):
        for k in range(3):
            flat[t, k] = _to_byte(tri_color[t, k])
    for r in nb.prange(h):
        lo, hi = row_span(img, r, extent, background)
        for c in range(lo, hi + 1):
            t = tri_buf[r, c]
            if t < 0:
                fill_background(img, r, c, c + 1, background)
            elif mode == FLAT:
                for k in range(3):
                    img[r, c, k] = flat[t, k]
            else:
                resolve_gouraud(img, r, c, t, colors)
    return img


@nb.njit(cache=True, inline="always")
def resolve_gouraud(img, r, c, t, colors):
    """img[r, c] = triangle t's interpolated colour at pixel (r, c), from its ``color_planes``.

    Textbook: :func:`viewer.render.textbook.gouraud`. Differs for speed: the colour/w and 1/w
    planes evaluated at the pixel, and their ratio.
    """
    dc = c - colors[t, ORIGIN_C]
    dr = r - colors[t, ORIGIN_R]
    inv = 1.0 / (
        colors[t, COLOR_W] + colors[t, COLOR_W + PER_C] * dc + colors[t, COLOR_W + PER_R] * dr
    )
    for k in range(3):
        j = COLOR_R + PLANE * k
        x = (colors[t, j] + colors[t, j + PER_C] * dc + colors[t, j + PER_R] * dr) * inv
        img[r, c, k] = _to_byte(x)


@by_value()
def material_vector(
    material, illumination=Illumination.PHONG, terms_on=(True, True, True)
) -> tuple[np.ndarray, int]:
    """Pack the material for the kernels; ``n_int`` >= 0 when the exponent is whole.

    The exponent is the one ``illumination`` uses (``MaterialConfig.exponent``).
    Cached per material (a read-only array): the shade stage asks on every frame.
    Its entries are in the order of the MAT_* table at the top of this module.
    """
    ka = material.ambient if terms_on[0] else 0.0
    kd = material.diffuse if terms_on[1] else 0.0
    ks = material.specular if terms_on[2] else 0.0
    n = float(material.exponent(illumination))
    mat = np.array([*material.color, *material.specular_color, ka, kd, ks, n], dtype=np.float64)
    n_int = int(n) if n.is_integer() and n < 2**31 else -1
    readonly(mat)
    return mat, n_int
