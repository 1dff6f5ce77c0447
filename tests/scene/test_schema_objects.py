"""Scenes of several objects: the [[objects]] schema, its merges, errors and round trip."""

from __future__ import annotations

import tomllib

import pytest

from viewer.scene import ObjectConfig, Scene, SceneError, load_scene
from viewer.scene.schema import (
    SINGLE_OBJECT_NAME,
    MaterialConfig,
    MeshConfig,
    SceneConfig,
    TransformConfig,
    diff,
    parse_scene,
)

TWO = {
    "material": {"shininess": 8.0},
    "objects": [
        {"name": "ball", "mesh": {"source": "sphere"}},
        {
            "mesh": {"source": "torus", "resolution": 12},
            "transform": {"translate": [1.5, 0.0, 0.0]},
            "material": {"color": [0.1, 0.9, 0.2]},
        },
    ],
}


def test_a_scene_without_objects_is_its_single_object():
    cfg = parse_scene({"mesh": {"source": "torus"}, "material": {"ambient": 0.3}})
    assert cfg.objects == () and not cfg.has_objects
    (obj,) = cfg.effective_objects
    assert obj == ObjectConfig(SINGLE_OBJECT_NAME, True, cfg.mesh, cfg.transform, cfg.material)


def test_objects_start_from_the_top_level_material_and_get_default_names():
    cfg = parse_scene(TWO)
    assert cfg.has_objects and cfg.effective_objects is cfg.objects
    ball, other = cfg.objects
    assert (ball.name, other.name) == ("ball", "object 2")
    assert ball.material == MaterialConfig(shininess=8.0)
    assert other.material == MaterialConfig(shininess=8.0, color=(0.1, 0.9, 0.2))
    assert other.mesh == MeshConfig(source="torus", resolution=12)
    assert other.transform == TransformConfig(translate=(1.5, 0.0, 0.0))
    assert cfg.mesh == MeshConfig() and cfg.transform == TransformConfig()


def test_the_material_applies_wherever_the_file_puts_it(tmp_path):
    text = '[[objects]]\nname = "a"\n\n[material]\ncolor = [0.0, 0.0, 1.0]\n'
    (tmp_path / "s.toml").write_text(text)
    assert load_scene(tmp_path / "s.toml").config.objects[0].material.color == (0.0, 0.0, 1.0)


def test_a_default_name_never_repeats_a_given_one():
    cfg = parse_scene({"objects": [{"name": "object 2"}, {}]})
    assert [o.name for o in cfg.objects] == ["object 2", "object 3"]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"objects": [{}], "mesh": {"source": "torus"}}, "mesh = {'source': 'torus'}: a scene"),
        ({"objects": [{}], "transform": {}}, "transform = {}: a scene with [[objects]]"),
        ({"objects": [{"name": "a"}, {"name": "a"}]}, "objects[1].name = 'a': must be unique"),
        ({"objects": [{"name": " "}]}, "objects[0].name = ' ': must not be empty"),
        ({"objects": [{"name": 3}]}, "objects[0].name = 3: must be a string"),
        ({"objects": [{"visible": "yes"}]}, "objects[0].visible = 'yes': must be true or false"),
        ({"objects": []}, "objects = []: the scene needs at least one object"),
        ({"objects": {"name": "a"}}, "objects = {'name': 'a'}: must be a list of object tables"),
        ({"objects": [3]}, "objects[0] = 3: must be a table of keys"),
        ({"objects": [{"colour": 1}]}, "objects[0].colour = 1: unknown key"),
        ({"objects": [{}, {"material": {"ambient": -1}}]}, "objects[1].material.ambient = -1"),
        ({"objects": [{"transform": {"scale": [0, 1, 1]}}]}, "objects[0].transform.scale"),
        ({"objects": [{"mesh": {"resolution": 0}}]}, "objects[0].mesh.resolution = 0"),
    ],
)
def test_bad_objects_get_one_line_naming_the_key(data, message):
    with pytest.raises(SceneError) as e:
        Scene(data)
    assert str(e.value).startswith(message) and "\n" not in str(e.value)


