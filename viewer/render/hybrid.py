r"""Hybrid shading: Phong only where it changes the picture (issue 20), in plain numpy.

Per triangle, :func:`departure_bound` bounds how far the exact per-pixel
Phong colour inside it can depart from the linear interpolation of the
exact colours at its corners, in 8-bit levels. A triangle under half a
level is shaded by interpolating its corner colours (Gouraud's algorithm,
with the exact Phong values at the corners); the others per pixel.
:func:`draw_hybrid` is the textbook renderer (:mod:`viewer.render.textbook`)
with that choice in its shading pass.

The bound
---------
Let :math:`\lambda` be the interpolation weights (barycentric: screen-space
or perspective-correct, the same for the normal and for the colours) and
:math:`g(\lambda)` one channel of the lit colour with the interpolated
normal :math:`n = u/|u|`, :math:`u = \sum_i \lambda_i N_i`, at the
interpolated position :math:`P = \sum_i \lambda_i P_i`. From a point
:math:`x` of the triangle to its corner :math:`e_i`, Taylor's theorem
gives :math:`g(e_i) = g(x) + g'_i(0) + \tfrac12 g''_i(\xi_i)`, the
derivatives taken along the segment (parameter t in [0, 1]). The
weights sum to one and :math:`\sum_i \lambda_i (e_i - x) = 0`, so the
first-order terms cancel:

.. math::

    g(x) - \sum_i \lambda_i g(e_i) = -\tfrac12 \sum_i \lambda_i g''_i(\xi_i).

Along that segment :math:`du = N_i - u(x) = \sum_j \lambda_j (N_i - N_j)`,
so :math:`|du| \le (1 - \lambda_i) D` with D the longest edge of the
triangle of normals (:math:`\max |N_j - N_k|`); likewise
:math:`|dP| \le (1 - \lambda_i) D_P`. Every bound on :math:`|g''|` below is
a sum of terms of degree two in :math:`(|du|, |dP|)`, so
:math:`|g''_i| \le (1 - \lambda_i)^2 G` with G the bound at (D, D_P), and
because :math:`\lambda (1 - \lambda)^2 \le 4/27` on [0, 1] (its maximum, at
1/3),

.. math::

    |g(x) - \sum_i \lambda_i g(e_i)| \le \tfrac12 \cdot 3 \cdot \tfrac{4}{27}\, G
    = \tfrac{2}{9}\, G.

The pieces of G (:func:`_unit_rates`): a unit vector :math:`h = w/|w|` of a
vector moving with speed :math:`|w'|` and acceleration :math:`|w''|`, with
:math:`|w| \ge m` on the segment, turns with speed :math:`|h'| \le |w'|/m`
and acceleration :math:`|h''| \le |w''|/m + 2 |w'|^2 / m^2` (the part of
:math:`h''` along h, :math:`-h |w'_\perp|^2/|w|^2`, is orthogonal to the
tangent part :math:`-2 h' (h \cdot w')/|w|`, and
:math:`a^2 (4 b^2 + a^2) \le 4 (a^2 + b^2)^2`). So n (w = u, linear),
V = normalize(-P) and a point light's L = normalize(Lp - P) (both linear
in P) have rates (n1, n2), (v1, v2), (l1, l2); the lower bounds m of |u|,
|P| and |Lp - P| come from a direction c:
:math:`|w| \ge w \cdot c \ge \min_i w_i \cdot c` (w is a convex combination
of its corner values). Then, by the product rule with unit-bounded factors:

* diffuse :math:`a = n \cdot L`: :math:`|a'| \le n_1 + l_1`,
  :math:`|a''| \le n_2 + 2 n_1 l_1 + l_2`. For a directional light it is
  sharper: :math:`u \cdot L` is linear in the weights, so the departure is
  exactly :math:`(u \cdot L)(1/|u| - 1)`, and
  :math:`1 - |u|^2 = \tfrac12 \sum_{ij} \lambda_i \lambda_j |N_i - N_j|^2
  \le D^2/3`: at most :math:`\max_i (N_i\cdot L)\,(1/\rho - 1)` with
  :math:`\rho` a lower bound of :math:`|u|` (:func:`_u_floor`: the larger of
  :math:`\sqrt{1 - D^2/3}` and the distance from the origin to the plane
  through the three normals, which holds every u);
* a point light's diffuse term has the same split:
  :math:`a - \sum_i \lambda_i a_i = a (1 - |u|) + (g - \sum_i \lambda_i g(e_i))`
  with :math:`g = u \cdot L` (at the corners g is :math:`a_i = N_i \cdot L_i`, and
  :math:`a = g/|u|`). The first part lies in :math:`[0, a_{hi} (1 - \rho)]` (a > 0
  inside, or there is no bound). The second is this module's bound applied to g:
  u is linear (:math:`u'' = 0`, :math:`|u'| \le (1 - \lambda_i) D`, :math:`|u| \le 1`),
  so :math:`|g''| = |2 u' \cdot L' + u \cdot L''| \le (1 - \lambda_i)^2 (2 D l_1 + l_2)`,
  and the departure is at most
  :math:`a_{hi} (1 - \rho) + \tfrac29 (2 D l_1 + l_2)`: about a third of the
  product rule's :math:`\tfrac29 (n_2 + 2 n_1 l_1 + l_2)`, whose
  :math:`n_2 \approx 2 D^2` the split replaces by :math:`\approx D^2/6`;
* Phong :math:`s = R \cdot V`, R = 2 (n.L) n - L, the reflection of L:
  :math:`|R'| \le 2 n_1 + l_1` (the two parts of
  :math:`n'(n\cdot L) + n(n' \cdot L)` are orthogonal),
  :math:`|R''| \le 4 n_2 + 4 n_1^2 + 4 n_1 l_1 + l_2`, then
  :math:`|s'| \le |R'| + v_1`, :math:`|s''| \le |R''| + 2 |R'| v_1 + v_2`;
* Blinn :math:`s = n \cdot H`, H = normalize(L + V), w = L + V with
  :math:`|L + V| = \sqrt{2 + 2 L \cdot V}`: :math:`|s'| \le n_1 + h_1`,
  :math:`|s''| \le n_2 + 2 n_1 h_1 + h_2`;
* the highlight :math:`S = s^e`:
  :math:`|S''| \le e |e - 1|\, s^{e-2} |s'|^2 + e\, s^{e-1} |s''|`, with s in
  its range over the triangle (:func:`_range`: within :math:`\sup|s'|` of
  every corner value, and within (2/9) :math:`\sup|s''|` of the
  interpolated ones, this very bound applied to s).

The per-channel bound is the sum over lights of kd C Il times the diffuse
departure and ks Cs Il (2/9) sup|S''|, times 255 for levels. On the
default sphere it is 1.3 to 1.6 times the departure measured on a dense
grid for most lit triangles (``docs/ISSUE20_PROGRESS.md``).

Where the bound cannot be made (a light's N.L changes sign inside the
triangle, so S jumps to 0; the colour may clamp at 1 in part of it; an
exponent below 2 with s reaching 0; the normals or the eye too close to a
zero of |u| or |P|; no renormalisation) it is infinite: the triangle is
shaded per pixel. It is conservative, not tight: a triangle it sends to
Phong may well have been fine interpolated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..scene.schema import Illumination, LightKind
from . import textbook as tb
from .bounds import THRESHOLD


def _min_length(W: np.ndarray) -> float:
    """A lower bound of |w| over the triangle whose corners w are the rows of W (3, 3)."""
    c = tb.unit(W.sum(axis=0))
    return float(np.min(W @ c))


def _u_floor(N: np.ndarray, D: float) -> float:
    """A lower bound of |u| over the triangle, u = sum lambda_i N_i, from unit normals N (3, 3).

    Two bounds, the larger kept: sqrt(1 - D^2/3) (the module docstring), and the distance
    from the origin to the plane through N_0, N_1, N_2, since every u lies in that plane
    (sharper where the triangle of normals is not equilateral: D/2 instead of D/sqrt(3)
    for a right one, as a split quad gives).
    """
    rho = math.sqrt(max(1.0 - D * D / 3.0, 0.0))
    cross = np.cross(N[1] - N[0], N[2] - N[0])
    area = float(np.linalg.norm(cross))
    if area > 0.0:
        rho = max(rho, abs(float(N[0] @ cross)) / area)
    return rho


def _unit_rates(speed: float, accel: float, m: float) -> tuple[float, float]:
    """Speed and acceleration bounds of w/|w| when |w'| <= speed, |w''| <= accel, |w| >= m."""
    if m <= 0.0:
        return math.inf, math.inf
    return speed / m, accel / m + 2.0 * speed * speed / (m * m)


