r"""The texture pass of the shade stage: each pixel's (u, v), its texel and its bump slopes.

What it computes, for every covered pixel of the G-buffer:

1. **(u, v) at the corners of the drawn triangles.** The mesh gives (u, v)
   per corner of each original triangle (:func:`viewer.scene.uv.corner_uv`).
   A corner the clipper made lies on an edge of its original triangle, at
   weights :math:`\lambda` over that triangle's corners, so its (u, v) is
   :math:`\sum_i \lambda_i (u_i, v_i)`, exactly as its P and N are
   (:func:`viewer.render.clip.extend`); an original corner keeps its own
   (:func:`clipped_corner_uv`).
2. **(u, v) as planes over the screen** (:func:`uv_planes`). Like every
   attribute, u and v are interpolated perspective-correctly (u/w, v/w and
   1/w are affine in the pixel, u = (u/w) / (1/w)) or, with
   ``render.perspective_correct = false``, affinely in screen space (the
   lecture's scanline algorithm, the checkerboard floor's distortion).
3. **The texel** (:func:`texel_image`): (u, v) times ``texture_scale``,
   the mip level from the screen-space derivatives of u and v (the quotient
   rule on the planes, :func:`viewer.render.texture.sampling.perspective_derivatives`;
   :math:`\lambda = \log_2 \rho`, ρ the longer of the pixel's two steps in
   level-0 texels), then ``texture_filter``'s lookup.
4. **The bump slopes** (:func:`bump_slopes`): the height field's
   :math:`(h_u, h_v)` at the pixel, which the Phong kernel turns into
   Blinn's perturbed normal with the triangle's tangents (:func:`view_tangents`).

None of it depends on the lights: a light drag reuses the texel and slope
images, kept with the G-buffer (``Raster.texture_pass``), and a texture,
filter or scale change recomputes them and nothing before the shade stage.
An untextured scene never calls this module.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..scene.uv import tangents
from .bumpkernels import field_at
from .clip import Clipped
from .jit import parallel
from .raster import B1, B2, ORIGIN_C, ORIGIN_R, PER_C, PER_R, VALUE
from .texture.filtering import MIPMAP
from .texture.sampling import lod, perspective_derivatives, sample

# uv_planes, (t, 11) float64: per drawn triangle its pixel origin, then the planes of
# u/w, v/w and 1/w (perspective-correct) or u, v and 1 (affine), three columns each
#   column  0   1   2-4   5-7   8-10
#           c0  r0  u/w   v/w   1/w
UV_U, UV_V, UV_Q = 2, 5, 8
UV_COLUMNS = 11


def clipped_corner_uv(
    corner_uv: np.ndarray, triangles: np.ndarray, cl: Clipped, n_orig: int
) -> np.ndarray:
    """(t, 3, 2) the (u, v) at each corner of each drawn (clipped) triangle.

    Parameters
    ----------
    corner_uv : (m, 3, 2) per corner of the original triangles (``triangles``, (m, 3))
    cl : the clipper's output; its triangles index the extended vertex list:
        the ``n_orig`` original vertices, then the ones it made.
    """
    out = np.empty((cl.triangles.shape[0], 3, 2))
    _corner_uv(np.ascontiguousarray(corner_uv, np.float64), np.ascontiguousarray(triangles),
               cl.triangles, cl.source, cl.new_source, cl.new_weights, n_orig, out)  # fmt: skip
    return out


@nb.njit(cache=True)
def _corner_uv(corner_uv, triangles, tris, source, new_source, new_weights, n_orig, out):
    """:func:`clipped_corner_uv` one drawn triangle at a time (a numpy version took 0.9 ms
    a frame on a 20k-triangle sphere)."""
    for t in range(tris.shape[0]):
        o = source[t]
        for k in range(3):
            v = tris[t, k]
            if v < n_orig:  # an original corner: which corner of its source triangle it is
                j = 0
                while j < 2 and triangles[o, j] != v:
                    j += 1
                out[t, k, 0], out[t, k, 1] = corner_uv[o, j, 0], corner_uv[o, j, 1]
            else:  # made by the clipper: the weighted sum over its original triangle's corners
                i = v - n_orig
                s = new_source[i]
                for d in range(2):
                    acc = 0.0
                    for c in range(3):
                        acc += new_weights[i, c] * corner_uv[s, c, d]
                    out[t, k, d] = acc


def uv_planes(cuv: np.ndarray, weights: np.ndarray, tris: np.ndarray, inv_w: np.ndarray,
              inv_w_top: float, persp: bool) -> np.ndarray:  # fmt: skip
    """(t, 11) float64 :data:`UV_COLUMNS`: u/w, v/w, 1/w (or u, v, 1) as planes over the screen.

    Each quantity q is affine in the corner weights, which are planes
    (``weights``, the G-buffer's), so q = q0 + b1 (q1 - q0) + b2 (q2 - q0)
    is a plane: its value at the triangle's origin pixel and its steps per
    column and per row. 1/w is taken in units of ``inv_w_top`` (any common
    factor cancels in the ratio).
    """
    out = np.empty((tris.shape[0], UV_COLUMNS))
    _uv_planes(cuv, weights, tris, inv_w, inv_w_top, persp and inv_w_top > 0.0, out)
    return out


@nb.njit(cache=True)
def _uv_planes(cuv, weights, tris, inv_w, inv_w_top, persp, out):
    """:func:`uv_planes`, one drawn triangle at a time."""
    for t in range(tris.shape[0]):
        out[t, ORIGIN_C], out[t, ORIGIN_R] = weights[t, ORIGIN_C], weights[t, ORIGIN_R]
        w0 = w1 = w2 = 1.0
        if persp:
            w0 = min(inv_w[tris[t, 0]] / inv_w_top, 1.0)
            w1 = min(inv_w[tris[t, 1]] / inv_w_top, 1.0)
            w2 = min(inv_w[tris[t, 2]] / inv_w_top, 1.0)
        for col in (UV_U, UV_V, UV_Q):
            if col == UV_Q:
                q0, q1, q2 = w0, w1, w2
            else:
                d = 0 if col == UV_U else 1
                q0, q1, q2 = cuv[t, 0, d] * w0, cuv[t, 1, d] * w1, cuv[t, 2, d] * w2
            e1, e2 = q1 - q0, q2 - q0
            for j in (VALUE, PER_C, PER_R):
                out[t, col + j] = weights[t, B1 + j] * e1 + weights[t, B2 + j] * e2
            out[t, col + VALUE] += q0


@nb.njit(cache=True, inline="always")
def pixel_uv(planes, t, r, c):
    """(u, u_x, u_y, v, v_x, v_y) at pixel (r, c) of triangle t: x per column, y per row."""
    dc = c - planes[t, ORIGIN_C]
    dr = r - planes[t, ORIGIN_R]
    pu = planes[t, UV_U + VALUE] + dc * planes[t, UV_U + PER_C] + dr * planes[t, UV_U + PER_R]
    pv = planes[t, UV_V + VALUE] + dc * planes[t, UV_V + PER_C] + dr * planes[t, UV_V + PER_R]
    q = planes[t, UV_Q + VALUE] + dc * planes[t, UV_Q + PER_C] + dr * planes[t, UV_Q + PER_R]
    qx, qy = planes[t, UV_Q + PER_C], planes[t, UV_Q + PER_R]
    u, ux, uy = perspective_derivatives(pu, planes[t, UV_U + PER_C], planes[t, UV_U + PER_R],
                                        q, qx, qy)  # fmt: skip
    v, vx, vy = perspective_derivatives(pv, planes[t, UV_V + PER_C], planes[t, UV_V + PER_R],
                                        q, qx, qy)  # fmt: skip
    return u, ux, uy, v, vx, vy


@parallel(error_model="numpy")
def texel_image(tri_buf, extent, planes, tri_sel, which, texels, dims, mode, su, sv, out):
    """Write the texel of every pixel whose triangle t has ``tri_sel[t] == which`` into ``out``.

    ``out`` (H, W, 3) float32 is filled in place; other pixels are left as
    they are, so a scene of several textures calls this once per texture.
    The mip level is taken only for MIPMAP (nearest and bilinear read level
    0; the inspector computes λ itself, :mod:`viewer.analysis.texel`). (u, v) is
    multiplied by the scale (su, sv) before the lookup, and so are its
    derivatives before the level is taken.

    Textbook: :func:`viewer.render.textbook.texel`. Differs for speed: one parallel pass over
    the rows, u and v and their derivatives from per-triangle planes.
    """
    h = tri_buf.shape[0]
    h0, w0 = dims[0, 1], dims[0, 2]
    for r in nb.prange(h):
        for c in range(extent[r, 0], extent[r, 1] + 1):
            t = tri_buf[r, c]
            if t < 0 or tri_sel[t] != which:
                continue
            u, ux, uy, v, vx, vy = pixel_uv(planes, t, r, c)
            level = lod(su * ux, sv * vx, su * uy, sv * vy, h0, w0) if mode == MIPMAP else 0.0
            red, green, blue = sample(texels, dims, mode, su * u, sv * v, level)
            out[r, c, 0], out[r, c, 1], out[r, c, 2] = red, green, blue


@parallel(error_model="numpy")
def bump_slopes(tri_buf, extent, planes, tri_sel, which, kind, tables, texels, dims,
                su, sv, height, out):  # fmt: skip
    """Write (h_u, h_v), the displacement's slopes per unit of u and v, into ``out`` (H, W, 2).

    :math:`h = b\\,f(s_u u, s_v v)`, so :math:`h_u = b\\,s_u f_u` and
    :math:`h_v = b\\,s_v f_v` (:func:`viewer.render.bumpfield.height`), for
    the pixels whose triangle has ``tri_sel[t] == which``.

    Textbook: :func:`viewer.render.textbook.bump`. Differs for speed: one parallel pass over the
    rows; the slopes kept per pixel, so a light drag does not evaluate the field again.
    """
    h = tri_buf.shape[0]
    for r in nb.prange(h):
        for c in range(extent[r, 0], extent[r, 1] + 1):
            t = tri_buf[r, c]
            if t < 0 or tri_sel[t] != which:
                continue
            u, _ux, _uy, v, _vx, _vy = pixel_uv(planes, t, r, c)
            _f, fu, fv = field_at(kind, su * u, sv * v, tables, texels, dims)
            out[r, c, 0] = height * su * fu
            out[r, c, 1] = height * sv * fv


def view_tangents(P: np.ndarray, triangles: np.ndarray, corner_uv: np.ndarray) -> np.ndarray:
    """(m, 6) float64: each original triangle's P_u, P_v in view space (units of P).

    On a triangle P is affine in (u, v), in view space as in object space (the
    model-view map is affine), so the tangents follow from the view positions
    directly (:func:`viewer.scene.uv.tangents`).
    """
    pu, pv = tangents(P, triangles, corner_uv)
    return np.ascontiguousarray(np.concatenate([pu, pv], axis=1), np.float64)


def uv_image(tri: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """(H, W, 2) float64 the interpolated (u, v) at every covered pixel (NaN elsewhere).

    The numbers :func:`texel_image` looks up (before ``texture_scale``), for
    the inspector and the tests; numpy, vectorised over the covered pixels.
    """
    out = np.full((*tri.shape, 2), np.nan)
    rows, cols = np.nonzero(tri >= 0)
    t = tri[rows, cols]
    dc = cols - planes[t, ORIGIN_C]
    dr = rows - planes[t, ORIGIN_R]

    def at(col: int) -> np.ndarray:
        return planes[t, col + VALUE] + dc * planes[t, col + PER_C] + dr * planes[t, col + PER_R]

    q = at(UV_Q)
    out[rows, cols, 0] = at(UV_U) / q
    out[rows, cols, 1] = at(UV_V) / q
    return out
