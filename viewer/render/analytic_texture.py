r"""The exact texture coordinates of the ideal surfaces, and the exactly textured image.

:func:`viewer.render.analytic.ray_cast` finds, at each pixel centre, the
exact point of the ideal surface (sphere, torus, plane, cylinder; the
prism's ideal is the cylinder). This module adds what a texture needs
there, without changing anything ``ray_cast`` or ``render_analytic``
return:

* :func:`surface_uv`: (u, v) of an object-space point of the surface, the
  inverse of the built-in's own parametrisation (:mod:`viewer.scene.uv`):
  sphere :math:`u = \operatorname{atan2}(x, z) / 2\pi \bmod 1`,
  :math:`v = 1/2 + \operatorname{atan2}(y, \sqrt{x^2 + z^2}) / \pi`; torus u
  the same, :math:`v = \operatorname{atan2}(y, \sqrt{x^2 + z^2} - R) / 2\pi
  \bmod 1`; plane :math:`((x + 1)/2, (y + 1)/2)`; cylinder side u the
  azimuth and :math:`v = (y + 1)/2`, caps :math:`((1 + x)/2, (1 \mp z)/2)`
  (which part was hit is read off the normal).
* :func:`exact_uv`: (u, v) at every pixel centre, and its screen-space
  derivatives by **ray differentials** (Igehy 1999): a ray through pixel
  (c, r) hits :math:`P = o + t\,d`; moving one pixel right changes the
  direction by :math:`d_c` (perspective) or the origin by :math:`o_c`
  (parallel), and the hit slides along the tangent plane,

  .. math:: P_c = t\,d_c + t_c\,d, \quad t_c = -\frac{t\,d_c\cdot n}{d\cdot n}
            \qquad\text{or}\qquad
            P_c = o_c + t_c\,d, \quad t_c = -\frac{o_c\cdot n}{d\cdot n},

  likewise for a row down; then :math:`u_c = \nabla u \cdot P_c` with
  :math:`\nabla u` the gradient of the inverse parametrisation (central
  differences 1e-6 apart, far below a pixel). These are the derivatives
  the filters' level of detail needs
  (:func:`viewer.render.texture.filtering.lod`), exact to first order.
* :func:`render_analytic_textured`: the exact answer a textured rendering
  approximates: the texel at the exact (u, v) with the exact level, by the
  same filter, lit by the contract's equation with the texel T in place of
  the material colour in the ambient and diffuse terms,
  :math:`I = T (k_a + k_d \sum_l \max(N\cdot L, 0) I_l) + k_s \sum_l S\,C_s I_l`.

How it plugs in: the error of perspective-incorrect interpolation (the
lesson's number) is the difference between the software renderer's
textured image and :func:`render_analytic_textured` on covered pixels;
``exact_uv(scene).uv`` against the interpolated (u, v) is the same error
before filtering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..scene.schema import Projection, SceneError
from ..scene.sources import TORUS_R
from .analytic import SOURCES, RayHits, ray_cast, view_rays
from .illumination import terms, to_8bit, view_lights
from .texture import filtering
from .transform import camera_basis, model_matrix

_EPS = 1e-6  # object units: the step of the gradient of (u, v)


def _azimuth(x, z):
    return np.mod(np.arctan2(x, z) / (2.0 * math.pi), 1.0)


def surface_uv(source: str, p, n) -> np.ndarray:
    """(..., 2) the built-in parametrisation's (u, v) at object-space points ``p`` (..., 3).

    ``n`` (..., 3): the outward normal there, which tells a cylinder's caps
    from its side. u is in [0, 1): a point on the seam has u = 0 (its
    corners in :mod:`viewer.scene.uv` may say 1).
    """
    p = np.asarray(p, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    rho = np.hypot(x, z)
    if source == "sphere":
        u, v = _azimuth(x, z), 0.5 + np.arctan2(y, rho) / math.pi
    elif source == "torus":
        u, v = _azimuth(x, z), np.mod(np.arctan2(y, rho - TORUS_R) / (2.0 * math.pi), 1.0)
    elif source == "plane":
        u, v = 0.5 * (x + 1.0), 0.5 * (y + 1.0)
    elif source in ("cylinder", "prism"):
        cap = np.abs(n[..., 1]) > 0.5
        top = n[..., 1] > 0.0
        u = np.where(cap, 0.5 * (1.0 + x), _azimuth(x, z))
        v = np.where(cap, np.where(top, 0.5 * (1.0 - z), 0.5 * (1.0 + z)), 0.5 * (y + 1.0))
    else:
        known = ", ".join(SOURCES)
        raise SceneError(f"mesh.source = {source!r}: render_analytic knows only {known}")
    return np.stack([u, v], axis=-1)


def _gradient(source: str, p: np.ndarray, n: np.ndarray) -> np.ndarray:
    """(..., 2, 3) d(u, v)/dp by central differences, the seam's jump of 1 taken out."""
    out = np.empty((*p.shape[:-1], 2, 3))
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = _EPS
        diff = surface_uv(source, p + step, n) - surface_uv(source, p - step, n)
        diff = np.mod(diff + 0.5, 1.0) - 0.5  # u (and the torus's v) wrap at 1
        out[..., axis] = diff / (2.0 * _EPS)
    return out


