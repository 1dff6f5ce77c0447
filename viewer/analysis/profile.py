r"""Intensity profiles along a line across the software image.

Sampling
--------
Screen coordinates are pixels, x right and y *down*; pixel (c, r) is the
square :math:`[c, c+1) \times [r, r+1)` with its centre at
:math:`(c + \tfrac12, r + \tfrac12)` (the rasterizer's convention). The
segment from ``p0`` to ``p1`` is first clipped to the image rectangle
:math:`[0, W] \times [0, H]`; then ``n`` equally spaced points

.. math:: q_k = a + \tfrac{k}{n-1} (b - a), \qquad k = 0 \dots n-1

on the clipped segment (a, b) each read the pixel that contains them
(nearest pixel centre: :math:`c = \lfloor x \rfloor`, :math:`r = \lfloor y
\rfloor`, clamped into the image), so every value is a value the image
really holds at a pixel centre, with no blending across an edge. The
default ``n = round(max(|b_x - a_x|, |b_y - a_y|)) + 1`` steps at most one
pixel along the major axis, so each pixel column (or row) the line crosses
is read once; :func:`scanline` gives a row's centres, one sample per pixel.
``distance`` is measured along the line from the ``p0`` given, in pixels.

Per sample and per shading model (a :class:`Curve`):

* ``rgb``: the rendered 8-bit values (flat, Gouraud and Phong all come from
  the same G-buffer: :func:`~viewer.analysis.inspector.render_models`);
* ``luminance``: their Rec. 709 luminance, :math:`Y = 0.2126 R + 0.7152 G +
  0.0722 B` in 8-bit levels (:func:`~viewer.analysis.perception.luminance`);
* ``exact_rgb`` / ``exact_luminance``: the same pixel's 255 I *before*
  rounding (the float64 evaluation of :mod:`viewer.analysis.inspector`),
  which the 8-bit values equal within one level;
* ``derivative``: :math:`dY/ds` of the exact luminance by finite differences
  (central, :math:`(Y_{k+1} - Y_{k-1}) / (s_{k+1} - s_{k-1})`; one-sided at the
  ends) in levels per pixel. The exact values are used because the 8-bit
  staircase of a gentle gradient would make the derivative jump between 0
  and a level per step everywhere, hiding the slope breaks at the edges;
* ``perceived``: the lateral-inhibition response to the *rendered*
  luminance (what the eye is shown), :mod:`viewer.analysis.perception`.

Edges
-----
Where the sampled (clipped) triangle id changes between samples k - 1 and k,
the line has crossed an edge. Its exact position is found by intersecting
the line with the screen-space edges of the two triangles (the vertices
snapped to the rasterizer's 1/256-pixel grid, the edges that decided the
coverage) and taking the intersection nearest the middle of the two
samples within one pixel of them; if none is found (a triangle narrower
than a sample step hid in between) the midpoint is reported with ``exact``
False. Triangles narrower than a step can be skipped altogether; they are
not in the profile either.

At each crossing between two triangles every curve also holds the exact
**value jump** :math:`[L]` and **slope break** :math:`[dL/ds]` of its model
there (:func:`viewer.analysis.slopebreak.edge_breaks`: each triangle's
interpolation extended to the crossing point, differentiated along the
line): what the pixels show at the Mach band, without the sampling.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from ..scene.schema import Shading, untextured_only
from .inspector import _cross, _model, model_colors, pixels, render_models, screen_xy
from .perception import DEFAULT, LateralInhibition, luminance
from .slopebreak import edge_breaks

CHANNELS = ("luminance", "r", "g", "b")


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


@dataclass(frozen=True)
class Curve:
    """One shading model's values along the line (arrays over the n samples)."""

    shading: Shading
    rgb: np.ndarray  # (n, 3) float64: the rendered 8-bit values
    luminance: np.ndarray  # (n,) Rec. 709 of rgb, 8-bit levels
    exact_rgb: np.ndarray  # (n, 3) float64: 255 I before rounding
    exact_luminance: np.ndarray  # (n,)
    derivative: np.ndarray  # (n,) d exact_luminance / ds, levels per pixel
    perceived: np.ndarray  # (n,) lateral inhibition of ``luminance``
    edge_value_jump: np.ndarray  # (e,) exact [L] at each edge crossing, levels (NaN: silhouette)
    edge_slope_break: np.ndarray  # (e,) exact [dL/ds] there, levels per pixel (NaN: silhouette)

    def values(self, channel: str = "luminance", exact: bool = False) -> np.ndarray:
        """(n,) ``"luminance"``, ``"r"``, ``"g"`` or ``"b"``, rendered or exact."""
        if channel not in CHANNELS:
            raise ValueError(f"channel = {channel!r}: must be one of {', '.join(CHANNELS)}")
        if channel == "luminance":
            return self.exact_luminance if exact else self.luminance
        rgb = self.exact_rgb if exact else self.rgb
        return rgb[:, "rgb".index(channel)]


