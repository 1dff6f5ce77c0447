r"""PLY files: the header checked against the data, and triangle strips read.

VTK's PLY reader is used for the vertices and faces, but it crashes the
process on a truncated binary file, silently returns zeros for a truncated
ASCII one, and ignores a ``tristrips`` element altogether (the common
``igea.ply`` arrives as 134345 points and no faces). So this module reads
the header itself (numpy only):

- :func:`check` compares what the header announces with what the file
  holds, before VTK sees it;
- :func:`read_strips` reads the index list of a ``tristrips`` element
  (ASCII, binary little and big endian) and :func:`strip_triangles` turns
  it into triangles.

A triangle strip :math:`s_0 s_1 s_2 s_3 \dots` is the triangles
:math:`(s_k, s_{k+1}, s_{k+2})`; every second one is wound the other way
round, so it is taken as :math:`(s_{k+1}, s_k, s_{k+2})` to keep all of
them facing the same side. An index of -1 ends one strip and starts the
next (parity counts from the start of each strip); triangles that repeat
an index (strips repeat vertices to turn corners or join strips) are
dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SIZES = {
    **dict.fromkeys(("char", "uchar", "int8", "uint8"), 1),
    **dict.fromkeys(("short", "ushort", "int16", "uint16"), 2),
    **dict.fromkeys(("int", "uint", "int32", "uint32", "float", "float32"), 4),
    **dict.fromkeys(("double", "float64"), 8),
}
# list lengths and indices are read as signed integers of their size: an unsigned
# restart marker 0xffffffff then reads as -1 too
_SIGNED = {1: "i1", 2: "i2", 4: "i4", 8: "i8"}
STRIPS = "tristrips"


class PlyError(ValueError):
    """A malformed or truncated PLY file; the message is one line."""


@dataclass
class Element:
    """One ``element`` of the header: its name, record count and properties.

    ``props`` holds (type, list item type or None, name) per property.
    """

    name: str
    count: int
    props: list[tuple[str, str | None, str]] = field(default_factory=list)

    def list_index(self) -> int | None:
        """The position of the element's one list property (None: no list)."""
        lists = [i for i, (_, item, _) in enumerate(self.props) if item is not None]
        if len(lists) > 1:
            raise PlyError(f"PLY element {self.name!r} has several list properties (not supported)")
        return lists[0] if lists else None


@dataclass
class Header:
    format: str
    elements: list[Element]
    body: int  # byte offset of the first data byte

    @property
    def order(self) -> str:
        return "<" if self.format == "binary_little_endian" else ">"

    def element(self, name: str) -> Element | None:
        return next((e for e in self.elements if e.name == name), None)


def parse_header(data: bytes) -> Header:
    """The header of a PLY file's bytes; PlyError if it is not one we can read."""
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise PlyError("not a PLY file (no 'ply' ... 'end_header' header)")
    body = data.index(b"\n", end) + 1 if b"\n" in data[end:] else len(data)
    fmt, elements = None, []
    try:
        for line in data[:end].decode("ascii", "replace").splitlines()[1:]:
            words = line.split()
            if not words or words[0] in ("comment", "obj_info"):
                continue
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append(Element(words[1], int(words[2])))
            elif words[0] == "property":
                if words[1] == "list":
                    elements[-1].props.append((words[2], words[3], words[4]))
                else:
                    elements[-1].props.append((words[1], None, words[2]))
    except (IndexError, ValueError):
        raise PlyError("malformed PLY header") from None
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise PlyError(f"unknown PLY format {fmt!r}")
    for e in elements:
        if e.count < 0:
            raise PlyError("negative PLY element count")
        for kind, item, _ in e.props:
            for t in (kind, item):
                if t is not None and t not in SIZES:
                    raise PlyError(f"unknown PLY property type {t!r}")
    return Header(fmt, elements, body)


# ------------------------------------------------------------------ ASCII
def _ascii_lines(data: bytes, header: Header) -> list[bytes]:
    """The non-blank data lines: one record per line, as every writer does."""
    return [x for x in data[header.body :].split(b"\n") if x.strip()]


def _check_ascii(data: bytes, header: Header) -> None:
    lines = _ascii_lines(data, header)
    elements = header.elements
    need = sum(e.count for e in elements)
    if len(lines) < need:
        raise PlyError(
            f"truncated: the header announces {need} data lines, the file has {len(lines)}"
        )
    if need and elements and elements[-1].count and elements[-1].props:
        last = lines[need - 1].split()
        props = elements[-1].props
        want = len(props)
        if props[0][1] is not None and last:
            want = len(props) + int(float(last[0]))
        if len(last) < want:
            raise PlyError("truncated: the last data line is incomplete")


# ----------------------------------------------------------------- binary
def _list_layout(header: Header, e: Element) -> tuple[int, int, np.dtype, int, int]:
    """(bytes before the list, size of its length, length dtype, item size, bytes after)."""
    li = e.list_index()
    if li is None:
        raise PlyError(f"PLY element {e.name!r} has no list property")
    kind, item, _ = e.props[li]
    assert item is not None  # a list property has an item type
    pre = sum(SIZES[k] for k, _, _ in e.props[:li])
    post = sum(SIZES[k] for k, _, _ in e.props[li + 1 :])
    csize = SIZES[kind]
    return pre, csize, np.dtype(header.order + _SIGNED[csize]), SIZES[item], post


