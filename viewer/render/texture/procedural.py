r"""The procedural textures: ``checker``, ``uv-grid`` and ``bricks``, drawn in numpy.

Every texture here is an (h, w, 3) float32 array in [0, 1], row 0 at the
top (v = 1), made once and kept read-only (the caller caches it). Texel
(r, c) covers :math:`u \in [c/w, (c+1)/w)`, :math:`v \in [1 - (r+1)/h,
1 - r/h)`; its centre is :math:`u = (c + 1/2)/w`, :math:`v = 1 - (r + 1/2)/h`
(:func:`texel_centres`). Each tiles seamlessly, so ``texture_scale``
repeats join without a visible edge.

* ``checker``: ``squares`` x ``squares`` squares of ``texels`` texels each,
  LIGHT and DARK; the square at u = v = 0 (bottom left) is light. Aliasing
  and moire on a receding floor, and the affine distortion of a
  perspective-incorrect interpolation, show best on it.
* ``uv-grid``: ``cells`` x ``cells`` cells, each labelled "i,j" with its
  column i (along u, from the left) and row j (along v, from the bottom)
  in the bitmap font of :mod:`.font`; the hue follows i and the cells
  alternate light and dark, with dark lines between them. On a surface it
  shows how the parametrisation runs: where u and v increase, where the
  seam is, how much each cell is stretched.
* ``bricks``: running bond, COURSES courses of BRICKS_PER_COURSE bricks per
  tile, every second course shifted by half a brick, mortar joints
  MORTAR wide (in texture units). :func:`brick_layout` is the one
  definition of the pattern; the ``bricks`` height field of
  :mod:`viewer.render.bumpfield` uses it too, so texture and bumps line up.
"""

from __future__ import annotations

import colorsys

import numpy as np

from .font import GLYPH_COLS, text_mask

LIGHT = (0.9, 0.9, 0.9)
DARK = (0.1, 0.1, 0.1)

COURSES = 8  # brick courses per tile (along v)
BRICKS_PER_COURSE = 4  # bricks per course per tile (along u): bricks twice as long as high
MORTAR = 0.012  # width of a mortar joint, in texture units (a course is 1/8 = 0.125 high)
BRICK = (0.63, 0.27, 0.19)
MORTAR_COLOUR = (0.78, 0.76, 0.72)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(np.clip(a, 0.0, 1.0), dtype=np.float32)
    a.flags.writeable = False
    return a


def texel_centres(h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """(h, w) u and v at the texel centres, row 0 at the top (v near 1)."""
    u = (np.arange(w) + 0.5) / w
    v = 1.0 - (np.arange(h) + 0.5) / h
    return np.broadcast_to(u[None, :], (h, w)), np.broadcast_to(v[:, None], (h, w))


def checker(squares: int = 8, texels: int = 32) -> np.ndarray:
    """(s t, s t, 3) checkerboard: ``squares`` a side, ``texels`` texels a square."""
    n = squares * texels
    col = np.arange(n) // texels
    row_from_bottom = (n - 1 - np.arange(n)) // texels
    light = (row_from_bottom[:, None] + col[None, :]) % 2 == 0
    return _frozen(np.where(light[..., None], LIGHT, DARK))


def uv_grid(cells: int = 8, cell_texels: int = 128) -> np.ndarray:
    """(c t, c t, 3) numbered grid: cell "i,j" at column i (u), row j (v) from the bottom.

    The labels are 6 texels a font cell at the default size (a digit 30 x
    42 texels): readable across a lecture hall on a sphere half the
    screen high. Lines 2 texels wide on each side of a cell border.
    """
    n = cells * cell_texels
    image = np.empty((n, n, 3))
    scale = max(1, cell_texels // (3 * GLYPH_COLS + 10))  # "i,j" fills about 70% of a cell
    line = max(1, cell_texels // 64)
    for j in range(cells):
        for i in range(cells):
            r0 = (cells - 1 - j) * cell_texels  # row j counts from the bottom
            c0 = i * cell_texels
            value = 0.95 if (i + j) % 2 == 0 else 0.78
            base = colorsys.hsv_to_rgb(i / cells, 0.45, value)
            cell = np.empty((cell_texels, cell_texels, 3))
            cell[:] = base
            cell[:line], cell[-line:], cell[:, :line], cell[:, -line:] = 0.15, 0.15, 0.15, 0.15
            mask = text_mask(f"{i},{j}", scale)
            top = (cell_texels - mask.shape[0]) // 2
            left = (cell_texels - mask.shape[1]) // 2
            cell[top : top + mask.shape[0], left : left + mask.shape[1]][mask] = 0.05
            image[r0 : r0 + cell_texels, c0 : c0 + cell_texels] = cell
    return _frozen(image)


def brick_layout(u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where (u, v) falls in the running bond (any u, v: the pattern repeats every 1).

    Returns
    -------
    course, brick : int arrays, which brick (course mod COURSES, brick mod
        BRICKS_PER_COURSE: the same brick in every repeat)
    x, y : float arrays in [0, 1), the position along the brick's length
        and up its height
    """
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    t = v * COURSES
    course = np.floor(t)
    y = t - course
    s = u * BRICKS_PER_COURSE + 0.5 * (course % 2)  # every second course half a brick on
    brick = np.floor(s)
    x = s - brick
    return (
        (course % COURSES).astype(np.int64),
        (brick % BRICKS_PER_COURSE).astype(np.int64),
        x,
        y,
    )


def joint_distance(x, y) -> np.ndarray:
    """Distance in texture units from a point of a brick (:func:`brick_layout`) to its edge."""
    along = np.minimum(x, 1.0 - x) / BRICKS_PER_COURSE
    up = np.minimum(y, 1.0 - y) / COURSES
    return np.minimum(along, up)


def _tone(course: np.ndarray, brick: np.ndarray) -> np.ndarray:
    """A fixed brightness in [0.82, 1.12) for each brick, from its position (an integer hash)."""
    h = (course * 7919 + brick * 104729 + 12345) % 1000
    h = (h * 7927) % 1000
    return 0.82 + 0.3 * h / 1000.0


def bricks(texels: int = 512) -> np.ndarray:
    """(t, t, 3) running-bond brick wall, one tile (module docstring)."""
    u, v = texel_centres(texels, texels)
    course, brick, x, y = brick_layout(u, v)
    mortar = joint_distance(x, y) < 0.5 * MORTAR
    colour = np.asarray(BRICK) * _tone(course, brick)[..., None]
    return _frozen(np.where(mortar[..., None], MORTAR_COLOUR, colour))