def test_a_missing_mesh_names_its_object(tmp_path):
    with pytest.raises(SceneError, match=r"^objects\[1\]\.mesh\.source = 'nope\.obj'"):
        Scene({"objects": [{}, {"mesh": {"source": "nope.obj"}}]}, base_dir=tmp_path)


def test_update_merges_objects_by_index_and_reports_dotted_keys():
    s = Scene(TWO)
    seen = []
    s.connect(seen.append)
    changed = s.update({"objects": [{}, {"material": {"color": [1.0, 0.0, 0.0]}}]})
    assert changed == {"objects[1].material.color"} and seen == [changed]
    assert s.config.objects[0].name == "ball"
    assert s.update({"objects": [{"visible": False}]}) == {"objects[0].visible"}
    assert s.update({"objects": [{}, {}, {"name": "third"}]}) == {"objects[2]"}
    assert s.config.objects[2].material == MaterialConfig(shininess=8.0)


def test_a_rejected_object_update_changes_nothing():
    s = Scene(TWO)
    before = s.config
    for bad in ({"objects": [{"name": "object 2"}]}, {"mesh": {"source": "cube"}}):
        with pytest.raises(SceneError):
            s.update(bad)
        assert s.config is before


def test_objects_merged_into_a_classic_scene_keep_what_it_drew():
    s = Scene({"mesh": {"source": "torus"}, "transform": {"rotate": [10.0, 0.0, 0.0]}})
    single = s.config.effective_objects[0]
    s.update({"objects": [{}, {"mesh": {"source": "cube"}}]})
    first, second = s.config.objects
    assert first == single and second.mesh.source == "cube"


def test_set_objects_add_and_remove():
    s = Scene(TWO)
    # replaced, not merged: object 0 is built afresh (from the top-level material)
    assert s.set_objects([{"name": "only"}]) == {"objects[0].name", "objects[1]"}
    assert s.config.objects[0].material == MaterialConfig(shininess=8.0)
    assert s.add_object({"mesh": {"source": "floor"}}) == 1
    assert [o.name for o in s.config.objects] == ["only", "object 2"]
    assert s.remove_object(0) == {"objects[0].name", "objects[0].mesh.source", "objects[1]"}
    with pytest.raises(SceneError, match="at least one object"):
        s.remove_object(0)
    with pytest.raises(SceneError, match="no such object"):
        s.remove_object(5)
    with pytest.raises(SceneError, match="at least one object"):
        s.set_objects([])


def test_add_object_to_a_classic_scene_keeps_its_object():
    s = Scene({"mesh": {"source": "cone"}})
    s.add_object()
    assert [o.mesh.source for o in s.config.objects] == ["cone", "sphere"]


def test_round_trip_of_a_scene_of_objects(tmp_path):
    s = Scene(TWO)
    s.update({"objects": [{"visible": False}]})
    text = s.to_toml()
    assert "[mesh]" not in text and "[transform]" not in text
    assert text.count("[[objects]]") == 2 and "[objects.material]" in text
    assert parse_scene(tomllib.loads(text)) == s.config
    (tmp_path / "s.toml").write_text(text)
    assert load_scene(tmp_path / "s.toml").config == s.config


def test_a_classic_scene_writes_what_it_always_wrote():
    s = load_scene("assets/scenes/07_crease_edges.toml")
    d = s.to_dict()
    assert "objects" not in d and {"mesh", "transform", "material"} <= set(d)
    assert "objects" not in s.to_toml()


def test_diff_reports_objects_added_removed_and_changed():
    a = parse_scene(TWO)
    b = parse_scene({"objects": [{"visible": False, "transform": {"scale": [2, 2, 2]}}]}, a)
    assert diff(a, b) == {"objects[0].visible", "objects[0].transform.scale"}
    assert diff(SceneConfig(), a) >= {"objects[0]", "objects[1]"}
