"""Scenes of several objects in the app: the selected object, the Objects panel, undo, files.

The panels that edit "the mesh", "the transform" and "the material" edit
the selected object of a scene with ``[[objects]]`` (the controller
routes their partials), and reach ``scene.update`` with exactly the
partials they always sent in a classic scene.
"""

import tomllib
from dataclasses import replace

import numpy as np
import pytest
from PySide6.QtCore import Qt

from tests.qt.helpers import settle
from viewer.qt.panels import GeometryPanel, ObjectsPanel, ShadingPanel
from viewer.qt.statusbar import FitLabel
from viewer.render.transform import model_matrix
from viewer.scene import Scene, load_scene
from viewer.scene.navigation import project
from viewer.scene.schema import MaterialConfig, to_dict
from viewer.scene.sources import load_mesh

TWO = {
    "title": "Two",
    "objects": [
        {"name": "floor", "mesh": {"source": "floor"}, "transform": {"translate": [0, -1, 0]}},
        {"name": "ball", "mesh": {"source": "sphere", "resolution": 12},
         "material": {"color": [0.2, 0.4, 0.9]}},
    ],
}  # fmt: skip


def object_points(cfg, i: int) -> np.ndarray:
    """The world vertices of object ``i``."""
    obj = cfg.effective_objects[i]
    m = model_matrix(obj.transform)
    return load_mesh(obj.mesh).positions @ m[:3, :3].T + m[:3, 3]


def updates(scene: Scene) -> list:
    """Every partial that reaches ``scene.update`` from now on."""
    seen: list = []
    original = scene.update

    def update(partial):
        seen.append(partial)
        return original(partial)

    scene.update = update
    return seen


def test_a_classic_scene_gets_exactly_the_partials_it_always_got(make_window):
    w = make_window()
    c = w.controller
    seen = updates(c.scene)
    shading, geometry = w.panel(ShadingPanel), w.panel(GeometryPanel)
    shading.sliders["diffuse"].valueChanged.emit(0.5)
    shading.color.colorChanged.emit((0.1, 0.2, 0.3))
    geometry.translate.valueChanged.emit((0.5, 0.0, 0.0))
    geometry.resolution.valueChanged.emit(20.0)
    assert seen == [
        {"material": {"diffuse": 0.5}},
        {"material": {"color": [0.1, 0.2, 0.3]}},
        {"transform": {"translate": [0.5, 0.0, 0.0]}},
        {"mesh": {"resolution": 20}},
    ]
    cfg = c.scene.config
    assert not cfg.has_objects and cfg.material.diffuse == 0.5 and cfg.mesh.resolution == 20
    assert c.object.name == "object 1" and c.object.material == cfg.material
    # one object: the panel lists it, and nothing says "of object 1"
    panel = w.panel(ObjectsPanel)
    assert panel.list.count() == 1 and not panel.remove_button.isEnabled()
    assert not shading.material_of.isVisible() and geometry.mesh_box.title() == "Mesh"
    assert w.status.object.isHidden() and "·" not in w.windowTitle().split("—")[1]
    # its one object is always shown: no box to hide it, V does nothing, the file stays classic
    assert panel.list.item(0).data(Qt.CheckStateRole) is None
    assert not w.actions_["object_visible"].isEnabled()
    assert not c.toggle_object_visible() and not c.scene.config.has_objects


