"""The Code dock: the textbook function of the model on show, and the inspected pixel's lines."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtGui import QTextCursor
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from tests.qt.helpers import point, settle
from viewer.analysis import codetrace
from viewer.qt.actions import ACTIONS
from viewer.qt.code import CodePanel

SCENE = {"mesh": {"resolution": 16}, "render": {"shading": "phong"}}


def dock(w) -> CodePanel:
    return next(p for p in w.panels if isinstance(p, CodePanel))


def open_dock(w) -> CodePanel:
    QTest.keyClick(w, Qt.Key_C)
    settle(w)
    d = dock(w)
    assert d.isVisible() and w.actions_["code"].isChecked()
    return d


def inspect_centre(w, d):
    vp = w.page.viewports()[0]
    QTest.keyClick(w, Qt.Key_I)
    width, height = w.controller.scene.config.render.size
    x, y = int(0.45 * width), int(0.42 * height)
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, point(vp, x + 0.5, y + 0.5))
    settle(w)
    d.flush()  # the trace waits DEBOUNCE_MS after the last change; no waiting in a test
    return x, y


def test_the_dock_follows_the_shading_model_keys(make_window):
    w = make_window(SCENE)
    d = open_dock(w)
    assert d.current().name == "phong"
    assert d.view.toPlainText().startswith("def phong(")
    QTest.keyClick(w, Qt.Key_2)
    settle(w)
    assert d.current().name == "gouraud" and d.view.toPlainText().startswith("def gouraud(")
    names = [d.picker.itemData(i) for i in range(d.picker.count())]
    assert names[:2] == ["gouraud", "scanline"] and "fragments" in names
    QTest.keyClick(w, Qt.Key_1)
    settle(w)
    assert d.view.toPlainText().startswith("def flat(")
    QTest.keyClick(w, Qt.Key_3)
    settle(w)
    assert d.view.toPlainText().startswith("def phong(")
    # B: the specular term's title follows the illumination model
    QTest.keyClick(w, Qt.Key_B)
    settle(w)
    assert "Blinn" in d.picker.itemText(d.picker.findData("specular"))
    # C again closes it, and the action says so
    QTest.keyClick(w, Qt.Key_C)
    settle(w)
    assert not d.isVisible() and not w.actions_["code"].isChecked()


def test_an_inspected_pixel_marks_the_lines_it_ran(make_window):
    w = make_window(SCENE)
    d = open_dock(w)
    assert d.view.marked == set()
    x, y = inspect_centre(w, d)
    insp = w.tools.inspector.inspection
    assert insp.covered and d.trace is not None and (d.trace.x, d.trace.y) == (x, y)
    header = d.header.text()
    assert f"Pixel ({x}, {y})" in header and f"triangle {insp.source}" in header
    assert "light 1 (directional)" in header
    # the pixel's own lines of phong(): the loop over its pixels and the write
    marked = d.view.marked_text()
    assert any("image[r, c] = to_8bit" in s for s in marked)
    assert any("for r, c, A_X in scanline" in s for s in marked)
    # values at the ends of the lines: the pixel written, the colour the textbook made
    notes = " ".join(d.view.notes.values())
    rgb = ", ".join(str(int(v)) for v in d.trace.color)
    assert f"image[y, x] = ({rgb})" in notes
    # the textbook's pixel is the fast renderer's, within one level
    image = w.page.viewports()[0].image_array()
    assert np.max(np.abs(d.trace.color.astype(int) - image[y, x].astype(int))) <= 1
    # the illumination model: N.L marked with its value, the specular line for a lit light
    d.select("illuminate")
    marked = d.view.marked_text()
    nl = insp.pixel.lights[0].NdotL
    assert any("NL = N @ L" in s for s in marked)
    assert any(s.strip().startswith("S = specular(") for s in marked) == (nl > 0)
    assert any(f"NL = {nl:.4g}" in v for v in d.view.notes.values())
    # the listing of every shown function says how many of its lines ran
    assert "lines ran" in d.picker.itemText(d.picker.currentIndex())


def test_the_code_is_read_only_and_copies(make_window):
    w = make_window(SCENE)
    d = open_dock(w)
    v = d.view
    before = v.toPlainText()
    assert v.isReadOnly()
    v.setFocus()
    QTest.keyClicks(v, "xyz")
    QTest.keyClick(v, Qt.Key_Delete)
    assert v.toPlainText() == before
    # Copy with nothing selected: the whole function, exactly as in textbook.py
    d.copy()
    assert QApplication.clipboard().text() == codetrace.listing("phong", "").text == before
    # a selection copies just that (Ctrl+C, as in any text field)
    cursor = v.textCursor()
    cursor.movePosition(QTextCursor.Start)
    cursor.movePosition(QTextCursor.EndOfLine, QTextCursor.KeepAnchor)
    v.setTextCursor(cursor)
    QApplication.clipboard().clear()
    QTest.keyClick(v, Qt.Key_C, Qt.ControlModifier)
    assert QApplication.clipboard().text() == before.splitlines()[0]


def test_the_dock_waits_while_hidden_and_grows_in_presentation_mode(make_window):
    w = make_window(SCENE)
    d = dock(w)
    assert not d.isVisible()
    w.tools.mode.set("inspect")
    width, height = w.controller.scene.config.render.size
    w.tools.inspector.inspect(int(0.45 * width), int(0.42 * height))
    settle(w)
    d.flush()
    assert d.trace is None  # nothing traced for a closed dock
    d = open_dock(w)
    d.flush()
    assert d.trace is not None and d.view.marked
    size = d.view.font().pointSizeF()
    w.set_presentation(True)
    settle(w)
    w.toggle_code(True)  # presentation put the docks away; C brings this one back
    settle(w)
    assert d.isVisible() and d.view.font().pointSizeF() > 1.3 * size
    assert d.view.font().fixedPitch() or "mono" in d.view.font().family().lower()
    w.set_presentation(False)
    settle(w)
    assert abs(d.view.font().pointSizeF() - size) < 1e-6


def test_the_shortcut_is_not_taken_twice():
    keys = [a.shortcut for a in ACTIONS if a.shortcut]
    assert keys.count("C") == 1
    assert len(keys) == len(set(keys))
