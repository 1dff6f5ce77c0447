"""The code behind a pixel: which lines of the textbook renderer made it, with their values.

:mod:`viewer.render.textbook` is the lecture in code. For one pixel (column
x, row y, row 0 at the top, as the pixel inspector addresses it) this
module runs that code again for that pixel alone and watches it run
(``sys.settrace``, restricted to the textbook's own frames):

1. the vertex stage for the whole mesh (numpy, vectorised: quick), then
   primitive assembly for the one mesh triangle that covers the pixel
   (the caller usually knows it from the fast renderer's G-buffer; without
   it the textbook's z-buffer is run to find it, which is slow on a big
   mesh);
2. :func:`~viewer.render.textbook.fragments` for the clipped piece that
   covers the pixel: the bounding box, the three edge functions and the
   top-left rule, traced; the arrays over the box are shown at the pixel;
3. the shading model's function on a G-buffer in which this triangle owns
   this one pixel, traced with everything it calls (the scanline, the
   illumination model). The scanline then starts at the pixel's own row,
   so its incremental updates take no step before the pixel: the value is
   the one the full picture computes, up to rounding.

Each executed line is recorded with the values, *after* it ran, of the
names written on it (:class:`Hit`); arrays the size of the image or of the
bounding box are read at the pixel. :func:`listings` gives the functions to
show for a shading and an illumination model with their source text.
"""

from __future__ import annotations

import ast
import inspect
import sys
from dataclasses import dataclass, field, replace
from functools import cache, partial
from types import SimpleNamespace
from typing import TypeGuard

import numpy as np

from ..render import textbook as tb
from ..render.geometry import geometry, normals
from ..render.hybrid import THRESHOLD, departure_bound
from ..scene.scene import Scene
from ..scene.schema import Illumination, Shading

MAX_NAMES = 5  # values shown per line: the names written on it, the first few
_MISSING = object()


# -------------------------------------------------------------- the listings
@dataclass(frozen=True)
class Listing:
    """One textbook function as the Code dock shows it."""

    name: str  # the function's name in viewer.render.textbook
    title: str  # what it is, in the lecture's words
    first_line: int  # line number of its first line (the def or a decorator) in textbook.py
    lines: tuple[str, ...]  # its source, one string per line, without line ends

    @property
    def text(self) -> str:
        return "\n".join(self.lines)


SHADING_TITLES = {
    Shading.FLAT: "flat shading: once per polygon",
    Shading.GOURAUD: "Gouraud shading: shades interpolated",
    Shading.PHONG: "Phong shading: normals interpolated",
}
#: Issue 20's models, shown through the textbook functions they choose or approximate
#: (their own code: ``viewer/render/hybrid.py`` and ``viewer/render/fastphong.py``)
VIA_TEXTBOOK: dict[Shading, tuple[tuple[str, str], ...]] = {
    Shading.HYBRID: (
        ("phong", "hybrid: Phong per pixel where its bound is half a level or more"),
        ("gouraud", "hybrid: Gouraud's interpolation where the bound is under half a level"),
    ),
    Shading.FAST_PHONG: (
        ("phong", "exact Phong, which fast Phong expands to second order (fastphong.py)"),
    ),
}
SCANLINE = (
    ("scanline", "scan conversion: P and Q on the edges"),
    ("edge_walk", "along an edge, incrementally"),
    ("span", "along the span from P to Q"),
)
SPECULAR_TITLES = {
    Illumination.PHONG: "the specular term: Phong, R·V",
    Illumination.BLINN_PHONG: "the specular term: Blinn-Phong, N·H",
}


@cache
def listing(name: str, title: str) -> Listing:
    """The source of textbook function ``name`` (inspect.getsourcelines)."""
    lines, first = inspect.getsourcelines(getattr(tb, name))
    return Listing(name, title, first, tuple(line.rstrip("\n") for line in lines))