def test_selecting_object_2_makes_the_panels_edit_only_it(make_window):
    w = make_window(TWO)
    c = w.controller
    panel, shading, geometry = w.panel(ObjectsPanel), w.panel(ShadingPanel), w.panel(GeometryPanel)
    assert [panel.list.item(k).text() for k in range(panel.list.count())] == ["floor", "ball"]
    selected = []
    c.object_selected.connect(selected.append)
    panel.list.setCurrentRow(1)
    assert c.selected_object == 1 and selected == [1]
    # the other panels show the ball's values
    assert shading.color.rgb() == pytest.approx((0.2, 0.4, 0.9), abs=1 / 255)
    assert geometry.source.currentData() == "sphere" and geometry.resolution.value() == 12
    assert "ball" in shading.material_of.text() and geometry.mesh_box.title() == "Mesh of ball"
    before = c.scene.config
    seen = updates(c.scene)
    shading.sliders["specular"].valueChanged.emit(0.25)
    assert seen == [{"objects": [{}, {"material": {"specular": 0.25}}]}]
    after = c.scene.config
    assert after.objects[1].material.specular == 0.25
    assert after.objects[0] == before.objects[0]  # the floor: untouched
    assert after.material == before.material  # the template: untouched
    assert after.objects[1].mesh == before.objects[1].mesh
    # the transform too, and the source
    geometry.translate.valueChanged.emit((1.5, 0.0, 0.0))
    assert c.scene.config.objects[1].transform.translate == (1.5, 0.0, 0.0)
    assert c.scene.config.objects[0].transform.translate == (0.0, -1.0, 0.0)
    assert c.open_source("cube")
    assert [o.mesh.source for o in c.scene.config.objects] == ["floor", "cube"]
    # back to the floor: the panels follow
    panel.list.setCurrentRow(0)
    assert geometry.source.currentData() == "floor"
    assert geometry.translate.value() == (0.0, -1.0, 0.0)
    assert shading.sliders["specular"].value() == pytest.approx(MaterialConfig().specular)


def test_the_visibility_box_hides_and_shows_an_object(make_window):
    w = make_window(TWO)
    c, panel = w.controller, w.panel(ObjectsPanel)
    changes = []
    c.changed.connect(changes.append)
    panel.list.item(1).setCheckState(Qt.Unchecked)
    assert [o.visible for o in c.scene.config.objects] == [True, False]
    assert changes[-1] == {"objects[1].visible"}
    assert panel.list.item(1).font().italic()  # a hidden one reads as such
    assert c.selected_object == 0  # ticking a box does not select
    c.select_object(1)
    settle(w)  # the status bar lays out its labels again
    assert "(hidden)" in w.status.object.shown_text()
    w.actions_["object_visible"].trigger()  # V shows it again
    assert c.scene.config.objects[1].visible
    assert panel.list.item(1).checkState() == Qt.Checked


def test_add_places_the_new_object_in_view_and_selects_it(make_window):
    w = make_window(TWO)
    c, panel = w.controller, w.panel(ObjectsPanel)
    texts = [a.text() for a in panel.add_menu.actions()]
    assert {"Sphere", "Cube", "Floor", "Torus", "Teapot"} <= set(texts)
    assert [a.text() for a in w.add_object_menu.actions()] == texts  # Edit > Add object too
    panel.add_menu.actions()[texts.index("Cube")].trigger()
    settle(w)
    cfg = c.scene.config
    assert [o.name for o in cfg.objects] == ["floor", "ball", "cube"]
    assert c.selected_object == 2 and panel.list.currentRow() == 2
    cube = cfg.objects[2]
    assert cube.mesh.source == "cube" and cube.material == cfg.material  # the template
    # beside the others, not inside them, and inside the view: the camera stepped back
    assert cube.transform.translate[0] > 1.5
    for i in (1, 2):  # the ball and the new cube, every vertex on screen
        xy, depth = project(cfg.camera, cfg.render.size, object_points(cfg, i))
        assert (depth > 0).all()
        assert (xy >= 0).all() and (xy <= cfg.render.size).all(), i
    # a second cube gets a name of its own; a floor goes under everything
    c.add_object("cube")
    c.add_object("floor")
    names = [o.name for o in c.scene.config.objects]
    assert names == ["floor", "ball", "cube", "cube 2", "floor 2"]
    floor = c.scene.config.objects[4]
    assert floor.transform.translate[1] == pytest.approx(-1.0)


