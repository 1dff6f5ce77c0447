"""A tiny bitmap font: the digits, a comma and the letters u and v, 5 x 7 cells.

The uv-grid texture numbers its cells with it, so that what a student sees
on a surface is drawn by code they can read (no font file, no Pillow).
Each glyph is 7 rows of 5 cells, ``#`` on and ``.`` off; :func:`text_mask`
lays glyphs out left to right, one empty column between them, and scales
every cell to ``scale`` x ``scale`` texels (``np.kron``: blocky on purpose,
crisp at any magnification under nearest filtering).
"""

from __future__ import annotations

import numpy as np

GLYPH_ROWS, GLYPH_COLS = 7, 5

_GLYPHS = {
    "0": (".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."),
    "1": ("..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."),
    "2": (".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"),
    "3": ("#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."),
    "4": ("...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."),
    "5": ("#####", "#....", "####.", "....#", "....#", "#...#", ".###."),
    "6": ("..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."),
    "7": ("#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."),
    "8": (".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."),
    "9": (".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."),
    ",": (".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."),
    "u": (".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"),
    "v": (".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."),
    " ": (".....", ".....", ".....", ".....", ".....", ".....", "....."),
}


def glyph(ch: str) -> np.ndarray:
    """(7, 5) bool bitmap of one character (KeyError for one the font lacks)."""
    return np.array([[c == "#" for c in row] for row in _GLYPHS[ch]], dtype=bool)


def text_mask(text: str, scale: int = 1) -> np.ndarray:
    """(7 scale, (6 n - 1) scale) bool: ``text`` in the font, row 0 at the top."""
    columns = []
    for k, ch in enumerate(text):
        if k:
            columns.append(np.zeros((GLYPH_ROWS, 1), dtype=bool))
        columns.append(glyph(ch))
    mask = np.hstack(columns) if columns else np.zeros((GLYPH_ROWS, 0), dtype=bool)
    return np.kron(mask, np.ones((scale, scale), dtype=bool))
