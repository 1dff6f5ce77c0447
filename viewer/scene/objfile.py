r"""Wavefront OBJ files, read by the file's own vertex indices (numpy only).

Why not VTK's reader: ``vtkOBJReader`` makes a new point for every distinct
(``v``, ``vt``, ``vn``) triple the faces use, so a model with texture
coordinates arrives cut open along every UV seam (``spot.obj``: 2930
positions become 17568 points, three per triangle). Normals computed on
that are face normals, and Gouraud and Phong look flat. The surface's
topology is in the position indices of the ``f`` statements: this reader
keeps them, and carries the file's normals per triangle *corner*.

Statements read::

    v x y z [w]      a position (a w, or r g b vertex colours, are ignored)
    vn x y z         a normal
    f c1 c2 c3 ...   a face; each corner is v, v/vt, v//vn or v/vt/vn
    l ..., p ...     lines and points: counted for the "no faces" message

Everything else (``vt``, ``o``, ``g``, ``s``, ``usemtl``, ``mtllib``,
comments) is skipped; a line ending in a backslash continues on the next.

Indices are 1-based; a negative index counts back from the latest ``v``
(``vn``) read so far: -1 is the one just before the face. A polygon
:math:`(c_0, c_1, \dots, c_k)` is fanned from its first corner into
:math:`(c_0, c_i, c_{i+1})`, :math:`i = 1 \dots k-1`, which keeps its winding
(exact for convex polygons, the usual case).

Parsing is vectorised per statement kind (one ``numpy`` conversion for all
the numbers of all the faces when the file uses one corner form
throughout, as exporters do), so a million-face file reads in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: What an OBJ file may hold, for error messages.
GRAMMAR = "OBJ statements v x y z, vn x y z, f with 3 or more corners v, v/vt, v//vn or v/vt/vn"


class ObjError(ValueError):
    """A malformed OBJ file; the message is one line, naming the file line where it can.

    ``allowed`` says what would have been valid there.
    """

    def __init__(self, problem: str, allowed: str = GRAMMAR):
        super().__init__(problem)
        self.allowed = allowed


@dataclass(frozen=True)
class ObjData:
    """What an OBJ file says, before any checking of the numbers.

    Attributes
    ----------
    positions : (n, 3) float64
        Every ``v`` of the file, in order (may hold NaN or inf: the caller checks).
    triangles : (m, 3) int64
        0-based indices into ``positions``, polygons fanned.
    corner_normals : (m, 3, 3) float64 or None
        The ``vn`` of each triangle corner, when every corner of every face
        names one; None otherwise.
    n_lines, n_points : int
        How many ``l`` and ``p`` statements the file has.
    """

    positions: np.ndarray
    triangles: np.ndarray
    corner_normals: np.ndarray | None
    n_lines: int
    n_points: int


def _statements(text: str) -> list[str]:
    """The file's lines, continuations joined, tabs as spaces, leading blanks removed."""
    text = text.replace("\\\r\n", " ").replace("\\\n", " ").replace("\t", " ")
    return [line.lstrip() for line in text.splitlines()]


def _floats(lines: list[str], at: list[int], what: str) -> np.ndarray:
    """(len(at), 3) float64: the three numbers after the keyword of each line."""
    rows = [lines[i].split()[1:4] for i in at]
    try:
        return np.array(rows, dtype=np.float64).reshape(len(at), 3)
    except ValueError:
        pass
    for i, row in zip(at, rows, strict=True):  # find the culprit, to name it
        try:
            if len(row) == 3:
                [float(x) for x in row]
                continue
        except ValueError:
            pass
        raise ObjError(f"line {i + 1}: {what} needs three numbers, got {_quote(lines[i])}")
    raise ObjError(f"cannot read the {what} lines")  # not reached: some row failed above


def _quote(line: str) -> str:
    line = " ".join(line.split())
    return repr(line if len(line) <= 60 else line[:57] + "...")


