r"""The scan-conversion stepper view: the lecture's scanline algorithm, one step at a time.

The board (:mod:`viewer.qt.stepper.canvas`) shows one triangle on a 16 x 16
grid of large pixels; the side panel shows the current step as the lecture
writes it, with its numbers, and the values it builds on (the vertex
attributes, P and Q on this scanline, the increment, X). The steps are
:class:`viewer.analysis.stepper.ScanConversion`'s: the vertex shades (or
normals), then per scanline the edge interpolation to P and Q
(:math:`x \mathrel{+}= \Delta x/\Delta y`, :math:`A \mathrel{+}= \Delta
A/\Delta y`), the span set-up, and the span interpolation to each pixel X
(:math:`A \mathrel{+}= \Delta A/\Delta x`), interpolating in screen space,
so its final pixels equal the renderer's (``perspective_correct = false``).

The triangle is a patch of a sphere facing the viewer: its vertex normals
are the sphere's at the vertices, and they stay with their vertex when it is
dragged (the shade of a moved vertex is relit, as its view position, and so
V, changes). It is lit by the scene's lights, as seen from the scene's
camera (a point light from where it stands relative to the focal point:
:func:`viewer.analysis.stepper_setup.stepper_lighting`), with the scene's material: the Shading and
Lights panels act on it.
The model is the scene's (Gouraud, or Phong; flat has nothing to
interpolate and is stepped as Gouraud) until G switches the stepper
alone between Gouraud and Phong; the main window's model stays.

Keys: Right / Left one step, Down / Up the next / previous scanline,
Home / End, Space play and pause, + / - speed, G switches Gouraud and Phong.
Drag a vertex to move it; the steps are rebuilt and the view stays at the
same place of the algorithm (the same pixel, or the nearest step of the
same scanline).
"""

from __future__ import annotations

import html
import re

import numpy as np
from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QFont, QFontMetricsF
from PySide6.QtWidgets import (
    QApplication,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QVBoxLayout,
    QWidget,
)

from ...analysis.stepper import ScanConversion, SceneLighting
from ...analysis.stepper_setup import GRID, START, highlight_normals, same_place, stepper_lighting
from ...render.illumination import to_8bit
from ...scene.schema import Shading
from .. import theme
from ..views import ViewMode, ViewPage
from .canvas import P_COLOR, Q_COLOR, X_COLOR, StepperCanvas, qcolor

SPEEDS = (1, 2, 4, 8, 16, 32, 64)  # steps per second when playing
DEFAULT_SPEED = 3  # index into SPEEDS: 8 steps per second
MONO_FAMILY = "DejaVu Sans Mono"
MONO = f'"{MONO_FAMILY}", monospace'  # inside style='...' attributes
TABLE_PT = 0.95  # the values table, times the application's type size
TEXT_PT = 1.0  # the step's text
LINE_CHARS = 40  # the step's text breaks a clause longer than this
SNAP = 1.0 / 16.0  # a dragged vertex lands on a 1/16-pixel position: short numbers

KEYS = {
    Qt.Key_Right: "next",
    Qt.Key_Left: "previous",
    Qt.Key_Down: "next_row",
    Qt.Key_Up: "previous_row",
    Qt.Key_Home: "first",
    Qt.Key_End: "last",
    Qt.Key_Space: "play",
    Qt.Key_Plus: "faster",
    Qt.Key_Equal: "faster",
    Qt.Key_Minus: "slower",
    Qt.Key_G: "toggle_model",
}
HELP = (
    ("→ ←", "one step"),
    ("↓ ↑", "next / previous scanline"),
    ("Home End", "first / last step"),
    ("Space", "play / pause"),
    ("+ −", "faster / slower"),
    ("G", "Gouraud ↔ Phong"),
    ("Drag", "a vertex to move it"),
)


_SUBSCRIPT = [
    (re.compile(r"\b([xyINA])_(P|Q)\b"), r"\1<sub>\2</sub>"),
    (re.compile(r"\b([xyIN])([123])\b"), r"\1<sub>\2</sub>"),
]


