"""Where a light's handle sits: off the object, towards the light as seen.

A handle drawn where the light's direction meets a sphere about the
object covers the very shading a lesson is about: a light from the eye's
side puts it right on the highlight. So a handle is placed *outside* the
object's picture, in screen space:

- its **azimuth** about the object's centre on screen is the light's
  direction as seen: a light from the upper right has its handle to the
  upper right of the object (a light straight from the eye, which has no
  such direction, to the upper right by convention);
- it sits just outside the object's outline, plus an **arrow** pointing
  at the object whose length is the light direction's length as seen,
  ``sin(theta)`` times :data:`REACH_PX`, theta the angle between the
  light's direction and the direction to the eye: a light from the eye
  has no arrow, a light from the side the longest; a light from behind
  the object (theta over 90 degrees) is drawn hollow.

Along the ray from the object's centre c in direction u, ``inner`` is the
first distance past every covered pixel of the G-buffer (swept by a band
as wide as the handle, plus a gap), ``outer`` the last distance that keeps
the handle inside the view; the handle sits at::

    t = min(inner + REACH_PX * sin(theta), outer)

When the object leaves no room (it fills the view along that ray) the
handle sits at the border, *crowded*, and is drawn faint.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

#: Pixels between the object's outline and the nearest edge of a handle.
GAP_PX = 10.0
#: Pixels between a handle's edge and the border of the view.
BORDER_PX = 6.0
#: The arrow of a light from the side, in pixels (scaled with the handle).
REACH_PX = 48.0
#: The screen direction of a light straight from the eye (up and to the right).
FRONTAL = (math.sqrt(0.5), -math.sqrt(0.5))


class Ray(NamedTuple):
    """The ray a handle slides along: from the object's centre ``(cx, cy)`` along ``(ux, uy)``."""

    cx: float
    cy: float
    ux: float
    uy: float
    inner: float  # the nearest distance clear of the object
    outer: float  # the farthest distance inside the view

    @property
    def crowded(self) -> bool:
        """No room between the object and the border."""
        return self.outer <= self.inner

    def at(self, t: float) -> tuple[float, float]:
        return self.cx + t * self.ux, self.cy + t * self.uy


def object_centre(mask: np.ndarray | None, size: tuple[int, int]) -> tuple[float, float]:
    """The centre of the covered pixels' bounding box, in image pixels; the image's if none."""
    w, h = size
    if mask is None or not mask.any():
        return w / 2.0, h / 2.0
    cols = np.flatnonzero(mask.any(axis=0))
    rows = np.flatnonzero(mask.any(axis=1))
    return (cols[0] + cols[-1] + 1) / 2.0, (rows[0] + rows[-1] + 1) / 2.0


def screen_direction(d_view: np.ndarray) -> tuple[float, float]:
    """The unit screen direction (x right, y down) of a view-space direction (y up)."""
    x, y = float(d_view[0]), -float(d_view[1])
    n = math.hypot(x, y)
    return FRONTAL if n < 1e-9 else (x / n, y / n)


def ray(
    mask: np.ndarray | None,
    size: tuple[int, int],
    centre: tuple[float, float],
    u: tuple[float, float],
    radius: float,
) -> Ray:
    """The ray of a handle of ``radius`` pixels from ``centre`` along unit ``u``."""
    w, h = size
    cx, cy = centre
    ux, uy = u
    edge = radius + BORDER_PX
    # the farthest t with the handle's centre inside the view, inset by `edge`
    outer = math.inf
    for c, d, hi in ((cx, ux, w), (cy, uy, h)):
        if d > 1e-12:
            outer = min(outer, (hi - edge - c) / d)
        elif d < -1e-12:
            outer = min(outer, (edge - c) / d)
    outer = max(0.0, outer)
    inner = radius + GAP_PX
    if mask is not None and mask.any():
        # covered pixels along the ray and two parallels a handle's radius to either side
        t = np.arange(0.0, max(outer, 0.0) + 2.0 * edge, 1.0)
        last = -1.0
        for k in (-1.0, 0.0, 1.0):
            x = cx + t * ux - k * radius * uy
            y = cy + t * uy + k * radius * ux
            inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
            hit = np.zeros(t.shape, dtype=bool)
            hit[inside] = mask[y[inside].astype(np.intp), x[inside].astype(np.intp)]
            if hit.any():
                last = max(last, float(t[np.flatnonzero(hit)[-1]]))
        if last >= 0.0:
            inner = last + radius + GAP_PX
    return Ray(cx, cy, ux, uy, inner, outer)


def place(r: Ray, theta: float, reach: float | None = None) -> tuple[float, float]:
    """The handle's position for the angle ``theta`` (radians) from the eye's direction.

    ``reach``: the arrow's length for a light from the side, in image pixels
    (default :data:`REACH_PX`).
    """
    if r.crowded:
        return r.at(r.outer)
    reach = REACH_PX if reach is None else reach
    return r.at(min(r.inner + reach * abs(math.sin(theta)), r.outer))


def arrow_end(r: Ray, radius: float) -> tuple[float, float]:
    """Where a handle's arrow ends: half the gap short of the object's outline."""
    return r.at(max(0.0, r.inner - radius - 0.5 * GAP_PX))
