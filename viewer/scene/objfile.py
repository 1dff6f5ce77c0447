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
    vt u [v [w]]     a texture coordinate (v defaults to 0; a w is ignored)
    f c1 c2 c3 ...   a face; each corner is v, v/vt, v//vn or v/vt/vn
    l ..., p ...     lines and points: counted for the "no faces" message

Everything else (``o``, ``g``, ``s``, ``usemtl``, ``mtllib``,
comments) is skipped; a line ending in a backslash continues on the next.

Indices are 1-based; a negative index counts back from the latest ``v``
(``vn``) read so far: -1 is the one just before the face. A polygon
:math:`(c_0, c_1, \dots, c_k)` is fanned from its first corner into
:math:`(c_0, c_i, c_{i+1})`, :math:`i = 1 \dots k-1`, which keeps its winding
(exact for convex polygons, the usual case).

Parsing works on the file's bytes, never line by line in Python: the text
is normalised (single spaces, one statement per line), each kind of
statement is gathered with one regular expression, and all its numbers are
converted by one ``numpy.fromstring`` call; per-line word and slash counts
come from the positions of the spaces and slashes. Only a file that mixes
corner forms, or a malformed one (to name the line), takes a slower path.
"""

from __future__ import annotations

import re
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
        How many ``l`` and ``p`` statements a file without faces has (for
        its error message; not counted when there are faces).
    corner_uv : (m, 3, 2) float64 or None
        The ``vt`` (u, v) of each triangle corner, when every corner of
        every face names one; None otherwise. Per corner, so a UV seam
        (one position, two ``vt``) needs no vertex of its own.
    """

    positions: np.ndarray
    triangles: np.ndarray
    corner_normals: np.ndarray | None
    n_lines: int
    n_points: int
    corner_uv: np.ndarray | None = None


def _clean(raw: bytes) -> bytes:
    """The text with one statement per line, words separated by single spaces.

    Line continuations are joined, comments dropped, tabs and CR turned to
    spaces, runs of blanks collapsed and lines trimmed; the result starts
    with a newline, so every statement follows one. Each pass runs only if
    the file needs it (a plain exporter's file needs none).
    """
    data = b"\n" + raw
    if b"\\\n" in data or b"\\\r\n" in data:
        data = data.replace(b"\\\r\n", b" ").replace(b"\\\n", b" ")
    if b"#" in data:
        data = re.sub(rb"#[^\n]*", b"", data)
    if any(c in data for c in (b"\t", b"\r", b"\f", b"\v", b"  ")):
        data = re.sub(rb"[ \t\r\f\v]+", b" ", data)
    if b" \n" in data or b"\n " in data or data.endswith(b" "):
        data = re.sub(rb" ?\n ?", b"\n", data).rstrip(b" ")
    return data


def _payloads(data: bytes, keyword: bytes) -> list[bytes]:
    """What follows ``keyword`` on each of its lines, in file order (b"" for a bare keyword)."""
    return re.findall(rb"\n" + keyword + rb"(?: ([^\n]*))?(?=\n|$)", data)


def _line_of(data: bytes, keyword: bytes, ordinal: int) -> int:
    """The 1-based line number of the ``ordinal``-th ``keyword`` statement (for messages)."""
    for k, m in enumerate(re.finditer(rb"\n" + keyword + rb"(?= |\n|$)", data)):
        if k == ordinal:
            return data.count(b"\n", 0, m.start() + 1)
    return 0


class _Lines:
    """Newline-joined statement payloads, counted per line without a Python loop."""

    def __init__(self, payloads: list[bytes]):
        self.n = len(payloads)
        self.joined = b"\n".join(payloads)
        self.bytes = np.frombuffer(self.joined, dtype=np.uint8)
        self.newlines = np.flatnonzero(self.bytes == 10)

    def per_line(self, positions: np.ndarray) -> np.ndarray:
        """(n,) how many of the byte ``positions`` fall on each line."""
        return np.bincount(np.searchsorted(self.newlines, positions), minlength=self.n)

    def words(self) -> np.ndarray:
        """(n,) words per line: single spaces separate them (see :func:`_clean`)."""
        length = np.diff(np.r_[-1, self.newlines, len(self.bytes)]) - 1
        return self.per_line(np.flatnonzero(self.bytes == 32)) + (length > 0)


