"""The texture and bump keys of the schema: defaults, rules, messages, per object."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import viewer
from viewer.render import bumpfield
from viewer.render.texture import NAMES
from viewer.scene.schema import (
    BUMP_NAMES,
    TEXTURE_NAMES,
    MaterialConfig,
    MeshConfig,
    SceneConfig,
    SceneError,
    TextureFilter,
    UVMapping,
    diff,
    parse_scene,
    to_dict,
)


def test_defaults_are_no_texture_no_bump():
    m, mesh = MaterialConfig(), MeshConfig()
    assert (m.texture, m.texture_scale, m.texture_filter) == ("", (1.0, 1.0), TextureFilter.MIPMAP)
    assert (m.bump, m.bump_height, m.displace) == ("", 0.02, False)
    assert mesh.uv is UVMapping.AUTO
    assert not (m.textured or m.bumped or m.displaced)


def test_names_are_the_renderers():
    assert TEXTURE_NAMES == NAMES
    assert BUMP_NAMES == bumpfield.FIELDS


def test_values_parse_and_round_trip():
    cfg = parse_scene(
        {
            "mesh": {"uv": "cylindrical"},
            "material": {
                "texture": "uv-grid",
                "texture_scale": [2, 3],
                "texture_filter": "nearest",
                "bump": "ripples",
                "bump_height": -0.05,
                "displace": True,
            },
        }
    )
    m = cfg.material
    assert m.texture_scale == (2.0, 3.0) and m.texture_filter is TextureFilter.NEAREST
    assert m.displaced and not m.bumped and m.textured
    assert parse_scene(to_dict(cfg)) == cfg
    assert diff(SceneConfig(), cfg) >= {"material.texture", "mesh.uv", "material.displace"}


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"mesh": {"uv": "cubic"}}, "mesh.uv = 'cubic': must be one of 'auto', 'spherical'"),
        ({"material": {"texture_filter": "aniso"}}, "material.texture_filter = 'aniso': must be"),
        ({"material": {"texture_scale": [1, 0]}}, "texture_scale = [1.0, 0.0]: both repeats"),
        ({"material": {"texture_scale": [1]}}, "texture_scale = [1]: must be a list of 2"),
        ({"material": {"texture": "  "}}, "material.texture = '  ': must be \"\" (none)"),
        ({"material": {"bump_height": "x"}}, "material.bump_height = 'x': must be a number"),
        ({"material": {"displace": 1}}, "material.displace = 1: must be true or false"),
    ],
)
def test_bad_values_name_key_value_rule(table, message):
    with pytest.raises(SceneError) as e:
        parse_scene(table)
    assert message in str(e.value)


def test_missing_image_is_refused_and_scene_kept(tmp_path):
    scene = viewer.load_scene({"material": {"texture": "checker"}})
    before = scene.config
    with pytest.raises(SceneError) as e:
        scene.update({"material": {"texture": "wood.png"}})
    assert "material.texture = 'wood.png': not one of checker" in str(e.value)
    assert "no such file" in str(e.value)
    assert scene.config is before
    with pytest.raises(SceneError, match=r"objects\[1\]\.material\.bump = 'h.png'"):
        viewer.load_scene({"objects": [{}, {"material": {"bump": "h.png"}}]})


def test_image_path_relative_to_the_scene_file(tmp_path):
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "wood.png")
    (tmp_path / "s.toml").write_text('[material]\ntexture = "wood.png"\nbump = "wood.png"\n')
    scene = viewer.load_scene(tmp_path / "s.toml")
    assert scene.config.material.texture == "wood.png"
    (tmp_path / "bad.png").write_text("not an image")
    with pytest.raises(SceneError, match=r"material\.texture = 'bad\.png'"):
        scene.update({"material": {"texture": "bad.png"}})


def test_a_texture_needs_texture_coordinates():
    scene = viewer.load_scene({"material": {"texture": "checker"}})
    with pytest.raises(SceneError) as e:
        scene.update({"mesh": {"uv": "none"}})
    assert "has no texture coordinates with mesh.uv = 'none'" in str(e.value)
    # a mesh without its own coordinates takes a projection
    viewer.load_scene({"mesh": {"source": "nut", "uv": "spherical"}, "material": {"bump": "noise"}})
    with pytest.raises(SceneError, match="choose 'spherical', 'cylindrical' or 'planar'"):
        viewer.load_scene({"mesh": {"source": "nut"}, "material": {"texture": "checker"}})


def test_each_object_its_own_texture():
    scene = viewer.load_scene(
        {
            "material": {"texture_filter": "bilinear"},
            "objects": [
                {"mesh": {"source": "floor"}, "material": {"texture": "checker"}},
                {"material": {"bump": "bumps"}},
            ],
        }
    )
    a, b = scene.config.effective_objects
    assert (a.material.texture, b.material.texture) == ("checker", "")
    assert a.material.texture_filter is b.material.texture_filter is TextureFilter.BILINEAR
    assert b.material.bumped
    assert scene.update({"objects": [{}, {"material": {"texture": "earth"}}]}) == {
        "objects[1].material.texture"
    }
