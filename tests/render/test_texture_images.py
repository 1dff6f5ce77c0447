"""Textures as float arrays: the procedural ones, the font, the earth map, image files."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from viewer.render.texture import NAMES, Texture, font, load_texture, procedural
from viewer.scene import SceneError, images


def test_every_name_is_a_read_only_float_texture_in_range():
    for name in NAMES:
        tex = load_texture(name)
        assert isinstance(tex, Texture) and tex.name == name
        img = tex.image
        assert img.dtype == np.float32 and img.ndim == 3 and img.shape[2] == 3
        assert not img.flags.writeable
        assert 0.0 <= img.min() and img.max() <= 1.0
        assert load_texture(name) is tex  # cached: levels are built once per texture
    assert load_texture("") is None


def test_checker_squares_and_the_light_corner():
    img = procedural.checker(squares=4, texels=3)
    assert img.shape == (12, 12, 3)
    light = np.isclose(img[..., 0], procedural.LIGHT[0])
    # bottom-left square (u = v = 0) is light; neighbours alternate
    assert light[-3:, :3].all() and not light[-3:, 3:6].any() and not light[-6:-3, :3].any()
    assert light.sum() == 72  # half the texels
    # tiles: the last column's pattern continues into the first
    assert not np.array_equal(light[:, -1], light[:, 0])


def test_uv_grid_labels_are_the_font_at_each_cell():
    cells, size = 4, 64
    img = procedural.uv_grid(cells, size)
    assert img.shape == (256, 256, 3)
    scale = size // (3 * font.GLYPH_COLS + 10)
    for i, j in ((0, 0), (3, 1), (2, 3)):
        r0, c0 = (cells - 1 - j) * size, i * size
        cell = img[r0 : r0 + size, c0 : c0 + size, 0]
        mask = font.text_mask(f"{i},{j}", scale)
        top, left = (size - mask.shape[0]) // 2, (size - mask.shape[1]) // 2
        ink = np.isclose(cell, 0.05)
        window = ink[top : top + mask.shape[0], left : left + mask.shape[1]]
        np.testing.assert_array_equal(window, mask)
        assert ink.sum() == mask.sum()  # no ink anywhere else in the cell
    # the hue follows u: columns differ, rows of one column keep the hue
    assert not np.allclose(img[200, 10], img[200, 80])


def test_font_glyphs_are_distinct():
    glyphs = {ch: font.glyph(ch).tobytes() for ch in "0123456789,uv"}
    assert len(set(glyphs.values())) == len(glyphs)
    assert font.text_mask("12", 2).shape == (14, 22)


def test_bricks_follow_the_layout_and_tile():
    img = procedural.bricks(256)
    u, v = procedural.texel_centres(256, 256)
    _, _, x, y = procedural.brick_layout(u, v)
    mortar = procedural.joint_distance(x, y) < 0.5 * procedural.MORTAR
    np.testing.assert_allclose(
        img[mortar], np.broadcast_to(procedural.MORTAR_COLOUR, img[mortar].shape)
    )
    assert 0.05 < mortar.mean() < 0.25
    # every second course is shifted by half a brick
    c0, _, x0, _ = procedural.brick_layout(0.1, 0.01)
    c1, _, x1, _ = procedural.brick_layout(0.1, 0.13)
    assert (c0, c1) == (0, 1) and abs(x1 - x0 - 0.5) < 1e-12
    # one tile repeats: the same brick at u and u + 1
    assert procedural.brick_layout(0.97, 0.5)[1] == procedural.brick_layout(1.97, 1.5)[1]


def test_earth_is_the_shipped_plate_carree_map():
    tex = load_texture("earth")
    assert tex.image.shape == (360, 720, 3)
    img = tex.image
    # 2 texels a degree, longitude -180 at the left, latitude +90 at the top:
    # Antarctica along the bottom is ice, the Pacific (0 N, 170 W) sea, the Sahara (23 N, 10 E) sand
    assert img[-2].mean() > 0.8
    pacific, sahara = img[180, 20], img[134, 380]
    assert pacific[2] > pacific[0] + 0.1 and sahara[0] > sahara[2] + 0.05
    assert (images.TEXTURES / "README.md").read_text().count("public domain")


# ------------------------------------------------------------- image files
def test_png_and_jpeg_files(tmp_path):
    rgb = np.zeros((3, 5, 3), dtype=np.uint8)
    rgb[0, 0] = (255, 0, 0)
    rgb[2, 4] = (0, 0, 255)
    Image.fromarray(rgb).save(tmp_path / "a.png")
    tex = load_texture("a.png", tmp_path)
    np.testing.assert_array_equal(tex.image, rgb / np.float32(255.0))
    assert tex.image[0, 0, 0] == 1.0  # row 0 is the top of the file
    Image.fromarray(np.full((8, 8, 3), 128, np.uint8)).save(tmp_path / "b.jpg", quality=95)
    np.testing.assert_allclose(load_texture(str(tmp_path / "b.jpg")).image, 128 / 255, atol=2 / 255)


def test_grey_alpha_palette_and_16_bit(tmp_path):
    Image.fromarray(np.array([[0, 255]], np.uint8), "L").save(tmp_path / "g.png")
    np.testing.assert_array_equal(images.read_image(tmp_path / "g.png")[0, :, 0], [0.0, 1.0])
    Image.fromarray(np.array([[[10, 20, 30, 0]]], np.uint8), "RGBA").save(tmp_path / "a.png")
    np.testing.assert_allclose(
        images.read_image(tmp_path / "a.png")[0, 0], np.array([10, 20, 30]) / 255
    )
    deep = np.array([[0, 1, 65535]], dtype=np.uint16)
    Image.fromarray(deep).save(tmp_path / "d.png")
    got = images.read_image(tmp_path / "d.png")[0, :, 0]
    np.testing.assert_allclose(got, deep[0] / 65535.0, rtol=1e-6)
    assert 0 < got[1] < 1 / 255  # 16 bits kept, not cut to 8


def test_an_edited_file_is_read_again(tmp_path):
    path = tmp_path / "t.png"
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(path)
    first = load_texture("t.png", tmp_path)
    Image.fromarray(np.full((2, 3, 3), 255, np.uint8)).save(path)
    second = load_texture("t.png", tmp_path)
    assert second is not first and second.image.shape == (2, 3, 3)


def test_bad_images_are_one_line_scene_errors(tmp_path):
    with pytest.raises(SceneError, match=r"^material.texture = 'chekcer': not a texture "
                       r"\(checker, uv-grid, bricks, earth\) and no such file"):  # fmt: skip
        load_texture("chekcer", tmp_path)
    (tmp_path / "notes.png").write_text("not an image")
    with pytest.raises(SceneError, match=r"'notes.png': notes.png is not an image Pillow can read"):
        load_texture("notes.png", tmp_path)
    full = tmp_path / "cut.png"
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (64, 64, 3), np.uint8)).save(full)
    (tmp_path / "half.png").write_bytes(full.read_bytes()[:400])
    with pytest.raises(SceneError, match=r"half.png cannot be read"):
        load_texture("half.png", tmp_path)
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(SceneError, match=r"is a folder"):
        load_texture("folder.png", tmp_path)
    with pytest.raises(SceneError, match=r"^material.bump = 'h.png': no such file"):
        images.read_image(tmp_path / "h.png", "material.bump", "h.png")
    for err in ("chekcer", "notes.png"):
        with pytest.raises(SceneError) as info:
            load_texture(err, tmp_path)
        assert "\n" not in str(info.value) and "allowed:" in str(info.value)


def test_too_large_an_image_is_refused_before_decoding(tmp_path, monkeypatch):
    monkeypatch.setattr(images, "MAX_SIDE", 4)
    Image.fromarray(np.zeros((2, 5, 3), np.uint8)).save(tmp_path / "wide.png")
    with pytest.raises(SceneError, match=r"wide.png is 5 x 2 pixels"):
        images.read_image(tmp_path / "wide.png")


def test_textures_and_uv_load_neither_numba_nor_vtk_nor_pillow_until_a_file_is_read():
    import subprocess
    import sys
    from pathlib import Path

    code = (
        "import sys; from viewer.render.texture import load_texture; "
        "from viewer.render import bumpfield; from viewer.scene import uv, sources; "
        "t = load_texture('uv-grid'); t.levels; uv.builtin_uv('teapot', 8); "
        "bumpfield.height(bumpfield.field('noise'), 0.3, 0.4, 0.02); "
        "bad = [m for m in sys.modules if m.split('.')[0] in "
        "('numba', 'pyvista', 'vtk', 'vtkmodules', 'PIL', 'PySide6')]; "
        "assert not bad, bad"
    )
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root, timeout=120)


def test_a_texture_made_by_hand_is_a_read_only_float32_copy():
    mine = np.zeros((2, 3, 3))
    tex = Texture("mine", mine)
    assert tex.image.dtype == np.float32 and not tex.image.flags.writeable
    mine[0, 0, 0] = 1.0
    assert tex.image[0, 0, 0] == 0.0
    shipped = load_texture("checker")
    assert Texture("again", shipped.image).image is shipped.image  # read-only float32: no copy
    with pytest.raises(ValueError, match=r"a texture is \(h, w, 3\)"):
        Texture("grey", np.zeros((2, 2)))
