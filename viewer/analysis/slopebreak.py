r"""Where the intensity's gradient jumps across triangle edges: the slope-break map.

Mach bands appear where the luminance's *slope* changes abruptly. Inside
one triangle Gouraud's intensity is affine in screen space (exactly so
without perspective correction), so all its slope changes sit on the
edges; Phong's interpolated normal is continuous across an edge and only
its derivative kinks there, so its breaks are small; flat's intensity is
constant per triangle: no slopes at all, only *steps*. This module
measures both orders at every *boundary*: two neighbouring pixels (along a
row, x, or a column, y) covered by different triangles. Silhouettes (a
boundary with the background) are not edges of the surface and are left
out.

Two measures
------------
With :math:`f_a` and :math:`f_b` the luminance (8-bit levels, Rec. 709) of
the shading model on the triangles a and b either side of a boundary:

* the **value jump** :math:`\Delta_0 = f_b(q) - f_a(q)`;
* the **slope break** :math:`\Delta_1 = \partial_u f_b(q) - \partial_u f_a(q)`,
  in levels per pixel along the axis u.

:func:`slope_breaks` (``method="analytic"``, the default) evaluates them
exactly: each triangle's interpolation is *affine in its own screen
barycentrics*, so it extends past its edge, and the model is evaluated in
float64 (:func:`viewer.analysis.inspector.points`) at the point q halfway
between the two pixel centres and at :math:`q \pm \delta u`
(:math:`\delta` = ``DELTA`` = 1/4 pixel; central differences, exact for
Gouraud's affine colours). The one-sided gradients are thus read *at the
edge*, free of the surface's smooth curvature and valid even for a
triangle one pixel wide. For shading that is continuous across the edge
that a and b share, :math:`|\Delta_0| \le |\Delta_1| / 2` (the edge passes
within half a pixel of q); for flat, :math:`\Delta_0` is the step between
the two triangles' colours and :math:`\Delta_1 = 0`. (Where a third
triangle slips between the two pixel centres unsampled, a and b share only
a corner or nothing, and the figures span both edges.)

:func:`breaks_from_image` (``method="image"``) measures the same from the
pixel values alone, for any image (the rendered 8-bit image as the eye
sees it, or a demonstration stimulus). Along a row, with the boundary
between pixels i and i + 1,

.. math::

    D^- = L_i - L_{i-1}, \qquad D^+ = L_{i+2} - L_{i+1}, \qquad J = L_{i+1} - L_i,

    C^- = L_i - 2 L_{i-1} + L_{i-2}, \qquad C^+ = L_{i+3} - 2 L_{i+2} + L_{i+1},

each only where all its pixels lie in *one* triangle, and

.. math::

    \Delta_1 = (D^+ - D^-) - (C^- + C^+), \qquad \Delta_0 = J - \tfrac12 (D^- + D^+).

:math:`D^+ - D^-` alone spans two pixels and so also holds about
:math:`2 L''` of any smooth curvature (a Phong highlight has a lot); the
in-triangle curvatures :math:`C^\pm` take that out to first order. The
slope break is *measured* only where both :math:`D^\pm` exist (triangles
at least two pixels across along the axis), else it is 0 and flagged; a
missing curvature, or a missing slope in :math:`\Delta_0`, borrows the
other side's (0 if neither exists). On 8-bit values the staircase of a
gentle gradient alone moves a slope by up to a level per pixel, which is
why the analytic method is the default.

Per pixel, the maps hold the largest :math:`|\Delta|` over the (up to
four) boundaries the pixel touches, 0 elsewhere; :func:`overlay` colours
one for drawing over the image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.schema import Shading
from .inspector import (
    _frame,
    _model,
    flat_colors,
    model_colors,
    points,
    render_models,
    screen_xy,
)
from .metrics import colormap
from .perception import luminance

DELTA = 0.25  # pixels: the half-step of the analytic one-sided derivatives
METHODS = ("analytic", "image")
# overlay colours from a faint yellow through orange to magenta; alpha grows with the value
OVERLAY_STOPS = (
    (0.0, (255, 240, 120)),
    (0.35, (255, 170, 40)),
    (0.7, (240, 60, 60)),
    (1.0, (220, 0, 220)),
)
MIN_VMAX = 1.0  # levels (per pixel): the default scale never amplifies sub-level breaks


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


# ------------------------------------------------------------ analytic
def edge_breaks(
    renderer,
    shading,
    before: np.ndarray,
    after: np.ndarray,
    q: np.ndarray,
    direction: np.ndarray,
    delta: float = DELTA,
    vertices_xy: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact value jumps and slope breaks of ``shading`` across e edges.

    Parameters
    ----------
    before, after
        (e,) clipped triangle ids either side (both covered).
    q
        (e, 2) screen points on (or next to) the edges, pixels.
    direction
        (e, 2) or (2,) unit vectors pointing from ``before`` to ``after``.

    Returns
    -------
    value_jump, slope_break
        (e,) :math:`f_b(q) - f_a(q)` in levels, and
        :math:`\\partial_u f_b(q) - \\partial_u f_a(q)` in levels per pixel.
    """
    before = np.asarray(before, dtype=np.int64).ravel()
    after = np.asarray(after, dtype=np.int64).ravel()
    e = before.size
    if e == 0:
        return np.zeros(0), np.zeros(0)
    if _model(shading, renderer) is Shading.FLAT:
        # constant on each triangle: the jump is the step between the two colours
        fa, fb = (luminance(255.0 * flat_colors(renderer, t)) for t in (before, after))
        return fb - fa, np.zeros(e)
    q = np.asarray(q, dtype=np.float64).reshape(e, 2)
    u = np.broadcast_to(np.asarray(direction, dtype=np.float64), (e, 2))
    offsets = np.array([-delta, 0.0, delta])
    pts = (q[:, None, :] + offsets[None, :, None] * u[:, None, :]).reshape(-1, 2)  # (3e, 2)
    xy = screen_xy(renderer) if vertices_xy is None else vertices_xy
    lum = []
    for t in (before, after):
        px = points(renderer, np.repeat(t, 3), pts, xy)
        lum.append(luminance(255.0 * model_colors(renderer, px, shading)).reshape(e, 3))
    fa, fb = lum
    slope_a = (fa[:, 2] - fa[:, 0]) / (2.0 * delta)
    slope_b = (fb[:, 2] - fb[:, 0]) / (2.0 * delta)
    return fb[:, 1] - fa[:, 1], slope_b - slope_a