@dataclass(frozen=True)
class EdgeCrossings:
    """Where the line crosses from one triangle (or the background) to another."""

    index: np.ndarray  # (e,) int: the first sample after the crossing
    distance: np.ndarray  # (e,) float64: along the line from p0, pixels
    exact: np.ndarray  # (e,) bool: from an edge intersection (else the midpoint)
    before: np.ndarray  # (e,) int32 clipped triangle before (-1 background)
    after: np.ndarray  # (e,) int32 clipped triangle after
    before_source: np.ndarray  # (e,) int32 original triangles
    after_source: np.ndarray  # (e,)

    @property
    def kind(self) -> np.ndarray:
        """(e,) str: "edge" (two mesh triangles), "silhouette" (the background on one
        side) or "clip" (two pieces of one triangle split by the near-plane clipper)."""
        k = np.full(self.index.shape, "edge", dtype=object)
        k[(self.before < 0) | (self.after < 0)] = "silhouette"
        k[(self.before >= 0) & (self.before_source == self.after_source)] = "clip"
        return k

    def __len__(self) -> int:
        return int(self.index.size)


@dataclass(frozen=True)
class Profile:
    """Intensity along a line across the software image (see the module docstring)."""

    p0: tuple[float, float]  # the start as given, pixels
    p1: tuple[float, float]
    start: tuple[float, float]  # the clipped segment actually sampled
    end: tuple[float, float]
    size: tuple[int, int]  # (W, H)
    step: float  # pixels between consecutive samples
    distance: np.ndarray  # (n,) from p0, pixels
    x: np.ndarray  # (n,) sample points, pixels
    y: np.ndarray  # (n,)
    col: np.ndarray  # (n,) int: the pixel read
    row: np.ndarray  # (n,) int
    covered: np.ndarray  # (n,) bool
    triangle: np.ndarray  # (n,) int32 clipped id, -1 background
    source: np.ndarray  # (n,) int32 original mesh triangle, -1 background
    shading: Shading  # the current model
    curves: dict[Shading, Curve]  # the current model and the overlays
    edges: EdgeCrossings
    model: LateralInhibition
    #: (n,) int32 the scene object each sample shows (its index in ``effective_objects``),
    #: -1 background: where the line passes from one object to another
    object: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))

    @property
    def n(self) -> int:
        return int(self.distance.size)

    @property
    def current(self) -> Curve:
        return self.curves[self.shading]

    @property
    def luminance(self) -> np.ndarray:
        return self.current.luminance

    @property
    def derivative(self) -> np.ndarray:
        return self.current.derivative

    @property
    def perceived(self) -> np.ndarray:
        return self.current.perceived

    @property
    def overlays(self) -> dict[Shading, Curve]:
        """The curves of the models other than the current one."""
        return {m: c for m, c in self.curves.items() if m is not self.shading}