def test_duplicate_and_remove(make_window, errors):
    w = make_window(TWO)
    c, panel = w.controller, w.panel(ObjectsPanel)
    c.select_object(1)
    panel.duplicate_button.click()
    objs = c.scene.config.objects
    assert [o.name for o in objs] == ["floor", "ball", "ball copy"]
    assert objs[2].material == objs[1].material and objs[2].mesh == objs[1].mesh
    assert objs[2].transform.translate != objs[1].transform.translate  # beside it, seen
    assert c.selected_object == 2
    panel.remove_button.click()
    assert [o.name for o in c.scene.config.objects] == ["floor", "ball"]
    assert c.selected_object == 1
    panel.remove_button.click()
    assert [o.name for o in c.scene.config.objects] == ["floor"]
    assert c.selected_object == 0 and not panel.remove_button.isEnabled()
    assert not w.actions_["remove_object"].isEnabled()
    assert not c.remove_object()  # the last one stays, with a message
    assert [o.name for o in c.scene.config.objects] == ["floor"]
    assert "at least one object" in errors[-1][1]


def test_rename_refuses_a_name_in_use_and_loses_nothing(make_window, errors):
    w = make_window(TWO)
    c, panel = w.controller, w.panel(ObjectsPanel)
    c.select_object(1)
    before = c.scene.config
    panel.name.setText("floor")
    panel.name.editingFinished.emit()
    assert errors and "must be unique" in errors[-1][1] and "floor" in errors[-1][1]
    assert c.scene.config == before and panel.name.text() == "ball"
    panel.name.setText("  ")
    panel.name.editingFinished.emit()
    assert "must not be empty" in errors[-1][1] and c.scene.config == before
    # in the list: double-click edits the item's text
    panel.list.item(1).setText("blue ball")
    assert c.scene.config.objects[1].name == "blue ball"
    assert panel.name.text() == "blue ball" and "blue ball" in w.windowTitle()
    panel.list.item(1).setText("floor")
    assert c.scene.config.objects[1].name == "blue ball"
    assert panel.list.item(1).text() == "blue ball"  # the refused name is not left shown


def test_a_classic_scene_becomes_a_scene_of_objects_by_adding_one(make_window):
    w = make_window({"mesh": {"source": "torus", "resolution": 12},
                     "material": {"color": [0.9, 0.9, 0.1]}})  # fmt: skip
    c = w.controller
    c.add_object("sphere")
    cfg = c.scene.config
    assert cfg.has_objects and [o.name for o in cfg.objects] == ["object 1", "sphere"]
    first = cfg.objects[0]
    assert first.mesh.source == "torus" and first.mesh.resolution == 12
    assert first.material.color == (0.9, 0.9, 0.1)
    c.undo()
    assert not c.scene.config.has_objects and c.scene.config.mesh.source == "torus"


