"""The Texture panel: each control sets exactly its key of the selected object.

A classic scene gets the partials the Shading panel would send
(``{"material": {...}}``, ``{"mesh": {...}}``); a scene of several objects
gets them in the selected object's table, the others untouched. A bad
image or a mapping that leaves a texture without coordinates is refused
with a message and changes nothing.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from PySide6.QtWidgets import QFileDialog

from tests.qt.helpers import settle
from viewer.qt.actions import ACTIONS
from viewer.qt.panels import TexturePanel
from viewer.scene.schema import MaterialConfig, TextureFilter, UVMapping, diff

TWO = {
    "title": "Two",
    "objects": [
        {"name": "floor", "mesh": {"source": "floor"}, "transform": {"translate": [0, -1, 0]}},
        {"name": "ball", "mesh": {"source": "sphere", "resolution": 12},
         "material": {"texture": "checker", "bump": "bumps"}},
    ],
}  # fmt: skip
CLASSIC = {"mesh": {"resolution": 12}, "material": {"texture": "checker", "bump": "bumps"}}


def panel(w) -> TexturePanel:
    return w.panel(TexturePanel)


def choose(combo, value):
    """Pick an entry of a combo box as a user does (activated is emitted)."""
    i = combo.findData(value)
    assert i >= 0, value
    combo.setCurrentIndex(i)
    combo.activated.emit(i)


def updates(scene) -> list:
    """Every partial that reaches ``scene.update`` from now on."""
    seen: list = []
    original = scene.update

    def update(partial):
        seen.append(partial)
        return original(partial)

    scene.update = update
    return seen


# (id, action on the panel, the one key it changes, its section and value)
CONTROLS = [
    ("texture", lambda p: choose(p.texture, "uv-grid"), "material.texture",
     ("material", {"texture": "uv-grid"})),
    ("no-texture", lambda p: choose(p.texture, ""), "material.texture",
     ("material", {"texture": ""})),
    ("scale-u", lambda p: p.scale["u"].spin.setValue(4.0), "material.texture_scale",
     ("material", {"texture_scale": [4.0, 1.0]})),
    ("scale-v", lambda p: p.scale["v"].spin.setValue(3.0), "material.texture_scale",
     ("material", {"texture_scale": [1.0, 3.0]})),
    ("filter", lambda p: choose(p.filter, "nearest"), "material.texture_filter",
     ("material", {"texture_filter": "nearest"})),
    ("mapping", lambda p: choose(p.mapping, "cylindrical"), "mesh.uv",
     ("mesh", {"uv": "cylindrical"})),
    ("bump", lambda p: choose(p.bump, "ripples"), "material.bump",
     ("material", {"bump": "ripples"})),
    ("bump-height", lambda p: p.bump_height.spin.setValue(-0.05), "material.bump_height",
     ("material", {"bump_height": -0.05})),
    ("displace", lambda p: p.displace.click(), "material.displace",
     ("material", {"displace": True})),
]  # fmt: skip


@pytest.mark.parametrize(("act", "key", "partial"), [c[1:] for c in CONTROLS],
                         ids=[c[0] for c in CONTROLS])  # fmt: skip
def test_each_control_changes_exactly_its_key_of_the_selected_object(
    make_window, errors, act, key, partial
):
    w = make_window(TWO)
    w.controller.select_object(1)
    before = w.controller.scene.config
    seen = updates(w.controller.scene)
    act(panel(w))
    settle(w)
    assert not errors
    after = w.controller.scene.config
    assert diff(before, after) == {f"objects[1].{key}"}
    section, table = partial
    assert seen == [{"objects": [{}, {section: table}]}]


@pytest.mark.parametrize(("act", "key", "partial"), [c[1:] for c in CONTROLS],
                         ids=[c[0] for c in CONTROLS])  # fmt: skip
def test_a_classic_scene_gets_the_partials_the_shading_panel_would(
    make_window, errors, act, key, partial
):
    w = make_window(CLASSIC)
    before = w.controller.scene.config
    seen = updates(w.controller.scene)
    act(panel(w))
    assert not errors
    section, table = partial
    assert seen == [{section: table}]
    assert diff(before, w.controller.scene.config) == {key}
    assert not w.controller.scene.config.has_objects


def test_the_panel_shows_the_selected_objects_values(make_window):
    w = make_window(TWO)
    p, c = panel(w), w.controller
    assert p.texture.currentData() == "" and p.bump.currentData() == ""  # the floor
    assert not p.filter.isEnabled() and not p.bump_height.isEnabled()
    assert p.texture_box.title() == "Texture of floor"
    c.select_object(1)
    assert p.texture.currentData() == "checker" and p.bump.currentData() == "bumps"
    assert p.filter.isEnabled() and p.bump_height.isEnabled() and p.displace.isEnabled()
    assert p.filter.currentData() == TextureFilter.MIPMAP.value
    assert p.mapping.currentData() == UVMapping.AUTO.value
    assert p.bump_height.value() == pytest.approx(MaterialConfig().bump_height)
    assert p.texture_box.title() == "Texture of ball"
    assert "Per pixel" in p.where.text()  # the default Phong shading bumps per pixel
    c.apply({"render": {"shading": "gouraud"}})
    assert "Per vertex" in p.where.text()
    # an undo echoes into the controls
    p.scale["u"].spin.setValue(8.0)
    assert c.object.material.texture_scale == (8.0, 1.0)
    c.undo()
    assert p.scale["u"].value() == pytest.approx(1.0)


def _dialog(monkeypatch, path) -> None:
    monkeypatch.setattr(
        QFileDialog, "getOpenFileName", staticmethod(lambda *a, **k: (str(path), ""))
    )


def test_open_image_sets_the_file_and_shows_it(make_window, errors, monkeypatch, tmp_path):
    image = tmp_path / "stripes.png"
    pixels = np.zeros((8, 8, 3), dtype=np.uint8)
    pixels[:, ::2] = 255
    Image.fromarray(pixels).save(image)
    w = make_window(TWO)
    w.controller.select_object(1)
    _dialog(monkeypatch, image)
    panel(w).open_texture.click()
    settle(w)
    assert not errors
    assert w.controller.scene.config.objects[1].material.texture == str(image.resolve())
    assert panel(w).texture.currentText() == "File: stripes.png"
    # the built-ins stay in the list, and choosing one leaves the file entry
    choose(panel(w).texture, "bricks")
    assert w.controller.object.material.texture == "bricks"
    assert panel(w).texture.findText("File: stripes.png") < 0
    # a height image too
    _dialog(monkeypatch, image)
    panel(w).open_bump.click()
    assert w.controller.object.material.bump == str(image.resolve())
    assert panel(w).bump.currentText() == "File: stripes.png"


@pytest.mark.parametrize("which", ["texture", "bump"])
def test_a_bad_image_is_refused_with_a_message_and_nothing_lost(
    make_window, errors, monkeypatch, tmp_path, which
):
    bad = tmp_path / "broken.png"
    bad.write_text("this is not a PNG")
    w = make_window(TWO)
    w.controller.select_object(1)
    settle(w)
    before, steps = w.controller.scene.config, len(w.controller.history.undo_steps)
    _dialog(monkeypatch, bad)
    button = panel(w).open_texture if which == "texture" else panel(w).open_bump
    button.click()
    settle(w)
    assert len(errors) == 1
    title, text = errors[0]
    assert title == "Cannot use broken.png"
    assert "broken.png" in text and f"material.{which}" in text and "\n" not in text
    assert w.controller.scene.config == before  # nothing changed, nothing lost
    assert len(w.controller.history.undo_steps) == steps
    current = {"texture": "checker", "bump": "bumps"}[which]
    assert getattr(panel(w), which).currentData() == current


def test_no_mapping_under_a_texture_is_refused(make_window, errors):
    w = make_window(CLASSIC)
    before = w.controller.scene.config
    choose(panel(w).mapping, "none")
    assert len(errors) == 1 and "no texture coordinates" in errors[0][1]
    assert w.controller.scene.config == before
    assert panel(w).mapping.currentData() == "auto"  # the control shows the scene again


def test_the_keys_step_through_the_choices(make_window):
    w = make_window({"mesh": {"resolution": 12}})
    c = w.controller
    specs = {a.key: a for a in ACTIONS}
    for key, shortcut in (("next_texture", "T"), ("next_texture_filter", "F"),
                          ("next_bump", "Shift+B"), ("displace", "D")):  # fmt: skip
        assert specs[key].shortcut == shortcut
    seen = []
    for _ in range(5):
        w.actions_["next_texture"].trigger()
        seen.append(c.object.material.texture)
    assert seen == ["checker", "uv-grid", "bricks", "earth", ""]
    filters = []
    for _ in range(3):
        w.actions_["next_texture_filter"].trigger()
        filters.append(c.object.material.texture_filter.value)
    assert filters == ["nearest", "bilinear", "mipmap"]
    w.actions_["next_bump"].trigger()
    assert c.object.material.bump == "bumps"
    w.actions_["displace"].trigger()
    assert c.object.material.displace and panel(w).displace.isChecked()
    # the panel's tooltips name the keys
    p = panel(w)
    assert "[T" in p.texture.property("tip") and "[F" in p.filter.toolTip()
    assert "[Shift+B" in p.bump.property("tip") and "[D]" in p.displace.text()


def test_the_inspector_dock_shows_the_texel_and_the_bumped_normal(make_window):
    """A textured, bumped pixel in the window: the dock's tree has the texture and bump
    groups, open, with u, v, the texel and N' beside N; the software pixel is reproduced."""
    from viewer.qt.inspector.panel import InspectorPanel

    w = make_window({"mesh": {"source": "plane", "resolution": 4},
                     "material": {"texture": "uv-grid", "bump": "ripples"}})  # fmt: skip
    width, height = w.controller.scene.config.render.size
    w.tools.inspector.inspect(width // 2 + 7, height // 2 - 5)
    settle(w)
    insp = w.tools.inspector.inspection
    assert insp.texture is not None and insp.bump is not None
    dock = w.panel(InspectorPanel)
    shown = {(item.text(0), item.text(1)) for item in dock.value_items}
    assert ("u, v", f"{insp.texture.u:.4f}, {insp.texture.v:.4f}") in shown
    assert any(q == "texel (row, column)" for q, _v in shown)
    assert any(q == "N' (perturbed)" for q, _v in shown)
    groups = {dock.tree.topLevelItem(k).text(0): dock.tree.topLevelItem(k)
              for k in range(dock.tree.topLevelItemCount())}  # fmt: skip
    assert groups["texture"].isExpanded() and groups["bump"].isExpanded()
    image = w.page.viewports()[0].image_array()
    assert np.abs(insp.color_8bit.astype(int) - image[insp.y, insp.x]).max() <= 1


def test_a_saved_scene_finds_its_images_from_wherever_it_is_saved(make_window, tmp_path):
    """A texture named relative to its scene's folder: saved beside it, still relative;
    saved into another folder, absolute, so the copy opens with the same image."""
    import tomllib

    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    pixels = np.zeros((4, 4, 3), dtype=np.uint8)
    pixels[::2] = 200
    Image.fromarray(pixels).save(here / "stripes.png")
    (here / "scene.toml").write_text(
        '[material]\ntexture = "stripes.png"\nbump = "stripes.png"\n[mesh]\nresolution = 8\n'
    )
    w = make_window()
    c = w.controller
    assert w.open_path(here / "scene.toml")
    assert c.save(here / "again.toml") and c.save(there / "copy.toml")
    beside = tomllib.loads((here / "again.toml").read_text())["material"]
    assert beside["texture"] == beside["bump"] == "stripes.png"
    away = tomllib.loads((there / "copy.toml").read_text())["material"]
    assert away["texture"] == away["bump"] == str((here / "stripes.png").resolve())
    assert w.open_path(there / "copy.toml")
    assert c.scene.config.material.texture == str((here / "stripes.png").resolve())