def _boundaries(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(tri)
    bx = (t[:, 1:] != t[:, :-1]) & (t[:, 1:] >= 0) & (t[:, :-1] >= 0)  # (H, W - 1)
    by = (t[1:, :] != t[:-1, :]) & (t[1:, :] >= 0) & (t[:-1, :] >= 0)  # (H - 1, W)
    return bx, by


def _analytic(renderer, shading) -> SlopeBreaks:
    tri = _frame(renderer).raster.gbuffer.tri
    h, w = tri.shape
    bx, by = _boundaries(tri)
    rx, cx = np.nonzero(bx)
    ry, cy = np.nonzero(by)
    before = np.concatenate([tri[rx, cx], tri[ry, cy]])
    after = np.concatenate([tri[rx, cx + 1], tri[ry + 1, cy]])
    # halfway between the two pixel centres: x = c + 1 on a row, y = r + 1 down a column
    q = np.concatenate(
        [np.stack([cx + 1.0, rx + 0.5], axis=1), np.stack([cy + 0.5, ry + 1.0], axis=1)]
    )
    u = np.concatenate([np.tile([1.0, 0.0], (rx.size, 1)), np.tile([0.0, 1.0], (ry.size, 1))])
    jump, brk = edge_breaks(renderer, shading, before, after, q, u)
    sx, vx = np.zeros(bx.shape), np.zeros(bx.shape)
    sy, vy = np.zeros(by.shape), np.zeros(by.shape)
    n = rx.size
    sx[rx, cx], vx[rx, cx] = brk[:n], jump[:n]
    sy[ry, cy], vy[ry, cy] = brk[n:], jump[n:]
    return _assemble(h, w, bx, by, bx.copy(), by.copy(), sx, sy, vx, vy, shading, "analytic")


# ------------------------------------------------------- from the pixels
def _shift(a: np.ndarray, k: int, fill) -> np.ndarray:
    """b[..., i] = a[..., i + k], and ``fill`` where i + k is out of range."""
    out = np.full(a.shape, fill, dtype=a.dtype)
    n = a.shape[-1]
    if k >= 0:
        out[..., : max(n - k, 0)] = a[..., k:]
    else:
        out[..., max(-k, 0) :] = a[..., : max(n + k, 0)]
    return out


def breaks_along(
    values: np.ndarray, tri: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Boundaries, slope breaks and value jumps along the last axis.

    Parameters
    ----------
    values
        (..., n) luminance (or any intensity), 8-bit levels.
    tri
        (..., n) int triangle id per sample, -1 for background.

    Returns
    -------
    boundary, measured, slope, value
        (..., n - 1) each: ``boundary[..., i]`` is True where samples i and
        i + 1 are covered by different triangles; ``measured`` where, in
        addition, both one-sided slopes exist; ``value`` is
        :math:`\\Delta_0` at every boundary and ``slope`` :math:`\\Delta_1` at the
        measured ones (0 elsewhere), in levels per sample step (see the
        module docstring).
    """
    L = np.asarray(values, dtype=np.float64)
    t = np.asarray(tri)
    if L.shape != t.shape:
        raise ValueError(f"values {L.shape} and tri {t.shape} differ in shape")
    n = L.shape[-1]
    if n < 2:
        shape = (*L.shape[:-1], 0)
        return (
            np.zeros(shape, dtype=bool),
            np.zeros(shape, dtype=bool),
            np.zeros(shape),
            np.zeros(shape),
        )
    covered = t >= 0
    same = (t[..., 1:] == t[..., :-1]) & covered[..., 1:]  # (..., n-1): step i in one triangle
    boundary = ~same & covered[..., 1:] & covered[..., :-1]
    D = np.diff(L, axis=-1)  # D[i] = L[i + 1] - L[i]
    # C[j]: the second difference centred on sample j + 1 (steps j and j + 1), in one triangle
    C = _shift(D, 1, 0.0) - D
    has_c = same & _shift(same, 1, False)
    # boundary i: D- = step i - 1, D+ = step i + 1; C- centred on sample i - 1, C+ on i + 2
    has_m, has_p = _shift(same, -1, False), _shift(same, 1, False)
    measured = boundary & has_m & has_p
    Dm, Dp = _shift(D, -1, 0.0), _shift(D, 1, 0.0)
    Dm = np.where(has_m, Dm, np.where(has_p, Dp, 0.0))  # a missing side borrows the other
    Dp = np.where(has_p, Dp, Dm)
    has_cm, has_cp = _shift(has_c, -2, False), _shift(has_c, 1, False)
    Cm, Cp = _shift(C, -2, 0.0), _shift(C, 1, 0.0)
    Cm = np.where(has_cm, Cm, np.where(has_cp, Cp, 0.0))
    Cp = np.where(has_cp, Cp, Cm)
    slope = np.where(measured, (Dp - Dm) - (Cm + Cp), 0.0)
    value = np.where(boundary, D - 0.5 * (Dm + Dp), 0.0)
    return boundary, measured, slope, value


def _spread(h, w, bx, vx, by, vy) -> np.ndarray:
    """(H, W): the largest |v| over the boundaries touching each pixel."""
    out = np.zeros((h, w))
    ax = np.where(bx, np.abs(vx), 0.0)
    ay = np.where(by, np.abs(vy), 0.0)
    out[:, :-1] = np.maximum(out[:, :-1], ax)
    out[:, 1:] = np.maximum(out[:, 1:], ax)
    out[:-1, :] = np.maximum(out[:-1, :], ay)
    out[1:, :] = np.maximum(out[1:, :], ay)
    return out


def _check_kind(kind: str) -> str:
    if kind not in ("slope", "value"):
        raise ValueError(f"kind = {kind!r}: must be 'slope' or 'value'")
    return kind


@dataclass(frozen=True)
class SlopeBreaks:
    """The slope-break and value-jump maps of one image (see the module docstring)."""

    slope: np.ndarray  # (H, W) max |slope break| at the pixel, levels per pixel
    value: np.ndarray  # (H, W) max |value jump| at the pixel, levels
    boundary_x: np.ndarray  # (H, W - 1) bool: pixels (r, c) and (r, c + 1) in different triangles
    boundary_y: np.ndarray  # (H - 1, W) bool: pixels (r, c) and (r + 1, c)
    measured_x: np.ndarray  # (H, W - 1) bool: boundaries whose slope break was measured
    measured_y: np.ndarray  # (H - 1, W)
    slope_x: np.ndarray  # (H, W - 1) signed slope break at each x boundary (0 elsewhere)
    slope_y: np.ndarray  # (H - 1, W)
    value_x: np.ndarray  # (H, W - 1) signed value jump
    value_y: np.ndarray  # (H - 1, W)
    shading: Shading | None
    method: str  # "analytic" | "image"

    def at_boundaries(self, kind: str = "slope") -> np.ndarray:
        """(b,) |slope break| at every measured x and y boundary (or |value jump| at
        every boundary): the figures the tests and the lesson text quote."""
        if _check_kind(kind) == "slope":
            vx, vy, mx, my = self.slope_x, self.slope_y, self.measured_x, self.measured_y
        else:
            vx, vy, mx, my = self.value_x, self.value_y, self.boundary_x, self.boundary_y
        return np.abs(np.concatenate([vx[mx], vy[my]]))

    def overlay(self, kind: str = "slope", vmax: float | None = None, opacity: float = 1.0):
        """(H, W, 4) uint8 RGBA overlay of the ``kind`` map; see :func:`overlay`."""
        return overlay(self.slope if _check_kind(kind) == "slope" else self.value, vmax, opacity)


def _assemble(h, w, bx, by, mx, my, sx, sy, vx, vy, shading, method) -> SlopeBreaks:
    out = SlopeBreaks(
        _spread(h, w, mx, sx, my, sy), _spread(h, w, bx, vx, by, vy),
        bx, by, mx, my, sx, sy, vx, vy, shading, method,
    )  # fmt: skip
    _frozen(out.slope, out.value, bx, by, mx, my, sx, sy, vx, vy)
    return out


def breaks_from_image(lum: np.ndarray, tri: np.ndarray, shading=None) -> SlopeBreaks:
    """:class:`SlopeBreaks` of an (H, W) luminance with its (H, W) triangle ids, from the
    pixel values alone (:func:`breaks_along` down every row and column)."""
    L = np.asarray(lum, dtype=np.float64)
    t = np.asarray(tri)
    if L.ndim != 2 or L.shape != t.shape:
        raise ValueError(f"lum {L.shape} and tri {t.shape}: need two (H, W) arrays")
    bx, mx, sx, vx = breaks_along(L, t)
    by, my, sy, vy = (a.T for a in breaks_along(L.T, t.T))
    h, w = L.shape
    return _assemble(h, w, bx, by, mx, my, sx, sy, vx, vy, shading, "image")


# ---------------------------------------------------------------- entry
def slope_breaks(renderer, shading=None, method: str = "analytic") -> SlopeBreaks:
    """The slope-break and value-jump maps of ``shading`` (None: ``render.shading``).

    ``method="analytic"`` evaluates the model exactly either side of every
    boundary of the current G-buffer; ``"image"`` renders the model's 8-bit
    image (``renderer.shade_as``: one shade stage, the frame on show and the
    stats unchanged) and measures it from its pixels.
    """
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    m = _model(shading, renderer)
    if method == "analytic":
        return _analytic(renderer, m)
    img = render_models(renderer, [m], m)[m]  # that model only
    return breaks_from_image(luminance(img), renderer.frame.raster.gbuffer.tri, m)


def overlay(magnitude: np.ndarray, vmax: float | None = None, opacity: float = 1.0) -> np.ndarray:
    """(H, W, 4) uint8 RGBA picture of a non-negative (H, W) map, for drawing over the image.

    ``t = magnitude / vmax`` clipped to [0, 1] picks the colour (faint
    yellow through orange and red to magenta) and the alpha ``255 t opacity``,
    so zero is fully transparent. ``vmax`` None is the map's maximum, at
    least ``MIN_VMAX`` so a map of sub-level breaks stays faint; pass one
    fixed ``vmax`` to compare flat, Gouraud and Phong on the same scale.
    """
    m = np.asarray(magnitude, dtype=np.float64)
    if m.ndim != 2:
        raise ValueError(f"magnitude: expected an (H, W) array, got shape {m.shape}")
    if vmax is None:
        vmax = max(float(m.max(initial=0.0)), MIN_VMAX)
    if not vmax > 0:
        raise ValueError(f"vmax = {vmax!r}: must be > 0")
    if not 0.0 <= opacity <= 1.0:
        raise ValueError(f"opacity = {opacity!r}: must be in [0, 1]")
    t = np.clip(m / vmax, 0.0, 1.0)
    out = np.empty((*m.shape, 4), np.uint8)
    out[..., :3] = colormap(t, OVERLAY_STOPS)
    out[..., 3] = np.floor(255.0 * opacity * t + 0.5).astype(np.uint8)
    return out
