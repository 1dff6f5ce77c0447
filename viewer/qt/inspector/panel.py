"""The pixel-inspector dock: every quantity of the shading equation at the inspected pixel.

Pick a pixel with the Inspect tool (I) in the software or the reference
view. At the top, side by side: the software pixel, the VTK reference
pixel at the same place (read after the frame settles) and this
inspector's own float64 evaluation of the contract's equation, which
reproduces the software pixel within one level; then how the current
model arrives at it (Gouraud: the three vertex colours and their weights;
flat: one evaluation at the centroid; Phong: one at the pixel). Below, a
table of everything :meth:`viewer.analysis.inspector.Inspection.as_rows`
gives, grouped: the pixel, its triangle, the interpolation (barycentrics,
weights, depth, view and world position, N), and each model's
evaluation, light by light (L, R or H, N·L, R·V or N·H, S, the diffuse and
specular terms). Colour rows carry a swatch. The current model's groups
are expanded, the other two folded.

The values are evaluated again after every frame, so they follow a light
or material change; the CSV export writes the same rows
(:func:`viewer.analysis.export.write_inspection_csv`).
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import numpy as np
from PySide6.QtCore import QSize, Qt
from PySide6.QtGui import QColor, QFont, QFontDatabase, QIcon, QPixmap
from PySide6.QtWidgets import (
    QAbstractItemView,
    QApplication,
    QFileDialog,
    QFrame,
    QGridLayout,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QTreeWidget,
    QTreeWidgetItem,
)

from ...scene.schema import Shading
from .. import theme
from ..panels.base import Panel, register_panel
from ..plots import MODEL_NAMES

MIN_WIDTH = 430  # the dock: room for the quantity names and three vectors' worth of values
RGB8 = re.compile(r"\((\d+), (\d+), (\d+)\)$")
MODEL_GROUPS = {
    Shading.PHONG: "phong (pixel)",
    Shading.FLAT: "flat (centroid)",
    Shading.GOURAUD: "gouraud",
    Shading.HYBRID: "hybrid",
    Shading.FAST_PHONG: "fast phong",
}


def _hex(rgb8) -> str:
    return QColor(*[int(v) for v in rgb8]).name()


def swatch_html(rgb8, size: int = 18) -> str:
    """A coloured square for a QLabel (rich text)."""
    c = _hex(rgb8)
    return (
        f"<span style='background-color:{c}; color:{c}; border: 1px solid #111;'>"
        f"{'&nbsp;' * max(1, size // 5)}</span>"
    )


def _icon(rgb8) -> QIcon:
    pm = QPixmap(14, 14)
    pm.fill(QColor(*[int(v) for v in rgb8]))
    return QIcon(pm)


@register_panel
class InspectorPanel(Panel):
    title = "Pixel inspector"
    tab_title = "Inspector"
    on_demand = True
    order = 50
    watches = ()  # it follows the tools' inspection, not scene keys

    def __init__(self, ctx):
        super().__init__(ctx)
        self.tools = ctx.window.tools
        self._structure: list[tuple[str, str]] | None = None
        self._items: list[QTreeWidgetItem] = []

        self.hint = QLabel(
            "Press <b>I</b> (the Inspect tool) and click a pixel in either view; hold the "
            "button and move to scrub across pixels."
        )
        self.hint.setWordWrap(True)
        self.body.addWidget(self.hint)
        self.header = QLabel("")
        self.header.setTextFormat(Qt.RichText)
        self.header.setWordWrap(True)
        self.body.addWidget(self.header)
        self.compare = QFrame()
        self.compare.setObjectName("inspector-compare")
        self.compare.setStyleSheet(
            f"QFrame#inspector-compare {{ background: {theme.BASE.name()}; border-radius: 4px; }}"
        )
        grid = QGridLayout(self.compare)
        grid.setContentsMargins(8, 6, 8, 6)
        grid.setHorizontalSpacing(10)
        grid.setVerticalSpacing(3)
        self.swatches: dict[str, tuple[QLabel, QLabel]] = {}
        tips = {
            "software": "The software renderer's pixel, as on screen",
            "VTK": "The VTK reference's pixel at the same place (read after the frame settles)",
            "equation": "This inspector's float64 evaluation of the equation, rounded",
        }
        for i, name in enumerate(("software", "VTK", "equation")):
            head = QLabel(f"<b>{name}</b>")
            head.setAlignment(Qt.AlignCenter)
            head.setToolTip(tips[name])
            sw = QLabel("")
            sw.setFixedSize(56, 26)
            value = QLabel("")
            value.setAlignment(Qt.AlignCenter)
            grid.addWidget(head, 0, i, Qt.AlignCenter)
            grid.addWidget(sw, 1, i, Qt.AlignCenter)
            grid.addWidget(value, 2, i, Qt.AlignCenter)
            self.swatches[name] = (sw, value)
        self.notes = QLabel("")
        self.notes.setTextFormat(Qt.RichText)
        self.notes.setWordWrap(True)
        grid.addWidget(self.notes, 3, 0, 1, 3)
        self.body.addWidget(self.compare)
        self.how = QLabel("")
        self.how.setTextFormat(Qt.RichText)
        self.how.setWordWrap(True)
        self.body.addWidget(self.how)

        self.tree = QTreeWidget()
        self.tree.setColumnCount(2)
        self.tree.setHeaderLabels(["quantity", "value"])
        self.tree.setRootIsDecorated(True)
        self.tree.setUniformRowHeights(True)
        self.tree.setAlternatingRowColors(True)
        self.tree.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.tree.header().setSectionResizeMode(0, QHeaderView.ResizeToContents)
        self.tree.header().setSectionResizeMode(1, QHeaderView.Stretch)
        self.tree.setMinimumHeight(260)
        self.tree.setMinimumWidth(MIN_WIDTH - 30)
        mono = QFontDatabase.systemFont(QFontDatabase.FixedFont)
        mono.setPointSizeF(QApplication.font().pointSizeF() * 0.95)
        self.mono = mono
        self.body.addWidget(self.tree, 1)

        row = QHBoxLayout()
        self.copy_button = QPushButton("Copy")
        self.copy_button.setToolTip("Copy every row to the clipboard, tab-separated")
        self.copy_button.clicked.connect(self.copy)
        self.csv_button = QPushButton("Export CSV...")
        self.csv_button.clicked.connect(self.export_csv_dialog)
        self.clear_button = QPushButton("Clear")
        self.clear_button.clicked.connect(self.tools.inspector.clear)
        row.addWidget(self.copy_button)
        row.addWidget(self.csv_button)
        row.addStretch(1)
        row.addWidget(self.clear_button)
        self.body.addLayout(row)
        self.tools.inspector.changed.connect(self.show_inspection)
        self.visibilityChanged.connect(lambda on: on and self.show_inspection())
        self.show_inspection()

    def fit_width(self) -> int:
        need = max(super().fit_width(), MIN_WIDTH)
        self.setMinimumWidth(need)
        return need

    def sizeHint(self) -> QSize:
        return QSize(MIN_WIDTH + 40, 600)

    # ----------------------------------------------------------------- show
    def show_inspection(self) -> None:
        insp = self.tools.inspector.inspection
        has = insp is not None
        for w in (self.header, self.compare, self.how, self.copy_button, self.csv_button,
                  self.clear_button):  # fmt: skip
            w.setEnabled(has)
        self.hint.setVisible(not has)
        if not has:
            self.header.setText("")
            self._show_compare(None)
            self.how.setText("")
            self.tree.clear()
            self._structure = None
            return
        self.header.setText(self._header(insp))
        self._show_compare(insp)
        self.how.setText(self._how(insp))
        self._fill_tree(insp)

    def _header(self, insp) -> str:
        model = MODEL_NAMES[insp.shading]
        illum = "Blinn-Phong (N·H)" if insp.R_or_H_label == "H" else "Phong (R·V)"
        if not insp.covered:
            return f"<b>Pixel ({insp.x}, {insp.y})</b> · background · {model}"
        # in a scene of several objects, whose pixel it is
        several = self.controller.scene.config.objects and insp.object_name
        return (
            f"<b>Pixel ({insp.x}, {insp.y})</b>"
            + (f" · <b>{html.escape(insp.object_name)}</b>" if several else "")
            + f" · triangle {insp.source}"
            + (f" (clipped piece {insp.triangle})" if insp.triangle != insp.source else "")
            + f" · {'front' if insp.front else 'back'} face"
            + f"<br>{model} shading · {illum} illumination"
        )

    def _show_compare(self, insp) -> None:
        """The three pixels side by side, and how far apart they are."""
        cells = {"software": None, "VTK": None, "equation": None}
        if insp is not None:
            cells = {
                "software": insp.rendered,
                "VTK": insp.reference_pixel,
                "equation": insp.color_8bit,
            }
        for name, rgb in cells.items():
            sw, value = self.swatches[name]
            if rgb is None:
                sw.setStyleSheet(f"background: {theme.WINDOW.name()}; border: 1px dashed #777;")
                value.setText("<i>after the frame settles</i>" if insp is not None else "")
                continue
            sw.setStyleSheet(f"background: {_hex(rgb)}; border: 1px solid #111;")
            value.setText(f"<tt>{', '.join(str(int(v)) for v in rgb)}</tt>")
        if insp is None:
            self.notes.setText("")
            return
        sw8, eq8 = insp.rendered.astype(int), insp.color_8bit.astype(int)
        d_eq = int(np.max(np.abs(sw8 - eq8)))
        notes = [
            "255 I before rounding: <tt>"
            + ", ".join(f"{255 * v:.2f}" for v in insp.color)
            + "</tt>",
            f"{'✓' if d_eq <= 1 else '✗'} software vs equation: at most {d_eq} "
            f"level{'' if d_eq == 1 else 's'} apart",
        ]
        if insp.reference_pixel is not None:
            diff = sw8 - insp.reference_pixel.astype(int)
            notes.append(f"software − VTK: <tt>{', '.join(f'{v:+d}' for v in diff)}</tt>")
        self.notes.setText("<br>".join(notes))

    @staticmethod
    def _how(insp) -> str:
        if not insp.covered:
            return "The background colour: no triangle covers this pixel centre."
        here = " · ".join(
            f"{name} {swatch_html(c)} <tt>{', '.join(str(int(v)) for v in c)}</tt>"
            for name, c in (
                ("flat", insp.flat.color_8bit),
                ("Gouraud", insp.gouraud.color_8bit),
                ("Phong", insp.pixel.color_8bit),
            )
        )
        return InspectorPanel._how_model(insp) + f"<br>This pixel in each model: {here}"

    @staticmethod
    def _how_model(insp) -> str:
        m = insp.shading
        if m is Shading.HYBRID and insp.hybrid is not None:
            h = insp.hybrid
            how = InspectorPanel._how_of(Shading.GOURAUD if h.interpolated else Shading.PHONG, insp)
            return (
                f"<b>Hybrid</b> drew this triangle <b>{h.method}</b>: {h.why} (the bound of "
                "how far per-pixel Phong can depart from interpolating its exact corner "
                f"colours).<br>{how}"
            )
        if m is Shading.FAST_PHONG and insp.fast is not None:
            nl = ", ".join(f"{v:.3f}" for v in insp.fast.d)
            exact = ", ".join(f"{lt.NdotL:.3f}" for lt in insp.pixel.lights)
            return (
                "<b>Fast Phong</b> (Bishop and Weimer): N·L and R·V (or N·H) as quadratics over "
                "the triangle, stepped by forward differences, the power from a table: "
                f"{swatch_html(insp.fast.color_8bit)}; N·L {nl} here, exactly {exact} "
                f"(exact Phong {swatch_html(insp.pixel.color_8bit)})"
            )
        return InspectorPanel._how_of(m, insp)

    @staticmethod
    def _how_of(m, insp) -> str:
        if m is Shading.GOURAUD:
            g = insp.gouraud
            terms = " + ".join(
                f"{w:.3f} × {swatch_html(v.color_8bit)}"
                for w, v in zip(g.weights, g.vertices, strict=True)
            )
            return (
                "<b>Gouraud</b>: lit once per vertex (vertex normals), the clamped colours "
                f"mixed with the pixel's weights:<br>{terms} = {swatch_html(g.color_8bit)}"
            )
        if m is Shading.FLAT:
            return (
                "<b>Flat</b>: lit once for the whole triangle, at its centroid with the face "
                f"normal: {swatch_html(insp.flat.color_8bit)} for every pixel of it"
            )
        return (
            "<b>Phong</b>: the normal interpolated to this pixel and renormalised, lit here: "
            f"{swatch_html(insp.pixel.color_8bit)}"
        )

    @property
    def value_items(self) -> tuple[QTreeWidgetItem, ...]:
        """The tree's rows of values, one per row of ``Inspection.as_rows()``, in order."""
        return tuple(self._items)

    def _fill_tree(self, insp) -> None:
        rows = insp.as_rows(4)
        structure = [(g, q) for g, q, _v in rows]
        if structure != self._structure:
            self._build_tree(rows, insp.shading)
            self._structure = structure
        for item, (_g, q, v) in zip(self._items, rows, strict=True):
            item.setText(1, v)
            item.setToolTip(1, v)  # the whole value when the column is too narrow
            m = RGB8.search(v)
            if m and ("colour" in q or "pixel" in q):
                item.setIcon(1, _icon(m.groups()))

    def _build_tree(self, rows, current: Shading) -> None:
        self.tree.clear()
        self._items = []
        groups: dict[str, QTreeWidgetItem] = {}
        bold = QFont(self.tree.font())
        bold.setWeight(QFont.DemiBold)
        open_groups = {"pixel", "triangle", "interpolation", "texture", "bump"}
        open_groups.add(MODEL_GROUPS[current])
        if current is Shading.HYBRID:  # and the group of the method it chose here
            chosen = next((v for g, q, v in rows if g == "hybrid" and q == "method"), "")
            open_groups.add("gouraud" if "Gouraud" in chosen else "phong (pixel)")
        for g, q, _v in rows:
            parent = groups.get(g)
            if parent is None:
                top, _, sub = g.partition(" · ")
                root = groups.get(top)
                if root is None:
                    root = QTreeWidgetItem(self.tree, [top, ""])
                    root.setFont(0, bold)
                    root.setForeground(0, theme.ACCENT)
                    root.setFirstColumnSpanned(True)
                    root.setExpanded(top in open_groups)
                    groups[top] = root
                if sub:
                    parent = QTreeWidgetItem(root, [sub, ""])
                    parent.setFont(0, bold)
                    parent.setFirstColumnSpanned(True)
                    parent.setExpanded(top in open_groups)
                    groups[g] = parent
                else:
                    parent = root
            item = QTreeWidgetItem(parent, [q, ""])
            item.setFont(1, self.mono)
            self._items.append(item)

    # --------------------------------------------------------------- export
    def rows(self) -> list[tuple[str, str, str]]:
        insp = self.tools.inspector.inspection
        return [] if insp is None else insp.as_rows(6)

    def copy(self) -> None:
        text = "\n".join("\t".join(r) for r in [("group", "quantity", "value"), *self.rows()])
        QApplication.clipboard().setText(text)
        self.ctx.window.statusBar().showMessage("Copied the inspector's values", 3000)

    def export_csv(self, path) -> Path | None:
        from ...analysis.export import write_inspection_csv
        from ...imageio import ExportError

        insp = self.tools.inspector.inspection
        if insp is None:
            self.ctx.window.show_error(
                "Nothing to export", "Inspect a pixel first (I, then click)."
            )
            return None
        try:
            out = write_inspection_csv(path, insp)
        except (ExportError, OSError) as e:
            self.ctx.window.show_error("Export failed", str(e))
            return None
        self.ctx.window.statusBar().showMessage(f"Exported the inspector's values to {out}", 5000)
        return out

    def export_csv_dialog(self) -> None:
        insp = self.tools.inspector.inspection
        c = self.controller
        stem = c.path.stem if c.path else Path(c.object.mesh.source).stem
        name = f"{stem}-pixel-{insp.x}-{insp.y}.csv" if insp is not None else f"{stem}-pixel.csv"
        path, _ = QFileDialog.getSaveFileName(
            self,
            "Export the inspector's values",
            str(self.ctx.window.export_folder() / name),
            "CSV (*.csv)",
        )
        if path:
            self.export_csv(path if path.lower().endswith(".csv") else path + ".csv")
