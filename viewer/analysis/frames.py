"""The renderer's frame as the analysis tools read it.

The inspector, the texel lookup and the slope-break map all start from the
renderer's current frame (drawn first if nothing has been drawn yet) and
from where its vertices landed on the screen, snapped as the rasterizer
snapped them; this module is that shared start, so that none of them needs
another's module.
"""

from __future__ import annotations

import numpy as np

from ..render.raster import SUBPIXEL


def current_frame(renderer):
    """``renderer.frame``, after a first render if the renderer has drawn nothing yet."""
    if renderer.frame.raster is None:
        renderer.render()
    return renderer.frame


def screen_xy(renderer, snapped: bool = True) -> np.ndarray:
    """(v, 2) screen positions of the extended vertices (pixels, y down).

    As the raster stage computed them from the clip coordinates; ``snapped``
    rounds them to the rasterizer's 1/256-pixel grid (halves up), the
    positions its edge functions, coverage and barycentrics are exact for.
    """
    xy = current_frame(renderer).raster.screen
    if snapped:
        xy = np.floor(xy * SUBPIXEL + 0.5) / SUBPIXEL
    return xy