def _range(g: np.ndarray, g1: float, g2: float) -> tuple[float, float]:
    """Bounds (lo, hi) of a quantity over the triangle from its corner values ``g`` (3,),
    given |g'| <= g1 and |g''| <= g2 along any segment of the triangle (at D, D_P).

    First order: within g1 of every corner value. Second order: within (2/9) g2
    of the interpolated corner values (this module's bound, applied to g itself).
    """
    lo = max(float(g.max()) - g1, float(g.min()) - 2.0 / 9.0 * g2)
    hi = min(float(g.min()) + g1, float(g.max()) + 2.0 / 9.0 * g2)
    return lo, hi


def _power_rates(e: float, s_lo: float, s_hi: float, s1: float, s2: float) -> float:
    """A bound of |(s^e)''| for s in [s_lo, s_hi] (clipped to [0, 1]), |s'| <= s1, |s''| <= s2."""
    s_lo, s_hi = max(s_lo, 0.0), min(s_hi, 1.0)
    if s_hi <= 0.0:
        return 0.0  # no highlight anywhere on the triangle
    if e == 0.0:
        return 0.0 if s_lo > 0.0 else math.inf  # s^0 = 1 jumps to 0 where s reaches 0
    if e < 2.0 and s_lo <= 0.0:
        return math.inf  # s^e has no bounded second derivative at s = 0
    low = s_hi if e >= 2.0 else s_lo  # where s^(e - 2) is largest
    hi1 = s_hi if e >= 1.0 else s_lo
    return e * abs(e - 1.0) * low ** (e - 2.0) * s1 * s1 + e * hi1 ** (e - 1.0) * s2