def _corners(lines: list[str], at: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners of the faces at ``at``: (counts (f,), v (c,), vn (c,)), raw file indices.

    ``vn`` is 0 where a corner names no normal (0 is no valid OBJ index).
    """
    words = [lines[i].split()[1:] for i in at]
    counts = np.fromiter((len(w) for w in words), dtype=np.int64, count=len(words))
    short = np.flatnonzero(counts < 3)
    if short.size:
        i = at[short[0]]
        raise ObjError(f"line {i + 1}: a face needs at least 3 corners, got {_quote(lines[i])}")
    # one corner form for the whole file (what exporters write): parse all at once
    slashes = np.fromiter((lines[i].count("/") for i in at), dtype=np.int64, count=len(at))
    doubles = np.fromiter((lines[i].count("//") for i in at), dtype=np.int64, count=len(at))
    k = words[0][0].count("/") if words else 0
    double = k == 2 and "//" in words[0][0]
    uniform = (
        k <= 2
        and np.array_equal(slashes, k * counts)
        and np.array_equal(doubles, counts if double else np.zeros_like(counts))
    )
    if uniform:
        text = " ".join(" ".join(w) for w in words)
        if double:
            text = text.replace("//", "/0/")
        try:
            parts = np.array(text.replace("/", " ").split(), dtype=np.int64)
        except ValueError:
            parts = None
        if parts is not None and parts.size == (k + 1) * counts.sum():
            parts = parts.reshape(-1, k + 1)
            vn = parts[:, 2] if k == 2 else np.zeros(len(parts), dtype=np.int64)
            return counts, parts[:, 0], vn
    # mixed forms, or something unreadable: corner by corner, to name the line
    v, vn = [], []
    for i, corner_words in zip(at, words, strict=True):
        for word in corner_words:
            fields = word.split("/")
            try:
                if len(fields) > 3:
                    raise ValueError
                v.append(int(fields[0]))
                vn.append(int(fields[2]) if len(fields) == 3 and fields[2] else 0)
            except ValueError:
                raise ObjError(
                    f"line {i + 1}: cannot read the face corner {word!r} (v, v/vt, v//vn "
                    "or v/vt/vn, whole numbers)"
                ) from None
    return counts, np.array(v, dtype=np.int64), np.array(vn, dtype=np.int64)


_PLURAL = {"vertex": "vertices", "normal": "normals"}


def _resolve(
    raw: np.ndarray, defined: np.ndarray, total: int, what: str, line: np.ndarray
) -> np.ndarray:
    """0-based indices from 1-based or negative (relative) ones; ObjError when impossible.

    ``defined`` is, per corner, how many ``v`` (``vn``) lines came before its face.
    """
    index = np.where(raw > 0, raw - 1, defined + raw)
    bad = np.flatnonzero((raw == 0) | (index < 0) | (index >= total))
    if bad.size:
        j = bad[0]
        where = f"line {line[j] + 1}: "
        allowed = f"{what} indices 1 .. {total}, or -1 .. -{defined[j]} counting back"
        if raw[j] == 0:
            raise ObjError(f"{where}{what} index 0 (OBJ indices start at 1)", allowed)
        if raw[j] < 0:
            raise ObjError(
                f"{where}{what} index {raw[j]} counts back past the first {what} "
                f"({defined[j]} defined before this face)",
                allowed,
            )
        raise ObjError(
            f"{where}a face uses {what} index {index[j]} ({raw[j]} in the file), but the file "
            f"has {total} {_PLURAL[what]}",
            allowed,
        )
    return index


def fan(counts: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(m, 3) triangles of polygons with ``counts`` corners each, listed one after another.

    Polygon :math:`(c_0, \\dots, c_k)` gives :math:`(c_0, c_i, c_{i+1})` for
    :math:`i = 1 \\dots k-1`; ``corners`` may be indices or row numbers.
    """
    counts = np.asarray(counts, dtype=np.int64)
    start = np.cumsum(counts) - counts
    n_tri = np.maximum(counts - 2, 0)
    poly = np.repeat(np.arange(len(counts)), n_tri)
    i = np.arange(n_tri.sum()) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri) + 1
    first = start[poly]
    return np.stack([corners[first], corners[first + i], corners[first + i + 1]], axis=-1)


def read_obj(path: str | Path) -> ObjData:
    """Read an OBJ file (module docstring); raises ObjError (one line) or OSError."""
    lines = _statements(Path(path).read_bytes().decode("latin-1"))
    v_at = [i for i, s in enumerate(lines) if s.startswith("v ")]
    vn_at = [i for i, s in enumerate(lines) if s.startswith("vn ")]
    f_at = [i for i, s in enumerate(lines) if s.startswith("f ")]
    n_lines = sum(1 for s in lines if s.startswith("l "))
    n_points = sum(1 for s in lines if s.startswith("p "))

    positions = _floats(lines, v_at, "a vertex") if v_at else np.zeros((0, 3))
    normals = _floats(lines, vn_at, "a normal") if vn_at else np.zeros((0, 3))
    if not f_at or not v_at:
        empty = np.zeros((0, 3), dtype=np.int64)
        return ObjData(positions, empty, None, n_lines, n_points)

    counts, v_raw, vn_raw = _corners(lines, f_at)
    face_line = np.asarray(f_at, dtype=np.int64)
    corner_line = np.repeat(face_line, counts)
    # how many v (vn) lines precede each face: what a negative index counts back from
    v_before = np.repeat(np.searchsorted(np.asarray(v_at), face_line), counts)
    v_index = _resolve(v_raw, v_before, len(v_at), "vertex", corner_line)
    triangles = fan(counts, v_index)

    corner_normals = None
    if vn_at and np.all(vn_raw != 0):
        vn_before = np.repeat(np.searchsorted(np.asarray(vn_at), face_line), counts)
        vn_index = _resolve(vn_raw, vn_before, len(vn_at), "normal", corner_line)
        corner_normals = normals[fan(counts, vn_index)]
    return ObjData(positions, triangles, corner_normals, n_lines, n_points)
