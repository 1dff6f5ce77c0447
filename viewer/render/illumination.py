r"""The Phong illumination model, term by term (the contract's semantics).

The contract: ``docs/ARCHITECTURE.md``, "Contract: illumination semantics".

All vectors are unit length and in view space (eye at the origin, looking
down -z). With :math:`I_l` = light colour x intensity, per colour channel

.. math::

    I = k_a C + \sum_l \left[ k_d \max(N\cdot L, 0)\, C\, I_l
        + k_s\, S\, C_s\, I_l \right]

    S = \max(R\cdot V, 0)^n,\quad R = 2 (N\cdot L) N - L \qquad \text{("phong")}

    S = \max(N\cdot H, 0)^n,\quad H = (L + V) / \lVert L + V \rVert
    \qquad \text{("blinn-phong")}

and :math:`S = 0` wherever :math:`N\cdot L \le 0`. The result is clamped to
[0, 1] and written as round(255 I). ``L`` points from the surface to the
light; ``V`` from the surface to the eye, ``normalize(-P)``: a local viewer
at the camera position, in parallel projection too (VTK's shader does the
same; measured). ``N`` is flipped on back faces by the caller (two-sided
lighting).

This module is the readable float64 reference, and the kernels are
tested against it: flat's and Gouraud's (``shading.py``) light in float64
scalars, as here, and keep the colours as float32; per-pixel Phong
(``phong.py``) computes in float32, as a GPU does, and agrees within one
8-bit level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..scene.schema import CameraConfig, Illumination, LightConfig, LightKind, MaterialConfig
from .transform import camera_basis, normalize

DIRECTIONAL, POINT = 0, 1

# A point light more than FAR_LIGHT times farther from the eye than any point to be
# lit reaches all of them from one direction to float32 precision (2**-24): its
# offset from any such point is its own position, rounded. It is handed to the
# kernels as a directional light, which spares them squaring that distance: the
# square overflows float32 beyond 1.8e19 (float64 beyond 1.3e154) and the
# surface would go dark instead.
FAR_LIGHT = 2.0**26


@dataclass(frozen=True)
class ViewLights:
    """The scene's lights in view space, as the shading kernels take them."""

    kind: np.ndarray  # (k,) int32: 0 directional, 1 point
    vec: np.ndarray  # (k, 3) float64: unit L for directional, position for point
    color: np.ndarray  # (k, 3) float64: colour * intensity (I_l)


def _unit3(x: float, y: float, z: float) -> tuple[float, float, float]:
    """(x, y, z) / |(x, y, z)| without squaring the vector itself (no overflow for a
    length over 1e154, no underflow); zero for a zero, infinite or NaN vector.

    Three floats, not an array: view_lights runs once per frame, and on a
    3-vector each numpy call costs more than the arithmetic.
    """
    big = max(abs(x), abs(y), abs(z))
    if not 0.0 < big < math.inf or x != x or y != y or z != z:  # zero, infinite or NaN
        return 0.0, 0.0, 0.0
    x, y, z = x / big, y / big, z / big
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


def _rotate(rot, x: float, y: float, z: float) -> tuple[float, float, float]:
    (a, b, c), (d, e, f), (g, h, i) = rot
    return a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z


def view_lights(
    lights: tuple[LightConfig, ...], cam: CameraConfig, extent: float | None = None
) -> ViewLights:
    """Put every light into view space.

    A directional light travels from ``position`` towards ``focal_point``,
    so L (surface to light) is ``normalize(position - focal_point)``.
    ``follow_camera`` lights are given in view coordinates already.

    ``extent``, when given, bounds the view coordinates (largest absolute
    value) of every point that will be lit: a point light more than
    FAR_LIGHT times farther from the eye is returned as directional, with
    L its direction from the eye.
    """
    rot, eye = camera_basis(cam)
    rot = rot.tolist()
    ex, ey, ez = eye.tolist()
    kind, vec, color = [], [], []
    for light in lights:
        px, py, pz = map(float, light.position)
        if light.kind is LightKind.DIRECTIONAL:
            fx, fy, fz = map(float, light.focal_point)
            d = (px - fx, py - fy, pz - fz)
            if not light.follow_camera:
                d = _rotate(rot, *d)
            kind.append(DIRECTIONAL)
            vec.append(_unit3(*d))
        else:
            p = (px, py, pz) if light.follow_camera else _rotate(rot, px - ex, py - ey, pz - ez)
            if extent is not None and max(abs(p[0]), abs(p[1]), abs(p[2])) > FAR_LIGHT * extent:
                kind.append(DIRECTIONAL)
                vec.append(_unit3(*p))
            else:
                kind.append(POINT)
                vec.append(p)
        k = float(light.intensity)
        cr, cg, cb = map(float, light.color)
        color.append((cr * k, cg * k, cb * k))
    return ViewLights(
        np.array(kind, dtype=np.int32),
        np.array(vec, dtype=np.float64).reshape(-1, 3),
        np.array(color, dtype=np.float64).reshape(-1, 3),
    )


