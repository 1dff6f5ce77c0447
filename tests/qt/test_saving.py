"""Saving: the shipped presets are read-only to the app; Save and Export use the user's folder."""

from pathlib import Path

import pytest
from PySide6.QtWidgets import QFileDialog

from tests.qt.helpers import settle
from viewer.assets import SCENES
from viewer.qt.main_window import is_shipped

PRESET = SCENES / "04_mach_bands.toml"


@pytest.fixture
def dialog(monkeypatch):
    """QFileDialog.getSaveFileName replaced: records where it starts, answers from a list."""
    calls: list[str] = []
    answers: list[str] = []

    def ask(_parent, _title, start, _filter, *args, **kwargs):
        calls.append(start)
        return (answers.pop(0) if answers else "", "")

    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(ask))
    return calls, answers


def test_save_of_a_shipped_preset_goes_to_the_user_folder(make_window, errors, dialog, user_folder):
    calls, answers = dialog
    original = PRESET.read_bytes()
    w = make_window()
    assert w.open_path(PRESET)
    settle(w)
    target = user_folder / PRESET.name
    answers.append(str(target))  # the teacher presses Enter: the offered path
    assert w.save()  # Ctrl+S
    assert Path(calls[0]) == target and not is_shipped(calls[0])
    assert PRESET.read_bytes() == original  # the preset is untouched
    assert target.is_file() and w.controller.path == target.resolve()
    # the next Ctrl+S writes over the user's own copy, without asking
    w.controller.apply({"material": {"shininess": 20.0}})
    assert w.save()
    assert len(calls) == 1 and "shininess = 20.0" in target.read_text()
    assert not errors


def test_a_path_inside_assets_is_refused_with_a_message(make_window, errors, dialog, tmp_path):
    calls, answers = dialog
    original = PRESET.read_bytes()
    w = make_window()
    assert w.open_path(PRESET)
    answers += [str(PRESET), str(tmp_path / "mine.toml")]  # over the preset, then elsewhere
    assert w.save_dialog()  # Save As
    assert PRESET.read_bytes() == original
    assert len(errors) == 1 and "read-only" in errors[0][0]
    assert "your own folder" in errors[0][1]
    assert not is_shipped(calls[1])  # asked again, in the user's folder
    assert (tmp_path / "mine.toml").is_file()
    # the direct call is refused too, and writes nothing
    new = SCENES / "never-written.toml"
    assert not w.save_scene(new)
    assert not new.exists() and len(errors) == 2


def test_save_and_export_start_in_the_remembered_user_folder(
    make_window, dialog, user_folder, tmp_path
):
    _calls, answers = dialog
    w = make_window()
    assert w.save_target() == user_folder / "scene.toml"
    assert w.export_folder() == user_folder  # not the repository's screenshots/
    assert user_folder.is_dir()  # made on first use
    elsewhere = tmp_path / "lectures"
    elsewhere.mkdir()
    answers.append(str(elsewhere / "monday"))
    assert w.save_dialog()
    assert (elsewhere / "monday.toml").is_file()  # the suffix added
    w.controller.path = None  # a new scene: Save As starts where the last save went
    assert w.save_target() == elsewhere / "scene.toml"
