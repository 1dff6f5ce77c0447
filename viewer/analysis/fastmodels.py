"""Issue 20's two models at pixels: which method hybrid gave a triangle, and fast Phong's values.

For the inspector, the profile and the hybrid-methods overlay, in float64
numpy on the renderer's current G-buffer, as the shade stage decides and
evaluates them:

* **hybrid**: :func:`hybrid_choice` bounds each triangle's departure from
  interpolation (:func:`viewer.render.bounds.raster_bounds`, the numpy twin
  of the kernel the shade stage runs) and names the reason; under
  :data:`~viewer.render.bounds.THRESHOLD` the triangle is interpolated
  (Gouraud's colours), else lit per pixel (Phong);
* **fast Phong**: :func:`fast_phong_terms` evaluates each light's
  second-order jets of d (N.L) and s (R.V or N.H) at the pixel centres
  (the values the kernel's forward differences reach there) and the
  colour with the power table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..render.bounds import REASONS, THRESHOLD, raster_bounds
from ..render.fastkernel import TABLE_SIZE, power_table
from ..render.illumination import to_8bit, view_lights
from ..scene.schema import Illumination

METHODS = ("interpolated (Gouraud)", "per pixel (Phong)")


@dataclass(frozen=True)
class HybridEval:
    """What hybrid decided for one triangle (the inspector's "which method and why")."""

    levels: float  # the departure bound in 8-bit levels (inf: none could be made)
    reason: str  # bounds.REASONS: "bounded", or why no bound could be made
    interpolated: bool  # the bound is under THRESHOLD: Gouraud's colours

    @property
    def method(self) -> str:
        return METHODS[0] if self.interpolated else METHODS[1]

    @property
    def why(self) -> str:
        """One line: the bound against the threshold, or the reason there is none."""
        if self.reason != REASONS[0]:
            return f"no bound: {self.reason}"
        rel = "<" if self.interpolated else "≥"
        return f"bound {self.levels:.3g} levels {rel} {THRESHOLD:g}"


@dataclass(frozen=True)
class FastEval:
    """Fast Phong at one pixel: each light's second-order d and s, and the colour."""

    d: np.ndarray  # (k,) the jet of N.L at the pixel
    s: np.ndarray  # (k,) the jet of R.V (or N.H)
    S: np.ndarray  # (k,) s^n from the table (0 where d <= 0)
    color: np.ndarray  # (3,) clamped
    color_8bit: np.ndarray  # (3,) uint8


def _lights(renderer):
    cfg = renderer.scene.config
    # as the shade stage does: a point light beyond FAR_LIGHT scene extents is directional
    return view_lights(cfg.lights, cfg.camera, extent=renderer.frame.raster.extent)


def hybrid_choice(renderer, tri) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per clipped triangle id in ``tri`` (p,): bound (levels), reason code, interpolated."""
    tri = np.asarray(tri, dtype=np.int64).ravel()
    uniq, inv = np.unique(tri, return_inverse=True)
    cfg = renderer.scene.config
    levels, reasons = raster_bounds(renderer.frame.raster, _lights(renderer), cfg, uniq)
    levels, reasons = levels[inv], reasons[inv]
    return levels, reasons, levels < THRESHOLD


def hybrid_eval(renderer, tri: int) -> HybridEval:
    levels, reasons, interpolated = hybrid_choice(renderer, [tri])
    return HybridEval(float(levels[0]), REASONS[int(reasons[0])], bool(interpolated[0]))


def fast_phong_terms(renderer, rows, cols, tri):
    """d, s, S (p, k) and the clamped colour (p, 3) of fast Phong at pixels (rows, cols)."""
    cfg = renderer.scene.config
    ras = renderer.frame.raster
    lights = _lights(renderer)
    blinn = cfg.render.illumination is Illumination.BLINN_PHONG
    tri = np.asarray(tri, dtype=np.int64)
    jets = ras.jets(lights, blinn)[tri]
    x = np.asarray(cols, dtype=np.float64) + 0.5 - jets[:, 0]
    y = np.asarray(rows, dtype=np.float64) + 0.5 - jets[:, 1]
    basis = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y], axis=-1)  # (p, 6)
    k = lights.kind.shape[0]
    d, s, S = (np.zeros((x.size, k)) for _ in range(3))
    for j in range(k):
        at = 2 + 12 * j
        d[:, j] = np.sum(jets[:, at : at + 6] * basis, axis=1)
        s[:, j] = np.sum(jets[:, at + 6 : at + 12] * basis, axis=1)
    # each pixel in its own object's material, with that material's power table
    materials = [o.material for o in cfg.effective_objects]
    owners = ras.triangle_objects()[tri]
    total = np.zeros((x.size, 3))
    grid = np.linspace(0.0, 1.0, TABLE_SIZE)
    for i in np.unique(owners):
        sel = owners == i
        m = materials[i]
        table = power_table(float(m.exponent(cfg.render.illumination)))
        C, Cs = np.asarray(m.color), np.asarray(m.specular_color)
        total[sel] = m.ambient * C
        for j in range(k):
            lit = d[sel, j] > 0.0
            S[sel, j] = np.where(lit, np.interp(np.clip(s[sel, j], 0.0, 1.0), grid, table), 0.0)
            Il = lights.color[j]
            total[sel] += m.diffuse * np.maximum(d[sel, j], 0.0)[:, None] * C * Il
            total[sel] += m.specular * S[sel, j][:, None] * Cs * Il
    return d, s, S, np.clip(total, 0.0, 1.0)


def fast_eval(renderer, row: int, col: int, tri: int) -> FastEval:
    d, s, S, color = fast_phong_terms(renderer, [row], [col], [tri])
    return FastEval(d[0], s[0], S[0], color[0], to_8bit(color[0]))
