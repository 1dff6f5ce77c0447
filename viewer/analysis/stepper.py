r"""The scan-conversion stepper: the lecture's scanline algorithm on one triangle, step by step.

One triangle on a coarse grid of large pixels (about 16 x 16), scan-converted
the way the lecture draws it on the board, every incremental update recorded
with its numbers so a teaching view can step forwards and backwards:

1. **vertices**: the attribute at each vertex: its shade :math:`I_i`
   (Gouraud) or its normal :math:`N_i` (Phong);
2. **edges**: for each scanline, at the pixel-centre height
   :math:`y = r + \tfrac12`, the span endpoints P (left) and Q (right) on the
   two active edges. An edge from vertex 1 to vertex 2 starts with

   .. math:: t = \frac{y - y_1}{y_2 - y_1},\quad x = x_1 + t (x_2 - x_1),\quad
             A = A_1 + t (A_2 - A_1)

   and is then stepped once per scanline,
   :math:`x \mathrel{+}= \Delta x / \Delta y`,
   :math:`A \mathrel{+}= \Delta A / \Delta y`;
3. **spans**: along the scanline from P to Q, the first covered pixel centre
   :math:`x_c` starts at :math:`A = A_P + (x_c - x_P)\,\Delta A/\Delta x` with
   :math:`\Delta A/\Delta x = (A_Q - A_P) / (x_Q - x_P)`, and each next pixel
   adds :math:`\Delta A / \Delta x`;
4. **pixels**: Gouraud writes the interpolated shade; Phong normalises the
   interpolated normal and evaluates the illumination model there.

A is the shade (r, g, b) for Gouraud; for Phong it is the normal and the
view-space position (the kernel interpolates both, so V and point lights are
right; the stepper's text shows the normal). Interpolation is linear in
*screen* space, exactly what the renderer does with
``render.perspective_correct = false`` (or any parallel projection): scanline
interpolation of a quantity that is linear over the triangle gives the same
value as the G-buffer's barycentric weights, so the stepper's pixels equal
the renderer's (tested to within one 8-bit level).

Which pixels are covered follows the rasterizer exactly (``raster.py``):
vertices snapped to 1/256 pixel, a pixel covered when its centre is inside,
a centre on an edge owned by left and bottom edges only. The stepper draws a
single triangle whatever its winding: no culling and no normal flip (a view
of one triangle has no back).

Screen coordinates are pixels, x right and y *down*, pixel (c, r) centred at
(c + 0.5, r + 0.5), as everywhere in the renderer.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..render.illumination import ViewLights, shade, view_lights
from ..scene.schema import Illumination, MaterialConfig, Shading

SUBPIXEL = 256  # the rasterizer's 8 sub-pixel bits
MAX_GRID = 256  # a teaching grid; larger ones would make millions of steps

#: A lighting function: view-space points (n, 3) and unit normals (n, 3) -> colours (n, 3) in [0, 1]
Lighting = Callable[[np.ndarray, np.ndarray], np.ndarray]


# --------------------------------------------------------------- lighting
@dataclass(frozen=True)
class SceneLighting:
    """The contract's illumination equation for a scene's lights and material.

    Call it with view-space points and unit normals; it returns the clamped
    colours (n, 3), float64 (:func:`viewer.render.illumination.shade`).
    """

    lights: ViewLights
    material: MaterialConfig
    illumination: Illumination = Illumination.PHONG

    @classmethod
    def from_scene(cls, scene) -> SceneLighting:
        """The lighting of a Scene (or SceneConfig): lights in view space, its material."""
        c = getattr(scene, "config", scene)
        return cls(view_lights(c.lights, c.camera), c.material, c.render.illumination)

    def __call__(self, P: np.ndarray, N: np.ndarray) -> np.ndarray:
        P = np.atleast_2d(np.asarray(P, dtype=np.float64))
        N = np.atleast_2d(np.asarray(N, dtype=np.float64))
        return shade(P, N, self.lights, self.material, self.illumination)


def view_positions(screen_xy, grid: tuple[int, int], depth: float = 5.0) -> np.ndarray:
    """View-space points (n, 3) that a parallel camera maps to ``screen_xy`` (n, 2).

    The camera: at (0, 0, ``depth``) looking at the origin down -z, y up,
    ``parallel_scale = H / 2`` for a W x H image, so one world unit is one
    pixel. Screen (x, y) is then world (x - W/2, H/2 - y, 0), view
    (x - W/2, H/2 - y, -depth). A scene with that camera and a mesh at those
    world points renders the stepper's triangle (see the tests).
    """
    xy = np.asarray(screen_xy, dtype=np.float64).reshape(-1, 2)
    w, h = grid
    return np.stack([xy[:, 0] - w / 2.0, h / 2.0 - xy[:, 1], np.full(len(xy), -float(depth))], 1)


# ----------------------------------------------------------------- steps
@dataclass(frozen=True)
class Step:
    """One move of the algorithm, with the numbers it used.

    Attributes
    ----------
    kind : str
        "vertex" (the attribute at a vertex), "edge" (P or Q on one scanline),
        "span" (a scanline's span set up: dA/dx and the first pixel), or
        "pixel" (one pixel written).
    row : int
        The scanline (pixel row); -1 for vertex steps.
    col : int
        The pixel column for pixel and span steps; the vertex index (0, 1, 2)
        for vertex steps; -1 for edge steps.
    x, y : float
        Where the value holds: the vertex, P or Q, or the pixel centre.
    value : (k,) float64
        The interpolated attribute there: (3,) shade for Gouraud; (6,)
        normal then view position for Phong (the normal *before*
        normalising).
    delta : (k,) float64 or None
        The increment this step added (dA/dy along an edge, dA/dx along a
        span), None where the value was computed from scratch (setup).
    dx : float or None
        Edge steps: the increment of x per scanline, dx/dy.
    color : (3,) float64 or None
        The colour in [0, 1]: the vertex shade (vertex steps) or the pixel's
        shade (pixel steps).
    side : str
        "P" or "Q" for edge steps, "" otherwise.
    edge : tuple[int, int] or None
        Edge steps: the vertices (indices 0..2) the edge runs between.
    span : tuple[float, float] or None
        Span and pixel steps: x of P and Q on this scanline.
    text : str
        The step as the lecture writes it, with its numbers.
    """

    kind: str
    row: int
    col: int
    x: float
    y: float
    value: np.ndarray
    delta: np.ndarray | None
    color: np.ndarray | None
    text: str
    side: str = ""
    edge: tuple[int, int] | None = None
    span: tuple[float, float] | None = None
    dx: float | None = None

    def __post_init__(self) -> None:
        # a step is a record: stepping back must show exactly what was computed
        for a in (self.value, self.delta, self.color):
            if a is not None:
                a.flags.writeable = False


def _fmt(v) -> str:
    a = np.atleast_1d(np.asarray(v, dtype=np.float64))
    if a.size == 1:
        return f"{a[0]:.3f}"
    return "(" + ", ".join(f"{x:.3f}" for x in a) + ")"


# ------------------------------------------------------------- coverage
def snap(screen_xy) -> np.ndarray:
    """(3, 2) int64 screen coordinates in 1/256 pixel, rounded half up (as the rasterizer)."""
    xy = np.asarray(screen_xy, dtype=np.float64)
    return np.floor(xy * SUBPIXEL + 0.5).astype(np.int64)


def coverage(screen_xy, grid: tuple[int, int]) -> np.ndarray:
    """(H, W) bool: the pixels whose centres the triangle covers, by the rasterizer's rules.

    Edge functions in exact integers on 1/256-pixel coordinates; a centre
    exactly on an edge belongs to the triangle only when the edge is a left
    edge or a bottom edge (GL's top-left rule with rows counted from the
    bottom, as the rasterizer does to match VTK).
    """
    w, h = grid
    X, Y = snap(screen_xy).T
    area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0])
    out = np.zeros((h, w), dtype=bool)
    if area == 0:
        return out
    order = (0, 1, 2) if area > 0 else (0, 2, 1)  # clockwise on a y-down screen
    px = np.arange(w, dtype=np.int64) * SUBPIXEL + SUBPIXEL // 2
    py = np.arange(h, dtype=np.int64) * SUBPIXEL + SUBPIXEL // 2
    cx, cy = np.meshgrid(px, py)  # (H, W) pixel centres
    out[:] = True
    for e in range(3):
        a, b = order[(e + 1) % 3], order[(e + 2) % 3]
        dx, dy = X[b] - X[a], Y[b] - Y[a]
        value = dx * (cy - Y[a]) - dy * (cx - X[a])
        owns = (dy == 0 and dx < 0) or dy < 0
        out &= value >= 0 if owns else value > 0
    return out


# ------------------------------------------------------------ the stepper
@dataclass(frozen=True)
class ScanConversion:
    """The lecture's scanline algorithm on one triangle, as a list of :class:`Step`.

    Parameters
    ----------
    screen : (3, 2) array
        Vertex positions in pixels (x right, y down). The algorithm runs on
        them snapped to 1/256 pixel (``corners``), as the rasterizer does.
    shading : "gouraud" or "phong"
    grid : (W, H)
        The pixel grid, e.g. (16, 16).
    normals : (3, 3) array, optional
        Vertex normals (view space). Required for Phong, and for Gouraud
        when ``shades`` is not given.
    shades : (3, 3) array, optional
        Gouraud only: the vertex colours in [0, 1]; else they are lit from
        ``normals`` with ``lighting``.
    positions : (3, 3) array, optional
        View-space vertex positions (for V and point lights); default
        :func:`view_positions` of ``screen``, and recomputed so when a
        vertex moves.
    lighting : callable, optional
        ``lighting(P, N) -> (n, 3)`` colours in [0, 1], e.g.
        :class:`SceneLighting`. Required for Phong and for lit Gouraud.

    Attributes
    ----------
    steps : list[Step]
        Vertices first, then scanline by scanline from the top: P, Q, the
        span's setup, its pixels left to right.
    corners : (3, 2) float64
        ``screen`` snapped to 1/256 pixel: the triangle that is scan-converted.
    mask : (H, W) bool
        The covered pixels (the rasterizer's rule).
    """

    screen: np.ndarray
    shading: Shading = Shading.GOURAUD
    grid: tuple[int, int] = (16, 16)
    normals: np.ndarray | None = None
    shades: np.ndarray | None = None
    positions: np.ndarray | None = None
    lighting: Lighting | None = None
    corners: np.ndarray = field(init=False, repr=False, compare=False)
    shades_given: bool = field(init=False, repr=False, compare=False)
    steps: list[Step] = field(init=False, repr=False, compare=False)
    mask: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        shading = Shading.parse("shading", self.shading)
        if shading is Shading.FLAT:
            raise ValueError("shading = 'flat': the stepper interpolates; use 'gouraud' or 'phong'")
        w, h = (int(v) for v in self.grid)
        if not (1 <= w <= MAX_GRID and 1 <= h <= MAX_GRID):
            raise ValueError(f"grid = {self.grid!r}: width and height must be in [1, {MAX_GRID}]")
        screen = np.asarray(self.screen, dtype=np.float64)
        if screen.shape != (3, 2) or not np.all(np.isfinite(screen)):
            raise ValueError(f"screen: expected 3 finite (x, y) points, got {screen.shape}")
        # the rasterizer's snapped positions are the corners that coverage and the
        # interpolation weights see; lighting keeps the exact view positions
        object.__setattr__(self, "corners", snap(screen) / SUBPIXEL)
        positions = self.positions
        positions = view_positions(screen, (w, h)) if positions is None else positions
        positions = np.asarray(positions, dtype=np.float64).reshape(3, 3)
        normals = None if self.normals is None else np.asarray(self.normals, float).reshape(3, 3)
        shades = None if self.shades is None else np.asarray(self.shades, float).reshape(3, 3)
        if shading is Shading.PHONG and (normals is None or self.lighting is None):
            raise ValueError("Phong needs vertex normals and a lighting function")
        object.__setattr__(self, "shades_given", shades is not None)
        if shading is Shading.GOURAUD and shades is None:
            if normals is None or self.lighting is None:
                raise ValueError("Gouraud needs vertex shades, or normals and a lighting function")
            shades = np.clip(self.lighting(positions, _unit(normals)), 0.0, 1.0)
        settled: dict[str, Any] = {"screen": screen, "shading": shading, "grid": (w, h)}
        settled |= {"positions": positions, "normals": normals, "shades": shades}
        for name, value in settled.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "mask", coverage(screen, (w, h)))
        object.__setattr__(self, "steps", self._build())

    # ---------------------------------------------------------- editing
    def with_vertex(self, i: int, xy) -> ScanConversion:
        """The same triangle with vertex ``i`` moved to screen ``xy`` (a drag).

        View positions follow the vertex when they were the default ones.
        """
        screen = np.array(self.screen)
        screen[i] = np.asarray(xy, dtype=np.float64)
        assert self.positions is not None  # settled by __post_init__
        default = np.allclose(self.positions, view_positions(self.screen, self.grid))
        return ScanConversion(
            screen,
            self.shading,
            self.grid,
            self.normals,
            self.shades if self.shades_given else None,
            None if default else self.positions,
            self.lighting,
        )

    # ----------------------------------------------------------- output
    def image_at(self, k: int | None = None) -> np.ndarray:
        """(H, W, 3) float64 colours written by steps[0 .. k] (all when None); NaN elsewhere."""
        w, h = self.grid
        img = np.full((h, w, 3), np.nan)
        upto = len(self.steps) if k is None else max(0, min(k + 1, len(self.steps)))
        for s in self.steps[:upto]:
            if s.kind == "pixel":
                img[s.row, s.col] = s.color
        return img

    def to_bytes(self, background=(0, 0, 0)) -> np.ndarray:
        """(H, W, 3) uint8 final image: round(255 I), halves up, as the renderer writes it."""
        img = self.image_at()
        out = np.empty(img.shape, dtype=np.uint8)
        out[:] = np.asarray(background, dtype=np.uint8)
        done = ~np.isnan(img[..., 0])
        out[done] = np.floor(np.clip(img[done], 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
        return out

    # ------------------------------------------------------------ build
    def _attributes(self) -> np.ndarray:
        """(3, k) attribute per vertex: shade, or normal and position."""
        if self.shading is Shading.GOURAUD:
            return np.array(self.shades)
        return np.concatenate([self.normals, self.positions], axis=1)

    def _pixel_color(self, a: np.ndarray) -> tuple[np.ndarray, str]:
        if self.shading is Shading.GOURAUD:
            c = np.clip(a, 0.0, 1.0)
            return c, f"I = {_fmt(c)}"
        n = a[:3]
        length = float(np.linalg.norm(n))
        unit = n / length if length > 0.0 else n
        assert self.lighting is not None  # Phong has one (checked by __post_init__)
        c = np.clip(self.lighting(a[None, 3:], unit[None])[0], 0.0, 1.0)
        return c, f"N = {_fmt(n)}, |N| = {length:.3f}, N/|N| = {_fmt(unit)} -> I = {_fmt(c)}"

    def _name(self) -> str:
        return "I" if self.shading is Shading.GOURAUD else "N"

    def _show(self, a: np.ndarray) -> str:
        # the lecture's quantity: the shade, or the normal (positions ride along unseen)
        return _fmt(a if self.shading is Shading.GOURAUD else a[:3])

    def _build(self) -> list[Step]:
        xy = self.corners
        attr = self._attributes()
        name = self._name()
        shades = self.shades if self.shades is not None else np.zeros((3, 3))  # Phong: unused
        steps = [
            Step(
                kind="vertex",
                row=-1,
                col=i,
                x=float(xy[i, 0]),
                y=float(xy[i, 1]),
                value=attr[i].copy(),
                delta=None,
                color=np.array(shades[i]) if self.shading is Shading.GOURAUD else None,
                text=f"vertex {i + 1} at ({xy[i, 0]:.3f}, {xy[i, 1]:.3f}): "
                f"{name}{i + 1} = {self._show(attr[i])}",
            )
            for i in range(3)
        ]
        rows = np.flatnonzero(self.mask.any(axis=1))
        if rows.size == 0:
            return steps
        # top, middle, bottom vertex by y (ties by x): the long edge top -> bottom
        # is one side of every span, the two short edges the other
        top, mid, bot = sorted(range(3), key=lambda i: (xy[i, 1], xy[i, 0]))
        long_edge = (top, bot)
        # the long edge is on the left when it passes left of the middle vertex
        long_is_left = _edge_x(xy, long_edge, xy[mid, 1]) < xy[mid, 0]
        running: dict[tuple[int, int], Step] = {}  # the last step on each edge
        for row in (int(r) for r in rows):
            y = row + 0.5
            # below the middle vertex the short side continues on mid -> bottom;
            # a flat bottom (mid and bottom at one height) keeps top -> mid
            use_upper = y < xy[mid, 1] or xy[mid, 1] == xy[bot, 1]
            short_edge = (top, mid) if use_upper else (mid, bot)
            left, right = (long_edge, short_edge) if long_is_left else (short_edge, long_edge)
            p = self._edge_step(left, row, "P", running.get(left))
            q = self._edge_step(right, row, "Q", running.get(right))
            running[left], running[right] = p, q
            steps += [p, q]
            steps += self._span_steps(row, p, q)
        return steps

    def _edge_step(self, e: tuple[int, int], row: int, side: str, last: Step | None) -> Step:
        """P or Q on scanline ``row``: set up from the edge's first vertex, or stepped."""
        xy, attr, name = self.corners, self._attributes(), self._name()
        a, b = e
        y = row + 0.5
        (x1, y1), (x2, y2) = xy[a], xy[b]
        dy = y2 - y1
        dxdy = (x2 - x1) / dy if dy != 0.0 else 0.0
        dady = (attr[b] - attr[a]) / dy if dy != 0.0 else np.zeros_like(attr[a])
        if last is not None and last.row == row - 1:
            # the lecture's incremental update: one scanline further down the edge
            x = last.x + dxdy
            value = last.value + dady
            delta = dady
            text = (
                f"scanline {row} (y = {y:.1f}), edge {a + 1}-{b + 1}: "
                f"x_{side} += dx/dy = {dxdy:.3f} -> {x:.3f}; "
                f"{name}_{side} += d{name}/dy = {self._show(dady)} -> {self._show(value)}"
            )
        else:
            t = (y - y1) / dy if dy != 0.0 else 0.0
            x = x1 + t * (x2 - x1)
            value = attr[a] + t * (attr[b] - attr[a])
            delta = None
            text = (
                f"scanline {row} (y = {y:.1f}), edge {a + 1}-{b + 1} starts: "
                f"t = (y - y{a + 1}) / (y{b + 1} - y{a + 1}) = {t:.3f}; "
                f"x_{side} = {x1:.3f} + t ({x2:.3f} - {x1:.3f}) = {x:.3f}; "
                f"{name}_{side} = {name}{a + 1} + t ({name}{b + 1} - {name}{a + 1}) "
                f"= {self._show(value)}"
            )
        return Step(
            kind="edge",
            row=row,
            col=-1,
            x=float(x),
            y=y,
            value=value,
            delta=delta,
            color=None,
            text=text,
            side=side,
            edge=(a, b),
            dx=dxdy,
        )

    def _span_steps(self, row: int, p: Step, q: Step) -> list[Step]:
        """The span from P to Q: its setup, then one step per covered pixel."""
        name = self._name()
        cols = np.flatnonzero(self.mask[row])
        c0, c1 = int(cols[0]), int(cols[-1])
        y = row + 0.5
        width = q.x - p.x
        dadx = (q.value - p.value) / width if abs(width) > 1e-12 else np.zeros_like(p.value)
        xc = c0 + 0.5
        a = p.value + (xc - p.x) * dadx
        span = (p.x, q.x)
        setup = Step(
            kind="span",
            row=row,
            col=c0,
            x=xc,
            y=y,
            value=a,
            delta=dadx,
            color=None,
            text=f"span y = {y:.1f} from P (x = {p.x:.3f}) to Q (x = {q.x:.3f}): "
            f"d{name}/dx = ({name}_Q - {name}_P) / (x_Q - x_P) = {self._show(dadx)}; "
            f"first pixel centre x = {xc:.1f}: "
            f"{name} = {name}_P + ({xc:.1f} - {p.x:.3f}) d{name}/dx = {self._show(a)}",
            span=span,
        )
        out = [setup]
        for c in range(c0, c1 + 1):
            if c > c0:
                a = a + dadx  # the incremental update along the span
            color, shown = self._pixel_color(a)
            how = "from the span setup" if c == c0 else f"{name} += d{name}/dx"
            out.append(
                Step(
                    kind="pixel",
                    row=row,
                    col=c,
                    x=c + 0.5,
                    y=y,
                    value=a,
                    delta=None if c == c0 else dadx,
                    color=color,
                    text=f"pixel ({c}, {row}), {how}: {shown}",
                    span=span,
                )
            )
        return out


def _edge_x(xy: np.ndarray, e: tuple[int, int], y: float) -> float:
    (x1, y1), (x2, y2) = xy[e[0]], xy[e[1]]
    if y2 == y1:
        return float(min(x1, x2))
    return float(x1 + (y - y1) / (y2 - y1) * (x2 - x1))


def _unit(n: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


__all__ = [
    "Lighting",
    "ScanConversion",
    "SceneLighting",
    "Step",
    "coverage",
    "snap",
    "view_positions",
]
