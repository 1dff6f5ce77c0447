"""The Code dock: the textbook function behind the picture, and the lines a pixel ran.

It shows the source of :mod:`viewer.render.textbook` that draws what is on
screen (:func:`viewer.analysis.codetrace.listings`): the current shading
model's function first (keys 1/2/3 and the Shading panel switch it), then
the scanline algorithm, the rasterizer and the illumination model (B
switches Phong / Blinn-Phong), one at a time, picked in a list above the
code. Read-only; select and Ctrl+C, or Copy.

With a pixel inspected (the Inspect tool, I, and a click) it re-runs the
textbook for that pixel (:func:`viewer.analysis.codetrace.trace`): the
lines that ran are marked, each with the values it produced at the end of
the line, and a line at the top says which pixel, which triangle, which
lights. The trace waits until the dock is on screen and the pixel or the
scene has rested for :data:`DEBOUNCE_MS` (a light drag re-inspects the
pixel every frame; the trace comes when the hand stops), so it costs a
frame nothing.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, Qt, QTimer
from PySide6.QtWidgets import (
    QApplication,
    QComboBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
)

from ...analysis import codetrace
from ..panels.base import BottomPanel, register_panel
from .editor import CodeView

DEBOUNCE_MS = 150
SOURCE = "viewer/render/textbook.py"


def trace_key(renderer, insp) -> tuple:
    """Everything a trace depends on: the scene as rendered, the pixel and its model."""
    c = renderer.scene.config
    scene = (c.mesh, c.transform, c.objects, c.camera, c.lights, c.material, c.render)
    return (*scene, insp.x, insp.y, insp.source, insp.shading)


@register_panel
class CodePanel(BottomPanel):
    title = "Code: the textbook function behind the picture"
    tab_title = "Code"
    on_demand = True
    area = Qt.TopDockWidgetArea  # alone while the window builds its docks: see _to_the_bottom
    order = 70

    def __init__(self, ctx):
        super().__init__(ctx)
        self.inspector = ctx.window.tools.inspector  # the inspected pixel (qt/inspector/pixel.py)
        self.header = QLabel("")
        self.header.setTextFormat(Qt.RichText)
        self.header.setWordWrap(True)
        self.header.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.body.addWidget(self.header)
        row = QHBoxLayout()
        self.picker = QComboBox()
        self.picker.setToolTip(f"Which function of {SOURCE} to show")
        # as narrow as a few words: the longest title must not widen the window (a bottom
        # dock's minimum width is the window's)
        self.picker.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.picker.setMinimumContentsLength(24)
        self.picker.currentIndexChanged.connect(lambda _i: self._show_listing())
        self.copy_button = QPushButton("Copy")
        self.copy_button.setToolTip("Copy the selected lines, or the whole function")
        self.copy_button.clicked.connect(self.copy)
        row.addWidget(QLabel("Function"))
        row.addWidget(self.picker, 1)
        row.addWidget(self.copy_button)
        self.body.addLayout(row)
        self.view = CodeView()
        self.view.setMinimumHeight(160)
        self.body.addWidget(self.view, 1)
        self.listings: list[codetrace.Listing] = []
        self._models = None  # (shading, illumination) the listings are for
        self.trace: codetrace.PixelTrace | None = None
        self._traced_key = None
        self._timer = QTimer(self, singleShot=True, interval=DEBOUNCE_MS)
        self._timer.timeout.connect(self._retrace)
        self.inspector.changed.connect(self._schedule)
        self.visibilityChanged.connect(self._on_visible)
        self._apply_font()
        self.sync(None)
        QTimer.singleShot(0, self._to_the_bottom)

    def _to_the_bottom(self) -> None:
        """Under the views, beside the profile plot, not in a tab group with it.

        The window docks each panel in its ``area`` and tabs the docks of one
        area together; a tab group of two closed docks leaves tab bars behind
        that no one sees whole. So the dock is made alone at the top and moved.
        """
        w = self.ctx.window
        if w.dockWidgetArea(self) == Qt.TopDockWidgetArea and not self.isFloating():
            # (not where the last session's layout, restored by now, put it)
            w.addDockWidget(Qt.BottomDockWidgetArea, self, Qt.Horizontal)
        for p in w.panels:  # the profile plot opened while this is open: share the width too
            if p is not self and w.dockWidgetArea(p) == Qt.BottomDockWidgetArea:
                p.visibilityChanged.connect(lambda on: on and self.isVisible() and self._share())

    def changeEvent(self, event) -> None:
        super().changeEvent(event)
        if event.type() in (QEvent.FontChange, QEvent.StyleChange) and "view" in self.__dict__:
            # presentation mode: the code grows with the type. After the style sheet has
            # re-polished the dock (which puts back the font the view had)
            QTimer.singleShot(0, self._apply_font)

    def _apply_font(self) -> None:
        self.view.set_font_size(QApplication.font().pointSizeF())

    # ------------------------------------------------------------- model
    def _model(self) -> tuple:
        cfg = self.controller.scene.config
        insp = self.inspector.inspection
        shading = insp.shading if insp is not None else cfg.render.shading
        return shading, cfg.render.illumination

    def sync(self, changed: set[str] | None) -> None:
        """Follow the shading and illumination model; then re-trace (when shown)."""
        models = self._model()
        if models != self._models:
            self._models = models
            self.listings = codetrace.listings(*models)
            self.picker.blockSignals(True)
            self.picker.clear()
            for lst in self.listings:
                self.picker.addItem(f"{lst.name}()  —  {lst.title}", lst.name)
            self.picker.setCurrentIndex(0)  # the shading model's own function
            self.picker.blockSignals(False)
            self._show_listing()
        self._schedule()

    def _on_visible(self, on: bool) -> None:
        if on:
            self.sync(None)
            self._share()
        self._sync_action()

    def _share(self) -> None:
        """Opened beside the profile plot: half the width each (the plot needs its controls)."""
        w = self.ctx.window
        if w.dockWidgetArea(self) != Qt.BottomDockWidgetArea or self.isFloating():
            return
        others = [
            p for p in w.panels
            if p is not self and p.isVisible() and not p.isFloating()
            and w.dockWidgetArea(p) == Qt.BottomDockWidgetArea
        ]  # fmt: skip
        if others:
            half = max(1, (self.width() + sum(p.width() for p in others)) // (len(others) + 1))
            w.resizeDocks([*others, self], [half] * (len(others) + 1), Qt.Horizontal)

    def _sync_action(self) -> None:
        a = getattr(self.ctx.window, "actions_", {}).get("code")
        if a is not None:
            a.blockSignals(True)
            a.setChecked(not self.isHidden())
            a.blockSignals(False)

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self._sync_action()  # also when the window restores the dock from its settings

    def hideEvent(self, event) -> None:
        super().hideEvent(event)
        self._sync_action()

    def current(self) -> codetrace.Listing | None:
        i = self.picker.currentIndex()
        return self.listings[i] if 0 <= i < len(self.listings) else None

    def select(self, name: str) -> None:
        """Show textbook function ``name`` (one of the listed)."""
        i = self.picker.findData(name)
        if i < 0:
            raise ValueError(f"the Code dock does not list {name!r} for this model")
        self.picker.setCurrentIndex(i)

    # ------------------------------------------------------------- trace
    def _schedule(self) -> None:
        if self._models != self._model():
            self.sync(None)  # the inspected view's model changed: other listings first
            return
        if not self.isVisible():
            return  # traced when shown
        insp = self.inspector.inspection
        if insp is None or not insp.covered:
            self._timer.stop()
            if self.trace is not None or self._traced_key is not None:
                self.trace, self._traced_key = None, None
                self._show_listing()
            self._show_header()
            return
        if trace_key(self.controller.renderer, insp) != self._traced_key:
            self._timer.start()  # again: the pixel or the scene is still moving

    def _retrace(self) -> None:
        insp = self.inspector.inspection
        if insp is None or not insp.covered or not self.isVisible():
            return
        renderer = self.controller.renderer
        key = trace_key(renderer, insp)
        try:
            self.trace = codetrace.trace(renderer.scene, insp.x, insp.y, insp.source, insp.shading)
        except ValueError:
            return  # the image is being resized: the next inspection tries again
        self._traced_key = key
        self._show_listing()

    def flush(self) -> None:
        """Trace now if a trace is due (tests; the timer does it otherwise)."""
        if self._timer.isActive():
            self._timer.stop()
            self._retrace()

    # -------------------------------------------------------------- show
    def _show_listing(self) -> None:
        lst = self.current()
        if lst is None:
            return
        self.view.show_source(lst.text, lst.first_line)
        t = self.trace
        if t is not None and t.covered:
            self.view.mark(t.lines(lst.name), codetrace.line_values(t, lst.name))
        self._show_header()
        self._label_picker()

    def _label_picker(self) -> None:
        t = self.trace
        for i, lst in enumerate(self.listings):
            ran = len(t.lines(lst.name)) if t is not None and t.covered else 0
            mark = f"   ·   {ran} lines ran" if ran else ""
            self.picker.setItemText(i, f"{lst.name}()  —  {lst.title}{mark}")

    def _show_header(self) -> None:
        insp, t, lst = self.inspector.inspection, self.trace, self.current()
        where = f"<b>{lst.name}()</b>, line {lst.first_line} of {SOURCE}" if lst else SOURCE
        if insp is None:
            self.header.setText(
                f"{where}: the code behind the picture. Inspect a pixel (I, then click) "
                "to mark the lines it runs and see their values."
            )
        elif not insp.covered:
            self.header.setText(
                f"Pixel ({insp.x}, {insp.y}): background. No triangle covers it, "
                f"so no shading code runs there. Showing {where}."
            )
        elif t is None or (t.x, t.y) != (insp.x, insp.y):
            self.header.setText(f"Pixel ({insp.x}, {insp.y}): tracing… Showing {where}.")
        else:
            self.header.setText(self._trace_header(t, where))

    def _trace_header(self, t: codetrace.PixelTrace, where: str) -> str:
        parts = [f"<b>Pixel ({t.x}, {t.y})</b>", f"triangle {t.source}"]
        if t.pieces > 1:
            parts[-1] += f" (piece {t.piece + 1} of {t.pieces}: cut by the clipper)"
        parts.append("front face" if t.front else "back face: N flipped (two-sided)")
        model = t.shading.label
        if t.method is not None and t.method is not t.shading:
            model += f" (this pixel: the textbook's {t.method.value})"
        parts.append(f"{model}, {t.illumination.value} illumination")
        parts += self._light_words(t)
        rgb = ", ".join(str(int(v)) for v in t.color)
        return (
            " · ".join(parts) + f"<br>Textbook colour ({rgb}). Marked: the lines of {where} "
            "this pixel ran, each with its values after it ran (| between repeated runs)."
        )

    def _light_words(self, t: codetrace.PixelTrace) -> list[str]:
        lights = self.controller.scene.config.lights
        where = {
            "flat": "at the centroid",
            "gouraud": "at the corners",
            "phong": "at the pixel",
        }[(t.method or t.shading).value]
        out = []
        for j, light in enumerate(lights):
            nl = [ev[j][1] for ev in t.lights if j < len(ev)]
            if not nl:
                continue
            lit = sum(n > 0 for n in nl)
            name = f"light {j + 1} ({light.kind.value})"
            if len(nl) == 1:
                state = "lit" if lit else "behind: skipped"
                out.append(f"{name}: N·L = {nl[0]:.3f} {where}, {state}")
            else:
                out.append(f"{name}: lit at {lit} of {len(nl)} corners")
        return out

    def copy(self) -> None:
        """The selection to the clipboard, or the whole function if nothing is selected."""
        cursor = self.view.textCursor()
        text = cursor.selectedText().replace("\u2029", "\n") if cursor.hasSelection() else ""
        QApplication.clipboard().setText(text or self.view.toPlainText())
