"""Edge-function rasterizer writing a G-buffer (a visibility buffer).

Coverage follows the GPU rules, so it can match VTK pixel for pixel:

* screen coordinates (x right, y down) are snapped to 1/256 pixel
  (8 sub-pixel bits) and the edge functions are evaluated in exact int64
  arithmetic, stepped incrementally along rows and columns;
* a pixel is covered when its centre (c + 0.5, r + 0.5) is inside the
  triangle; a centre exactly on an edge belongs to the triangle only if
  the edge is a *left* edge or a *bottom* edge of the image (GL's top-left
  rule in framebuffer rows, which count from the bottom, as measured
  against VTK), so two triangles sharing an edge never both cover, nor
  both miss, a pixel;
* within a row the covered span is solved for exactly from the three edge
  inequalities (one integer division each), so the work is proportional to
  covered pixels, not to the bounding box (long slivers cost nothing); this
  measured faster, even for the 3-8 pixel boxes of a fine mesh, than
  stepping the edge functions across the box.

The G-buffer stores, per pixel, the triangle id (-1 for background), and
per triangle the planes of its depth key and of its *screen-space*
barycentrics (b1, b2; b0 = 1 - b1 - b2), from which any pixel's depth and
weights follow: one frame-sized store per fragment instead of four (the
depth test itself runs in a band-sized buffer that stays in cache).
Shading turns these into perspective-correct weights when asked, so one
G-buffer serves flat, Gouraud and Phong, with or without perspective
correction, and a light drag never re-rasterizes.

The depth key is larger-is-closer: 1/w in perspective (affine in screen
space, and its float precision is relative, so near/far ratios of 1e9
still separate surfaces 1e-3 of the viewing distance apart), and view z
in parallel projection. Ties go to the later triangle (GL_LEQUAL, as VTK).

The rows are split into horizontal bands processed by parallel threads;
each band walks the triangle list in order, so the result is deterministic.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from .jit import parallel
from .memo import readonly, readonly_view

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS
HALF = SUBPIXEL // 2
BAND_ROWS = 16
BIN_RUNS = 16  # the triangle list is binned in this many runs, in parallel

# Named columns. numba reads module-level integers as compile-time constants, so a
# named column costs what the bare number did. Not always inside a parallel kernel:
# numba's parallel analysis of np.empty((t, 8)) and of shade_phong's kept rows makes
# other machine code from a named number, so those few stay literals, commented (the
# compiled code of every kernel is the same as with bare numbers; checked with
# inspect_asm).
#
# A plane over the screen is a quantity that is affine in the pixel's row and column:
# three numbers, its value at the centre of the triangle's pixel (c0, r0) and its steps
# per column and per row, q(r, c) = q[VALUE] + (c - c0) q[PER_C] + (r - r0) q[PER_R].
# The tables of planes (this G-buffer's, Gouraud's colours, Phong's attributes) start
# with the pixel (c0, r0) and hold one plane per quantity, PLANE columns each.
VALUE, PER_C, PER_R = 0, 1, 2  # a plane's columns, from its first
PLANE = 3  # columns per plane
ORIGIN_C, ORIGIN_R = 0, 1  # every table of planes: the pixel (c0, r0) the planes start at
# GBuffer.planes, (t, 8) float64: the screen-space weights of corners 1 and 2
#   column  0   1   2   3    4    5   6    7
#           c0  r0  b1  b1c  b1r  b2  b2c  b2r
B1, B2 = 2, 5  # the first column of each weight's plane
WEIGHT_COLUMNS = 8


@dataclass(frozen=True)
class GBuffer:
    """Per-pixel visibility: which triangle, where in it, how deep.

    The rasterizer writes only the triangle id of each pixel; how deep the
    pixel is and where in its triangle it lies follow from the triangle alone.
    Its depth key and the screen-space weights of its corners are affine over
    the screen, so ``depth_planes`` holds each triangle's key at one pixel and
    its steps per column and per row (``depth`` is evaluated from them), and
    ``planes`` holds, per triangle, the weights of corners 1 and 2 at one
    pixel and their steps per column and per row, and ``b1`` / ``b2`` are
    evaluated from them (on first use: the shading kernels read ``planes``).
    """

    tri: np.ndarray  # (H, W) int32, -1 where nothing is drawn
    # (t, 3) float64 per triangle: its depth key at the centre of pixel (c0, r0) of
    # ``planes`` and the key's steps per column and per row (see ``depth``)
    depth_planes: np.ndarray
    # (t, 8) float64 per triangle: c0, r0, then b1 at the centre of pixel (c0, r0), its
    # step per column and per row, then the same for b2 (see ``weights_at``)
    planes: np.ndarray
    writes: np.ndarray | None = None  # (H, W) int32 coverage count, when asked for
    visible: np.ndarray | None = None  # (t,) bool: the triangle won at least one pixel
    covered: int = 0  # pixels with tri >= 0
    # (H, 2) int32: per row, the first and last column any triangle touched (first >
    # last: none); outside them the row is background, so later passes skip it
    extent: np.ndarray | None = None
    n_visible: int = 0  # triangles that won at least one pixel

    @property
    def mask(self) -> np.ndarray:
        return self.tri >= 0

    @functools.cached_property
    def depth(self) -> np.ndarray:
        """(H, W) float32 depth key (1/w or view z, larger is closer), -inf where nothing is drawn.

        The depth test runs in a band-sized scratch buffer (see ``_raster``), so no
        frame-sized depth buffer is written on every camera move; only the pixel
        inspector and the overlays read depth, and this evaluates, on first use,
        each covered pixel's triangle's depth plane at the pixel's centre: the
        plane the depth test stepped along the rows, so the two agree to float64
        rounding before the cast to float32.
        """
        out = _depth_image(self.tri, self.planes, self.depth_planes)
        readonly(out)
        return out

    @functools.cached_property
    def _weights(self) -> tuple[np.ndarray, np.ndarray]:
        b1, b2 = _weight_images(self.tri, self.planes)
        readonly(b1, b2)
        return b1, b2

    @property
    def b1(self) -> np.ndarray:
        """(H, W) float32 screen-space weight of each pixel's triangle's corner 1 (0: none)."""
        return self._weights[0]

    @property
    def b2(self) -> np.ndarray:
        """(H, W) float32 screen-space weight of corner 2 (corner 0 has 1 - b1 - b2)."""
        return self._weights[1]


@nb.njit(cache=True, inline="always")
def weights_at(planes, t, r, c):
    """(b1, b2) float64 of triangle t at the centre of pixel (r, c).

    Textbook: :func:`viewer.render.textbook.fragments`. Differs for speed: the weights follow
    from per-triangle planes (a value and steps per column and row), not from edge functions
    divided by the area at each pixel.
    """
    dc = c - planes[t, ORIGIN_C]
    dr = r - planes[t, ORIGIN_R]
    b1 = planes[t, B1] + planes[t, B1 + PER_C] * dc + planes[t, B1 + PER_R] * dr
    b2 = planes[t, B2] + planes[t, B2 + PER_C] * dc + planes[t, B2 + PER_R] * dr
    return b1, b2


@parallel()
def _depth_image(tri_buf, planes, depth_planes):
    """Textbook: :func:`viewer.render.textbook.rasterize`. Differs for speed: the rasterizer keeps
    depth only in a band-sized buffer; this rebuilds the frame's z-buffer from the depth planes
    when asked.
    """
    h, w = tri_buf.shape
    out = np.full((h, w), -np.inf, np.float32)
    for r in nb.prange(h):
        for c in range(w):
            t = tri_buf[r, c]
            if t >= 0:
                dc = c - planes[t, ORIGIN_C]
                dr = r - planes[t, ORIGIN_R]
                out[r, c] = depth_planes[t, Z] + depth_planes[t, DZ] * dc + depth_planes[t, RZ] * dr
    return out


@parallel()
def _weight_images(tri_buf, planes):
    """Textbook: :func:`viewer.render.textbook.fragments`. Differs for speed: the weights of every
    pixel from the triangles' planes, on request only.
    """
    h, w = tri_buf.shape
    b1 = np.zeros((h, w), np.float32)
    b2 = np.zeros((h, w), np.float32)
    for r in nb.prange(h):
        for c in range(w):
            t = tri_buf[r, c]
            if t >= 0:
                b1[r, c], b2[r, c] = weights_at(planes, t, r, c)
    return b1, b2


@nb.njit(cache=True)
def _ceil_div(a, b):
    """Textbook: none; it serves :func:`viewer.render.textbook.fragments` for speed: integer
    rounding for the span solver (``_clip_span``).
    """
    # b > 0; Python floor division rounds towards -inf, so negate twice
    return -((-a) // b)


@nb.njit(cache=True, inline="always")
def _clip_span(e, a, c0, lo, hi):
    """Narrow [lo, hi] to the columns c where e + a (c - c0) >= 0 (exact integers).

    Textbook: :func:`viewer.render.textbook.fragments`. Differs for speed: instead of testing
    the three edge functions at every pixel of the bounding box, each edge's inequality is
    solved for its end of the row's span, exactly, in integers.
    """
    if a > 0:
        return max(lo, c0 + _ceil_div(-e, a)), hi
    if a < 0:
        return lo, min(hi, c0 + e // (-a))
    if e < 0:
        return lo, lo - 1
    return lo, hi


# the integer record of a triangle (int64): its pixel box, the edge functions' steps per
# column (A) and per row (S) and their values at the centre of pixel (c0, r0) (E), biased
# by the fill rule (0 for edges that own their centres, -1 otherwise)
C0, C1, R0, R1 = 0, 1, 2, 3
A_, S_, E_ = 4, 7, 10
INT_FIELDS = 13
# the float record (float64): the depth key at the centre of pixel (c0, r0) and its
# steps per column and per row
Z, DZ, RZ = 0, 1, 2
FLOAT_FIELDS = 3


@parallel()
def _setup(X, Y, key, key_top, tris, width, height):
    """Per-triangle constants, one contiguous record each (see INT_FIELDS, FLOAT_FIELDS).

    Returns area (t,) int64, twice the snapped area in 1/256^2 pixel units (0: draws
    nothing), the integer and float records, and the G-buffer's barycentric planes
    (``GBuffer.planes``). Each triangle is oriented clockwise on screen (y down) here;
    the planes are of its *own* corners 1 and 2 all the same. The depth plane is of
    ``key / key_top``: the key in units of its largest drawn value (1: as given).

    Textbook: :func:`viewer.render.textbook.fragments`. Differs for speed: the orientation,
    bounding box, top-left bias (``owns_ties``), edge-function steps and depth plane of each
    triangle are computed once, in parallel, before any pixel is touched.
    """
    t = tris.shape[0]
    area = np.zeros(t, np.int64)
    ints = np.empty((t, INT_FIELDS), np.int64)
    # these two are zeroed below for triangles that draw nothing; the G-buffer keeps both
    flts = np.empty((t, FLOAT_FIELDS), np.float64)
    planes = np.empty((t, 8), np.float64)  # WEIGHT_COLUMNS (a literal: see above)
    for i in nb.prange(t):
        v0, v1, v2 = tris[i, 0], tris[i, 1], tris[i, 2]
        a2 = (X[v1] - X[v0]) * (Y[v2] - Y[v0]) - (Y[v1] - Y[v0]) * (X[v2] - X[v0])
        swapped = a2 < 0
        if swapped:  # make every triangle clockwise on screen (y down): positive area
            v1, v2 = v2, v1
            a2 = -a2
        if a2 == 0:
            planes[i, :] = 0.0
            flts[i, :] = 0.0
            continue  # degenerate after snapping: covers no pixel centre
        xmin = min(X[v0], min(X[v1], X[v2]))
        xmax = max(X[v0], max(X[v1], X[v2]))
        ymin = min(Y[v0], min(Y[v1], Y[v2]))
        ymax = max(Y[v0], max(Y[v1], Y[v2]))
        # pixels whose centres 256c + 128 can lie in [xmin, xmax]
        c0 = max(_ceil_div(xmin - HALF, SUBPIXEL), 0)
        c1 = min((xmax - HALF) // SUBPIXEL, width - 1)
        r0 = max(_ceil_div(ymin - HALF, SUBPIXEL), 0)
        r1 = min((ymax - HALF) // SUBPIXEL, height - 1)
        if c0 > c1 or r0 > r1:
            planes[i, :] = 0.0
            flts[i, :] = 0.0
            continue
        area[i] = a2
        rec = ints[i]
        rec[C0], rec[C1], rec[R0], rec[R1] = c0, c1, r0, r1
        px = c0 * SUBPIXEL + HALF
        py = r0 * SUBPIXEL + HALF
        idx = (v0, v1, v2)
        inv_area = 1.0 / float(a2)
        z = dz = rz = 0.0
        # the triangle's own corners 1 and 2 are oriented corners 2 and 1 if turned
        own1 = 2 if swapped else 1
        own2 = 1 if swapped else 2
        planes[i, ORIGIN_C], planes[i, ORIGIN_R] = c0, r0
        for e in range(3):
            # edge e is opposite corner e and runs from corner e+1 to corner e+2
            a = idx[(e + 1) % 3]
            b = idx[(e + 2) % 3]
            dx = X[b] - X[a]
            dy = Y[b] - Y[a]
            # GL's top-left rule, applied (as by Mesa's llvmpipe, VTK's rasterizer here)
            # to framebuffer rows counted from the *bottom*: on our y-down screen that
            # owns centres on left and bottom edges. Clockwise on a y-down screen, a
            # bottom edge runs horizontally to the left, a left edge runs upwards.
            owns = (dy == 0 and dx < 0) or dy < 0
            true_e = dx * (py - Y[a]) - dy * (px - X[a])  # corner e's weight times a2
            rec[A_ + e] = -dy * SUBPIXEL
            rec[S_ + e] = dx * SUBPIXEL
            rec[E_ + e] = true_e + (0 if owns else -1)
            # corner e's weight at (c0, r0) and its steps: the edge function / a2
            we, wc, wr = true_e * inv_area, -dy * SUBPIXEL * inv_area, dx * SUBPIXEL * inv_area
            k = key[idx[e]] / key_top
            z += we * k
            dz += wc * k
            rz += wr * k
            if e == own1:
                planes[i, B1], planes[i, B1 + PER_C], planes[i, B1 + PER_R] = we, wc, wr
            elif e == own2:
                planes[i, B2], planes[i, B2 + PER_C], planes[i, B2 + PER_R] = we, wc, wr
        flts[i, Z], flts[i, DZ], flts[i, RZ] = z, dz, rz
    return area, ints, flts, planes


@parallel()
def _bin(area, ints, n_bands, chunks):
    """Triangle ids per horizontal band, in triangle order (a counting sort).

    Each band then walks only the triangles that overlap it, instead of
    testing every triangle's bounding box. The triangles are cut into
    ``chunks`` runs, counted and placed in parallel; a band lists the
    first run's triangles, then the second's, and so on, so the order (and
    with it which of two equally near triangles wins a pixel) is kept.

    Textbook: :func:`viewer.render.textbook.rasterize`. Differs for speed: the triangles are
    sorted into bands of rows, so that each band walks only the triangles that reach it; the
    order is kept, so depth ties still go to the later triangle.
    """
    t = area.shape[0]
    chunks = max(1, chunks)
    size = (t + chunks - 1) // chunks
    count = np.zeros((chunks, n_bands), np.int64)
    for k in nb.prange(chunks):
        for i in range(k * size, min(t, (k + 1) * size)):
            if area[i] != 0:
                for b in range(ints[i, R0] // BAND_ROWS, ints[i, R1] // BAND_ROWS + 1):
                    count[k, b] += 1
    # where each run's ids start in each band: band by band, run by run
    fill = np.empty((chunks, n_bands), np.int64)
    start = np.empty(n_bands + 1, np.int64)
    total = 0
    for b in range(n_bands):
        start[b] = total
        for k in range(chunks):
            fill[k, b] = total
            total += count[k, b]
    start[n_bands] = total
    ids = np.empty(total, np.int32)
    for k in nb.prange(chunks):
        for i in range(k * size, min(t, (k + 1) * size)):
            if area[i] != 0:
                for b in range(ints[i, R0] // BAND_ROWS, ints[i, R1] // BAND_ROWS + 1):
                    ids[fill[k, b]] = i
                    fill[k, b] += 1
    return start, ids


@nb.njit(cache=True)
def _band_order(n_bands):
    """The bands in the order the parallel loop takes them: bit-reversed (0, 16, 8, 24...).

    A prange hands each of its T threads one contiguous run of iterations. In
    image order that would give one thread the top of the picture and another
    the bottom, and a scene drawn mostly in one half keeps one thread busy
    while the other waits.
    In bit-reversed order every contiguous run of the sequence is spread down
    the image: its first half holds the even bands, its first quarter every
    fourth band, and so on, so the work is shared out evenly whatever the
    number of threads (and the loop need not ask numba for it).

    Textbook: none; it serves :func:`viewer.render.textbook.rasterize` for speed: the order in
    which the parallel loop takes the bands, to share the work between threads.
    """
    bits = 0
    while (1 << bits) < n_bands:
        bits += 1
    order = np.empty(n_bands, np.int64)
    k = 0
    for i in range(1 << bits):
        band = 0
        for b in range(bits):
            band |= ((i >> b) & 1) << (bits - 1 - b)
        if band < n_bands:
            order[k] = band
            k += 1
    return order


@parallel()
def _raster(X, Y, key, key_top, tris, width, height, count_writes):
    """Textbook: :func:`viewer.render.textbook.rasterize`. Differs for speed: bands of rows in
    parallel, edge functions stepped incrementally, each row's span solved exactly
    (``_clip_span``), and the depth test in a band-sized float32 buffer: depths closer than
    float32 tells apart are a tie, which the later triangle wins, as in the textbook.
    """
    area, ints, flts, planes = _setup(X, Y, key, key_top, tris, width, height)
    tri_buf = np.empty((height, width), np.int32)  # cleared band by band in the loop
    writes = np.zeros((height if count_writes else 1, width if count_writes else 1), np.int32)
    visible = np.zeros(tris.shape[0], np.bool_)
    extent = np.empty((height, 2), np.int32)
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    covered = np.zeros(n_bands, np.int64)
    start, ids = _bin(area, ints, n_bands, BIN_RUNS)
    # Everything is indexed as array[i, k] and array[r, c]: a row view (ints[i],
    # depth[r]) is a new array object whose reference count the loop would update
    order = _band_order(n_bands)
    for k in nb.prange(n_bands):
        band = order[k]
        br0 = band * BAND_ROWS
        br1 = min(br0 + BAND_ROWS, height) - 1
        tri_buf[br0 : br1 + 1] = -1
        # The depth test needs depth only within this band, and only between the
        # leftmost and rightmost columns its triangles reach: a band-sized buffer
        # that stays in the core's cache, not a frame-sized one that every camera
        # move would clear and write (4 bytes a pixel, 3.7 MB at 1280 x 720).
        # ``GBuffer.depth`` rebuilds the frame's depth from the planes when asked.
        bc0, bc1 = width, -1
        for j in range(start[band], start[band + 1]):
            bc0 = min(bc0, ints[ids[j], C0])
            bc1 = max(bc1, ints[ids[j], C1])
        depth = np.empty((BAND_ROWS, width), np.float32)
        depth[:, bc0 : bc1 + 1] = -np.inf  # empty when no triangle reaches the band
        extent[br0 : br1 + 1, 0] = width
        extent[br0 : br1 + 1, 1] = -1
        for j in range(start[band], start[band + 1]):
            i = ids[j]
            c0, c1 = ints[i, C0], ints[i, C1]
            r0, r1 = max(ints[i, R0], br0), min(ints[i, R1], br1)
            # the triangle's constants in scalars (registers), not small arrays
            a0, a1, a2 = ints[i, A_], ints[i, A_ + 1], ints[i, A_ + 2]
            s0, s1, s2 = ints[i, S_], ints[i, S_ + 1], ints[i, S_ + 2]
            # edge functions at the centre of pixel (c0, r0), stepped down to the band
            dr = r0 - ints[i, R0]
            e0_ = ints[i, E_] + s0 * dr
            e1_ = ints[i, E_ + 1] + s1 * dr
            e2_ = ints[i, E_ + 2] + s2 * dr
            dz, rz = flts[i, DZ], flts[i, RZ]
            zr = flts[i, Z] + rz * dr  # depth at (c0, r)
            for r in range(r0, r1 + 1):
                # the exact covered span of this row: e_k + a_k * (c - c0) >= 0 for all k,
                # each edge inequality solved for its end of the span
                lo, hi = c0, c1
                lo, hi = _clip_span(e0_, a0, c0, lo, hi)
                lo, hi = _clip_span(e1_, a1, c0, lo, hi)
                lo, hi = _clip_span(e2_, a2, c0, lo, hi)
                if lo <= hi:
                    extent[r, 0] = min(extent[r, 0], lo)
                    extent[r, 1] = max(extent[r, 1], hi)
                    z = zr + dz * (lo - c0)
                    for c in range(lo, hi + 1):
                        if count_writes:
                            writes[r, c] += 1
                        if z >= depth[r - br0, c]:
                            depth[r - br0, c] = z
                            tri_buf[r, c] = i
                        z += dz
                e0_ += s0
                e1_ += s1
                e2_ += s2
                zr += rz
        # which triangles won a pixel of this band (bands may mark the same one: the
        # same value), and how many pixels are covered
        n = 0
        for r in range(br0, br1 + 1):
            for c in range(extent[r, 0], extent[r, 1] + 1):
                t = tri_buf[r, c]
                if t >= 0:
                    visible[t] = True
                    n += 1
        covered[band] = n
    # sums as plain loops: covered.sum() would be one more function (a parallel
    # reduction here) for numba to compile on a first start, for 45 numbers
    n_covered = 0
    for b in range(n_bands):
        n_covered += covered[b]
    n_visible = 0
    for i in range(visible.shape[0]):
        n_visible += visible[i]
    return tri_buf, flts, planes, writes, visible, n_covered, extent, n_visible


@parallel()
def _draw(clip, P, tris, parallel, width, height, count_writes):
    """The raster stage from clip coordinates on, in one call (see ``rasterize_clip``).

    Textbook: :func:`viewer.render.textbook.viewport`. Differs for speed: the divide, the
    viewport, the snapping and the depth key of every vertex in one parallel pass, then
    ``_raster``.
    """
    k = clip.shape[0]
    inv_w = np.empty(k)
    screen = np.empty((k, 2))
    X = np.empty(k, np.int64)
    Y = np.empty(k, np.int64)
    key = np.empty(k)
    hx, hy = 0.5 * width, 0.5 * height
    for i in nb.prange(k):  # project, snap and pick the depth key in one pass
        iw, x, y = _project(clip, i, hx, hy)
        inv_w[i], screen[i, 0], screen[i, 1] = iw, x, y
        X[i], Y[i] = _snap_point(x, y)
        # the depth key: view z in parallel projection, 1/w in perspective
        key[i] = P[i, 2] if parallel else iw
    inv_w_top = max_abs_over(inv_w, tris)
    top = max_abs_over(key, tris) if parallel else inv_w_top
    out = _raster(X, Y, key, top if top > 0.0 else 1.0, tris, width, height, count_writes)
    return inv_w, screen, inv_w_top, out


_BIG = float(np.finfo(np.float64).max)


@nb.njit(cache=True, inline="always")
def _project(clip, i, hx, hy):
    """1/w and screen x, y (pixels, y down) of row i of the clip coordinates (hx, hy:
    half the viewport).

    Vertices with w <= 0 (at or behind the eye) belong only to clipped or culled
    triangles, which never read them; they get 1/w = 0 and stay finite anyway.
    So do vertices in front of the eye but (all but) in its plane: their 1/w is
    capped at the largest float and ``_snap_point`` clamps their screen position.

    Textbook: :func:`viewer.render.textbook.viewport`. Differs for speed: multiplies by 1/w
    (computed once, also kept for interpolation) instead of dividing, and keeps vertices at or
    behind the eye finite.
    """
    w = clip[i, 3]
    iw = min(1.0 / w, _BIG) if w > 0.0 else 0.0
    return iw, (clip[i, 0] * iw + 1.0) * hx, (1.0 - clip[i, 1] * iw) * hy


@nb.njit(cache=True, inline="always")
def _snap_point(x, y):
    """(x, y) to 1/256-pixel integers, rounding halves up (see ``_snap``).

    Textbook: :func:`viewer.render.textbook.viewport`. Differs for speed: clamps coordinates far
    off screen (which only culled or clipped triangles have) instead of refusing them.
    """
    lim = 2.0**40
    x = x * SUBPIXEL
    y = y * SUBPIXEL
    x = min(max(x, -lim), lim) if x == x else lim
    y = min(max(y, -lim), lim) if y == y else lim
    return np.int64(math.floor(x + 0.5)), np.int64(math.floor(y + 0.5))


@parallel()
def _snap(xy):
    """Screen coordinates to 1/256-pixel integers, rounding halves up.

    Vertices far outside the guard band (or not finite) belong only to
    culled or clipped triangles, which never read them; they are clamped so
    the conversion stays defined.

    Textbook: :func:`viewer.render.textbook.viewport`. Differs for speed: all vertices in one
    parallel call (``_snap_point``).
    """
    n = xy.shape[0]
    X = np.empty(n, np.int64)
    Y = np.empty(n, np.int64)
    for i in nb.prange(n):
        X[i], Y[i] = _snap_point(xy[i, 0], xy[i, 1])
    return X, Y


@nb.njit(cache=True)
def max_abs_over(values, tris):
    """max |values[v]| over the corners v of ``tris`` (0 when there are none).

    The largest depth key or 1/w among the vertices actually drawn, without
    gathering an (m, 3) copy first.

    Textbook: none; it serves :func:`viewer.render.textbook.rasterize` for speed: the scale that
    keeps the float32 depth key in range.
    """
    top = 0.0
    for t in range(tris.shape[0]):
        for c in range(3):
            a = abs(values[tris[t, c]])
            if a > top:
                top = a
    return top


@nb.njit(cache=True)
def max_abs(values):
    """max |v| over a 2-d array (0 when empty; NaN is skipped), without a temporary.

    Textbook: none; it serves :func:`viewer.render.textbook.phong` for speed: the extent that
    keeps the float32 Phong kernel in range.
    """
    top = 0.0
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            a = abs(values[i, j])
            if a > top:
                top = a
    return top


@nb.njit(cache=True)
def marks(ids, n):
    """(n,) bool: which of 0..n-1 occur in ``ids`` (negative ids are skipped).

    The G-buffer's triangle ids say which triangles are visible, and their
    corners which vertices Gouraud must light; a linear pass, not a sort.

    Textbook: none; it serves :func:`viewer.render.textbook.shade` for speed: which triangles
    and vertices are visible, so flat and Gouraud light only those.
    """
    out = np.zeros(n, np.bool_)
    for i in ids:
        if i >= 0:
            out[i] = True
    return out


def rasterize(
    screen_xy: np.ndarray,
    key: np.ndarray,
    triangles: np.ndarray,
    width: int,
    height: int,
    count_writes: bool = False,
) -> GBuffer:
    """Rasterize triangles into a G-buffer.

    Parameters
    ----------
    screen_xy : (n, 2) float64 screen coordinates (pixels, y down)
    key : (n,) float64 depth key per vertex, affine in screen space, larger is closer
    triangles : (t, 3) int32
    count_writes : also count, per pixel, the fragments that passed the coverage test
    """
    X, Y = _snap(np.ascontiguousarray(screen_xy, dtype=np.float64))
    tris = readonly_view(np.ascontiguousarray(triangles, dtype=np.int32))  # as rasterize_clip
    out = _raster(
        X, Y, np.ascontiguousarray(key, dtype=np.float64), 1.0, tris, int(width), int(height),
        bool(count_writes),
    )  # fmt: skip
    return _gbuffer(out, count_writes)


def _gbuffer(out: tuple, count_writes: bool) -> GBuffer:
    tri, depth_planes, planes, writes, visible, covered, extent, n_visible = out
    return GBuffer(
        tri, depth_planes, planes, writes if count_writes else None, visible, int(covered), extent,
        int(n_visible),
    )  # fmt: skip


def rasterize_clip(
    clip: np.ndarray,
    P: np.ndarray,
    triangles: np.ndarray,
    parallel: bool,
    width: int,
    height: int,
    count_writes: bool = False,
) -> tuple[GBuffer, np.ndarray, np.ndarray, float]:
    """The raster stage from clip coordinates: project, snap, rasterize, in one call.

    The depth key is 1/w in perspective and view z (``P[:, 2]``) in parallel
    projection, divided by its largest value over the drawn corners so that the
    float32 depth test holds it at any scene scale (1/w of a scene 1e-40
    across, or the view z of one 1e40 wide, would leave float32's range and tie
    every pixel). Returns the G-buffer, 1/w (k,), the screen coordinates (k, 2)
    before snapping and the largest |1/w| over the drawn corners (0: none).
    """
    # read-only, C-ordered, of one dtype each: one compiled type for every caller
    clip, P, triangles = (
        readonly_view(np.ascontiguousarray(a, dtype=t))
        for a, t in ((clip, np.float64), (P, np.float64), (triangles, np.int32))
    )
    inv_w, screen, inv_w_top, out = _draw(
        clip, P, triangles, bool(parallel), int(width), int(height), bool(count_writes)
    )
    return _gbuffer(out, count_writes), inv_w, screen, float(inv_w_top)