def test_undo_and_redo_every_kind_of_edit(make_window):
    w = make_window(TWO)
    c, shading = w.controller, w.panel(ShadingPanel)
    start = c.scene.config
    assert not w.actions_["undo"].isEnabled()
    c.select_object(1)
    # a slider drag is one step
    shading.sliders["diffuse"].pressed.emit()
    for v in (0.1, 0.2, 0.3):
        shading.sliders["diffuse"].valueChanged.emit(v)
    shading.sliders["diffuse"].released.emit()
    assert len(c.history.undo_steps) == 1 and w.actions_["undo"].isEnabled()
    shading.sliders["diffuse"].pressed.emit()  # a second drag of the same slider: its own step
    shading.sliders["diffuse"].valueChanged.emit(0.4)
    shading.sliders["diffuse"].released.emit()
    assert len(c.history.undo_steps) == 2
    # navigation is not an edit
    from viewer.scene.navigation import orbit

    c.apply(orbit(c.scene.config.camera, 20.0, 0.0))
    orbited = c.scene.config.camera
    assert len(c.history.undo_steps) == 2
    c.set_object_visible(0, False)
    c.rename_object(1, "blue")
    c.add_object("torus")
    assert len(c.history.undo_steps) == 5
    w.actions_["undo"].trigger()  # the add, and the camera step it took
    assert [o.name for o in c.scene.config.objects] == ["floor", "blue"]
    assert c.selected_object == 1 and c.scene.config.camera == orbited
    c.undo()
    assert c.scene.config.objects[1].name == "ball"
    c.undo()
    assert c.scene.config.objects[0].visible
    c.undo()
    assert c.scene.config.objects[1].material.diffuse == pytest.approx(0.3)
    assert shading.sliders["diffuse"].value() == pytest.approx(0.3)  # the panel follows
    c.undo()
    cfg = c.scene.config
    assert cfg.objects == start.objects and cfg.camera == orbited  # the camera stays
    assert not c.undo() and not w.actions_["undo"].isEnabled()
    w.actions_["redo"].trigger()
    assert c.scene.config.objects[1].material.diffuse == pytest.approx(0.3)
    assert w.actions_["redo"].isEnabled()
    c.apply({"material": {"ambient": 0.2}})  # a new edit forgets what was undone
    assert not c.history.redo_steps and not w.actions_["redo"].isEnabled()


def test_opening_a_scene_starts_a_new_history_at_object_1(make_window, tmp_path):
    w = make_window(TWO)
    c = w.controller
    c.select_object(1)
    c.apply({"material": {"ambient": 0.3}})
    path = tmp_path / "one.toml"
    path.write_text('[mesh]\nsource = "cube"\n', encoding="utf-8")
    assert w.open_path(path)
    assert c.selected_object == 0 and not c.history.undo_steps
    assert w.panel(ObjectsPanel).list.count() == 1


def test_next_and_previous_object_keys(make_window):
    w = make_window(TWO)
    c = w.controller
    assert w.actions_["next_object"].shortcut().toString() == "."
    assert w.actions_["next_object"].isEnabled()
    w.actions_["next_object"].trigger()
    assert c.selected_object == 1
    w.actions_["next_object"].trigger()
    assert c.selected_object == 0  # round the list
    w.actions_["previous_object"].trigger()
    assert c.selected_object == 1
    assert w.panel(ObjectsPanel).list.currentRow() == 1


def test_a_scene_of_objects_saves_and_reopens_identically(make_window, tmp_path, user_folder):
    w = make_window(TWO)
    c = w.controller
    c.select_object(1)
    c.apply({"material": {"shininess": 64.0}, "transform": {"rotate": [0.0, 30.0, 0.0]}})
    c.add_object("teapot")
    c.set_object_visible(0, False)
    saved = c.scene.config
    user_folder.mkdir()
    path = user_folder / "two.toml"
    assert w.save_scene(path)
    text = path.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    assert [o["name"] for o in data["objects"]] == ["floor", "ball", "teapot"]
    assert "mesh" not in data and "transform" not in data
    c.apply({"material": {"shininess": 2.0}})
    assert w.open_path(path)
    assert c.scene.config == saved
    assert load_scene(path).config == saved  # headless too


def test_a_classic_scene_saves_as_it_always_did(make_window, user_folder):
    w = make_window({"mesh": {"source": "torus"}, "material": {"color": [0.5, 0.5, 0.5]}})
    c = w.controller
    c.apply({"material": {"diffuse": 0.4}})
    user_folder.mkdir()
    path = user_folder / "classic.toml"
    assert w.save_scene(path)
    text = path.read_text(encoding="utf-8")
    assert "objects" not in text
    from viewer.scene.scene import dumps_toml

    assert text == dumps_toml(to_dict(c.scene.config))
    assert load_scene(path).config == c.scene.config