def _floats(data: bytes, payloads: list[bytes], keyword: bytes, what: str) -> np.ndarray:
    """(len(payloads), 3) float64: the first three numbers of each line."""
    n = len(payloads)
    if not n:
        return np.zeros((0, 3))
    lines = _Lines(payloads)
    try:
        numbers = np.fromstring(lines.joined, dtype=np.float64, sep=" ")
    except ValueError:
        numbers = None
    if numbers is not None:
        per_line = lines.words()
        if numbers.size == per_line.sum() and per_line.min() >= 3:
            if numbers.size == 3 * n:  # the usual case: x y z on every line
                return numbers.reshape(n, 3)
            first = np.cumsum(per_line) - per_line  # some lines add a w, or r g b colours
            return numbers[first[:, None] + np.arange(3)]
    for k, payload in enumerate(payloads):  # find the culprit, to name its line
        words = payload.split()
        try:
            if len(words) >= 3:
                [float(x) for x in words[:3]]
                continue
        except ValueError:
            pass
        line = _line_of(data, keyword, k)
        raise ObjError(f"line {line}: {what} needs three numbers, got {_quote(keyword, payload)}")
    raise ObjError(f"cannot read the {what} lines")  # not reached: some line failed above


def _quote(keyword: bytes, payload: bytes) -> str:
    line = (keyword + b" " + payload).decode("latin-1").strip()
    return repr(line if len(line) <= 60 else line[:57] + "...")