def _break(clause: str, width: int) -> list[str]:
    """A clause in lines of at most ``width``, cut before its last " -> " or " = (" first."""
    if len(clause) <= width:
        return [clause]
    for sep in (" -> ", " = ("):
        cut = clause.rfind(sep)
        if cut > 8:
            return [*_break(clause[:cut], width), "    " + clause[cut + 1 :]]
    return [clause]


def lecture_html(text: str, width: int = LINE_CHARS) -> str:
    """A step's text with the lecture's notation: subscripts, arrows, one clause a line.

    A clause longer than ``width`` characters is broken before its last
    " -> " or " = (", as on the board (:func:`_break`); lines never break
    inside (no "dI/" then "dx").
    """
    head, _, rest = text.partition(": ")
    head = head.replace(" from P ", "\nfrom P ")  # a span: where, then between what
    clauses = re.split(r"; |, (?=\|N\||N/\|N\|)| (?=-> I = )|(?<=\d): (?=[IN] = )", rest)
    lines = [f"<b>{html.escape(h)}</b>" for h in head.split("\n")]
    for c in (c for c in clauses if c):
        for part in _break(c, width):
            part = html.escape(part).replace("-&gt; ", "→ ")
            lines.append("&nbsp;&nbsp;" + part.replace("  ", "&nbsp;&nbsp;"))
    body = "<br>".join(f"<span style='white-space:nowrap'>{line}</span>" for line in lines)
    for pattern, repl in _SUBSCRIPT:
        body = pattern.sub(repl, body)
    return body


def _nbsp(text: str) -> str:
    """Escaped, with no line break inside (a key's help stays on one line)."""
    return html.escape(text).replace(" ", "&nbsp;")


def _vec(v) -> str:
    a = np.atleast_1d(np.asarray(v, dtype=np.float64))
    return "(" + ", ".join(f"{x:.3f}" for x in a) + ")"


def _swatch(c) -> str:
    return f"<span style='background:{qcolor(c).name()}'>&nbsp;&nbsp;&nbsp;&nbsp;</span>"