def derivative(values: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Finite-difference dv/ds: central inside, one-sided at the ends; zeros if n < 2."""
    v = np.asarray(values, dtype=np.float64)
    if v.size < 2:
        return np.zeros_like(v)
    return np.gradient(v, np.asarray(distance, dtype=np.float64))


def scanline(size: tuple[int, int], row: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """(p0, p1) through the centres of image row ``row``: one sample per pixel by default."""
    w, h = size
    if not 0 <= row < h:
        raise ValueError(f"scanline: row = {row!r}: must be in [0, {h})")
    return (0.5, row + 0.5), (w - 0.5, row + 0.5)


def snap_45(x0: float, y0: float, x1: float, y1: float) -> tuple[float, float]:
    r"""(x1, y1) turned about (x0, y0) onto the nearest multiple of 45°, its length kept.

    With :math:`d = (x_1 - x_0, y_1 - y_0)` at angle :math:`\alpha`, the end
    becomes :math:`(x_0, y_0) + |d| (\cos\alpha', \sin\alpha')`,
    :math:`\alpha' = \tfrac{\pi}{4} \operatorname{round}(4 \alpha / \pi)`
    (the profile tool's Shift: a horizontal, vertical or diagonal line).
    """
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    a = round(math.atan2(dy, dx) / (math.pi / 4)) * (math.pi / 4)
    return x0 + length * math.cos(a), y0 + length * math.sin(a)


def distance_to_segment(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    r"""Distance from (px, py) to the segment (x0, y0)-(x1, y1).

    The nearest point is :math:`a + t (b - a)` with
    :math:`t = \operatorname{clamp}((p - a) \cdot (b - a) / |b - a|^2, 0, 1)`;
    a segment of length 0 is its end point.
    """
    dx, dy = x1 - x0, y1 - y0
    den = dx * dx + dy * dy
    t = 0.0 if den == 0 else min(max(((px - x0) * dx + (py - y0) * dy) / den, 0.0), 1.0)
    return math.hypot(px - (x0 + t * dx), py - (y0 + t * dy))


def _clip_segment(p0, p1, w, h) -> tuple[float, float] | None:
    """Liang-Barsky: the parameter range [t0, t1] of p0 + t (p1 - p0) inside [0,w]x[0,h]."""
    (x0, y0), (x1, y1) = p0, p1
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, x0), (dx, w - x0), (-dy, y0), (dy, h - y0)):
        if p == 0.0:
            if q < 0.0:
                return None  # parallel to this side and outside it
            continue
        t = q / p
        if p < 0.0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
    return (t0, t1) if t0 <= t1 else None


def _crossings(renderer, xy, p0, u, distance, tri, source) -> EdgeCrossings:
    idx = np.flatnonzero(tri[1:] != tri[:-1]) + 1
    dist = np.empty(idx.size)
    exact = np.zeros(idx.size, dtype=bool)
    tris = renderer.frame.raster.clipped.triangles
    origin = np.asarray(p0, dtype=np.float64)
    for e, k in enumerate(idx):
        lo, hi = distance[k - 1], distance[k]
        mid = 0.5 * (lo + hi)
        best = None
        for t in (tri[k - 1], tri[k]):
            if t < 0:
                continue
            corners = xy[tris[t]]  # (3, 2)
            a = corners
            d = np.roll(corners, -1, axis=0) - corners  # edges a -> a + d
            den = _cross(u, d)  # (3,)
            ok = np.abs(den) > 1e-12
            with np.errstate(divide="ignore", invalid="ignore"):
                s = np.where(ok, _cross(a - origin, d) / den, np.nan)  # along the line
                tau = np.where(ok, _cross(a - origin, u) / den, np.nan)  # along the edge
            good = ok & (tau >= -1e-9) & (tau <= 1 + 1e-9) & (s >= lo - 1.0) & (s <= hi + 1.0)
            for sv in s[good]:
                if best is None or abs(sv - mid) < abs(best - mid):
                    best = float(sv)
        dist[e] = mid if best is None else best
        exact[e] = best is not None
    before, after = tri[idx - 1], tri[idx]
    out = EdgeCrossings(idx, dist, exact, before, after, source[idx - 1], source[idx])
    _frozen(out.index, out.distance, out.exact, out.before, out.after)
    _frozen(out.before_source, out.after_source)
    return out


def sample_line(
    renderer,
    p0,
    p1,
    n: int | None = None,
    *,
    fractions: bool = False,
    shading=None,
    overlays: Iterable = (),
    model: LateralInhibition = DEFAULT,
) -> Profile:
    """Sample the software image along the segment ``p0`` -> ``p1``.

    Parameters
    ----------
    renderer
        A :class:`~viewer.render.pipeline.Renderer`; brought up to date with
        the scene (only the stages whose inputs changed run).
    p0, p1
        (x, y) in pixels (x right, y down), or viewport fractions in [0, 1]
        when ``fractions`` is True (``x W``, ``y H``: the ``view.profile``
        convention).
    n
        Number of samples (>= 1); default: one per pixel step along the
        major axis (see the module docstring).
    shading
        The current model (the one on show): None is ``render.shading``.
        Every model is shaded with ``renderer.shade_as``: the renderer's
        frame and stats are left as they are.
    overlays
        Other models to sample from the same G-buffer ("flat", "gouraud",
        "phong"); each costs one shade stage.
    model
        The lateral-inhibition parameters for ``perceived``.

    A segment entirely outside the image gives a profile of zero samples.
    """
    cfg = renderer.scene.config
    cur = _model(shading, renderer)
    # hybrid and fast Phong draw untextured scenes only: on a textured one they have no curve
    overlays = [m for m in overlays if untextured_only(cfg, _model(m, renderer)) is None]
    images = render_models(renderer, overlays, cur)  # snapshots: the frame is left as it is
    w, h = cfg.render.size
    scale = (w, h) if fractions else (1.0, 1.0)
    a0 = (float(p0[0]) * scale[0], float(p0[1]) * scale[1])
    a1 = (float(p1[0]) * scale[0], float(p1[1]) * scale[1])
    for name, p in (("p0", a0), ("p1", a1)):
        if not all(np.isfinite(p)):
            raise ValueError(f"sample_line: {name} = {p!r}: must be finite")
    vec = np.subtract(a1, a0)
    length = float(np.hypot(*vec))
    u = vec / length if length > 0 else np.array([1.0, 0.0])
    span = _clip_segment(a0, a1, w, h)
    if span is None:
        t = np.zeros(0)
        start = end = a0
    else:
        start = tuple(np.add(a0, span[0] * vec))
        end = tuple(np.add(a0, span[1] * vec))
        if length == 0.0:
            n = 1  # a point: one sample (a derivative needs two distinct positions)
        elif n is None:
            n = round(float(np.max(np.abs(np.subtract(end, start))))) + 1
        if n < 1:
            raise ValueError(f"sample_line: n = {n!r}: must be >= 1")
        t = np.linspace(span[0], span[1], n) if n > 1 else np.array([span[0]])
    # linspace on the coordinates themselves: a line through pixel centres stays on them
    x = np.linspace(start[0], end[0], t.size)
    y = np.linspace(start[1], end[1], t.size)
    distance = np.linspace(t[0] * length, t[-1] * length, t.size) if t.size else t * length
    step = float(distance[1] - distance[0]) if distance.size > 1 else 1.0
    col = np.clip(np.floor(x), 0, w - 1).astype(np.int64)
    row = np.clip(np.floor(y), 0, h - 1).astype(np.int64)
    gb = renderer.frame.raster.gbuffer
    tri = gb.tri[row, col]
    covered = tri >= 0
    # indexed where covered only: with nothing in view the clipped arrays are empty
    source = np.full(tri.shape, -1, dtype=np.int32)
    source[covered] = renderer.frame.raster.clipped.source[tri[covered]]
    owner = np.full(tri.shape, -1, dtype=np.int32)
    owner[covered] = renderer.frame.raster.triangle_objects()[tri[covered]]
    px = pixels(renderer, row[covered], col[covered])
    bg = 255.0 * np.clip(np.asarray(cfg.render.background, dtype=np.float64), 0, 1)
    xy = screen_xy(renderer)
    edges = _crossings(renderer, xy, a0, u, distance, tri, source)
    inner = (edges.before >= 0) & (edges.after >= 0)  # both sides on the surface
    at = np.asarray(a0) + edges.distance[inner, None] * u  # (e', 2) the crossing points
    curves = {}
    for m, img in images.items():
        rgb = img[row, col].astype(np.float64)
        exact = np.broadcast_to(bg, rgb.shape).copy()
        exact[covered] = 255.0 * model_colors(renderer, px, m)
        lum, ex_lum = luminance(rgb), luminance(exact)
        jump, brk = np.full(len(edges), np.nan), np.full(len(edges), np.nan)
        jump[inner], brk[inner] = edge_breaks(
            renderer, m, edges.before[inner], edges.after[inner], at, u, vertices_xy=xy
        )
        c = Curve(
            m,
            rgb,
            lum,
            exact,
            ex_lum,
            derivative(ex_lum, distance),
            model(lum, spacing=step) if lum.size else lum.copy(),
            jump,
            brk,
        )
        _frozen(c.rgb, c.luminance, c.exact_rgb, c.exact_luminance, c.derivative, c.perceived)
        _frozen(c.edge_value_jump, c.edge_slope_break)
        curves[m] = c
    _frozen(distance, x, y, col, row, covered, tri, source, owner)
    return Profile(
        a0, a1, start, end, (w, h), step, distance, x, y, col, row, covered, tri, source,
        cur, curves, edges, model, owner,
    )  # fmt: skip


def profile_from_config(renderer, **kwargs) -> Profile | None:
    """The line placed by the scene's ``view.profile`` (fractions), or None if there is none."""
    line = renderer.scene.config.view.profile
    if not line:
        return None
    return sample_line(renderer, line[:2], line[2:], fractions=True, **kwargs)