def _corners(
    data: bytes, payloads: list[bytes]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The corners of the faces: (counts (f,), v (c,), vn (c,), vt (c,)), raw file indices.

    ``vn`` (``vt``) is 0 where a corner names no normal (texture
    coordinate): 0 is no valid OBJ index.
    """
    lines = _Lines(payloads)
    counts = lines.words()
    short = np.flatnonzero(counts < 3)
    if short.size:
        k = int(short[0])
        line = _line_of(data, b"f", k)
        raise ObjError(
            f"line {line}: a face needs at least 3 corners, got {_quote(b'f', payloads[k])}"
        )
    # one corner form for the whole file (what exporters write): parse all at once
    first = payloads[0].split(b" ", 1)[0]
    k = first.count(b"/")
    double = k == 2 and b"//" in first
    if k <= 2:
        at = np.flatnonzero(lines.bytes == 47)  # "/"
        slashes = lines.per_line(at)
        doubles = lines.per_line(at[:-1][np.diff(at) == 1])  # "//"
        if np.array_equal(slashes, k * counts) and np.array_equal(
            doubles, counts if double else np.zeros_like(counts)
        ):
            text = lines.joined.replace(b"//", b"/0/") if double else lines.joined
            try:
                parts = np.fromstring(text.replace(b"/", b" "), dtype=np.int64, sep=" ")
            except ValueError:
                parts = None
            if parts is not None and parts.size == (k + 1) * counts.sum():
                parts = parts.reshape(-1, k + 1)
                vn = parts[:, 2] if k == 2 else np.zeros(len(parts), dtype=np.int64)
                vt = parts[:, 1] if k >= 1 else np.zeros(len(parts), dtype=np.int64)
                return counts, parts[:, 0], vn, vt
    # mixed forms, or something unreadable: corner by corner, to name the line
    v_ids: list[int] = []
    vn_ids: list[int] = []
    vt_ids: list[int] = []
    for f, payload in enumerate(payloads):
        for word in payload.split():
            fields = word.split(b"/")
            try:
                if len(fields) > 3:
                    raise ValueError
                v_ids.append(int(fields[0]))
                vn_ids.append(int(fields[2]) if len(fields) == 3 and fields[2] else 0)
                vt_ids.append(int(fields[1]) if len(fields) >= 2 and fields[1] else 0)
            except ValueError:
                raise ObjError(
                    f"line {_line_of(data, b'f', f)}: cannot read the face corner "
                    f"{word.decode('latin-1')!r} (v, v/vt, v//vn or v/vt/vn, whole numbers)"
                ) from None
    v, vn, vt = (np.array(a, dtype=np.int64) for a in (v_ids, vn_ids, vt_ids))
    return counts, v, vn, vt


_PLURAL = {"vertex": "vertices", "normal": "normals", "texture coordinate": "texture coordinates"}


def _defined_before(data: bytes, keyword: bytes, n_faces: int) -> np.ndarray:
    """(n_faces,) how many ``keyword`` statements precede each face: what -1 counts back from.

    Only files with negative indices need it, so it may cost a pass over the statements.
    """
    kinds = np.array(re.findall(rb"\n(" + keyword + rb"|f) ", data))
    if not kinds.size:
        return np.zeros(n_faces, dtype=np.int64)
    return np.cumsum(kinds == keyword)[kinds == b"f"]


def _resolve(
    raw: np.ndarray, data: bytes, keyword: bytes, counts: np.ndarray, total: int, what: str
) -> np.ndarray:
    """0-based indices from 1-based or negative (relative) ones; ObjError when impossible."""
    face = None
    if np.any(raw < 0):
        face = np.repeat(np.arange(len(counts)), counts)
        defined = _defined_before(data, keyword, len(counts))[face]
    else:
        defined = np.full(raw.shape, total, dtype=np.int64)
    index = np.where(raw > 0, raw - 1, defined + raw)
    bad = np.flatnonzero((raw == 0) | (index < 0) | (index >= total))
    if bad.size:
        j = bad[0]
        if face is None:
            face = np.repeat(np.arange(len(counts)), counts)
        where = f"line {_line_of(data, b'f', int(face[j]))}: "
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
    data = _clean(Path(path).read_bytes())
    positions = _floats(data, _payloads(data, b"v"), b"v", "a vertex")
    vn_lines = _payloads(data, b"vn")
    normals = _floats(data, vn_lines, b"vn", "a normal")
    faces = _payloads(data, b"f")
    if not faces or not len(positions):
        empty = np.zeros((0, 3), dtype=np.int64)
        return ObjData(positions, empty, None, data.count(b"\nl "), data.count(b"\np "))

    counts, v_raw, vn_raw, vt_raw = _corners(data, faces)
    v_index = _resolve(v_raw, data, b"v", counts, len(positions), "vertex")
    triangles = fan(counts, v_index)
    corner_normals = None
    if len(normals) and np.all(vn_raw != 0):
        vn_index = _resolve(vn_raw, data, b"vn", counts, len(normals), "normal")
        corner_normals = normals[fan(counts, vn_index)]
    return ObjData(positions, triangles, corner_normals, 0, 0, _corner_uv(data, counts, vt_raw))


def _corner_uv(data: bytes, counts: np.ndarray, vt_raw: np.ndarray) -> np.ndarray | None:
    """(m, 3, 2) the ``vt`` of every triangle corner, or None.

    None unless every corner names a ``vt`` and every ``vt`` line reads as
    one to three numbers: texture coordinates are extra, so a file whose
    ``vt`` are missing or malformed still loads exactly as it did before
    this reader knew them, only without coordinates.
    """
    payloads = _payloads(data, b"vt")
    if not payloads or not np.all(vt_raw != 0):
        return None
    lines = _Lines(payloads)
    per_line = lines.words()
    try:
        numbers = np.fromstring(lines.joined, dtype=np.float64, sep=" ")
    except ValueError:
        return None
    if numbers.size != per_line.sum() or per_line.min() < 1 or not np.isfinite(numbers).all():
        return None
    first = np.cumsum(per_line) - per_line
    u = numbers[first]
    v = np.where(per_line >= 2, numbers[np.minimum(first + 1, numbers.size - 1)], 0.0)
    try:
        index = _resolve(vt_raw, data, b"vt", counts, len(u), "texture coordinate")
    except ObjError:
        return None
    return np.stack([u, v], axis=-1)[fan(counts, index)]