class StepperPage(ViewPage):
    """The stepper view: the board on the left, the step and its numbers on the right."""

    def __init__(self, ctx):
        super().__init__(ctx)
        self.normals: np.ndarray | None = None  # (3, 3): set on the first build
        self.conv: ScanConversion | None = None
        self.k = 0
        self.speed = DEFAULT_SPEED
        self._key = None
        self._scene_model = self.controller.scene.config.render.shading
        self._own_model: Shading | None = None  # G's choice, while the scene's stays
        self._dragging = False
        self.canvas = StepperCanvas(self)
        self.canvas.vertex_pressed.connect(self._drag_started)
        self.canvas.vertex_moved.connect(self.move_vertex)
        self.canvas.vertex_released.connect(self._drag_finished)
        self.timer = QTimer(self)
        self.timer.timeout.connect(self._tick)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(0)
        lay.addWidget(self.canvas, 1)
        lay.addWidget(self._side_panel())
        self.controller.replaced.connect(self._on_replaced)
        self.rebuild()

    # ------------------------------------------------------ page protocol
    def viewports(self):
        return []  # no view of the scene here: the scene tools leave this page alone

    def primary(self):
        return self.canvas

    def render_frame(self):
        self.rebuild()  # only when the lights, the material or the model changed
        return [], False

    def images(self):
        return {"stepper": self.canvas.image_array()}

    # ---------------------------------------------------------- building
    def model(self) -> Shading:
        """The model stepped: the scene's, until G picks the other one for the stepper alone.

        G changes only the stepper (the other views keep the scene's model); a
        new choice of the scene's model (the Shading panel, keys 1-3) is
        followed again.
        """
        s = self.controller.scene.config.render.shading
        if s is not self._scene_model:  # the scene's model was changed meanwhile
            self._scene_model, self._own_model = s, None
        if self._own_model is not None:
            return self._own_model
        return Shading.PHONG if s is Shading.PHONG else Shading.GOURAUD

    @property
    def lighting(self) -> SceneLighting:
        """What lights the steps: :func:`stepper_lighting` of the scene."""
        return self.conv.lighting

    def _inputs_key(self):
        c = self.controller.scene.config
        return (c.lights, c.camera, c.material, c.objects, c.render.illumination, self.model())

    def rebuild(self, force: bool = False) -> None:
        """Rebuild the steps if what lights them changed, staying at the same place."""
        key = self._inputs_key()
        if key == self._key and not force and self.conv is not None:
            return
        self._key = key
        screen = START if self.conv is None else self.conv.screen
        lighting = stepper_lighting(self.controller.scene)
        if self.normals is None:
            self.normals = highlight_normals(screen, lighting)
        new = ScanConversion(screen, self.model(), GRID, normals=self.normals, lighting=lighting)
        self._replace(new)

    def _on_replaced(self) -> None:
        """Another scene, other lights: the normals are placed again at the next build,
        and the model is the new scene's."""
        self.normals = None
        self._key = None
        self._scene_model, self._own_model = self.controller.scene.config.render.shading, None

    def _replace(self, new: ScanConversion) -> None:
        k = 0 if self.conv is None else same_place(self.conv, self.k, new)
        self.conv = new
        self.show_step(k)

    def move_vertex(self, i: int, x: float, y: float) -> None:
        """Vertex ``i`` to grid (x, y), kept on the grid, on a 1/16-pixel position."""
        w, h = GRID
        x = min(max(round(x / SNAP) * SNAP, 0.0), float(w))
        y = min(max(round(y / SNAP) * SNAP, 0.0), float(h))
        if (x, y) == tuple(self.conv.screen[i]):
            return
        self._replace(self.conv.with_vertex(i, (x, y)))

    def reset_triangle(self) -> None:
        """The starting triangle, its normals placed again for the scene's lights as they are."""
        lighting = stepper_lighting(self.controller.scene)
        self.normals = highlight_normals(START, lighting)
        self._key = self._inputs_key()
        self._replace(
            ScanConversion(START, self.model(), GRID, normals=self.normals, lighting=lighting)
        )

    def _drag_started(self, _i: int) -> None:
        self._dragging = True
        self.pause()

    def _drag_finished(self, _i: int) -> None:
        self._dragging = False

    # ---------------------------------------------------------- stepping
    def show_step(self, k: int) -> None:
        n = len(self.conv.steps)
        self.k = max(0, min(int(k), n - 1))
        self.canvas.set_state(self.conv, self.k)
        self._update_text()

    def next(self) -> None:
        self.show_step(self.k + 1)

    def previous(self) -> None:
        self.show_step(self.k - 1)

    def first(self) -> None:
        self.show_step(0)

    def last(self) -> None:
        self.show_step(len(self.conv.steps) - 1)

    def next_row(self) -> None:
        row = self.conv.steps[self.k].row
        j = next((j for j, s in enumerate(self.conv.steps) if s.row > row), None)
        self.show_step(len(self.conv.steps) - 1 if j is None else j)

    def previous_row(self) -> None:
        row = self.conv.steps[self.k].row
        starts = [j for j, s in enumerate(self.conv.steps) if s.kind == "edge" and s.side == "P"]
        before = [j for j in starts if self.conv.steps[j].row < row]
        self.show_step(before[-1] if before else 0)

    def play(self) -> None:
        """Space: play from here (from the start when at the end), or pause."""
        if self.timer.isActive():
            self.pause()
            return
        if self.k >= len(self.conv.steps) - 1:
            self.first()
        self.timer.start(round(1000 / SPEEDS[self.speed]))
        self._update_controls()

    def pause(self) -> None:
        self.timer.stop()
        self._update_controls()

    def faster(self) -> None:
        self._set_speed(self.speed + 1)

    def slower(self) -> None:
        self._set_speed(self.speed - 1)

    def _set_speed(self, index: int) -> None:
        self.speed = max(0, min(index, len(SPEEDS) - 1))
        if self.timer.isActive():
            self.timer.setInterval(round(1000 / SPEEDS[self.speed]))
        self._update_controls()

    def _tick(self) -> None:
        if self.k >= len(self.conv.steps) - 1:
            self.pause()
            return
        self.next()

    def toggle_model(self) -> None:
        """Gouraud <-> Phong, in the stepper only: the scene's model stays as it is."""
        self._own_model = Shading.GOURAUD if self.model() is Shading.PHONG else Shading.PHONG
        self.rebuild()

    # -------------------------------------------------------------- keys
    def handles_key(self, event) -> bool:
        mods = event.modifiers() & ~(Qt.KeypadModifier | Qt.ShiftModifier)
        return event.key() in KEYS and mods == Qt.NoModifier

    def key(self, event) -> bool:
        """Handle a key press from the board or the panel; True if it was the stepper's."""
        if not self.handles_key(event):
            return False
        getattr(self, KEYS[event.key()])()
        return True

    def keyPressEvent(self, event) -> None:
        if not self.key(event):
            super().keyPressEvent(event)

    def showEvent(self, event) -> None:
        super().showEvent(event)
        QTimer.singleShot(0, self.canvas.setFocus)  # the keys work as soon as the view shows

    def hideEvent(self, event) -> None:
        self.pause()
        super().hideEvent(event)

    # -------------------------------------------------------- side panel
    def _side_panel(self) -> QWidget:
        side = QWidget()
        side.setObjectName("stepper-side")
        col = QVBoxLayout(side)
        col.setContentsMargins(16, 14, 16, 14)
        col.setSpacing(10)
        self.title = QLabel()
        self.title.setTextFormat(Qt.RichText)
        self.title.setWordWrap(True)
        self.counter = QLabel()
        self.counter.setTextFormat(Qt.RichText)
        self.step_text = QLabel()
        self.step_text.setTextFormat(Qt.RichText)
        self.step_text.setWordWrap(True)
        self.step_text.setAlignment(Qt.AlignTop | Qt.AlignLeft)
        self.values = QLabel()
        self.values.setTextFormat(Qt.RichText)
        self.values.setAlignment(Qt.AlignTop | Qt.AlignLeft)
        self.written = QLabel()
        self.written.setTextFormat(Qt.RichText)
        self.written.setWordWrap(True)
        for w in (self.title, self.counter, self.step_text, self.values, self.written):
            w.setTextInteractionFlags(Qt.NoTextInteraction)
            col.addWidget(w)
        col.addStretch(1)
        buttons = QHBoxLayout()
        self.buttons = {}
        for name, text, tip in (
            ("first", "|◀", "First step (Home)"),
            ("previous", "◀", "Previous step (Left)"),
            ("play", "Play", "Play / pause (Space)"),
            ("next", "▶", "Next step (Right)"),
            ("last", "▶|", "Last step (End)"),
        ):
            b = QPushButton(text)
            b.setToolTip(tip)
            b.setFocusPolicy(Qt.NoFocus)  # Space and the arrows stay with the board
            b.clicked.connect(getattr(self, name))
            buttons.addWidget(b)
            self.buttons[name] = b
        col.addLayout(buttons)
        row = QHBoxLayout()
        self.model_button = QPushButton()
        self.model_button.setFocusPolicy(Qt.NoFocus)
        self.model_button.setToolTip("Interpolate shades (Gouraud) or normals (Phong)  [G]")
        self.model_button.clicked.connect(self.toggle_model)
        self.speed_label = QLabel()
        slower, faster = QPushButton("−"), QPushButton("+")
        for b, fn, tip in (
            (slower, self.slower, "Slower (−)"),
            (faster, self.faster, "Faster (+)"),
        ):
            b.setFocusPolicy(Qt.NoFocus)
            b.setToolTip(tip)
            b.clicked.connect(fn)
            b.setFixedWidth(36)
        reset = QPushButton("Reset")
        reset.setToolTip("The starting triangle, its normals placed for the scene's lights")
        reset.setFocusPolicy(Qt.NoFocus)
        reset.clicked.connect(self.reset_triangle)
        row.addWidget(self.model_button)
        row.addWidget(reset)
        row.addStretch(1)
        row.addWidget(slower)
        row.addWidget(self.speed_label)
        row.addWidget(faster)
        col.addLayout(row)
        self.help = QLabel()
        self.help.setTextFormat(Qt.RichText)
        self.help.setWordWrap(True)
        col.addWidget(self.help)
        self.side = side
        # never squeezed: on a short screen (presentation type) the panel scrolls
        scroll = QScrollArea()
        scroll.setWidget(side)
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QScrollArea.NoFrame)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        scroll.setSizePolicy(QSizePolicy.Fixed, QSizePolicy.Expanding)
        self.side_scroll = scroll
        self._fit_side()
        return scroll

    def _fit_side(self) -> None:
        """As wide as the step's lines and the table's rows at the current type size."""
        widths = []
        for factor, sample in (
            (TABLE_PT, "N_X  14.20  14.60  (-0.450, -0.525, -0.722)  ████"),
            (TEXT_PT, "x" * (LINE_CHARS + 3)),
        ):
            font = QFont(MONO_FAMILY)
            font.setPointSizeF(QApplication.font().pointSizeF() * factor)
            widths.append(QFontMetricsF(font).horizontalAdvance(sample))
        bar = self.side_scroll.verticalScrollBar().sizeHint().width()
        self.side_scroll.setFixedWidth(round(max(widths)) + 48 + bar)
        # the step's text takes at most six lines: room for them, so the table below stays put
        font = QFont(MONO_FAMILY)
        font.setPointSizeF(QApplication.font().pointSizeF() * TEXT_PT)
        self.step_text.setMinimumHeight(round(6.3 * QFontMetricsF(font).lineSpacing()))

    def changeEvent(self, event) -> None:
        super().changeEvent(event)
        if event.type() == event.Type.FontChange and self.conv is not None:
            self._fit_side()
            self._update_text()

    def _pt(self, factor: float) -> str:
        return f"{QApplication.font().pointSizeF() * factor:.1f}pt"

    def _update_controls(self) -> None:
        playing = self.timer.isActive()
        self.buttons["play"].setText("Pause" if playing else "Play")
        name = self.model().value.capitalize()
        self.model_button.setText(f"{name}  [G]")
        self.speed_label.setText(f"{SPEEDS[self.speed]} steps/s")

    def _update_text(self) -> None:
        conv, s = self.conv, self.conv.steps[self.k]
        flat = self.controller.scene.config.render.shading is Shading.FLAT
        flat = flat and self._own_model is None  # stepped as Gouraud for want of another
        what = "shades" if conv.shading is Shading.GOURAUD else "normals"
        note = " (flat has nothing to interpolate)" if flat else ""
        self.title.setText(
            f"<span style='font-size:{self._pt(1.6)}; font-weight:600'>Scan conversion · "
            f"{conv.shading.value.capitalize()}</span><br>"
            f"<span style='color:{theme.MUTED.name()}'>one triangle on {GRID[0]} × {GRID[1]} "
            f"pixels, {what} interpolated in screen space{note}</span>"
        )
        kinds = {
            "vertex": "vertex",
            "edge": "edge → " + s.side,
            "span": "span set-up",
            "pixel": "pixel X",
        }
        where = f" · scanline {s.row}" if s.row >= 0 else ""
        self.counter.setText(
            f"<span style='font-size:{self._pt(1.25)}'>Step <b>{self.k + 1}</b> of "
            f"{len(conv.steps)} · {kinds[s.kind]}{where}</span>"
        )
        self.step_text.setText(
            f"<div style='font-size:{self._pt(TEXT_PT)}; font-family:{MONO}'>"
            f"{lecture_html(s.text)}</div>"
        )
        self.values.setText(self._values_html())
        self.written.setText(self._written_html())
        keys = " · ".join(f"<b>{_nbsp(k)}</b>&nbsp;{_nbsp(v)}" for k, v in HELP)
        self.help.setText(f"<span style='color:{theme.MUTED.name()}'>{keys}</span>")
        self._update_controls()

    def _values_html(self) -> str:
        """The quantities this step builds on, as a table: vertices, P, Q, the increment, X."""
        conv, ctx = self.conv, self.canvas.ctx
        gouraud = conv.shading is Shading.GOURAUD
        name = "I" if gouraud else "N"
        rows = []

        def row(label, color, x, y, value, swatch=None, bold=False):
            v = _vec(value[:3])
            cells = [
                f"<td style='color:{color}'><b>{label}</b></td>",
                f"<td align='right'>{'' if x is None else f'{x:.2f}'}</td>",
                f"<td align='right'>{'' if y is None else f'{y:.2f}'}</td>",
                f"<td>{'<b>' + v + '</b>' if bold else v}</td>",
                f"<td>{'' if swatch is None else _swatch(swatch)}</td>",
            ]
            rows.append("<tr>" + "".join(cells) + "</tr>")

        for i in range(3):
            x, y = conv.corners[i]
            current = ctx is not None and ctx.vertex == i
            color = X_COLOR.name() if current else theme.TEXT.name()
            shade = conv.shades[i] if gouraud else None
            value = conv.steps[i].value  # the three vertex steps come first
            row(f"{name}<sub>{i + 1}</sub>", color, x, y, value, shade, current)
        if ctx is not None and ctx.row >= 0:
            for j, side, color in ((ctx.p, "P", P_COLOR), (ctx.q, "Q", Q_COLOR)):
                if j >= 0:
                    s = conv.steps[j]
                    row(
                        f"{name}<sub>{side}</sub>",
                        color.name(),
                        s.x,
                        s.y,
                        s.value,
                        s.value if gouraud else None,
                        j == ctx.k,
                    )
            if ctx.span >= 0:
                d = conv.steps[ctx.span].delta
                row(f"d{name}/dx", theme.MUTED.name(), None, None, d, None, ctx.span == ctx.k)
            if ctx.pixel >= 0:
                s = conv.steps[ctx.pixel]
                row(f"{name}<sub>X</sub>", X_COLOR.name(), s.x, s.y, s.value, s.color, True)
        head = (
            f"<tr style='color:{theme.MUTED.name()}'><td></td><td align='right'>x</td>"
            f"<td align='right'>y</td><td>{name}</td><td></td></tr>"
        )
        return (
            f"<table cellspacing='0' cellpadding='3' style='font-size:{self._pt(TABLE_PT)}; "
            f"font-family:{MONO}'>{head}{''.join(rows)}</table>"
        )

    def _written_html(self) -> str:
        ctx = self.canvas.ctx
        if ctx is None or ctx.pixel < 0:
            return ""
        s = self.conv.steps[ctx.pixel]
        r, g, b = to_8bit(s.color).tolist()
        text = f"X is written as <b>({r}, {g}, {b})</b> = round(255 I)"
        if self.conv.shading is Shading.PHONG:
            length = float(np.linalg.norm(s.value[:3]))
            text += f"; |N<sub>X</sub>| = {length:.3f} before normalising"
        return f"<span style='font-size:{self._pt(1.1)}'>{text}</span>"


#: its entry in View > Mode (registered by :mod:`viewer.qt.view_modes`)
STEPPER_MODE = ViewMode(
    "stepper",
    "Scan-conversion stepper",
    "Ctrl+7",
    StepperPage,
    "The scanline algorithm on one triangle, step by step, with its numbers",
)
