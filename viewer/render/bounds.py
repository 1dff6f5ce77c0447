"""Hybrid's departure bound for many triangles at once (numpy, one pass over arrays).

The same bound as :func:`viewer.render.hybrid.departure_bound`, with the
same maths (its module docstring), for arrays of triangles: the step
towards hybrid shading in the fast renderer, where a Python loop over
200k triangles would cost more than shading them. Each triangle gets the
bound in levels and a reason code (an index into ``REASONS``).
"""

from __future__ import annotations

import numpy as np

from ..scene.schema import Illumination, LightKind
from .illumination import DIRECTIONAL

THRESHOLD = 0.5  # levels: under half a level, interpolation cannot change a rounded byte by 2

# the reasons, in the words of hybrid.departure_bound; the first that applies is kept
REASONS = (
    "bounded",
    "normals not renormalised",
    "the normals or the eye too close to a zero length",
    "a point light too close to the triangle",
    "N.L changes sign inside",
    "N.L may change sign inside",
    "L + V too close to zero",
    "the highlight's power has no bounded curvature",
    "the normals too far apart",
    "the colour may clamp at 1 inside",
)
(BOUNDED, NOT_RENORMALISED, ZERO_LENGTH, LIGHT_CLOSE, SIGN, MAY_SIGN, HALFWAY, POWER, APART,
 CLAMP) = range(len(REASONS))  # fmt: skip


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def _min_length(W: np.ndarray) -> np.ndarray:
    """(t,) lower bounds of |w| over each triangle with corner values W (t, 3, 3)."""
    c = _unit(W.sum(axis=1))
    return np.min(_dot(W, c[:, None, :]), axis=1)