def view_vectors(P: np.ndarray) -> np.ndarray:
    """(..., 3) V: surface to eye (the eye is the view-space origin)."""
    return normalize(-P)


@dataclass
class Terms:
    """Every quantity of the equation at each point, per light (for tests and the inspector)."""

    L: np.ndarray  # (k, ..., 3)
    NdotL: np.ndarray  # (k, ...)
    R_or_H: np.ndarray  # (k, ..., 3): R for phong, H for blinn-phong
    spec_dot: np.ndarray  # (k, ...): R.V or N.H
    ambient: np.ndarray  # (..., 3)
    diffuse: np.ndarray  # (k, ..., 3)
    specular: np.ndarray  # (k, ..., 3)

    @property
    def total(self) -> np.ndarray:
        """Unclamped I, (..., 3)."""
        return self.ambient + self.diffuse.sum(axis=0) + self.specular.sum(axis=0)


def terms(
    P: np.ndarray,
    N: np.ndarray,
    lights: ViewLights,
    material: MaterialConfig,
    illumination: Illumination,
) -> Terms:
    """Evaluate the model at points ``P`` (..., 3) with normals ``N`` (..., 3), float64."""
    P = np.asarray(P, dtype=np.float64)
    N = np.asarray(N, dtype=np.float64)
    V = view_vectors(P)
    C = np.asarray(material.color)
    Cs = np.asarray(material.specular_color)
    n = material.exponent(illumination)
    Ls, NLs, RHs, SDs, Ds, Ss = [], [], [], [], [], []
    for kind, vec, Il in zip(lights.kind, lights.vec, lights.color, strict=True):
        L = np.broadcast_to(vec, P.shape) if kind == DIRECTIONAL else normalize(vec - P)
        NL = np.sum(N * L, axis=-1)
        lit = NL > 0.0
        if Illumination(illumination) is Illumination.PHONG:
            RH = 2.0 * NL[..., None] * N - L
            sd = np.sum(RH * V, axis=-1)
        else:
            RH = normalize(L + V)
            sd = np.sum(N * RH, axis=-1)
        # R.V and N.H are at most 1 for unit vectors, but rounding gives 1 + 2**-52, and
        # (1 + 2**-52)**n overflows for n > 3e18: times a zero channel that is NaN
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            S = np.where(lit, np.power(np.clip(sd, 0.0, 1.0), n), 0.0)
        Ls.append(L)
        NLs.append(NL)
        RHs.append(RH)
        SDs.append(sd)
        Ds.append(material.diffuse * np.maximum(NL, 0.0)[..., None] * C * Il)
        Ss.append(material.specular * S[..., None] * Cs * Il)
    ambient = np.broadcast_to(material.ambient * C, P.shape).copy()
    return Terms(
        np.array(Ls),
        np.array(NLs),
        np.array(RHs),
        np.array(SDs),
        ambient,
        np.array(Ds),
        np.array(Ss),
    )


def shade(P, N, lights, material, illumination) -> np.ndarray:
    """Clamped I in [0, 1], (..., 3) float64."""
    return np.clip(terms(P, N, lights, material, illumination).total, 0.0, 1.0)


def to_8bit(intensity: np.ndarray) -> np.ndarray:
    """round(255 I) as uint8 (halves round up, as the kernels do), I clamped to [0, 1] first."""
    return np.floor(np.clip(intensity, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