def listings(shading, illumination) -> list[Listing]:
    """The textbook functions behind a picture: the shading model's, the rasterizer, the light.

    In order: the shading model's function (:func:`~viewer.render.textbook.flat`,
    ``gouraud`` or ``phong``), for Gouraud and Phong the scanline algorithm
    that carries their values (``scanline``, ``edge_walk``, ``span``), the
    rasterizer (``fragments``), and the illumination model (``illuminate``
    and ``specular``, titled after ``illumination``).
    """
    model = Shading.parse("shading", shading)
    illum = Illumination.parse("illumination", illumination)
    if model in VIA_TEXTBOOK:
        names = list(VIA_TEXTBOOK[model])
    else:
        names = [(model.value, SHADING_TITLES[model])]
    if model is not Shading.FLAT:
        names += list(SCANLINE)
    names += [
        ("fragments", "the rasterizer: box, edge functions, top-left rule"),
        ("illuminate", "the illumination model, term by term"),
        ("specular", SPECULAR_TITLES[illum]),
    ]
    return [listing(n, t) for n, t in names]


# ------------------------------------------------------------------ the trace
@dataclass(frozen=True)
class Hit:
    """One execution of one line: the values of its names after it ran.

    ``values`` maps a name as shown (``"NL"``, or ``"e[pixel]"`` for an
    array read at the pixel) to the value (a float, an int, a small array,
    or a short string for anything else).
    """

    line: int  # line number in textbook.py
    call: int  # which call of the function (0, 1, ...): Gouraud lights three corners
    values: dict


@dataclass
class PixelTrace:
    """What the textbook did for one pixel (see the module docstring)."""

    x: int
    y: int
    shading: Shading
    illumination: Illumination
    covered: bool  # False: background, nothing ran
    # the textbook function that ran: flat, gouraud or phong (hybrid: the one its bound
    # chose for the triangle; fast Phong: the exact Phong it approximates)
    method: Shading | None = None
    source: int | None = None  # the mesh triangle
    piece: int = 0  # which piece of it the clipper made covers the pixel
    pieces: int = 0  # how many pieces it was cut into (1: not clipped)
    front: bool | None = None  # it faces the viewer (else: N flipped, two-sided lighting)
    color: np.ndarray | None = None  # (3,) uint8: the textbook's colour of the pixel
    lights: list = field(default_factory=list)  # per evaluation: [(light index, N.L), ...]
    hits: list[Hit] = field(default_factory=list)
    calls: dict = field(default_factory=dict)  # function name -> how many times it ran

    def lines(self, name: str | None = None) -> set[int]:
        """The textbook line numbers that ran (in function ``name``'s calls, or any)."""
        return {h.line for h in self.hits_of(name)}

    def hits_of(self, name: str | None) -> list[Hit]:
        if name is None:
            return list(self.hits)
        first, last = _span_of(name)
        return [h for h in self.hits if first <= h.line <= last]


@cache
def _span_of(name: str) -> tuple[int, int]:
    lines, first = inspect.getsourcelines(getattr(tb, name))
    return first, first + len(lines) - 1


@cache
def _names_by_line() -> dict[int, tuple[str, ...]]:
    """Per line of textbook.py that starts a statement: the names whose values to show.

    The names it writes (``x = ...``, ``image[r, c] = ...``, a loop's target)
    if any; else, for a test, a ``return`` or a call, the names it reads. A
    compound statement (``if``, ``for``, ``while``) counts only its header.
    """
    tree = ast.parse(inspect.getsource(tb))
    out: dict[int, tuple[str, ...]] = {}
    for node in ast.walk(tree):
        if not isinstance(node, ast.stmt) or isinstance(node, ast.FunctionDef | ast.ClassDef):
            continue
        if isinstance(node, ast.Return):
            out[node.lineno] = ()  # its value is shown as "return"
            continue
        if isinstance(node, ast.If | ast.While):
            parts: list[ast.AST] = [node.test]
        elif isinstance(node, ast.For):
            parts = [node.target, node.iter]
        else:
            parts = [node]
        written = [n.id for p in parts for n in ast.walk(p) if _written(n)]
        targets = [t for t in getattr(node, "targets", [getattr(node, "target", None)]) if t]
        for t in targets:  # image[r, c] = ...: image is what changes
            while isinstance(t, ast.Subscript | ast.Attribute):
                t = t.value
            if isinstance(t, ast.Name):
                written.append(t.id)
        read = [n.id for p in parts for n in ast.walk(p) if isinstance(n, ast.Name)]
        out[node.lineno] = tuple(dict.fromkeys(written or read))
    return out