@dataclass(frozen=True)
class ExactUV:
    """Per pixel (H, W, ...), row 0 at the top; zeros where the ray missed.

    hit : (H, W) bool
    uv : (H, W, 2) float64, (u, v) of the built-in's parametrisation
    d_dx, d_dy : (H, W, 2) float64, d(u, v) per pixel to the right and per pixel down
    """

    hit: np.ndarray
    uv: np.ndarray
    d_dx: np.ndarray
    d_dy: np.ndarray

    def lod(self, h: int, w: int, scale=(1.0, 1.0)) -> np.ndarray:
        """(H, W) the level of detail on an h x w texture repeated ``scale`` times."""
        su, sv = scale
        return filtering.lod(su * self.d_dx[..., 0], sv * self.d_dx[..., 1],
                             su * self.d_dy[..., 0], sv * self.d_dy[..., 1], h, w)  # fmt: skip


def exact_uv(scene) -> ExactUV:
    """(u, v) and its screen-space derivatives at every pixel centre (module docstring).

    Raises
    ------
    SceneError
        A ``mesh.source`` that :func:`viewer.render.analytic.render_analytic` does not know.
    """
    return _exact(scene, ray_cast(scene))


def _exact(scene, hits: RayHits) -> ExactUV:
    source = scene.mesh.source
    cam = scene.camera
    width, height = scene.render.size
    rot, _ = camera_basis(cam)
    mv_inv = np.linalg.inv(rot @ model_matrix(scene.transform)[:3, :3])
    _, direction = view_rays(cam, width, height)
    d = direction[hits.hit] @ mv_inv.T  # object-space directions of the hit rays
    p = hits.p_object[hits.hit]
    n = hits.n_object[hits.hit]
    t = hits.depth[hits.hit]
    aspect = width / height
    if cam.projection is Projection.PARALLEL:
        step_c = np.array([2.0 * cam.parallel_scale * aspect / width, 0.0, 0.0])
        step_r = np.array([0.0, -2.0 * cam.parallel_scale / height, 0.0])
    else:
        tan_half = math.tan(math.radians(cam.view_angle) / 2.0)
        step_c = np.array([2.0 * tan_half * aspect / width, 0.0, 0.0])
        step_r = np.array([0.0, -2.0 * tan_half / height, 0.0])
    grad = _gradient(source, p, n)
    dn = np.sum(d * n, axis=-1)
    slides = []
    for step in (step_c, step_r):
        s = mv_inv @ step  # the object-space change of the direction (or the origin)
        if cam.projection is Projection.PARALLEL:
            tc = -np.sum(s * n, axis=-1) / dn
            slide = s + tc[:, None] * d
        else:
            tc = -t * np.sum(s * n, axis=-1) / dn
            slide = t[:, None] * s + tc[:, None] * d
        slides.append(np.einsum("kij,kj->ki", grad, slide))

    def grid(values: np.ndarray) -> np.ndarray:
        out = np.zeros((height, width, 2))
        out[hits.hit] = values
        return out

    return ExactUV(hits.hit, grid(surface_uv(source, p, n)), grid(slides[0]), grid(slides[1]))


def render_analytic_textured(scene, texture, filter: str = "mipmap", scale=(1.0, 1.0)):
    """The ideal surface, textured exactly: (image (H, W, 3) uint8, mask (H, W) bool).

    Parameters
    ----------
    scene : Scene or SceneConfig, as for :func:`viewer.render.analytic.render_analytic`
    texture : :class:`viewer.render.texture.Texture`
    filter : "nearest", "bilinear" or "mipmap"
    scale : ``material.texture_scale``

    The texel replaces the material colour in the ambient and diffuse terms
    (module docstring); the background as ``render_analytic``'s.
    """
    hits = ray_cast(scene)
    ex = _exact(scene, hits)
    m = ex.hit
    h, w = texture.image.shape[:2]
    u, v = filtering.scaled(ex.uv[m, 0], ex.uv[m, 1], scale)
    lam = ex.lod(h, w, scale)[m] if filter == "mipmap" else None
    texel = filtering.sample(texture.levels, u, v, filter, lam)
    lights = view_lights(scene.lights, scene.camera)
    white = replace(scene.material, color=(1.0, 1.0, 1.0))
    tm = terms(hits.p_view[m], hits.n_view[m], lights, white, scene.render.illumination)
    lit = tm.ambient + tm.diffuse.sum(axis=0)
    intensity = np.clip(texel * lit + tm.specular.sum(axis=0), 0.0, 1.0)
    width, height = scene.render.size
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = to_8bit(np.asarray(scene.render.background, dtype=np.float64))
    image[m] = to_8bit(intensity)
    return image, m
