"""Scenes of several objects in the app's files: open, save and reopen bit for bit."""

import numpy as np

from tests.conftest import write_obj
from tests.qt.helpers import settle, software
from viewer.assets import SCENES


def test_the_cornell_box_saves_and_reopens_exactly(make_window, tmp_path):
    w = make_window()
    assert w.open_path(SCENES / "cornell-box.toml")
    settle(w)
    image = software(w)
    assert len(w.controller.scene.config.objects) == 7
    cfg = w.controller.scene.config
    assert w.save_scene(tmp_path / "box.toml")
    assert (tmp_path / "box.toml").read_text().count("[[objects]]") == 7
    assert w.open_path(tmp_path / "box.toml")
    settle(w)
    assert w.controller.scene.config.objects == cfg.objects
    assert np.array_equal(software(w), image)


def test_an_objects_mesh_file_is_saved_relative_to_the_scene(make_window, tmp_path):
    mesh = write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    w = make_window()
    c = w.controller
    c.scene.set_objects([{"mesh": {"source": "sphere"}}, {"mesh": {"source": str(mesh)}}])
    settle(w)
    image = software(w)
    assert w.save_scene(tmp_path / "two.toml")
    assert 'source = "tri.obj"' in (tmp_path / "two.toml").read_text()
    assert w.open_path(tmp_path / "two.toml")
    settle(w)
    assert np.array_equal(software(w), image)


def test_opening_a_mesh_file_over_a_scene_of_objects_gives_its_one_object(make_window, tmp_path):
    mesh = write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    w = make_window()
    assert w.open_path(SCENES / "cornell-box.toml")
    settle(w)
    assert w.open_path(mesh)
    settle(w)
    cfg = w.controller.scene.config
    assert not cfg.objects and cfg.mesh.source == str(mesh.resolve())
    assert software(w).any()