@dataclass
class Bound:
    """What :func:`departure_bound` found for one triangle (the inspector's "why")."""

    levels: float  # the bound, in 8-bit levels (inf: none could be made)
    reason: str  # what decided it


def departure_bound(P, N, lights, material, illumination, renormalize: bool = True) -> Bound:
    """Bound the departure of per-pixel Phong from interpolated corner colours, in levels.

    ``P``, ``N``: the corners' view positions and unit normals (3, 3), N facing
    the viewer; ``lights``: :func:`viewer.render.textbook.lights_in_view`.
    The maths is in this module's docstring: (2/9) G times 255, G the bound
    of the colour's second derivative over the triangle.
    """
    if not renormalize:
        return Bound(math.inf, "normals not renormalised")
    P, N = np.asarray(P, float), np.asarray(N, float)
    blinn = Illumination(illumination) is Illumination.BLINN_PHONG
    e = float(material.exponent(illumination))
    C, Cs = np.asarray(material.color), np.asarray(material.specular_color)
    D = max(float(np.linalg.norm(N[i] - N[j])) for i, j in ((0, 1), (1, 2), (2, 0)))
    DP = max(float(np.linalg.norm(P[i] - P[j])) for i, j in ((0, 1), (1, 2), (2, 0)))
    n1, n2 = _unit_rates(D, 0.0, _min_length(N))
    v1, v2 = _unit_rates(DP, 0.0, _min_length(-P))
    if not math.isfinite(n2 + v2):
        return Bound(math.inf, "the normals or the eye too close to a zero length")
    V = tb.unit(-P)
    rho = _u_floor(N, D)  # |u| >= rho inside
    G = np.zeros(3)  # the departure bound per channel, in [0, 1] units
    hi = np.full(3, material.ambient) * C  # an upper bound of the unclamped colour
    lo = hi.copy()  # and a lower bound
    for kind, vec, Il in lights:
        if not np.any(Il > 0.0):
            continue  # a black light adds nothing
        if kind is LightKind.DIRECTIONAL:
            L, l1, l2 = np.broadcast_to(vec, (3, 3)), 0.0, 0.0
        else:
            L = tb.unit(vec - P)
            l1, l2 = _unit_rates(DP, 0.0, _min_length(vec - P))
            if not math.isfinite(l2):
                return Bound(math.inf, "a point light too close to the triangle")
        a = np.sum(N * L, axis=1)  # n.L at the corners
        a1, a2 = n1 + l1, n2 + 2.0 * n1 * l1 + l2
        a_lo, a_hi = _range(a, a1, a2)
        if kind is LightKind.DIRECTIONAL:
            # u.L is linear in the weights: its sign inside is decided by the corners
            if np.all(a <= 0.0):
                continue
            if not np.all(a > 0.0):
                return Bound(math.inf, "N.L changes sign inside")
        elif a_hi <= 0.0:
            continue
        elif a_lo <= 0.0:
            return Bound(math.inf, "N.L may change sign inside")
        a_lo, a_hi = max(a_lo, 0.0), min(a_hi, 1.0)
        if blinn:  # s = n.H, H = (L + V) / |L + V|
            c = np.sum(L * V, axis=1)
            c_lo, _ = _range(c, l1 + v1, l2 + 2.0 * l1 * v1 + v2)
            h1, h2 = _unit_rates(l1 + v1, l2 + v2, math.sqrt(max(2.0 + 2.0 * c_lo, 0.0)))
            if not math.isfinite(h2):
                return Bound(math.inf, "L + V too close to zero")
            s = np.sum(N * tb.unit(L + V), axis=1)
            s1, s2 = n1 + h1, n2 + 2.0 * n1 * h1 + h2
        else:  # s = R.V, R = 2 (n.L) n - L: n's reflection turns R twice as fast as n
            R1, R2 = 2.0 * n1 + l1, 4.0 * n2 + 4.0 * n1 * n1 + 4.0 * n1 * l1 + l2
            s = 2.0 * a * np.sum(N * V, axis=1) - np.sum(L * V, axis=1)
            s1, s2 = R1 + v1, R2 + 2.0 * R1 * v1 + v2
        s_lo, s_hi = _range(s, s1, s2)
        S2 = _power_rates(e, s_lo, s_hi, s1, s2) if material.specular > 0.0 else 0.0
        if not math.isfinite(S2):  # an exponent below 2 with s reaching 0
            return Bound(math.inf, "the highlight's power has no bounded curvature")
        if kind is LightKind.DIRECTIONAL:
            # n.L = (u.L) / |u| and u.L = sum lambda_i N_i.L is linear: the departure is
            # exactly (u.L)(1/|u| - 1) >= 0, and 1 - |u|^2 = (1/2) sum_ij lambda_i lambda_j
            # |N_i - N_j|^2 <= D^2 / 3 (as in the module docstring)
            if D * D >= 3.0:
                return Bound(math.inf, "the normals too far apart")
            diffuse = float(a.max()) * (1.0 / rho - 1.0)
        else:
            # n.L = (u.L)/|u|: a (1 - |u|), then u.L's departure (the module docstring)
            diffuse = a_hi * (1.0 - rho) + 2.0 / 9.0 * (2.0 * D * l1 + l2)
        G = G + Il * (material.diffuse * C * diffuse + material.specular * Cs * 2.0 / 9.0 * S2)
        hi = hi + Il * (material.diffuse * C * a_hi + material.specular * Cs * _power(s_hi, e))
        lo = lo + Il * (material.diffuse * C * a_lo + material.specular * Cs * _power(s_lo, e))
    if np.any((hi > 1.0) & (lo < 1.0)):
        return Bound(math.inf, "the colour may clamp at 1 inside")
    G = np.where(lo >= 1.0, 0.0, G)  # white throughout: interpolation is exact
    levels = 255.0 * float(G.max())
    return Bound(levels, "bounded")


