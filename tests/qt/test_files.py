"""Files: export, opening bad files, Save then Open, settings across a restart, drops."""

import numpy as np
import pytest
from PIL import Image
from PySide6.QtCore import QPoint

from tests.qt.helpers import drag, drop_file, settle, software
from viewer.qt.lesson.panel import LessonPanel
from viewer.qt.panels import LightsPanel
from viewer.qt.settings import Settings

LESSON = """title = "A lesson"
description = "Look at the **cylinder**."

[mesh]
source = "cylinder"
resolution = 12

[render]
shading = "gouraud"
"""


@pytest.fixture
def lesson(tmp_path):
    """A preset scene file (the tests do not depend on the shipped presets)."""
    folder = tmp_path / "scenes"
    folder.mkdir()
    path = folder / "01_lesson.toml"
    path.write_text(LESSON)
    (folder / "02_other.toml").write_text('title = "Another"\n[mesh]\nsource = "torus"\n')
    return path


@pytest.mark.parametrize(
    ("panel", "scale"),
    [("software", 1), ("software", 2), ("reference", 2), ("side-by-side", 1), ("diff", 1)],
)
def test_export_writes_a_png_of_the_requested_size(make_window, errors, tmp_path, panel, scale):
    w = make_window()
    width, height = w.controller.scene.config.render.size
    out = w.export(tmp_path / f"{panel}.png", scale, panel)
    assert out is not None and not errors
    img = np.asarray(Image.open(out))
    W, H = width * scale, height * scale
    expected = {
        "software": (H, W),
        "reference": (H, W),
        "side-by-side": (H, 2 * W + 4),  # two panels and the separator
    }.get(panel)
    if expected is not None:
        assert img.shape[:2] == expected
    else:  # the heat map with its colour bar under it
        assert img.shape[1] == W and img.shape[0] > H
    if panel == "software" and scale == 1:
        assert np.array_equal(img[..., :3], software(w))  # exactly what is on screen
    # at 2x the pixels are rendered, not scaled: the silhouette is as sharp as at 1x
    if scale == 2 and panel == "software":
        one = w.export(tmp_path / "one.png", 1, "software")
        big = np.asarray(Image.open(out))
        small = np.asarray(Image.open(one))
        colours = [len(np.unique(a.reshape(-1, 3), axis=0)) for a in (big, small)]
        assert colours[0] > colours[1]


def test_export_of_the_whole_window(make_window, tmp_path):
    w = make_window()
    out = w.export(tmp_path / "window.png", 2, "window")
    img = np.asarray(Image.open(out))
    assert img.shape[:2] == (2 * w.height(), 2 * w.width())
    assert img.std() > 10  # not blank


def test_export_to_a_missing_folder_says_so_and_writes_nothing(make_window, errors, tmp_path):
    w = make_window()
    assert w.export(tmp_path / "nope" / "x.png", 1, "software") is None
    assert len(errors) == 1 and "does not exist" in errors[0][1]
    assert not (tmp_path / "nope").exists()


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("garbage.toml", b"this is [not toml"),
        ("bad-value.toml", b"[camera]\nview_angle = 200.0\n"),
        ("garbage.ply", b"\x00\x01\x02 definitely not a mesh" * 10),
        ("garbage.obj", b"v 1 2\nf 1 2 9\n"),
        ("missing.stl", None),
    ],
)
def test_opening_a_bad_file_shows_an_error_and_keeps_the_scene(
    make_window, errors, tmp_path, name, content
):
    w = make_window({"mesh": {"source": "torus"}, "render": {"shading": "gouraud"}})
    w.controller.set_display(wireframe=True)
    settle(w)
    cfg, before, path = w.controller.scene.config, software(w), w.controller.path
    f = tmp_path / name
    if content is not None:
        f.write_bytes(content)
    assert not w.open_path(f)
    settle(w)
    assert len(errors) == 1
    title, text = errors[0]
    assert name in title and "\n" not in text.strip()  # one line that says what is wrong
    assert w.controller.scene.config == cfg and w.controller.path == path
    assert np.array_equal(software(w), before)


