"""The intensity-profile dock: the profile line's luminance (or R, G, B) plotted with pyqtgraph.

The line is placed with the Profile tool (P) or by the scene
(``view.profile``); :func:`viewer.analysis.profile.sample_line` reads it
from the software renderer's current frame. Plotted, against the distance
along the line in pixels:

* the current model, thick, and optionally the other two models sampled
  from the same G-buffer (one shade stage each, so this stays cheap);
* the triangle edges the line crosses, as vertical lines (dashed: an edge
  between two triangles; faint: the silhouette);
* the perceived brightness of the current model's luminance, from the
  difference-of-Gaussians lateral-inhibition model of
  :mod:`viewer.analysis.perception` (its surround width, centre width and
  strength are set here and shared with the Mach-band view);
* underneath, the first derivative dY/ds of each model (exact, not from
  the 8-bit staircase): Gouraud's is a staircase whose steps sit exactly on
  the edges, which is where the eye sees Mach bands.

The title line sums up each model's edges: the largest slope break
[dY/ds] and value jump [Y] over the crossed edges. The profile is sampled
after each displayed frame (so it follows a light drag, an orbit or the
line being dragged at the frame rate, never more often) and only while
the dock is visible; moving the mouse over the plot marks the same point
on the line in the views.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np
from PySide6.QtCore import QEvent, Qt, QTimer
from PySide6.QtWidgets import (
    QApplication,
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSizePolicy,
    QVBoxLayout,
    QWidget,
)

from ...scene.schema import Shading
from .. import plots
from ..panels.base import BottomPanel, register_panel
from ..widgets import LabeledSlider

CHANNELS = (
    ("luminance", "Luminance Y"),
    ("r", "Red"),
    ("g", "Green"),
    ("b", "Blue"),
    ("rgb", "R, G and B"),
)
DRAG_INTERVAL_MS = 30.0  # the plot's fastest update while a drag is on (the view: every frame)
Y_LABELS = {"luminance": "Y", "r": "R", "g": "G", "b": "B", "rgb": "R, G, B"}
#: what ``profile_plots.build_plot_area`` sets on the panel
PLOT_ATTRIBUTES = frozenset(
    "glw heading legend plot dplot curves dcurves rgb perceived_curve zero edge_lines "
    "dedge_lines cursor_lines".split()
)


@register_panel
class ProfilePanel(BottomPanel):
    title = "Intensity profile"
    on_demand = True
    order = 60
    watches = ("view.profile", "view.overlays", "render.shading")

    def __init__(self, ctx):
        super().__init__(ctx)
        self._plots_built = False
        self.tools = ctx.window.tools
        self.profile = None
        self.sample_ms: deque[float] = deque(maxlen=240)  # sampling + plotting, per update
        self.updates = 0
        self._key = None
        self._style_key: tuple | None = ()
        self._heading_shown: tuple | None = None
        self._last_update = 0.0
        self._catch_up = QTimer(self, singleShot=True)
        self._catch_up.timeout.connect(self._catch_up_now)
        self._timer = QTimer(self, singleShot=True, interval=0)
        self._timer.timeout.connect(lambda: self.refresh(force=True))

        row = QHBoxLayout()
        row.setSpacing(10)
        row.addWidget(self._controls())
        row.addLayout(self._plots(), 1)
        self.body.addLayout(row, 1)
        self.tools.perception.changed.connect(self._on_perception)
        self.tools.mode.changed.connect(lambda _t: self._sync_tool())
        self.visibilityChanged.connect(self._on_visibility)
        self.sync(None)

    # -------------------------------------------------------------- widgets
    def _controls(self) -> QWidget:
        box = QWidget()
        box.setSizePolicy(QSizePolicy.Fixed, QSizePolicy.Preferred)
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.setSpacing(6)

        line = QHBoxLayout()
        self.draw_button = QPushButton("Draw line  [P]")
        self.draw_button.setCheckable(True)
        self.draw_button.setToolTip(
            "The Profile tool: drag across the software view to draw the line, drag its ends "
            "to move them; a click places a scanline"
        )
        self.draw_button.toggled.connect(self.tools.mode.set_profile)
        self.scanline_button = QPushButton("Middle row")
        self.scanline_button.setToolTip("The scanline through the middle of the image")
        self.scanline_button.clicked.connect(
            lambda: self.tools.line.scanline(self.tools.size()[1] // 2)
        )
        self.clear_button = QPushButton("Clear")
        self.clear_button.clicked.connect(self.tools.line.clear)
        for b in (self.draw_button, self.scanline_button, self.clear_button):
            line.addWidget(b)
        col.addLayout(line)

        grid = QGridLayout()
        grid.setVerticalSpacing(2)
        self.channel = QComboBox()
        for value, text in CHANNELS:
            self.channel.addItem(text, value)
        self.channel.setToolTip(
            "Luminance: Rec. 709 of the 8-bit values, Y = .2126R + .7152G + .0722B"
        )
        self.channel.currentIndexChanged.connect(lambda _i: self._replot())
        grid.addWidget(self.channel, 0, 0, 1, 3)
        self.models: dict[Shading, QCheckBox] = {}
        for i, m in enumerate(Shading):
            b = QCheckBox(plots.MODEL_NAMES[m])
            # the lecture's three by default; issue 20's two (below them) when asked
            b.setChecked(m in (Shading.FLAT, Shading.GOURAUD, Shading.PHONG))
            b.setStyleSheet(
                f"QCheckBox {{ color: {plots.MODEL_COLORS[m].name()}; font-weight: 600; }}"
            )
            b.toggled.connect(lambda _on: self._timer.start())
            grid.addWidget(b, 1 + i // 3, i % 3)
            self.models[m] = b
        self.edges = QCheckBox("Edges")
        self.edges.setToolTip("Vertical lines where the line crosses a triangle edge")
        self.derivative = QCheckBox("dY/ds")
        self.derivative.setToolTip("The first derivative along the line, levels per pixel")
        self.perceived = QCheckBox("Perceived")
        self.perceived.setToolTip(
            "Perceived brightness: the luminance through a difference-of-Gaussians "
            "lateral-inhibition model (centre minus k x surround, normalised)"
        )
        self.perceived.setStyleSheet(
            f"QCheckBox {{ color: {plots.PERCEIVED.name()}; font-weight: 600; }}"
        )
        for i, b in enumerate((self.edges, self.derivative, self.perceived)):
            b.setChecked(True)
            b.toggled.connect(lambda _on: self._replot())
            grid.addWidget(b, 3, i)  # under the models' two rows
        col.addLayout(grid)

        inh = QGroupBox("Lateral inhibition")
        inh.setToolTip(
            "Perceived = (G_σc − k G_σs) ∗ Y / (1 − k): a difference of Gaussians; the centre "
            "width σc is set in the Mach-band view (Ctrl+6)"
        )
        form = QVBoxLayout(inh)
        form.setSpacing(0)
        form.setContentsMargins(6, 2, 6, 2)
        self.surround = LabeledSlider(
            "σs", 1.5, 40.0, 1, log=True, label_width=22,
            tip="Inhibition (surround) width, pixels: how far the inhibition reaches",
        )  # fmt: skip
        self.strength = LabeledSlider(
            "k", 0.0, 0.95, 2, label_width=22, tip="Inhibition strength k in [0, 1)"
        )
        for s, name in ((self.surround, "surround"), (self.strength, "strength")):
            s.valueChanged.connect(lambda v, n=name: self.tools.perception.set(**{n: float(v)}))
            form.addWidget(s)
        self._show_perception(self.tools.perception.model)
        col.addWidget(inh)

        sbl = QGridLayout()
        sbl.setVerticalSpacing(2)
        self.slope_map = QCheckBox("Slope-break map on the view  [K]")
        self.slope_map.setToolTip(
            "Colour the software view where the intensity's slope jumps across a triangle "
            "edge (where Mach bands appear); flat shows its steps instead"
        )
        self.slope_map.toggled.connect(self.tools.slope_breaks.toggle)
        self.slope_kind = QComboBox()
        for value, text in (("auto", "auto"), ("slope", "slope breaks"), ("value", "value jumps")):
            self.slope_kind.addItem(text, value)
        self.slope_kind.setToolTip(
            "auto: value jumps for flat (it has no slopes), else slope breaks"
        )
        self.slope_kind.currentIndexChanged.connect(self._slope_style)
        self.slope_scale = QDoubleSpinBox()
        self.slope_scale.setRange(0.05, 100.0)
        self.slope_scale.setDecimals(2)
        self.slope_scale.setSingleStep(0.25)
        self.slope_scale.setPrefix("full at ")
        self.slope_scale.setValue(self.tools.slope_breaks.scale["slope"])
        self.slope_scale.setToolTip("Full colour at this slope break (levels per pixel)")
        self.slope_scale.valueChanged.connect(self._slope_style)
        sbl.addWidget(self.slope_map, 0, 0, 1, 2)
        sbl.addWidget(self.slope_kind, 1, 0)
        sbl.addWidget(self.slope_scale, 1, 1)
        col.addLayout(sbl)

        ex = QHBoxLayout()
        self.png_button = QPushButton("Export PNG...")
        self.png_button.setToolTip("The plot as an image (twice the on-screen size)")
        self.png_button.clicked.connect(self.export_png_dialog)
        self.csv_button = QPushButton("Export CSV...")
        self.csv_button.setToolTip(
            "Every sample: pixel, triangle, each model's values, derivative, perceived"
        )
        self.csv_button.clicked.connect(self.export_csv_dialog)
        ex.addWidget(self.png_button)
        ex.addWidget(self.csv_button)
        col.addLayout(ex)
        col.addStretch(1)
        return box

    def _plots(self) -> QVBoxLayout:
        lay = QVBoxLayout()
        lay.setSpacing(2)
        self._plot_layout = lay  # the plot area goes in on first use (_ensure_plots)
        self.readout = QLabel("")
        self.readout.setTextFormat(Qt.RichText)
        self.readout.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)  # clip, not widen
        self.hint = QLabel("")
        self.hint.setWordWrap(True)
        self.hint.setStyleSheet(f"color: {plots.theme.MUTED.name()};")
        lay.addWidget(self.readout)
        lay.addWidget(self.hint)
        return lay

    def _ensure_plots(self) -> None:
        """Build the pyqtgraph plots, once: when the dock is first shown or read.

        The dock starts hidden, and pyqtgraph is slow to import, so the
        window's first frame does not wait for it.
        """
        if self._plots_built:
            return
        self._plots_built = True
        from .plots import build_plot_area

        self._plot_layout.insertWidget(0, build_plot_area(self), 1)

    def __getattr__(self, name: str):
        # the plot widgets (self.plot, self.curves, ...) are built on first read
        if name in PLOT_ATTRIBUTES and not self.__dict__.get("_plots_built", True):
            self._ensure_plots()
            return getattr(self, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def style_axes(self) -> None:
        plots.style_plot(self.plot, "", "Y (levels)")
        plots.style_plot(self.dplot, "distance along the line (pixels)", "dY/ds")
        for p in (self.plot, self.dplot):
            p.getAxis("left").setWidth(int(5.5 * self.fontMetrics().averageCharWidth()) + 40)
        if self._plots_built:
            self.legend.setLabelTextSize(f"{QApplication.font().pointSizeF():.0f}pt")

    def _on_visibility(self, on: bool) -> None:
        if on:
            self._ensure_plots()
            self._timer.start()

    def changeEvent(self, event) -> None:
        super().changeEvent(event)
        if event.type() == QEvent.FontChange and self.__dict__.get("_plots_built"):
            self.style_axes()  # presentation mode: the axes grow with the type
            self._style_key = ()  # the legend's type too
            self._replot()  # the dock's height is the window's (viewer.qt.layout) to keep

    # ---------------------------------------------------------------- model
    def sync(self, changed) -> None:
        cur = self.controller.scene.config.render.shading
        for m, b in self.models.items():
            b.setEnabled(m is not cur)
            b.setToolTip(
                "The current model: always drawn, thick" if m is cur else f"Also plot {m.value}"
            )
        self.slope_map.blockSignals(True)
        self.slope_map.setChecked(self.tools.slope_breaks.enabled)
        self.slope_map.blockSignals(False)
        self._sync_tool()
        has = bool(self.controller.scene.config.view.profile)
        self.clear_button.setEnabled(has)
        if changed is None or "view.profile" in changed or "render.shading" in changed:
            self._timer.start()

    def _sync_tool(self) -> None:
        self.draw_button.blockSignals(True)
        self.draw_button.setChecked(self.tools.mode.tool == "profile")
        self.draw_button.blockSignals(False)

    def _show_perception(self, m) -> None:
        self.surround.set_value(m.surround)
        self.strength.set_value(m.strength)

    def _on_perception(self) -> None:
        self._show_perception(self.tools.perception.model)
        self._timer.start()

    def _slope_style(self, *_args) -> None:
        layer = self.tools.slope_breaks
        layer.kind = self.slope_kind.currentData()
        kind = "slope" if layer.kind == "auto" else layer.kind
        self.slope_scale.setToolTip(
            "Full colour at this slope break (levels per pixel)"
            if kind == "slope"
            else "Full colour at this value jump (levels)"
        )
        layer.scale[kind] = float(self.slope_scale.value())
        layer.restyle()

    def on_frame(self, _stats: dict) -> None:
        """After each frame; while a drag is on, at most every :data:`DRAG_INTERVAL_MS`.

        Sampling three models and repainting the plot costs about as much as
        the frame of a light drag itself; updating the plot at half the frame
        rate leaves the view at the full rate. A frame skipped here asks for
        another once the interval is over, so the plot always catches up.
        """
        if self.ctx.scheduler.interacting:
            wait = DRAG_INTERVAL_MS - 1e3 * (time.perf_counter() - self._last_update)
            if wait > 0.0:
                if not self._catch_up.isActive():
                    self._catch_up.start(max(1, int(wait + 0.5)))
                return
        self.refresh()

    def _catch_up_now(self) -> None:
        """The update a fast frame skipped; if another frame is on its way, it brings it."""
        if self.ctx.scheduler.frame_due:
            return
        self.refresh()

    def overlay_models(self) -> list[Shading]:
        cur = self.controller.scene.config.render.shading
        return [m for m, b in self.models.items() if m is not cur and b.isChecked()]

    @property
    def catching_up(self) -> bool:
        """An update a fast frame skipped is waiting for its time (see :meth:`on_frame`)."""
        return self._catch_up.isActive()

    @property
    def sampled_scene_key(self) -> tuple | None:
        """The :func:`~viewer.analysis.keys.scene_key` the curves on show were sampled
        for; None when nothing is (the dock hidden or never filled)."""
        return None if self._key is None else self._key[0]

    def refresh(self, force: bool = False) -> bool:
        """Sample the line again if anything it shows changed; True if it did."""
        from ...analysis.keys import scene_key
        from ...analysis.profile import sample_line

        if not self.isVisible():
            self._key = None  # sampled again when shown
            return False
        page = self.tools.page()
        if page is None or not self.tools.scene_viewports():
            return False  # the Mach-band view: no scene on show
        line = self.tools.line.pixels()
        cfg = self.controller.scene.config
        model = self.tools.perception.model
        key = (scene_key(cfg), line, tuple(self.overlay_models()), model)
        if key == self._key and not force:
            return False
        self._key = key
        if line is None:
            self.profile = self.tools.line.profile = None
            self._replot()
            return True
        t0 = time.perf_counter()
        r = self.controller.renderer
        self.profile = sample_line(
            r, line[:2], line[2:], overlays=self.overlay_models(), model=model
        )
        self.tools.line.profile = self.profile
        self._replot()
        self.sample_ms.append(1e3 * (time.perf_counter() - t0))
        self._last_update = time.perf_counter()
        self.updates += 1
        self.tools.repaint()  # the edge ticks on the line
        return True

    # ------------------------------------------------------------- plotting
    def _replot(self) -> None:
        """Show ``self.profile``. Per frame only the data and the positions change: pens,
        the legend and the heading are set again only when what is plotted changes."""
        prof = self.profile
        if prof is None or prof.n == 0:
            self._restyle(None)
            for c in self._all_curves():
                c.setData([], [])
            self.edge_lines.show([], [])
            self.dedge_lines.show([], [])
            self._set_heading("")
            self.hint.setText(
                "No profile line. Press <b>P</b> (or <i>Draw line</i>) and drag across the "
                "software view; a click picks a scanline."
                if prof is None
                else "The line lies outside the image."
            )
            return
        self.hint.setText("")
        ch = self.channel.currentData()
        d = prof.distance
        cur = prof.shading
        shown = [cur, *[m for m in prof.curves if m is not cur]]
        dplot_on = self.derivative.isChecked()
        self._restyle((ch, tuple(shown), self.perceived.isChecked(), dplot_on, prof.model))
        if ch == "rgb":
            for i, c in enumerate("rgb"):
                self.rgb[c].setData(d, prof.current.rgb[:, i])
        else:
            for m in shown:
                self.curves[m].setData(d, prof.curves[m].values(ch))
        if self.perceived.isChecked():
            self.perceived_curve.setData(d, prof.perceived)
        if dplot_on:
            for m in shown:
                self.dcurves[m].setData(d, prof.curves[m].derivative)
        e = prof.edges
        on = self.edges.isChecked()
        kinds = e.kind.tolist() if on else []
        dist = e.distance.tolist() if on else []
        self.edge_lines.show(dist, kinds)
        self.dedge_lines.show(dist if dplot_on else [], kinds)
        self.plot.setXRange(float(d[0]), float(d[-1]), padding=0.01)
        self._fit_y(prof, shown, ch, dplot_on)
        self._set_heading(self._heading(prof, shown))

    def _all_curves(self) -> list:
        return [*self.curves.values(), *self.dcurves.values(), *self.rgb.values(),
                self.perceived_curve]  # fmt: skip

    def _restyle(self, style) -> None:
        """Pens, legend and axis labels for ``style`` = (channel, models, perceived, dY/ds,
        model), or None for an empty plot; nothing to do if it is the one on show."""
        if style == self._style_key and self.legend.columnCount == self._legend_columns():
            return
        self._style_key = style
        self.legend.clear()
        self.legend.setColumnCount(self._legend_columns())
        for c in self._all_curves():
            c.setData([], [])
        if style is None:
            return
        ch, shown, perceived, dplot_on, model = style
        cur = shown[0]
        if ch == "rgb":
            for c in "rgb":
                self.rgb[c].setPen(plots.pen(plots.CHANNEL_COLORS[c], 2.5))
                self.legend.addItem(self.rgb[c], f"{c.upper()} ({cur.value})")
        else:
            for m in shown:
                self.curves[m].setPen(plots.pen(plots.MODEL_COLORS[m], 3.5 if m is cur else 2.0))
                self.curves[m].setZValue(10 if m is cur else 0)  # the current model on top
                self.legend.addItem(
                    self.curves[m], plots.MODEL_NAMES[m] + ("  (current)" if m is cur else "")
                )
        if perceived:
            self.perceived_curve.setPen(plots.pen(plots.PERCEIVED, 2.2, Qt.DashLine))
            self.perceived_curve.setZValue(20)
            self.legend.addItem(self.perceived_curve, f"perceived, σs {model.surround:g} px")
        for m in shown:
            self.dcurves[m].setPen(plots.pen(plots.MODEL_COLORS[m], 2.8 if m is cur else 1.6))
            self.dcurves[m].setZValue(10 if m is cur else 0)
        self.dplot.setVisible(dplot_on)
        self.plot.getAxis("bottom").setLabel("" if dplot_on else "distance along the line (pixels)")
        self.plot.setLabel("left", f"{Y_LABELS[ch]} (levels)")

    def _legend_columns(self) -> int:
        return 4 if self.glw.width() > 520 else 2

    def _fit_y(self, prof, shown, ch, dplot_on) -> None:
        """Y ranges that show the surface: its values and slopes, not the silhouettes'."""
        cov = prof.covered
        inside = cov & np.roll(cov, 1) & np.roll(cov, -1)  # not next to the background
        inside[[0, -1]] = False
        if ch == "rgb":
            ys = [prof.current.rgb.ravel()]
        else:
            ys = [prof.curves[m].values(ch) for m in shown]
        if self.perceived.isChecked() and inside.any():
            # the model over- and undershoots a step to black by half the range: those bands
            # run off the scale, the surface's stay on it
            ys.append(prof.perceived[inside])
        lo, hi = min(float(y.min()) for y in ys), max(float(y.max()) for y in ys)
        pad = 0.06 * (hi - lo) + 2.0
        self.plot.setYRange(lo - pad, hi + pad, padding=0.0)
        if not dplot_on:
            return
        # the derivative at a silhouette is the jump to the background, and flat's is a
        # spike at every step: both left off the scale
        smooth = [m for m in shown if m is not Shading.FLAT] or shown
        ds = [prof.curves[m].derivative[inside] for m in smooth]
        ds = [x for x in ds if x.size]
        if not ds:
            return
        # the 2nd to 98th percentile: Gouraud's staircase, not the dark rim's steep fall
        allv = np.concatenate(ds)
        lo = min(0.0, float(np.percentile(allv, 2)))
        hi = max(0.0, float(np.percentile(allv, 98)))
        pad = 0.25 * (hi - lo) + 0.05
        self.dplot.setYRange(lo - pad, hi + pad, padding=0.0)

    def _heading(self, prof, shown) -> str:
        """Two short lines: the line, then what each model does at the crossed edges."""
        inner = (prof.edges.before >= 0) & (prof.edges.after >= 0) & (prof.edges.kind == "edge")
        n_inner = int(np.count_nonzero(inner))
        length = prof.distance[-1] - prof.distance[0]
        first = (
            f"<b>{plots.MODEL_NAMES[prof.shading]}</b> · {prof.n} samples over {length:.0f} px"
            f" · <b>{n_inner}</b> triangle edge{'' if n_inner == 1 else 's'} crossed"
        )
        if not n_inner:
            return first
        # what each model does at an edge: flat steps, Gouraud and Phong bend
        parts = []
        for m in shown:
            c = prof.curves[m]
            color = plots.MODEL_COLORS[m].name()
            if m is Shading.FLAT:
                v = float(np.nanmax(np.abs(c.edge_value_jump[inner])))
                what = f"step <b>{v:.1f}</b>"
            else:
                v = float(np.nanmax(np.abs(c.edge_slope_break[inner])))
                what = f"Δslope <b>{v:.2f}</b>/px"
            parts.append(f"<span style='color:{color}'>{m.value} {what}</span>")
        return f"{first}<br>largest at an edge: " + " · ".join(parts)  # Δslope = [dY/ds]

    def _set_heading(self, html: str) -> None:
        size = f"{0.95 * QApplication.font().pointSizeF():.1f}pt"
        if (html, size) != self._heading_shown:  # a new text layout is not free
            self._heading_shown = (html, size)
            self.heading.setText(html, size=size)

    def hover(self, pos) -> None:
        prof = self.profile
        hit = None
        if prof is not None and prof.n:
            for p in (self.plot, self.dplot):
                if p.isVisible() and p.vb.sceneBoundingRect().contains(pos):
                    hit = p.vb.mapSceneToView(pos).x()
        if hit is None:
            for c in self.cursor_lines:
                c.hide()
            self.readout.setText("")
            if self.tools.line.cursor is not None:
                self.tools.line.cursor = None
                self.tools.repaint()
            return
        k = int(np.clip(np.searchsorted(prof.distance, hit), 0, prof.n - 1))
        if k > 0 and abs(prof.distance[k - 1] - hit) < abs(prof.distance[k] - hit):
            k -= 1
        for c in self.cursor_lines:
            c.setPos(float(prof.distance[k]))
            c.show()
        ch = self.channel.currentData()
        vals = []
        for m, c in prof.curves.items():
            color = plots.MODEL_COLORS[m].name()
            v = c.rgb[k] if ch == "rgb" else [c.values(ch)[k]]
            vals.append(
                f"<span style='color:{color}'>{m.value} {', '.join(f'{x:.0f}' for x in v)}</span>"
            )
        per = (
            f"<span style='color:{plots.PERCEIVED.name()}'>perceived {prof.perceived[k]:.1f}</span>"
        )
        self.readout.setText(
            f"s = {prof.distance[k]:.1f} px · pixel ({prof.col[k]}, {prof.row[k]}) · "
            + " · ".join(vals)
            + f" · {per} · dY/ds {prof.current.derivative[k]:+.2f}"
        )
        self.tools.line.cursor = (float(prof.x[k]), float(prof.y[k]))
        self.tools.repaint()

    # --------------------------------------------------------------- export
    def _default_path(self, suffix: str) -> Path:
        c = self.controller
        stem = c.path.stem if c.path else Path(c.object.mesh.source).stem
        shading = c.scene.config.render.shading.value
        return self.ctx.window.export_folder() / f"{stem}-profile-{shading}.{suffix}"

    def export_png(self, path) -> Path | None:
        """The plot (heading, curves, derivative) as PNG at twice its size, atomically."""
        from ...imageio import ExportError

        self.refresh(force=True)
        try:
            out = plots.export_plot_png(self.glw.scene(), path)
        except (ExportError, OSError) as e:
            self.ctx.window.show_error("Export failed", str(e))
            return None
        self.ctx.window.statusBar().showMessage(f"Exported the profile plot to {out}", 5000)
        return out

    def export_csv(self, path) -> Path | None:
        """Every sample of the profile (see :func:`viewer.analysis.export.profile_columns`)."""
        from ...analysis.export import write_profile_csv
        from ...imageio import ExportError

        self.refresh(force=True)
        if self.profile is None:
            self.ctx.window.show_error("Nothing to export", "Draw a profile line first (P).")
            return None
        try:
            out = write_profile_csv(path, self.profile)
        except (ExportError, OSError, ValueError) as e:
            self.ctx.window.show_error("Export failed", str(e))
            return None
        self.ctx.window.statusBar().showMessage(f"Exported {self.profile.n} samples to {out}", 5000)
        return out

    def export_png_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(
            self, "Export the profile plot", str(self._default_path("png")), "PNG (*.png)"
        )
        if path:
            self.export_png(path if path.lower().endswith(".png") else path + ".png")

    def export_csv_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(
            self, "Export the profile data", str(self._default_path("csv")), "CSV (*.csv)"
        )
        if path:
            self.export_csv(path if path.lower().endswith(".csv") else path + ".csv")
