"""The status bar: what the last frame cost, stage by stage, and what it skipped.

``geometry · normals · transform · raster · shade`` with the milliseconds
of each stage that ran (amber) and each stage that was skipped struck
through in grey (its inputs had not changed; the tooltip says so too),
then triangles drawn and culled, covered pixels, the reference's time,
and frames per second while something moves ("idle" when nothing does:
nothing renders then).
"""

from __future__ import annotations

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QLabel, QStatusBar

from ..render.pipeline import STAGES
from . import theme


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


def stages_html(stats: dict) -> str:
    if not stats:
        return ""
    parts = []
    for s in STAGES:
        if s in stats.get("stages_run", ()):
            ms = stats["ms"].get(s, 0.0)
            parts.append(f"<span style='color:{theme.ACCENT.name()}'>{s} <b>{ms:.1f}</b></span>")
        else:
            parts.append(f"<span style='color:{theme.MUTED.name()}'><s>{s}</s></span>")
    total = stats.get("ms", {}).get("total", 0.0)
    n = stats.get("renders", 1)
    times = f" ×{n}" if n > 1 else ""
    return " · ".join(parts) + f" &nbsp;=&nbsp; <b>{total:.1f} ms</b>{times}"


def counts_text(stats: dict) -> str:
    if not stats:
        return ""
    culled = stats.get("triangles_culled_backface", 0) + stats.get("triangles_culled_frustum", 0)
    hidden = stats.get("triangles_culled_hidden", 0)
    skipped = f" · {hidden:,} hidden" if hidden else ""
    return (
        f"{stats.get('triangles', 0):,} tris · {stats.get('triangles_visible', 0):,} visible"
        f" · {culled:,} culled{skipped} · {stats.get('covered_pixels', 0):,} px"
    )


class StatusPanel:
    """The labels of the main window's status bar, updated after each frame."""

    def __init__(self, bar: QStatusBar, scheduler):
        self.scheduler = scheduler
        self.stages = QLabel("")
        self.stages.setTextFormat(Qt.RichText)
        self.stages.setToolTip(
            "The last frame, stage by stage: amber = ran (milliseconds), "
            "grey and struck through = skipped because its inputs had not changed"
        )
        self.counts = QLabel("")
        self.counts.setToolTip(
            "Triangles in the mesh; visible: won at least one pixel; culled: back faces "
            "(when culling is on) and triangles outside the view; hidden: the inside of a "
            "closed solid seen from outside, never rasterized because its own front faces "
            "cover it"
        )
        self.reference = QLabel("")
        self.fps = QLabel("idle")
        self.fps.setMinimumWidth(90)
        self.fps.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
        bar.addWidget(self.stages, 1)
        bar.addPermanentWidget(self.counts)
        bar.addPermanentWidget(self.reference)
        bar.addPermanentWidget(self.fps)
        # parented to the bar: a timer of its own would outlive the labels of a closed window
        self._idle = QTimer(bar, singleShot=True, interval=700)
        self._idle.timeout.connect(self._show_fps)
        self.last: dict = {}

    def show_frame(self, stats: list[dict]) -> None:
        merged = merge_stats(stats)
        if merged:
            self.last = merged
            self.stages.setText(stages_html(merged))
            self.counts.setText(counts_text(merged))
        self._show_fps()
        self._idle.start()  # one check after the motion stops, to say "idle"

    def show_reference(self, stats: dict | None) -> None:
        if stats:
            hit = "cached" if stats.get("ms", 0.0) < 1.0 else f"{stats['ms']:.0f} ms"
            self.reference.setText(f"VTK {hit}")

    def _show_fps(self) -> None:
        fps = self.scheduler.fps()
        self.fps.setText("idle" if fps is None else f"<b>{fps:.0f}</b> fps")
