"""The status bar: what the last frame cost, stage by stage, and what it skipped.

``geometry · normals · transform · raster · shade`` with the milliseconds
of each stage that ran (amber) and each stage that was skipped struck
through in grey (its inputs had not changed; the tooltip says so too),
then triangles drawn and culled, covered pixels, the reference's time,
and frames per second while something moves ("idle" when nothing does:
nothing renders then).

Nothing is ever cut: each label is a :class:`FitLabel` with a few
variants of its text, from the fullest to the shortest (the stages that
ran only, the two costliest and how many more, the frame's total), and
shows the fullest that fits the width it gets; the status bar at 1024
pixels still reads whole.

A frame that took longer than :data:`COMPILE_MS` is, in practice, numba
compiling the kernels it needed (the first frame after an install, or
the first with a model not used before); it is said so, in seconds
("first frame: 11 s, compiling kernels (once)"), not as a stage time
nobody can read.
"""

from __future__ import annotations

import html
import re

from PySide6.QtCore import QSize, Qt, QTimer
from PySide6.QtGui import QFont, QFontMetrics
from PySide6.QtWidgets import QLabel, QSizePolicy, QStatusBar

from ..render.pipeline import STAGES
from . import theme

#: a frame slower than this (milliseconds) was compiling kernels
COMPILE_MS = 1000.0
_TAGS = re.compile(r"<[^>]+>")
_BOLD = re.compile(r"<b>(.*?)</b>")  # split: the odd parts are bold
_ENTITIES = {"&nbsp;": " ", "&amp;": "&", "&lt;": "<", "&gt;": ">"}


def plain_text(html: str) -> str:
    """The text a rich-text label shows (tags dropped, the few entities we use decoded)."""
    text = _TAGS.sub("", html)
    for entity, char in _ENTITIES.items():
        text = text.replace(entity, char)
    return text


class FitLabel(QLabel):
    """A rich-text label that shows the fullest of its variants that fits its width.

    Its minimum width is the shortest variant's, its preferred width the
    fullest's, so the status bar's layout shares the room and each label
    then picks what fits: a label is shortened by whole phrases, never cut.
    """

    #: the variant whose width is the preferred one (0: the fullest); a label that should
    #: give way to its neighbours when the bar is tight asks for less
    hint_variant = 0

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setTextFormat(Qt.RichText)
        self.setSizePolicy(QSizePolicy.Preferred, QSizePolicy.Preferred)
        self.variants: list[str] = [""]
        self._widths: list[int] = [0]

    def set_variants(self, variants: list[str]) -> None:
        """The texts, fullest first; the one on show is chosen now and on every resize."""
        variants = [v for v in variants if v is not None] or [""]
        if variants == self.variants:
            return
        self.variants = variants
        self._widths = [self.text_width(v) for v in variants]
        self.updateGeometry()
        self._fit()

    def text_width(self, html: str) -> int:
        """The width ``html`` takes in this label: its ``<b>`` parts measured in bold."""
        bold = QFont(self.font())
        bold.setBold(True)
        fm, fm_bold = QFontMetrics(self.font()), QFontMetrics(bold)
        width = 0
        for k, part in enumerate(_BOLD.split(html)):
            width += (fm_bold if k % 2 else fm).horizontalAdvance(plain_text(part))
        margins = self.contentsMargins()
        return width + margins.left() + margins.right() + 2 * self.margin() + 4

    def shown_text(self) -> str:
        """The plain text of the variant on show."""
        return plain_text(self.text())

    def fits(self) -> bool:
        """Whether the variant on show fits the label's width."""
        k = self.variants.index(self.text()) if self.text() in self.variants else 0
        return self._widths[k] <= self.width()

    def _fit(self) -> None:
        w = self.width()
        choice = next(
            (v for v, need in zip(self.variants, self._widths, strict=True) if need <= w),
            self.variants[-1],
        )
        if choice != self.text():
            self.setText(choice)

    def sizeHint(self) -> QSize:
        k = min(self.hint_variant, len(self._widths) - 1)
        return QSize(self._widths[k], super().sizeHint().height())

    def minimumSizeHint(self) -> QSize:
        return QSize(min(self._widths), super().minimumSizeHint().height())

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._fit()

    def changeEvent(self, event) -> None:
        super().changeEvent(event)
        if event.type() == event.Type.FontChange:  # presentation mode: measure again
            variants, self.variants = self.variants, []
            self.set_variants(variants)


def merge_stats(stats: list[dict]) -> dict:
    """Several renders of one frame (the triptych) as one: stages united, times summed."""
    if not stats:
        return {}
    out = dict(stats[0])
    run = [s for s in STAGES if any(s in st.get("stages_run", ()) for st in stats)]
    ms: dict[str, float] = {}
    for st in stats:
        for k, v in st.get("ms", {}).items():
            ms[k] = ms.get(k, 0.0) + v
    out.update(stages_run=run, stages_skipped=[s for s in STAGES if s not in run], ms=ms)
    out["renders"] = len(stats)
    return out


def _seconds(ms: float) -> str:
    return f"{ms / 1e3:.0f} s" if ms >= 10e3 else f"{ms / 1e3:.1f} s"