def _power(s: float, e: float) -> float:
    """S = s^e of s clipped to [0, 1], 0 where s <= 0 (the contract)."""
    return min(s, 1.0) ** e if s > 0.0 else 0.0


# ---------------------------------------------------------------------- the renderer
@dataclass
class HybridPicture:
    """The textbook picture drawn with hybrid shading, and what each triangle got."""

    picture: tb.Picture
    interpolated: np.ndarray  # (t,) bool per clipped triangle: corner colours interpolated
    bounds: list[Bound]  # per clipped triangle (only those that won a pixel are computed)


def draw_hybrid(scene, threshold: float = THRESHOLD) -> HybridPicture:
    """The textbook pipeline with hybrid shading in its shading pass."""
    c = scene.config
    r = c.render
    phong = scene.copy()
    phong.update({"render": {"shading": "phong"}})
    pic = tb.draw(phong)
    lights = tb.lights_in_view(c.lights, *tb.look_at(c.camera))
    materials = [obj.material for obj in c.effective_objects]  # each triangle: its object's
    image = pic.image.copy()
    n = len(pic.triangles)
    interpolated = np.zeros(n, bool)
    bounds = [Bound(math.nan, "hidden")] * n
    for k in np.unique(pic.ids[pic.ids >= 0]):
        tri = pic.triangles[k]
        sign = 1.0 if tri.front else -1.0
        material = materials[tri.obj]
        bounds[k] = departure_bound(
            tri.P, sign * tri.N, lights, material, r.illumination, r.renormalize
        )
        if bounds[k].levels < threshold:
            interpolated[k] = True
            light = partial(
                tb.illuminate, lights=lights, material=material, illumination=r.illumination
            )
            tb.gouraud(image, pic.ids, k, tri, light, r.perspective_correct)
    # the per-pixel triangles were drawn by tb.draw already (Phong)
    out = tb.Picture(image, pic.source, pic.ids, pic.depth, pic.triangles)
    return HybridPicture(out, interpolated, bounds)


def render_hybrid(scene) -> np.ndarray:
    """The picture of ``scene`` with hybrid shading: (H, W, 3) uint8, as ``viewer.render``."""
    return draw_hybrid(scene).picture.image
