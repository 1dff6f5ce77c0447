r"""The Mach-band demonstration stimuli: the illusion without any shading.

Two classic grey images, each uniform down its columns so that one row is
its whole luminance profile:

* :func:`stepped_strip`: ``n`` equal-width uniform steps from dark to light
  (the "Chevreul staircase"). Each step is perceived as lighter next to its
  darker neighbour and darker next to its lighter one, so it looks
  scalloped although it is flat.
* :func:`ramp_plateau`: a dark plateau, a linear ramp, a light plateau
  (Mach's own stimulus). A bright band appears where the ramp meets the
  light plateau and a dark band where it leaves the dark one, although the
  luminance has no extremum there: only its slope breaks. That is what a
  Gouraud-shaded mesh shows at every edge.

Pixel column ``c`` has its centre at ``x = c + 0.5``; luminances are 8-bit
grey levels (R = G = B, so the Rec. 709 luminance equals the grey level).
Run :mod:`viewer.analysis.perception` on :attr:`Stimulus.luminance` for the
perceived-brightness curve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Stimulus:
    """A demonstration image, its luminance row and where its features are."""

    name: str
    image: np.ndarray  # (H, W, 3) uint8 grey
    luminance: np.ndarray  # (W,) float64: the grey level of each column, 8-bit levels
    distance: np.ndarray  # (W,) float64: column centres c + 0.5, pixels
    features: np.ndarray  # (f,) float64: x of the steps (pixel boundaries) or the knees
    description: str


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


def _levels(name: str, low: float, high: float) -> tuple[float, float]:
    for key, v in (("low", low), ("high", high)):
        if not 0.0 <= v <= 1.0:
            raise ValueError(f"{name}: {key} = {v!r}: must be in [0, 1]")
    return 255.0 * low, 255.0 * high


def _check_size(name: str, width: int, height: int) -> None:
    if width < 2 or height < 1:
        raise ValueError(f"{name}: size {width}x{height}: need width >= 2, height >= 1")


def _stimulus(name, row_levels, height, features, description) -> Stimulus:
    grey = np.floor(np.clip(row_levels, 0.0, 255.0) + 0.5).astype(np.uint8)  # round half up
    image = np.ascontiguousarray(np.broadcast_to(grey[None, :, None], (height, grey.size, 3)))
    lum = grey.astype(np.float64)  # the profile reads the 8-bit image, so does this
    dist = np.arange(grey.size) + 0.5
    feats = np.asarray(features, dtype=np.float64)
    _frozen(image, lum, dist, feats)
    return Stimulus(name, image, lum, dist, feats, description)


def stepped_strip(
    n_steps: int = 8, width: int = 512, height: int = 128, low: float = 0.15, high: float = 0.85
) -> Stimulus:
    """``n_steps`` uniform grey steps, dark to light, left to right.

    Column c belongs to step ``floor(c n / W)``; step ``i`` has the level
    ``low + (high - low) i / (n - 1)`` (times 255, rounded). ``features``
    are the x positions of the n - 1 step edges (pixel boundaries).
    """
    _check_size("stepped_strip", width, height)
    if not 2 <= n_steps <= width:
        raise ValueError(f"stepped_strip: n_steps = {n_steps!r}: must be in [2, width]")
    lo, hi = _levels("stepped_strip", low, high)
    step = (np.arange(width) * n_steps) // width  # (W,) step index of each column
    levels = lo + (hi - lo) * step / (n_steps - 1)
    edges = np.flatnonzero(np.diff(step)) + 1.0  # boundary between column c - 1 and c at x = c
    desc = (
        f"{n_steps} uniform steps from {lo:.0f} to {hi:.0f}: each looks lighter at its "
        "dark neighbour and darker at its light one (Chevreul's illusion)"
    )
    return _stimulus("stepped strip", levels, height, edges, desc)


def ramp_plateau(
    width: int = 512,
    height: int = 128,
    low: float = 0.2,
    high: float = 0.8,
    ramp: tuple[float, float] = (0.375, 0.625),
) -> Stimulus:
    """Dark plateau, linear ramp, light plateau: Mach's stimulus.

    With the ramp from ``xa = ramp[0] W`` to ``xb = ramp[1] W`` (pixels),
    column c's level is ``low`` for ``x = c + .5 <= xa``, ``high`` for
    ``x >= xb`` and linear in x between (times 255, rounded). ``features`` =
    ``(xa, xb)``: the lower knee, where the dark band is seen, and the upper
    knee, where the bright band is seen.
    """
    _check_size("ramp_plateau", width, height)
    a, b = ramp
    if not 0.0 <= a < b <= 1.0:
        raise ValueError(f"ramp_plateau: ramp = {ramp!r}: need 0 <= start < end <= 1")
    lo, hi = _levels("ramp_plateau", low, high)
    xa, xb = a * width, b * width
    x = np.arange(width) + 0.5
    levels = lo + (hi - lo) * np.clip((x - xa) / (xb - xa), 0.0, 1.0)
    desc = (
        f"plateau {lo:.0f}, ramp from x = {xa:g} to {xb:g} px, plateau {hi:.0f}: a dark band "
        "at the lower knee, a bright band at the upper one, where only the slope breaks"
    )
    return _stimulus("ramp to plateau", levels, height, (xa, xb), desc)