def _written(node: ast.AST) -> TypeGuard[ast.Name]:
    return isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)


def _at_pixel(name: str, value, frame_locals: dict, pixel: tuple[int, int], shape):
    """(shown name, value): an array of the image's or the box's shape is read at the pixel."""
    r, c = pixel
    if isinstance(value, tuple) and len(value) <= 3:
        parts = [_at_pixel(name, v, frame_locals, pixel, shape) for v in value]
        if any(p[0] != name for p in parts):
            return f"{name}[pixel]", tuple(p[1] for p in parts)
        return name, value
    if not isinstance(value, np.ndarray) or value.ndim < 2:
        return name, value
    if value.shape[:2] == tuple(shape):
        return f"{name}[y, x]", value[r, c]
    rows, cols = frame_locals.get("rows"), frame_locals.get("cols")
    if isinstance(rows, np.ndarray) and isinstance(cols, np.ndarray) and rows.ndim == 2:
        i, j = r - int(rows.flat[0]), c - int(cols.flat[0])
        h, w = rows.shape[0], cols.shape[-1]
        if value.shape == (h, w) and 0 <= i < h and 0 <= j < w:
            return f"{name}[pixel]", value[i, j]
        if value.shape == (h, 1) and 0 <= i < h:
            return f"{name}[pixel]", value[i, 0]
        if value.shape == (1, w) and 0 <= j < w:
            return f"{name}[pixel]", value[0, j]
    return name, value


def _keep(value):
    """A value as the trace keeps it: numbers and small arrays as such, anything else as text."""
    if isinstance(value, bool | int | float | np.bool_ | np.integer | np.floating):
        return value.item() if isinstance(value, np.generic) else value
    if isinstance(value, np.ndarray):
        return value.copy() if value.size <= 9 else f"array {value.shape}"
    if isinstance(value, tuple) and len(value) <= 3:
        return tuple(_keep(v) for v in value)
    if isinstance(value, range):
        return f"range({value.start}, {value.stop})"
    if isinstance(value, tb.Triangle):
        return f"Triangle(source={value.source}, front={value.front})"
    if isinstance(value, partial):
        return f"{value.func.__name__}(…)"
    if hasattr(value, "name") and hasattr(value, "value"):  # an enum member
        return value.name
    if isinstance(value, list):
        small = len(value) <= 4 and all(isinstance(v, int | float) for v in value)
        return tuple(value) if small else f"[{len(value)} items]"
    return type(value).__name__


class _Recorder:
    """The trace function: line events in textbook.py, values taken at the next event."""

    def __init__(self, pixel, shape):
        self.pixel, self.shape = pixel, shape
        self.file = tb.__file__
        self.names = _names_by_line()
        self.pending: dict = {}  # frame -> (line, call) that ran last and waits for its values
        self.call_of: dict = {}  # frame -> its call number
        self.calls: dict[str, int] = {}
        self.hits: list[Hit] = []

    def __call__(self, frame, event, _arg):
        code = frame.f_code
        if code.co_filename != self.file or code.co_name.startswith("<"):
            return None  # numpy and the rest, and a lambda or comprehension: not traced
        if frame not in self.call_of:  # a new call (a generator resumed is the same one)
            name = frame.f_code.co_name
            self.call_of[frame] = self.calls.get(name, 0)
            self.calls[name] = self.call_of[frame] + 1
        return self.local

    def local(self, frame, event, arg):
        if frame in self.pending:
            line, call = self.pending.pop(frame)
            self.hits.append(Hit(line, call, self._values(line, frame.f_locals)))
            if event == "return" and arg is not None and not _is_gen(frame):
                self.hits[-1].values["return"] = _keep(arg)
        if event == "line":
            self.pending[frame] = (frame.f_lineno, self.call_of[frame])
        return self.local

    def _values(self, line: int, local: dict) -> dict:
        out = {}
        for name in self.names.get(line, ()):
            value = local.get(name, _MISSING)
            if value is _MISSING or inspect.ismodule(value):
                continue
            if callable(value) and not isinstance(value, partial):
                continue  # a function called on the line: its name says enough
            shown, value = _at_pixel(name, value, local, self.pixel, self.shape)
            out[shown] = _keep(value)
            if len(out) == MAX_NAMES:
                break
        return out