def _binary_offsets(data: bytes, header: Header) -> dict[str, int]:
    """The byte offset where each element starts; PlyError if the file is cut short."""
    offset, starts = header.body, {}
    for e in header.elements:
        starts[e.name] = offset
        if e.list_index() is None:
            offset += e.count * sum(SIZES[k] for k, _, _ in e.props)
        else:
            # one list per record (faces): assume every list has the first one's
            # length, then check that assumption over the whole element
            pre, csize, ctype, isize, post = _list_layout(header, e)
            if e.count and offset + pre + csize > len(data):
                raise PlyError(f"truncated in element {e.name!r}")
            n0 = int(np.frombuffer(data, ctype, 1, offset + pre)[0]) if e.count else 0
            stride = pre + csize + n0 * isize + post
            total = offset + e.count * stride
            uniform = n0 >= 0 and total <= len(data)
            if uniform and e.count:
                view = np.frombuffer(data, np.uint8, e.count * stride, offset)
                view = view.reshape(e.count, stride)
                counts = view[:, pre : pre + csize].copy().view(ctype).ravel()
                uniform = bool(np.all(counts == n0))
            if uniform:
                offset = total
            else:  # mixed list lengths: walk the records
                for _ in range(e.count):
                    if offset + pre + csize > len(data):
                        raise PlyError(f"truncated in element {e.name!r}")
                    k = int(np.frombuffer(data, ctype, 1, offset + pre)[0])
                    if k < 0:
                        raise PlyError(f"negative list length in element {e.name!r}")
                    offset += pre + csize + k * isize + post
        if offset > len(data):
            raise PlyError(
                f"truncated: element {e.name!r} needs {offset} bytes, the file has {len(data)}"
            )
    return starts


# ------------------------------------------------------------------ public
def check(path: str | Path) -> str | None:
    """Why a PLY file is malformed or truncated, or None if its data are complete."""
    data = Path(path).read_bytes()
    try:
        header = parse_header(data)
        if header.format == "ascii":
            _check_ascii(data, header)
        else:
            _binary_offsets(data, header)
    except PlyError as e:
        return str(e)
    return None


def has_strips(path: str | Path) -> bool:
    """The file is a PLY whose header declares a ``tristrips`` element with a list."""
    with Path(path).open("rb") as f:
        head = f.read(65536)
    try:
        header = parse_header(head)
        e = header.element(STRIPS)
        return e is not None and e.list_index() is not None
    except PlyError:
        return False


def read_strips(path: str | Path) -> np.ndarray:
    """The ``tristrips`` index list (int64), records joined by -1; PlyError if unreadable.

    Call :func:`check` first: this assumes the file is complete.
    """
    data = Path(path).read_bytes()
    header = parse_header(data)
    e = header.element(STRIPS)
    li = None if e is None else e.list_index()
    if e is None or li is None:
        raise PlyError(f"no {STRIPS!r} element with an index list")
    records: list[np.ndarray] = []
    item = e.props[li][1]
    assert item is not None  # a list property has an item type
    if header.format == "ascii":
        largest = 2 ** (8 * SIZES[item]) - 1 if item.startswith("u") else None
        first = 0
        for other in header.elements:
            if other is e:
                break
            first += other.count
        for line in _ascii_lines(data, header)[first : first + e.count]:
            words = line.split()
            try:
                n = int(float(words[li]))
                record = np.array(words[li + 1 : li + 1 + n], dtype=np.int64)
            except (IndexError, ValueError):
                raise PlyError(f"cannot read a line of the {STRIPS!r} element") from None
            if largest is not None:
                record[record == largest] = -1  # as the binary branch reads it
            records.append(record)
    else:
        offset = _binary_offsets(data, header)[e.name]
        pre, csize, ctype, isize, post = _list_layout(header, e)
        itype = np.dtype(header.order + _SIGNED[isize])
        for _ in range(e.count):
            n = int(np.frombuffer(data, ctype, 1, offset + pre)[0])
            start = offset + pre + csize
            records.append(np.frombuffer(data, itype, n, start).astype(np.int64))
            offset = start + n * isize + post
    if not records:
        return np.zeros(0, dtype=np.int64)
    restart = np.array([-1], dtype=np.int64)
    joined = [part for r in records for part in (r, restart)][:-1]
    return np.concatenate(joined)


def strip_triangles(strip) -> np.ndarray:
    """(m, 3) int64 triangles of a strip index list with -1 restarts (module docstring).

    Consistently wound: even triangles :math:`(s_k, s_{k+1}, s_{k+2})`, odd
    ones :math:`(s_{k+1}, s_k, s_{k+2})`, k counted from the strip's start;
    triangles that repeat an index are dropped.
    """
    s = np.asarray(strip, dtype=np.int64).ravel()
    if s.size < 3:
        return np.zeros((0, 3), dtype=np.int64)
    a, b, c = s[:-2], s[1:-1], s[2:]
    # where the strip containing each position began (just after the last -1)
    i = np.arange(s.size)
    begin = np.maximum.accumulate(np.where(s == -1, i, -1)) + 1
    k = i[:-2] - begin[:-2]  # the triangle's number within its strip
    odd = k % 2 == 1
    tri = np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=-1)
    inside = (a != -1) & (b != -1) & (c != -1)
    proper = (a != b) & (b != c) & (a != c)
    return tri[inside & proper]
