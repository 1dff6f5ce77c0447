r"""Fast Phong shading (Bishop and Weimer, 1986), in plain numpy (issue 20).

Phong shading normalises the interpolated normal at every pixel, a square
root and a division, then takes a power. Bishop and Weimer expand the
lit intensity itself to second order (Taylor) in the screen position over
each triangle: a quadratic

.. math::

    T(x, y) = c_0 + c_x x + c_y y + c_{xx} x^2 + c_{xy} x y + c_{yy} y^2

is evaluated along a span by forward differences, two additions a pixel
(:func:`span_values`), and the specular exponent is applied by a table
(:class:`PowerTable`).

What is expanded, per triangle, about its centroid on the screen
(:func:`triangle_jets`):

* the normal is interpolated in screen space, :math:`u(x, y)` linear, as
  in the 1986 paper (no perspective correction);
* L and V are taken at the triangle's centroid in view space and held
  fixed over it (the paper's light and eye at infinity); H = (L + V)/|L + V|;
* diffuse :math:`d = u\cdot L / \sqrt{u \cdot u}`; specular
  :math:`s = u \cdot H / \sqrt{u \cdot u}` (Blinn-Phong) or
  :math:`s = 2 (u \cdot L)(u \cdot V) / (u \cdot u) - L \cdot V`
  (Phong's R.V);
* the expansions use :math:`(1 + \varepsilon)^k \approx 1 + k\varepsilon +
  \tfrac{k (k - 1)}{2} \varepsilon^2` for :math:`(u \cdot u)^{-1/2}` and
  :math:`(u \cdot u)^{-1}`, products truncated at second order
  (:class:`Jet`).

Where it breaks down: the expansion's error grows with the third power of
the triangle's size in normal angle, and the highlight's power multiplies
the error of s by about :math:`n s^{n-1}`: large triangles and high
exponents (measured in ``docs/ISSUE20_PROGRESS.md``). The fixed L and V
add the error of a local viewer and point lights.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.schema import Illumination, LightKind
from . import textbook as tb

TABLE_SIZE = 1024  # entries of the power table over s in [0, 1], linearly interpolated


@dataclass(frozen=True)
class Jet:
    """A quadratic in (x, y), the offsets from the expansion point:
    c[0] + c[1] x + c[2] y + c[3] x^2 + c[4] x y + c[5] y^2."""

    c: np.ndarray  # (6,)

    def __add__(self, other: Jet) -> Jet:
        return Jet(self.c + other.c)

    def scale(self, k: float) -> Jet:
        return Jet(k * self.c)

    def __mul__(self, other: Jet) -> Jet:
        """The product, truncated at second order."""
        a, b = self.c, other.c
        return Jet(
            np.array(
                [
                    a[0] * b[0],
                    a[0] * b[1] + a[1] * b[0],
                    a[0] * b[2] + a[2] * b[0],
                    a[0] * b[3] + a[3] * b[0] + a[1] * b[1],
                    a[0] * b[4] + a[4] * b[0] + a[1] * b[2] + a[2] * b[1],
                    a[0] * b[5] + a[5] * b[0] + a[2] * b[2],
                ]
            )
        )

    def power(self, k: float) -> Jet:
        """self^k to second order: c0^k (1 + e)^k, e = (self - c0) / c0 (c0 > 0)."""
        c0 = self.c[0]
        e = Jet(np.concatenate([[0.0], self.c[1:] / c0]))
        one = Jet(np.array([1.0, 0, 0, 0, 0, 0]))
        return (one + e.scale(k) + (e * e).scale(k * (k - 1) / 2.0)).scale(c0**k)


def linear_jet(value: float, dx: float, dy: float) -> Jet:
    return Jet(np.array([value, dx, dy, 0.0, 0.0, 0.0]))


def dot_jets(u: list[Jet], w) -> Jet:
    """u . w for a vector of jets u (3) and a constant vector w."""
    return u[0].scale(w[0]) + u[1].scale(w[1]) + u[2].scale(w[2])


@dataclass(frozen=True)
class PowerTable:
    """s^n for s in [0, 1] as a table, linearly interpolated (the paper's table look-up)."""

    n: float
    values: np.ndarray  # (TABLE_SIZE,)

    @classmethod
    def of(cls, n: float) -> PowerTable:
        return cls(n, np.linspace(0.0, 1.0, TABLE_SIZE) ** n)

    def __call__(self, s: float) -> float:
        x = min(max(s, 0.0), 1.0) * (TABLE_SIZE - 1)
        i = min(int(x), TABLE_SIZE - 2)
        return float(self.values[i] + (x - i) * (self.values[i + 1] - self.values[i]))


def normal_plane(tri: tb.Triangle) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The screen-space interpolated normal u = u0 + ux x + uy y about the screen centroid.

    Returns (centre (2,), u0, ux, uy (3,) each), N flipped on back faces.
    """
    xy = tri.screen / tb.SUBPIXEL
    N = tri.N if tri.front else -tri.N
    centre = xy.mean(axis=0)
    # the gradient of a linear function from its three corner values: solve for (ux, uy)
    E = np.array([xy[1] - xy[0], xy[2] - xy[0]])  # (2, 2): edge vectors as rows
    dN = np.array([N[1] - N[0], N[2] - N[0]])  # (2, 3)
    grad = np.linalg.solve(E, dN)  # rows: du/dx, du/dy
    return centre, N.mean(axis=0), grad[0], grad[1]


def triangle_jets(tri: tb.Triangle, lights, illumination) -> list[tuple[Jet, Jet]]:
    """Per light, the second-order jets of the diffuse dot d and the specular dot s."""
    _, u0, ux, uy = normal_plane(tri)
    u = [linear_jet(u0[i], ux[i], uy[i]) for i in range(3)]
    uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    inv_len, inv_sq = uu.power(-0.5), uu.power(-1.0)
    centroid = tri.P.mean(axis=0)
    V = tb.unit(-centroid)
    out = []
    for kind, vec, _ in lights:
        L = vec if kind is LightKind.DIRECTIONAL else tb.unit(vec - centroid)
        uL = dot_jets(u, L)
        d = uL * inv_len
        if Illumination(illumination) is Illumination.BLINN_PHONG:
            s = dot_jets(u, tb.unit(L + V)) * inv_len
        else:
            s = (uL * dot_jets(u, V)).scale(2.0) * inv_sq
            s = Jet(s.c - np.array([L @ V, 0, 0, 0, 0, 0]))
        out.append((d, s))
    return out


def span_values(jet: Jet, y: float, x0: float, count: int) -> np.ndarray:
    """The jet at x0, x0 + 1, ... (count values) on the row y, by forward differences.

    On a row the quadratic is A + B x + C x^2; from one pixel to the next it
    changes by D = B + C (2x + 1), and D by 2C: two additions a pixel.
    """
    c = jet.c
    A, B, C = c[0] + c[2] * y + c[5] * y * y, c[1] + c[4] * y, c[3]
    value, step, step2 = A + B * x0 + C * x0 * x0, B + C * (2.0 * x0 + 1.0), 2.0 * C
    out = np.empty(count)
    for i in range(count):
        out[i] = value
        value, step = value + step, step + step2
    return out


def shade_triangle(image, ids, k, tri: tb.Triangle, lights, material, illumination, table):
    """Fast-Phong shading of triangle k's pixels, row by row along its spans."""
    centre, *_ = normal_plane(tri)
    jets = triangle_jets(tri, lights, illumination)
    C, Cs = np.asarray(material.color), np.asarray(material.specular_color)
    mine = ids == k
    for r in np.flatnonzero(mine.any(axis=1)):
        cols = np.flatnonzero(mine[r])
        first, count = cols[0], cols[-1] - cols[0] + 1
        y, x0 = r + 0.5 - centre[1], first + 0.5 - centre[0]
        I = np.broadcast_to(material.ambient * C, (count, 3)).copy()
        for (d, s), (_, _, Il) in zip(jets, lights, strict=True):
            dv, sv = span_values(d, y, x0, count), span_values(s, y, x0, count)
            lit = dv > 0.0
            S = np.array([table(x) if on else 0.0 for x, on in zip(sv, lit, strict=True)])
            I += material.diffuse * np.maximum(dv, 0.0)[:, None] * C * Il
            I += material.specular * S[:, None] * Cs * Il
        image[r, cols] = tb.to_8bit(I[cols - first])


def draw_fast_phong(scene) -> tb.Picture:
    """The textbook pipeline with fast-Phong shading in its shading pass."""
    c = scene.config
    r = c.render
    flat = scene.copy()
    flat.update({"render": {"shading": "flat"}})  # the cheapest pass; every pixel is redrawn
    pic = tb.draw(flat)
    lights = tb.lights_in_view(c.lights, *tb.look_at(c.camera))
    materials = [obj.material for obj in c.effective_objects]  # each triangle: its object's
    tables = [PowerTable.of(float(m.exponent(r.illumination))) for m in materials]
    image = pic.image.copy()
    for k in np.unique(pic.ids[pic.ids >= 0]):
        tri = pic.triangles[k]
        m = tri.obj
        shade_triangle(image, pic.ids, k, tri, lights, materials[m], r.illumination, tables[m])
    return tb.Picture(image, pic.source, pic.ids, pic.depth, pic.triangles)


def render_fast_phong(scene) -> np.ndarray:
    """The picture of ``scene`` with fast-Phong shading: (H, W, 3) uint8."""
    return draw_fast_phong(scene).image