def test_a_mesh_file_of_an_object_is_saved_relative_to_the_scene(make_window, user_folder):
    from viewer.assets import ASSETS

    mesh = user_folder / "meshes" / "tri.obj"
    mesh.parent.mkdir(parents=True)
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", encoding="utf-8")
    assert ASSETS.exists()
    w = make_window(TWO)
    c = w.controller
    c.select_object(1)
    ball = c.object
    assert c.open_object_mesh(mesh)  # Geometry's Open... among objects: this object's mesh
    cfg = c.scene.config
    assert [o.mesh.source for o in cfg.objects] == ["floor", str(mesh.resolve())]
    # where the ball was, as large: the triangle's bounding sphere onto the ball's
    from viewer.scene.camera import bounding_sphere

    centre, radius = bounding_sphere(object_points(cfg, 1))
    was_centre, was_radius = bounding_sphere(
        object_points(replace(cfg, objects=(cfg.objects[0], ball)), 1)
    )
    assert radius == pytest.approx(was_radius) and centre == pytest.approx(was_centre)
    path = user_folder / "with-file.toml"
    assert w.save_scene(path)
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    assert data["objects"][1]["mesh"]["source"] == "meshes/tri.obj"


@pytest.mark.parametrize("size", [(1280, 800), (1024, 768)])
def test_the_status_bar_names_the_selected_object_and_is_not_cut(make_window, size):
    w = make_window(TWO)
    c = w.controller
    c.add_object("teapot")
    c.rename_object(2, "the big teapot from Utah")
    w.resize(*size)
    settle(w)
    c.apply({"lights": [{"position": [2.0, 1.0, 3.0]}]})
    settle(w)
    lab = w.status.object
    assert lab.isVisible() and isinstance(lab, FitLabel)
    assert lab.fits(), (lab.shown_text(), lab.width())
    assert "3" in lab.shown_text()
    for other in (w.status.stages, w.status.counts):
        assert other.fits(), (other.shown_text(), other.width())
    if size[0] >= 1280:  # the object's name gives way: the stage line still names what ran
        assert "shade" in w.status.stages.shown_text()
    assert "the big teapot from Utah (3 of 3)" in w.windowTitle()
    c.select_object(0)
    assert "floor (1 of 3)" in w.windowTitle()


def test_help_lists_the_object_keys(make_window):
    from viewer.qt.dialogs import ShortcutsDialog

    w = make_window()
    dlg = ShortcutsDialog(w)
    rows = {dlg.table.item(r, 0).text(): dlg.table.item(r, 1).text()
            for r in range(dlg.table.rowCount())}  # fmt: skip
    assert rows["."] == "Next object" and rows[","] == "Previous object"
    assert rows["Ctrl+Z"] == "Undo" and rows["Ctrl+Shift+Z"] == "Redo"
    assert rows["V"].startswith("Show or hide")


def test_open_mesh_replaces_the_scene_but_geometry_open_replaces_the_object(
    make_window, tmp_path, monkeypatch
):
    from PySide6.QtWidgets import QFileDialog

    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", encoding="utf-8")
    w = make_window(TWO)
    c = w.controller
    c.select_object(1)
    asked = []

    def choose(_parent, title, *_args):
        asked.append(title)
        return str(mesh), ""

    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(choose))
    w.panel(GeometryPanel).open_button.click()  # among objects: the selected one's mesh
    assert asked == ["A mesh for ball"]
    assert [o.name for o in c.scene.config.objects] == ["floor", "ball"]
    assert c.scene.config.objects[1].mesh.source == str(mesh.resolve())
    assert w.panel(GeometryPanel).source.currentText() == "File: tri.obj"
    c.undo()
    assert c.scene.config.objects[1].mesh.source == "sphere"
    assert w.open_path(mesh)  # File > Open: the file is the scene's one object
    assert not c.scene.config.has_objects and c.selected_object == 0
    assert w.panel(ObjectsPanel).list.count() == 1