def stages_variants(stats: dict, first: bool = False) -> list[str]:
    """The stage line's variants, fullest first (see the module docstring).

    ``first``: the window's first frame (whose compile time is named as such).
    """
    if not stats:
        return [""]
    ms = stats.get("ms", {})
    total = ms.get("total", 0.0)
    n = stats.get("renders", 1)
    times = f" ×{n}" if n > 1 else ""
    if total >= COMPILE_MS:
        what = "first frame" if first else "this frame"
        return [
            f"<b>{what}: {_seconds(total)}</b>, compiling kernels (once per install)",
            f"<b>{what}: {_seconds(total)}</b>, compiling kernels (once)",
            f"<b>{_seconds(total)}</b>: compiling (once)",
        ]
    ran, ran_names, parts = [], [], []
    amber = theme.ACCENT.name()
    for s in STAGES:
        if s in stats.get("stages_run", ()):
            text = f"<span style='color:{amber}'>{s} <b>{ms.get(s, 0.0):.1f}</b></span>"
            ran.append(text)
            ran_names.append(s)
            parts.append(text)
        else:
            parts.append(f"<span style='color:{theme.MUTED.name()}'><s>{s}</s></span>")
    sum_ = f"&nbsp;=&nbsp; <b>{total:.1f} ms</b>{times}"
    out = [" · ".join(parts) + " " + sum_]
    if ran and len(ran) < len(parts):
        out.append(" · ".join(ran) + " " + sum_)
    # the two costliest stages, in pipeline order, and how many more ran
    top = sorted(sorted(range(len(ran)), key=lambda k: -ms.get(ran_names[k], 0.0))[:2])
    if len(ran) > len(top):
        more = len(ran) - len(top)
        out.append(" · ".join(ran[k] for k in top) + f" · {more} more " + sum_)
    return [*out, f"frame <b>{total:.1f} ms</b>{times}"]


def stages_html(stats: dict) -> str:
    """The fullest stage line (every stage, the skipped ones struck through)."""
    return stages_variants(stats)[0]


def counts_variants(stats: dict) -> list[str]:
    """The triangle and pixel counts, fullest first."""
    if not stats:
        return [""]
    culled = stats.get("triangles_culled_backface", 0) + stats.get("triangles_culled_frustum", 0)
    hidden = stats.get("triangles_culled_hidden", 0)
    skipped = f" · {hidden:,} hidden" if hidden else ""
    tris = f"{stats.get('triangles', 0):,} tris"
    visible = f"{stats.get('triangles_visible', 0):,} visible"
    px = f"{stats.get('covered_pixels', 0):,} px"
    return [
        f"{tris} · {visible} · {culled:,} culled{skipped} · {px}",
        f"{tris} · {visible} · {px}",
        tris,
    ]


def counts_text(stats: dict) -> str:
    return counts_variants(stats)[0]


def object_variants(obj, index: int, count: int) -> list[str]:
    """The selected object's label, fullest first ("" for a scene of one object)."""
    if count <= 1:
        return [""]
    hidden = " (hidden)" if not obj.visible else ""
    name = html.escape(obj.name, quote=False)  # a name is the user's text, not markup
    return [
        f"object <b>{name}</b>{hidden} · {index + 1} of {count}",
        f"<b>{name}</b>{hidden} · {index + 1} of {count}",
        f"<b>{name}</b>{hidden} {index + 1}/{count}",
        f"<b>{index + 1}/{count}</b>",
    ]


class StatusPanel:
    """The labels of the main window's status bar, updated after each frame."""

    def __init__(self, bar: QStatusBar, scheduler):
        self.scheduler = scheduler
        self.stages = FitLabel()
        self.stages.setToolTip(
            "The last frame, stage by stage: amber = ran (milliseconds), "
            "grey and struck through = skipped because its inputs had not changed. "
            "A frame of seconds is numba compiling the kernels it needs, once."
        )
        self.counts = FitLabel()
        self.counts.setToolTip(
            "Triangles in the mesh; visible: won at least one pixel; culled: back faces "
            "(when culling is on) and triangles outside the view; hidden: the inside of a "
            "closed solid seen from outside, never rasterized because its own front faces "
            "cover it"
        )
        self.object = FitLabel()
        self.object.hint_variant = 1  # "teapot · 2 of 3": the stage times keep their room
        self.object.setToolTip(
            "The selected object: the Geometry and Shading panels edit it "
            "(the Objects panel, or . and , to choose another)"
        )
        self.object.hide()
        self.reference = QLabel("")
        self.fps = QLabel("idle")
        self.fps.setMinimumWidth(QFontMetrics(self.fps.font()).horizontalAdvance("000 fps") + 16)
        self.fps.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
        bar.addWidget(self.stages, 1)
        bar.addPermanentWidget(self.object)
        bar.addPermanentWidget(self.counts)
        bar.addPermanentWidget(self.reference)
        bar.addPermanentWidget(self.fps)
        # parented to the bar: a timer of its own would outlive the labels of a closed window
        self._idle = QTimer(bar, singleShot=True, interval=700)
        self._idle.timeout.connect(self._show_fps)
        self.last: dict = {}
        self.frames = 0

    def show_frame(self, stats: list[dict]) -> None:
        merged = merge_stats(stats)
        if merged:
            self.last = merged
            self.stages.set_variants(stages_variants(merged, first=self.frames == 0))
            self.counts.set_variants(counts_variants(merged))
            self.frames += 1
        self._show_fps()
        self._idle.start()  # one check after the motion stops, to say "idle"

    def show_object(self, obj, index: int, count: int) -> None:
        """Name the selected object (``index`` of ``count``); nothing for a single object."""
        self.object.setVisible(count > 1)
        self.object.set_variants(object_variants(obj, index, count))

    def show_reference(self, stats: dict | None) -> None:
        if stats:
            ms = stats.get("ms", 0.0)
            if ms < 1.0:
                hit = "cached"
            elif ms >= COMPILE_MS:
                hit = f"{_seconds(ms)} (first render)"
            else:
                hit = f"{ms:.0f} ms"
            self.reference.setText(f"VTK {hit}")

    def _show_fps(self) -> None:
        fps = self.scheduler.fps()
        self.fps.setText("idle" if fps is None else f"<b>{fps:.0f}</b> fps")