def _u_floor(N: np.ndarray, D: np.ndarray) -> np.ndarray:
    """(t,) lower bounds of |u| over each triangle of unit normals N (t, 3, 3), as
    hybrid._u_floor: the larger of sqrt(1 - D^2/3) and the distance of the normals' plane."""
    rho = np.sqrt(np.maximum(1.0 - D * D / 3.0, 0.0))
    cross = np.cross(N[:, 1] - N[:, 0], N[:, 2] - N[:, 0])
    area = np.linalg.norm(cross, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        plane = np.where(area > 0.0, np.abs(_dot(N[:, 0], cross)) / area, 0.0)
    return np.maximum(rho, plane)


def _unit_rates(speed, accel, m):
    """(t,) speed and acceleration bounds of w/|w|; inf where m <= 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = m > 0.0
        safe = np.where(ok, m, 1.0)
        r1 = np.where(ok, speed / safe, np.inf)
        r2 = np.where(ok, accel / safe + 2.0 * speed * speed / (safe * safe), np.inf)
    return r1, r2


def _range(g, g1, g2):
    lo = np.maximum(g.max(axis=1) - g1, g.min(axis=1) - 2.0 / 9.0 * g2)
    hi = np.minimum(g.min(axis=1) + g1, g.max(axis=1) + 2.0 / 9.0 * g2)
    return lo, hi


def _power(s, e: float):
    return np.where(s > 0.0, np.minimum(np.maximum(s, 0.0), 1.0) ** e, 0.0)


def _power_rates(e: float, s_lo, s_hi, s1, s2):
    """(t,) bounds of |(s^e)''| (inf where none), as hybrid._power_rates."""
    s_lo, s_hi = np.maximum(s_lo, 0.0), np.minimum(s_hi, 1.0)
    dark = s_hi <= 0.0
    if e == 0.0:
        return np.where(dark | (s_lo > 0.0), 0.0, np.inf)
    low = s_hi if e >= 2.0 else s_lo
    hi1 = s_hi if e >= 1.0 else s_lo
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out = e * abs(e - 1.0) * low ** (e - 2.0) * s1 * s1 + e * hi1 ** (e - 1.0) * s2
    if e < 2.0:
        out = np.where(s_lo <= 0.0, np.inf, out)
    return np.where(dark, 0.0, out)


def departure_bounds(P, N, lights, material, illumination, renormalize: bool = True):
    """Bounds in levels (t,) and reason codes (t,) int for triangles P, N (t, 3, 3).

    N faces the viewer (flipped on back faces by the caller); ``lights`` as
    :func:`viewer.render.textbook.lights_in_view` gives them.
    """
    P, N = np.asarray(P, float), np.asarray(N, float)
    t = P.shape[0]
    reason = np.zeros(t, np.int64)

    def fail(mask, code):
        reason[(reason == BOUNDED) & mask] = code

    if not renormalize:
        return np.full(t, np.inf), np.full(t, NOT_RENORMALISED)
    blinn = Illumination(illumination) is Illumination.BLINN_PHONG
    e = float(material.exponent(illumination))
    C, Cs = np.asarray(material.color), np.asarray(material.specular_color)
    pairs = ((0, 1), (1, 2), (2, 0))
    D = np.max([np.linalg.norm(N[:, i] - N[:, j], axis=1) for i, j in pairs], axis=0)
    DP = np.max([np.linalg.norm(P[:, i] - P[:, j], axis=1) for i, j in pairs], axis=0)
    n1, n2 = _unit_rates(D, 0.0, _min_length(N))
    v1, v2 = _unit_rates(DP, 0.0, _min_length(-P))
    fail(~np.isfinite(n2 + v2), ZERO_LENGTH)
    V = _unit(-P)
    rho = _u_floor(N, D)
    G = np.zeros((t, 3))
    hi = np.broadcast_to(material.ambient * C, (t, 3)).copy()
    lo = hi.copy()
    with np.errstate(invalid="ignore", over="ignore"):
        for kind, vec, Il in lights:
            if not np.any(np.asarray(Il) > 0.0):
                continue
            if kind is LightKind.DIRECTIONAL:
                L = np.broadcast_to(vec, P.shape)
                l1 = l2 = np.zeros(t)
            else:
                L = _unit(vec - P)
                l1, l2 = _unit_rates(DP, 0.0, _min_length(vec - P))
                fail(~np.isfinite(l2), LIGHT_CLOSE)
            a = _dot(N, L)
            a1, a2 = n1 + l1, n2 + 2.0 * n1 * l1 + l2
            a_lo, a_hi = _range(a, a1, a2)
            if kind is LightKind.DIRECTIONAL:
                off = np.all(a <= 0.0, axis=1)
                fail(~off & ~np.all(a > 0.0, axis=1), SIGN)
            else:
                off = a_hi <= 0.0
                fail(~off & (a_lo <= 0.0), MAY_SIGN)
            a_lo, a_hi = np.maximum(a_lo, 0.0), np.minimum(a_hi, 1.0)
            if blinn:
                c_lo, _ = _range(_dot(L, V), l1 + v1, l2 + 2.0 * l1 * v1 + v2)
                h1, h2 = _unit_rates(l1 + v1, l2 + v2, np.sqrt(np.maximum(2.0 + 2.0 * c_lo, 0.0)))
                fail(~off & ~np.isfinite(h2), HALFWAY)
                s = _dot(N, _unit(L + V))
                s1, s2 = n1 + h1, n2 + 2.0 * n1 * h1 + h2
            else:
                R1, R2 = 2.0 * n1 + l1, 4.0 * n2 + 4.0 * n1 * n1 + 4.0 * n1 * l1 + l2
                s = 2.0 * a * _dot(N, V) - _dot(L, V)
                s1, s2 = R1 + v1, R2 + 2.0 * R1 * v1 + v2
            s_lo, s_hi = _range(s, s1, s2)
            if material.specular > 0.0:
                S2 = _power_rates(e, s_lo, s_hi, s1, s2)
            else:
                S2 = np.zeros(t)
            fail(~off & ~np.isfinite(S2), POWER)
            if kind is LightKind.DIRECTIONAL:
                fail(~off & (D * D >= 3.0), APART)
                diffuse = a.max(axis=1) * (1.0 / np.maximum(rho, 1e-300) - 1.0)
            else:
                diffuse = a_hi * (1.0 - rho) + 2.0 / 9.0 * (2.0 * D * l1 + l2)
            on = (~off)[:, None]
            spec = (
                material.specular * Cs * (2.0 / 9.0) * np.where(np.isfinite(S2), S2, 0.0)[:, None]
            )
            G += np.where(on, Il * (material.diffuse * C * diffuse[:, None] + spec), 0.0)
            top = (
                material.diffuse * C * a_hi[:, None]
                + material.specular * Cs * _power(s_hi, e)[:, None]
            )
            bottom = (
                material.diffuse * C * a_lo[:, None]
                + material.specular * Cs * _power(s_lo, e)[:, None]
            )
            hi += np.where(on, Il * top, 0.0)
            lo += np.where(on, Il * bottom, 0.0)
    fail(np.any((hi > 1.0) & (lo < 1.0), axis=1), CLAMP)
    G = np.where(lo >= 1.0, 0.0, G)
    levels = np.where(reason == BOUNDED, 255.0 * G.max(axis=1), np.inf)
    return levels, reason


def light_list(fl) -> list:
    """:class:`viewer.render.illumination.ViewLights` as ``departure_bounds`` takes lights."""
    return [
        (LightKind.DIRECTIONAL if k == DIRECTIONAL else LightKind.POINT, v, c)
        for k, v, c in zip(fl.kind, fl.vec, fl.color, strict=True)
    ]


def raster_bounds(ras, fl, config, ids=None) -> tuple[np.ndarray, np.ndarray]:
    """The bound and reason of clipped triangles ``ids`` (default: all) of a ``Raster``
    lit by the view-space lights ``fl``; back faces with the flipped normal (two-sided).

    Each triangle is bounded with its own object's material (a scene of
    several objects: ``Raster.triangle_objects``).
    """
    ids = np.arange(ras.clipped.triangles.shape[0]) if ids is None else np.asarray(ids)
    tris = ras.clipped.triangles[ids]
    sign = np.where(ras.front[ids], 1.0, -1.0)[:, None, None]
    P, N = ras.P[tris], sign * ras.N[tris]
    r = config.render
    materials = [o.material for o in config.effective_objects]
    owners = ras.triangle_objects()[ids]
    levels = np.empty(ids.shape[0])
    reasons = np.empty(ids.shape[0], np.int64)
    for i in np.unique(owners):
        sel = owners == i
        levels[sel], reasons[sel] = departure_bounds(
            P[sel], N[sel], light_list(fl), materials[i], r.illumination, r.renormalize
        )
    return levels, reasons


def frame_bounds(frame, config) -> tuple[np.ndarray, np.ndarray]:
    """The bound and reason (t,) of every clipped triangle of a renderer's ``Frame``.

    ``frame``: :attr:`viewer.render.pipeline.Renderer.frame` (its raster and
    its view-space lights); ``config``: the scene's config it was drawn with.
    Back faces are lit with the flipped normal, as two-sided lighting does.
    """
    return raster_bounds(frame.raster, frame.lights, config)
