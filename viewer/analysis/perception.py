r"""Luminance and a lateral-inhibition model of perceived brightness (numpy only).

Luminance
---------
The renderer writes the model's intensity without gamma (the contract:
``round(255 I)``), so an 8-bit value is proportional to the model's I. The
luminance of a pixel is the Rec. 709 (sRGB primaries) weighted sum of its
three 8-bit values,

.. math:: Y = 0.2126\,R + 0.7152\,G + 0.0722\,B \qquad\text{(8-bit levels, 0..255)}

taken on the stored values as they are. It is the relative luminance *of the
shading model*; a display would apply its transfer curve on top, which is
the same monotone map for every model and does not move a Mach band.

Lateral inhibition
------------------
Mach bands are explained by lateral inhibition (Hartline and Ratliff's
Limulus eye; Ratliff, *Mach Bands*, 1965): each receptor's response is its
own excitation minus a fraction of its neighbours'. The classic continuous
form is a difference of Gaussians (DoG) acting on the luminance
:math:`L(x)`:

.. math::

    P(x) = \frac{(G_{\sigma_c} * L)(x) - k\,(G_{\sigma_s} * L)(x)}{1 - k},
    \qquad G_\sigma(x) = \frac{e^{-x^2 / 2\sigma^2}}{\sqrt{2\pi}\,\sigma}

with

* :math:`\sigma_c` the **centre width** (the receptor's own blur),
* :math:`\sigma_s > \sigma_c` the **inhibition (surround) width**, how far
  the inhibition reaches,
* :math:`0 \le k < 1` the **inhibition strength**.

Dividing by :math:`1 - k` normalises the response so that a uniform field
is perceived at its own level. Because both kernels are symmetric and sum
to one, a linear ramp is also mapped to itself: :math:`G * (a + b x) = a + b x`
exactly. The model therefore adds nothing where the luminance is affine and
responds only to its *curvature*: writing
:math:`P = G_c * L + \frac{k}{1-k}(G_c * L - G_s * L)` and expanding for a
smooth L, :math:`G_c * L - G_s * L \approx \tfrac12(\sigma_c^2 - \sigma_s^2) L''`,
so P overshoots where L bends down (a ramp meeting a bright plateau: the
bright Mach band) and undershoots where it bends up (the dark band), and a
*break in slope* (Gouraud's piecewise-linear intensity across an edge) is
the strongest such curvature a smooth surface can show.

Discretisation: the kernels are sampled at the sample positions
(:math:`x = j\,h` for a spacing h in pixels), truncated at
:math:`\pm 4\sigma` and renormalised to sum to one (a width of 0 is the
identity). The signal is extended past its ends by **reflection** about the
end samples' outer edges (``numpy.pad(mode="symmetric")``: ``..., L1, L0 |
L0, L1, ...``), so a flat field stays flat up to its ends; a ramp that meets
an end is reflected into a peak or trough there, and the model (like an eye
at the edge of a printed strip) reports a band at the end.

Defaults (pixels): centre 1.0, surround 6.0, strength 0.5, chosen so that
the bands at a ramp-to-plateau junction of a few dozen pixels are clearly
visible and a few pixels wide at the viewport's scale.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REC709 = np.array([0.2126, 0.7152, 0.0722])  # R, G, B weights; they sum to 1


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Rec. 709 luminance of ``rgb`` (..., 3), in the same units (8-bit levels here)."""
    return np.asarray(rgb, dtype=np.float64) @ REC709


def gaussian_kernel(sigma: float, spacing: float = 1.0) -> np.ndarray:
    """Sampled Gaussian of width ``sigma`` (pixels) on a grid of ``spacing`` pixels.

    Odd length ``2 r + 1`` with ``r = ceil(4 sigma / spacing)``, summing to one;
    ``sigma = 0`` gives ``[1.0]`` (the identity).
    """
    if sigma < 0 or not np.isfinite(sigma):
        raise ValueError(f"sigma = {sigma!r}: must be a finite number >= 0")
    if not spacing > 0:
        raise ValueError(f"spacing = {spacing!r}: must be > 0")
    s = sigma / spacing  # in samples
    if s == 0.0:
        return np.ones(1)
    r = int(np.ceil(4.0 * s))
    j = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-0.5 * (j / s) ** 2)
    return g / g.sum()


def blur(signal: np.ndarray, sigma: float, spacing: float = 1.0, axis: int = -1) -> np.ndarray:
    """Gaussian blur along ``axis`` with reflected ends (see the module docstring)."""
    x = np.asarray(signal, dtype=np.float64)
    g = gaussian_kernel(sigma, spacing)
    r = g.size // 2
    if r == 0 or x.shape[axis] == 0:
        return x.copy()
    x = np.moveaxis(x, axis, -1)
    pad = [(0, 0)] * (x.ndim - 1) + [(r, r)]
    xp = np.pad(x, pad, mode="symmetric")  # repeated reflection if r exceeds the length
    n = x.shape[-1]
    out = np.zeros_like(x)
    for j in range(g.size):  # a short kernel: a few shifted adds beat an FFT here
        out += g[j] * xp[..., j : j + n]
    return np.moveaxis(out, -1, axis)


@dataclass(frozen=True)
class LateralInhibition:
    """The difference-of-Gaussians brightness model; widths in pixels.

    Parameters
    ----------
    centre
        :math:`\\sigma_c`, the centre (excitation) width, >= 0.
    surround
        :math:`\\sigma_s`, the inhibition width, > ``centre``. The one the
        user changes to see the bands widen.
    strength
        :math:`k` in [0, 1): 0 is no inhibition (P is just the centre blur).
    """

    centre: float = 1.0
    surround: float = 6.0
    strength: float = 0.5

    def __post_init__(self) -> None:
        if not (np.isfinite(self.centre) and self.centre >= 0.0):
            raise ValueError(f"centre = {self.centre!r}: must be a finite width >= 0 (pixels)")
        if not (np.isfinite(self.surround) and self.surround > self.centre):
            raise ValueError(
                f"surround = {self.surround!r}: must be a finite width > centre "
                f"({self.centre!r} pixels)"
            )
        if not (0.0 <= self.strength < 1.0):
            raise ValueError(f"strength = {self.strength!r}: must be in [0, 1)")

    def __call__(self, signal: np.ndarray, spacing: float = 1.0, axis: int = -1) -> np.ndarray:
        """Perceived brightness P of ``signal`` sampled every ``spacing`` pixels along ``axis``."""
        k = self.strength
        c = blur(signal, self.centre, spacing, axis)
        s = blur(signal, self.surround, spacing, axis)
        return (c - k * s) / (1.0 - k)

    def describe(self) -> str:
        """One line for a plot legend or a CSV header."""
        return (
            f"DoG lateral inhibition: centre {self.centre:g} px, "
            f"surround {self.surround:g} px, strength {self.strength:g}"
        )


DEFAULT = LateralInhibition()


def perceived(
    signal: np.ndarray,
    spacing: float = 1.0,
    model: LateralInhibition = DEFAULT,
    axis: int = -1,
) -> np.ndarray:
    """Perceived brightness of a luminance ``signal``: ``model(signal, spacing, axis)``."""
    return model(signal, spacing, axis)
