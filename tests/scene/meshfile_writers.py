"""Small mesh files with the features of models from the wild, written by the tests.

Each writer returns the path it wrote. The geometry is exact and known, so
tests can say what the reader must make of it: a UV sphere whose OBJ has
texture-coordinate (and normal) seams, a cube whose every corner is a UV
seam, a height-field grid as PLY faces or as triangle strips.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np


# ------------------------------------------------------------------ sphere
def uv_sphere(ns: int = 16, nb: int = 8):
    """A unit UV sphere: positions (n, 3), faces (lists of corners), and per corner its (i, j).

    Poles are single vertices; ring i (1 .. nb-1) has ns vertices at polar
    angle pi i / nb from +y. Faces: triangles at the poles, quads between
    rings, counter-clockwise seen from outside. A corner's (i, j) is its
    texture-grid cell, with j running 0 .. ns: j = ns is the u = 1 copy of
    the j = 0 meridian (the UV seam), and each pole triangle has its own
    pole texture coordinate, as exporters write them.
    """
    pos = [(0.0, 1.0, 0.0)]
    for i in range(1, nb):
        t = math.pi * i / nb
        for j in range(ns):
            p = 2.0 * math.pi * j / ns
            pos.append((math.sin(t) * math.sin(p), math.cos(t), math.sin(t) * math.cos(p)))
    pos.append((0.0, -1.0, 0.0))
    south = len(pos) - 1

    def vid(i, j):
        return 0 if i == 0 else south if i == nb else 1 + (i - 1) * ns + j % ns

    faces = []
    for j in range(ns):
        faces.append([(0, j), (1, j), (1, j + 1)])
        for i in range(1, nb - 1):
            faces.append([(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)])
        faces.append([(nb - 1, j), (nb, j), (nb - 1, j + 1)])
    corners = [[vid(i, j) for i, j in f] for f in faces]
    return np.array(pos), corners, faces, (nb, ns)


def write_sphere_obj(
    path: Path,
    uv: bool = True,
    normals: str | None = None,
    negative: bool = False,
    quads: bool = True,
    ns: int = 16,
    nb: int = 8,
) -> Path:
    """The UV sphere as OBJ.

    uv : write ``vt`` on a (nb+1) x (ns+1) grid and use it (seams at u = 0/1, poles)
    normals : None, "corner" (one ``vn`` per face corner: normal-index seams
        everywhere) or "vertex" (one ``vn`` per position, same index as ``v``)
    negative : write every index relative (-1 = the latest), each face right
        after its own copies of nothing: all v/vt/vn first, so index - count
    quads : keep the quads (else split each into two triangles)
    """
    pos, corners, cells, (nb_, ns_) = uv_sphere(ns, nb)
    lines = ["# a UV sphere", "o sphere", "mtllib none.mtl"]
    lines += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in pos]
    if uv:
        grid_uv = [(j / ns_, 1 - i / nb_) for i in range(nb_ + 1) for j in range(ns_ + 1)]
        lines += [f"vt {u:.17g} {v:.17g}" for u, v in grid_uv]
    vn_count = 0
    if normals == "vertex":
        lines += [f"vn {x:.17g} {y:.17g} {z:.17g}" for x, y, z in pos]
        vn_count = len(pos)
    elif normals == "corner":
        for face in corners:
            for v in face:
                lines.append("vn {:.17g} {:.17g} {:.17g}".format(*pos[v]))
        vn_count = sum(len(f) for f in corners)
    lines += ["g body", "usemtl skin", "s 1"]
    n_v, n_vt = len(pos), (nb_ + 1) * (ns_ + 1)
    corner_no = 0
    for face, cell in zip(corners, cells, strict=True):
        words = []
        for v, (i, j) in zip(face, cell, strict=True):
            t = i * (ns_ + 1) + j
            if normals == "vertex":
                n = v
            elif normals == "corner":
                n = corner_no
            else:
                n = None
            corner_no += 1
            if negative:
                v_, t_, n_ = v - n_v, t - n_vt, None if n is None else n - vn_count
            else:
                v_, t_, n_ = v + 1, t + 1, None if n is None else n + 1
            if uv and n is not None:
                words.append(f"{v_}/{t_}/{n_}")
            elif uv:
                words.append(f"{v_}/{t_}")
            elif n is not None:
                words.append(f"{v_}//{n_}")
            else:
                words.append(f"{v_}")
        if quads or len(words) == 3:
            lines.append("f " + " ".join(words))
        else:
            lines.append(f"f {words[0]} {words[1]} {words[2]}")
            lines.append(f"f {words[0]} {words[2]} {words[3]}")
    path.write_text("\n".join(lines) + "\n")
    return path


# -------------------------------------------------------------------- cube
CUBE_V = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]


def cube_quads() -> list[list[int]]:
    """The six faces of CUBE_V (0-based), counter-clockwise seen from outside."""
    index = {p: k for k, p in enumerate(CUBE_V)}
    quads = []
    for axis in range(3):
        b, c = (axis + 1) % 3, (axis + 2) % 3
        for s in (-1, 1):
            quad = []
            for ub, uc in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0, 0, 0]
                p[axis], p[b], p[c] = s, ub, uc
                quad.append(index[tuple(p)])
            quads.append(quad if s > 0 else quad[::-1])
    return quads


def write_cube_obj(path: Path, uv: bool = True, face_normals: bool = False) -> Path:
    """The cube as six OBJ quads; ``uv``: each face its own 4 ``vt`` (every corner a
    seam); ``face_normals``: 6 ``vn``, one per face (hard edges the file means)."""
    lines = [f"v {x} {y} {z}" for x, y, z in CUBE_V]
    quads = cube_quads()
    if uv:
        lines += [f"vt {u} {v}" for _ in quads for u, v in ((0, 0), (1, 0), (1, 1), (0, 1))]
    if face_normals:
        for q in quads:
            p = np.array([CUBE_V[k] for k in q], float)
            n = np.cross(p[1] - p[0], p[2] - p[0])
            lines.append("vn {:g} {:g} {:g}".format(*(n / np.linalg.norm(n))))
    for f, q in enumerate(quads):
        words = []
        for k, v in enumerate(q):
            t, n = 4 * f + k + 1, f + 1
            if uv and face_normals:
                words.append(f"{v + 1}/{t}/{n}")
            elif uv:
                words.append(f"{v + 1}/{t}")
            elif face_normals:
                words.append(f"{v + 1}//{n}")
            else:
                words.append(f"{v + 1}")
        lines.append("f " + " ".join(words))
    path.write_text("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------- grid and strips
def grid(rows: int = 4, cols: int = 6):
    """A height-field grid: positions (rows*cols, 3), vertex (r, c) = r*cols + c at
    (c, -r, z), and its triangles as a face list facing +z (from above).

    Between rows r and r+1, with a_c = (r, c) and b_c = (r+1, c), the faces
    are (a_c, b_c, a_{c+1}) and (a_{c+1}, b_c, b_{c+1}): what the strip
    a_0 b_0 a_1 b_1 ... means (every second triangle turned round).
    """
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    z = 0.2 * np.sin(1.3 * c) * np.cos(0.7 * r)
    pos = np.stack([c, -r, z], -1).reshape(-1, 3).astype(float)
    tris = []
    for row in range(rows - 1):
        a = [row * cols + k for k in range(cols)]
        b = [(row + 1) * cols + k for k in range(cols)]
        for k in range(cols - 1):
            tris += [(a[k], b[k], a[k + 1]), (a[k + 1], b[k], b[k + 1])]
    return pos, np.array(tris)


def grid_strips(rows: int, cols: int, join: str) -> list[list[int]]:
    """The grid as strip records: ``join`` = "restart" (one record, rows joined by -1),
    "records" (one record per row) or "degenerate" (one record, rows joined by
    repeating two vertices: four zero-area triangles that keep the parity)."""
    rows_ = []
    for row in range(rows - 1):
        s = []
        for k in range(cols):
            s += [row * cols + k, (row + 1) * cols + k]
        rows_.append(s)
    if join == "records":
        return rows_
    out = rows_[0]
    for s in rows_[1:]:
        out = out + ([-1] if join == "restart" else [out[-1], s[0]]) + s
    return [out]


_STRUCT = {"float": "f", "int": "i", "uint": "I", "uchar": "B", "ushort": "H", "double": "d"}


def write_ply(
    path: Path,
    fmt: str,
    positions,
    faces=None,
    strips=None,
    list_types=("int", "int"),
    normals=None,
) -> Path:
    """A PLY file: ``fmt`` ascii | binary_little_endian | binary_big_endian.

    ``faces``: index lists (a ``face`` element); ``strips``: strip records
    (a ``tristrips`` element, -1 restarts; for an unsigned index type -1 is
    written as its largest value); ``normals``: per-vertex nx ny nz.
    """
    pos = np.asarray(positions, float)
    head = ["ply", f"format {fmt} 1.0", "comment written by the tests"]
    head += [f"element vertex {len(pos)}"] + [f"property float {a}" for a in "xyz"]
    if normals is not None:
        head += ["property float nx", "property float ny", "property float nz"]
    if faces is not None:
        head += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    if strips is not None:
        head += [f"element tristrips {len(strips)}",
                 f"property list {list_types[0]} {list_types[1]} vertex_indices"]  # fmt: skip
    head.append("end_header")
    rows = [list(p) + (list(normals[k]) if normals is not None else []) for k, p in enumerate(pos)]
    unsigned = list_types[1].startswith("u")
    records = [] if strips is None else [
        [(2 ** (8 * struct.calcsize(_STRUCT[list_types[1]])) - 1) if unsigned and i == -1 else i
         for i in s] for s in strips
    ]  # fmt: skip
    if fmt == "ascii":
        body = [" ".join(f"{x:.9g}" for x in row) for row in rows]
        body += [" ".join(map(str, [len(f), *f])) for f in faces or []]
        body += [" ".join(map(str, [len(s), *s])) for s in records]
        path.write_text("\n".join(head + body) + "\n")
        return path
    e = "<" if fmt == "binary_little_endian" else ">"
    data = bytearray(("\n".join(head) + "\n").encode("ascii"))
    for row in rows:
        data += struct.pack(f"{e}{len(row)}f", *row)
    for f in faces or []:
        data += struct.pack(f"{e}B{len(f)}i", len(f), *f)
    ct, it = _STRUCT[list_types[0]], _STRUCT[list_types[1]]
    for s in records:
        data += struct.pack(f"{e}{ct}{len(s)}{it}", len(s), *s)
    path.write_bytes(bytes(data))
    return path


def canonical(triangles) -> np.ndarray:
    """Triangles as a sorted array, each rotated to start at its smallest index.

    Rotation keeps the winding: two lists are the same oriented triangles
    exactly when their canonical forms are equal.
    """
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    k = np.argmin(t, axis=1)
    rolled = np.stack([t[np.arange(len(t)), (k + i) % 3] for i in range(3)], axis=1)
    return rolled[np.lexsort(rolled.T[::-1])]


def sphere_strips(ns: int = 16, nb: int = 8):
    """The UV sphere as strip records: one record, a strip per band between rings
    (a_0 b_0 a_1 b_1 ... closing on a_0 b_0) joined by -1 restarts, and each pole
    triangle as a record of its own. Positions as :func:`uv_sphere`."""
    pos, corners, _, _ = uv_sphere(ns, nb)
    bands = []
    for i in range(1, nb - 1):
        a = [1 + (i - 1) * ns + j % ns for j in range(ns + 1)]
        b = [1 + i * ns + j % ns for j in range(ns + 1)]
        bands += [x for pair in zip(a, b, strict=True) for x in pair] + [-1]
    caps = [f for f in corners if len(f) == 3]
    return pos, [bands[:-1], *caps]