def _is_gen(frame) -> bool:
    return bool(frame.f_code.co_flags & inspect.CO_GENERATOR)


def _setup(scene):
    """The vertex stage of the whole scene (the textbook's ``draw``, before assembly)."""
    c = scene.config
    mesh = normals(geometry(c.mesh, scene.base_dir), c.mesh)
    width, height = c.render.size
    mv, normal_matrix = tb.model_view(c.transform, c.camera, c.render.normal_matrix)
    proj = tb.projection(c.camera, width / height)
    P, N, clip = tb.vertex_stage(mesh, mv, normal_matrix, proj, c.render.renormalize)
    return mesh, P, N, clip


def _one_triangle(mesh, t: int) -> SimpleNamespace:
    """``mesh`` with only triangle t (same vertices): assembly of that triangle alone."""
    return SimpleNamespace(triangles=mesh.triangles[t : t + 1])


def _covering(mesh, P, N, clip, config, x, y, source):
    """The clipped piece covering pixel (x, y): (pieces of its triangle, the piece's index)."""
    shape = (config.render.size[1], config.render.size[0])
    if source is None:  # the textbook's z-buffer decides: every triangle, slow on a big mesh
        triangles = tb.assemble(mesh, P, N, clip, config)
        ids, _ = tb.rasterize(triangles, shape)
        k = int(ids[y, x])
        if k < 0:
            return [], -1
        source = triangles[k].source
    pieces = tb.assemble(_one_triangle(mesh, source), P, N, clip, config)
    for i, piece in enumerate(pieces):
        piece.source = source
        rows, cols, _ = tb.fragments(piece, shape)
        if np.any((rows == y) & (cols == x)):
            return pieces, i
    return pieces, -1


def _owner(scene, x: int, y: int, source: int | None):
    """A scene of several objects as the one object that owns the pixel's triangle.

    Returns (a scene of that object alone, its own number of the triangle,
    the number of the object's first triangle in the scene), or None for the
    background. The textbook draws one object the same way whatever else is
    in the scene (each object has its own vertex stage), so tracing the
    pixel's object alone runs exactly the lines the whole scene runs for it.
    A scene without objects is returned as it is.
    """
    c = scene.config
    if not c.objects:
        return scene, source, 0
    if source is None:  # the textbook's z-buffer over every object decides
        source = int(tb.draw(scene).source[y, x])
        if source < 0:
            return None
    first = 0
    for obj in c.objects:
        if not obj.visible:
            continue
        n = geometry(obj.mesh, scene.base_dir).triangles.shape[0]
        if source < first + n:
            config = replace(c, objects=(), mesh=obj.mesh, transform=obj.transform,
                             material=obj.material)  # fmt: skip
            return Scene(config, scene.base_dir), source - first, first
        first += n
    return None


