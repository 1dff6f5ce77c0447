"""Every control a lesson's text names is in the window opened on that lesson.

The lesson texts follow one convention: *italic* names a control (a
slider, a check box, a colour button: its label), **bold** names a choice
(a shading model, a combo entry, a radio button, a menu action) or a key
(**2**, **K**, **Ctrl+4**). This test opens each lesson as File > Open does
and looks every emphasised phrase up among the window's widgets, menus and
shortcuts; a control the text asks the student to move must also be
enabled. A lesson that names a control the window does not have fails
here, not in front of a class.
"""

from __future__ import annotations

import re

import pytest
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QAbstractButton,
    QComboBox,
    QGroupBox,
    QLabel,
    QWidget,
)

from tests.qt.helpers import settle
from viewer.assets import SCENES

LESSONS = sorted(SCENES.glob("[0-9][0-9]_*.toml"))


def emphasised(markdown: str) -> tuple[list[str], list[str]]:
    """(bold phrases, italic phrases) of a Markdown text."""
    bold = re.findall(r"\*\*(.+?)\*\*", markdown)
    rest = re.sub(r"\*\*(.+?)\*\*", " ", markdown)
    italic = re.findall(r"(?<!\w)\*(?!\s)(.+?)(?<!\s)\*(?!\w)", rest)
    return bold, italic


def normal(text: str) -> str:
    """Lower case, no mnemonic '&', no key hint in brackets, single spaces."""
    text = re.sub(r"\[[^\]]*\]", " ", text.replace("&", ""))
    return " ".join(text.lower().split()).rstrip(":")


def names(text: str, phrase: str) -> bool:
    """Whether ``text`` (a label) is ``phrase`` or starts with it as whole words."""
    t, p = normal(text), normal(phrase)
    return t == p or (t.startswith(p) and not t[len(p)].isalnum())


def controls(window) -> list[tuple[str, QWidget]]:
    """(label, the widget it controls) for every labelled control of the window."""
    out: list[tuple[str, QWidget]] = []
    for w in window.findChildren(QWidget):
        if isinstance(w, QAbstractButton) and w.text():
            out.append((w.text(), w))
        elif isinstance(w, QGroupBox) and w.title():
            out.append((w.title(), w))
        elif isinstance(w, QLabel) and w.text():
            # a form row's label controls its buddy; a labelled slider's, the slider
            out.append((w.text(), w.buddy() or w.parentWidget()))
    return out


def choices(window) -> list[str]:
    """Every entry the student can pick: combo items, buttons, menu actions."""
    out = [c.itemText(k) for c in window.findChildren(QComboBox) for k in range(c.count())]
    out += [b.text() for b in window.findChildren(QAbstractButton) if b.text()]
    out += [a.text() for a in window.findChildren(QAction) if a.text()]
    return out


def keys(window) -> set[str]:
    """The window's keyboard shortcuts, as Qt writes them ("Ctrl+4", "K", "2")."""
    out = set()
    for a in window.findChildren(QAction):
        for seq in a.shortcuts():
            out.add(seq.toString(QKeySequence.PortableText))
    return out


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_every_control_the_lesson_names_is_in_the_window(make_window, path):
    w = make_window()
    assert w.open_path(path)
    settle(w)
    bold, italic = emphasised(w.controller.scene.config.description)
    labelled = controls(w)
    for phrase in italic:
        found = [c for text, c in labelled if names(text, phrase)]
        assert found, f"{path.name}: no control labelled {phrase!r}"
        assert any(c.isEnabled() for c in found), f"{path.name}: {phrase!r} is disabled"
    picks, shortcuts = choices(w), keys(w)
    for phrase in bold:
        ok = phrase in shortcuts or any(names(text, phrase) for text in picks)
        assert ok, f"{path.name}: {phrase!r} is neither a choice nor a key of the window"


def test_the_convention_is_checked_on_a_text_that_breaks_it(make_window):
    """A control that does not exist is caught (the test is not vacuous)."""
    w = make_window()
    bold, italic = emphasised("Tick *gamma correction* and pick **Cook-Torrance**, then **K**.")
    assert italic == ["gamma correction"] and bold == ["Cook-Torrance", "K"]
    assert not any(names(text, "gamma correction") for text, _ in controls(w))
    assert not any(names(text, "Cook-Torrance") for text in choices(w))
    assert "K" in keys(w) and any(names(t, "resolution") for t, _ in controls(w))


KEY = re.compile(r"^(?:[A-Z0-9]|F\d{1,2}|Esc|(?:Ctrl|Shift)\+\S+)$")


def test_the_lecture_plan_names_only_controls_and_keys_the_window_has(make_window):
    """docs/CLASSROOM.md follows the lessons' convention: each *italic* control exists and
    is enabled in the window opened on the lesson of its step, each bold key is a shortcut."""
    plan = (SCENES.parent.parent / "docs" / "CLASSROOM.md").read_text(encoding="utf-8")
    steps = re.split(r"\n### ", plan)[1:]
    assert len(steps) == len(LESSONS)  # every lesson, once
    w = make_window()
    shortcuts = keys(w)
    for step in steps:
        preset = re.search(r"`(\d\d_\w+\.toml)`", step).group(1)
        assert w.open_path(SCENES / preset)
        settle(w)
        bold, italic = emphasised(step)
        labelled = controls(w)
        for phrase in italic:
            found = [c for text, c in labelled if names(text, phrase)]
            assert found, f"{preset}: no control labelled {phrase!r}"
            assert any(c.isEnabled() for c in found), f"{preset}: {phrase!r} is disabled"
        for phrase in bold:
            if KEY.match(phrase):
                assert phrase in shortcuts, f"{preset}: {phrase!r} is not a key of the window"
    assert {re.search(r"`(\d\d_\w+\.toml)`", st).group(1) for st in steps} == {
        p.name for p in LESSONS
    }