def test_save_then_open_reproduces_the_image_exactly(make_window, tmp_path, lesson):
    w = make_window({"mesh": {"source": "torus", "resolution": 20}}, mode="side-by-side")
    c = w.controller
    c.apply(
        {
            "render": {"shading": "gouraud", "illumination": "blinn-phong"},
            "material": {"color": [0.2, 0.6, 0.3], "shininess": 12.5, "ambient": 0.0},
            "transform": {"scale": [1.0, 1.5, 0.8], "rotate": [20.0, 0.0, 0.0]},
        }
    )
    c.set_lights([{"position": [1.0, 2.0, 1.0]}, {"kind": "point", "position": [-2.0, 0.5, 2.0]}])
    vp = w.page.viewports()[0]
    drag(vp, vp.rect().center(), vp.rect().center() + QPoint(35, -20))
    c.set_display(silhouette=True, reference_model="vtk-gouraud")
    settle(w)
    image, ref, cfg = software(w), np.array(w.page.viewports()[1].image_array()), c.scene.config
    path = tmp_path / "saved.toml"
    assert w.save_scene(path)
    assert w.open_path(lesson)
    settle(w)
    assert not np.array_equal(software(w), image)
    assert w.open_path(path)
    settle(w)
    assert c.scene.config == cfg
    assert np.array_equal(software(w), image)
    assert np.array_equal(w.page.viewports()[1].image_array(), ref)
    assert c.display.silhouette and c.display.reference_model == "vtk-gouraud"


def test_a_mesh_file_saved_with_the_scene_is_found_relative_to_it(make_window, tmp_path):
    from tests.conftest import write_obj

    mesh = write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    w = make_window()
    assert w.open_path(mesh)
    settle(w)
    image = software(w)
    assert w.save_scene(tmp_path / "with_mesh.toml")
    assert 'source = "tri.obj"' in (tmp_path / "with_mesh.toml").read_text()
    assert w.open_path(tmp_path / "with_mesh.toml")
    settle(w)
    assert np.array_equal(software(w), image)


def test_settings_survive_a_restart(make_window, settings_path, tmp_path, lesson):
    w = make_window()
    w.resize(780, 620)  # within the off-screen platform's 800x800 screen: restoreGeometry clamps
    w.panel(LightsPanel).raise_()
    assert w.open_path(lesson)
    # the view belongs to the scene (a preset brings its own): set it after opening
    w.set_view_mode("triptych")
    w.controller.set_display(wireframe=True, light_handles=False)
    settle(w)
    w.export(tmp_path / "shot.png", 1, "software")
    cfg = w.controller.scene.config
    size = (w.width(), w.height())
    w.close()

    again = make_window(settings=Settings(settings_path))
    assert again.restore_last_scene()
    settle(again)
    assert (again.width(), again.height()) == size
    assert again.controller.scene.config.view == cfg.view
    assert again.mode == "triptych"
    assert again.controller.display.wireframe and not again.controller.display.light_handles
    assert again.controller.path == lesson.resolve()
    assert again.controller.scene.config.mesh == cfg.mesh
    assert again.export_folder() == tmp_path
    recent = Settings(settings_path).recent_files()
    assert str(lesson.resolve()) in recent
    assert again.recent_menu.actions()[0].text() == lesson.name


def test_dropping_a_file_opens_it(make_window, lesson):
    w = make_window()
    drop_file(w, lesson)
    settle(w)
    assert w.controller.scene.config.mesh.source == "cylinder"
    assert "A lesson" in w.panel(LessonPanel).text.toPlainText()


def test_lesson_panel_lists_presets_and_opens_them(make_window, lesson):
    w = make_window()
    panel = w.panel(LessonPanel)
    panel.folder = lesson.parent
    panel.refresh_presets()
    titles = [panel.list.item(i).text() for i in range(panel.list.count())]
    assert titles == ["A lesson", "Another"]  # file-name order, shown by title
    panel.list.setCurrentRow(0)
    panel.open_button.click()
    settle(w)
    assert w.controller.scene.config.mesh.source == "cylinder"
    assert "Look at the cylinder" in panel.text.toPlainText()  # the Markdown, rendered
    assert panel.list.item(0).font().bold()  # the current preset is marked
    assert w.controller.scene.config.render.size == w.page.primary().render_size()