def trace(scene, x: int, y: int, source: int | None = None, shading=None) -> PixelTrace:
    """Run the textbook for pixel (column ``x``, row ``y``) of ``scene`` and record its lines.

    ``source`` is the mesh triangle at the pixel if the caller knows it (the
    fast renderer's G-buffer, ``Inspection.source``); ``shading`` overrides
    the scene's ``render.shading``. A pixel no piece of the triangle covers
    (the background) comes back with ``covered`` False and no lines.
    """
    c, r = scene.config, scene.config.render
    width, height = r.size
    x, y = int(x), int(y)
    if not (0 <= x < width and 0 <= y < height):
        raise ValueError(f"trace: pixel ({x}, {y}) is outside the {width}x{height} image")
    model = r.shading if shading is None else Shading.parse("shading", shading)
    out = PixelTrace(x, y, model, r.illumination, covered=False)
    owner = _owner(scene, x, y, source)
    if owner is None:
        return out
    scene, source, first = owner
    c = scene.config
    mesh, P, N, clip = _setup(scene)
    pieces, i = _covering(mesh, P, N, clip, c, x, y, source)
    if i < 0:
        return out
    tri = pieces[i]
    out.covered, out.source, out.front = True, first + tri.source, tri.front
    lights = tb.lights_in_view(c.lights, *tb.look_at(c.camera))
    out.method = model
    if model is Shading.HYBRID:
        sign = 1.0 if tri.front else -1.0
        bound = departure_bound(tri.P, sign * tri.N, lights, c.material, r.illumination,
                                r.renormalize)  # fmt: skip
        out.method = Shading.GOURAUD if bound.levels < THRESHOLD else Shading.PHONG
    elif model is Shading.FAST_PHONG:
        out.method = Shading.PHONG
    out.piece, out.pieces = i, len(pieces)
    shape = (height, width)
    ids = np.full(shape, -1, dtype=np.int64)
    ids[y, x] = 0  # the G-buffer of this one pixel: this triangle owns it
    image = np.zeros((height, width, 3), np.uint8)
    light = partial(tb.illuminate, lights=lights, material=c.material, illumination=r.illumination)
    perspective = r.perspective_correct
    recorder = _Recorder((y, x), shape)
    before = sys.gettrace()
    sys.settrace(recorder)
    try:
        tb.fragments(tri, shape)
        if out.method is Shading.FLAT:
            tb.flat(image, ids, 0, tri, light, P[mesh.triangles[tri.source]])
        elif out.method is Shading.GOURAUD:
            tb.gouraud(image, ids, 0, tri, light, perspective)
        elif out.method is Shading.PHONG:
            tb.phong(image, ids, 0, tri, light, perspective, r.renormalize)
    finally:
        sys.settrace(before)
    out.hits, out.calls = recorder.hits, recorder.calls
    out.color = image[y, x].copy()
    out.lights = _lights_seen(out)
    return out


def _lights_seen(t: PixelTrace) -> list[list[tuple[int, float]]]:
    """Per call of ``illuminate``: (light index, N.L) in the order its loop met the lights."""
    line = _line_of("illuminate", "NL = N @ L")
    per_call: dict[int, list] = {}
    for h in t.hits:
        if h.line == line and isinstance(h.values.get("NL"), float):
            seen = per_call.setdefault(h.call, [])
            seen.append((len(seen), h.values["NL"]))
    return [per_call[k] for k in sorted(per_call)]


@cache
def _line_of(name: str, text: str) -> int:
    """The line number in textbook.py of the first line of function ``name`` holding ``text``."""
    lst = listing(name, "")
    return lst.first_line + next(i for i, s in enumerate(lst.lines) if text in s)


# --------------------------------------------------------------- as text
def format_value(value) -> str:
    """A value in a few characters: 4 significant digits, vectors in parentheses."""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return format_value(value.item())
        if value.ndim == 1:
            return "(" + ", ".join(format_value(v.item()) for v in value) + ")"
        return "[" + ", ".join(format_value(row) for row in value) + "]"
    if isinstance(value, tuple):
        return "(" + ", ".join(format_value(v) for v in value) + ")"
    return str(value)


def line_values(t: PixelTrace, name: str, limit: int = 3) -> dict[int, str]:
    """Per line of function ``name`` that ran: ``"a = 1 · b = (0.5, 0.2, 0)"``.

    A line that ran more than once (a loop over the lights, Gouraud's three
    corners) shows each run's values separated by `` | ``, at most ``limit``.
    """
    runs: dict[int, list[str]] = {}
    for h in t.hits_of(name):
        text = " · ".join(f"{k} = {format_value(v)}" for k, v in h.values.items())
        seen = runs.setdefault(h.line, [])
        if text and (not seen or seen[-1] != text):  # a loop's header checked once more at its end
            seen.append(text)
    out = {}
    for line, texts in runs.items():
        shown = texts[:limit]
        more = len(texts) - len(shown)
        out[line] = " | ".join(shown) + (f" | … {more} more" if more > 0 else "")
    return {k: v for k, v in out.items() if v}
