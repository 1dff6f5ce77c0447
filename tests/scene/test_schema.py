"""The scene schema: defaults, merging, and a clear message for every rejection."""

import pytest

from viewer.scene import Scene, SceneError, load_scene
from viewer.scene.schema import SceneConfig, Shading, parse_scene, to_dict


def test_defaults_match_the_contract():
    c = SceneConfig()
    assert c.mesh.source == "sphere" and c.mesh.resolution == 16
    assert c.camera.position == (0.0, 0.0, 5.0) and c.camera.view_angle == 30.0
    assert c.lights[0].kind.value == "directional" and c.lights[0].position == (1.0, 1.0, 1.0)
    assert c.material.color == (0.8, 0.3, 0.2) and c.material.shininess == 32.0
    assert c.render.shading is Shading.PHONG and c.render.size == (640, 480)


@pytest.mark.parametrize(
    ("data", "key"),
    [
        ({"camera": {"position": [0, 0, 0], "focal_point": [0, 0, 0]}}, "camera.focal_point"),
        ({"camera": {"view_up": [0, 0, -1]}}, "camera.view_up"),
        ({"camera": {"view_up": [0, 0, 0]}}, "camera.view_up"),
        ({"camera": {"clipping_range": [5.0, 1.0]}}, "camera.clipping_range"),
        ({"camera": {"clipping_range": [2.0, 2.0]}}, "camera.clipping_range"),
        ({"camera": {"clipping_range": [0.0, 1.0]}}, "camera.clipping_range"),
        ({"camera": {"clipping_range": [-1.0, 1.0]}}, "camera.clipping_range"),
        ({"camera": {"view_angle": 0}}, "camera.view_angle"),
        ({"camera": {"view_angle": 180}}, "camera.view_angle"),
        ({"camera": {"parallel_scale": 0}}, "camera.parallel_scale"),
        ({"camera": {"projection": "fisheye"}}, "camera.projection"),
        ({"material": {"ambient": -0.1}}, "material.ambient"),
        ({"material": {"diffuse": -1}}, "material.diffuse"),
        ({"material": {"specular": -1}}, "material.specular"),
        ({"material": {"shininess": -2}}, "material.shininess"),
        ({"material": {"color": [1.5, 0, 0]}}, "material.color"),
        ({"render": {"size": [0, 10]}}, "render.size"),
        ({"render": {"size": [20000, 10]}}, "render.size"),
        ({"render": {"shading": "toon"}}, "render.shading"),
        ({"render": {"illumination": "cook-torrance"}}, "render.illumination"),
        ({"render": {"cull_backfaces": "yes"}}, "render.cull_backfaces"),
        ({"mesh": {"source": "no_such_mesh.obj"}}, "mesh.source"),
        ({"mesh": {"resolution": 0}}, "mesh.resolution"),
        ({"mesh": {"crease_angle": 200}}, "mesh.crease_angle"),
        ({"mesh": {"normal_weighting": "random"}}, "mesh.normal_weighting"),
        ({"mesh": {"colour": 1}}, "mesh.colour"),
        ({"transform": {"scale": [1, 0, 1]}}, "transform.scale"),
        ({"transform": {"translate": [0, float("nan"), 0]}}, "transform.translate[1]"),
        ({"transform": {"rotate": [0, float("inf"), 0]}}, "transform.rotate[1]"),
        ({"lights": [{"intensity": -1}]}, "lights[0].intensity"),
        ({"lights": [{"kind": "spot"}]}, "lights[0].kind"),
        (
            {"lights": [{}, {"position": [0, 0, 0], "focal_point": [0, 0, 0]}]},
            "lights[1].focal_point",
        ),
        ({"lights": {"kind": "point"}}, "lights"),
        ({"camera": {"position": [0, 0]}}, "camera.position"),
        ({"camera": {"position": "far"}}, "camera.position"),
        ({"renderer": {}}, "renderer"),
        ({"view": {"mode": "quad"}}, "view.mode"),
        ({"view": {"overlays": ["sparkles"]}}, "view.overlays"),
        ({"view": {"overlays": "wireframe"}}, "view.overlays"),
        ({"view": {"profile": [0.1, 0.2, 1.5, 0.2]}}, "view.profile"),
        ({"view": {"profile": [0.1, 0.2]}}, "view.profile"),
        ({"view": {"normals_length": -1}}, "view.normals_length"),
        ({"view": {"reference_model": "raytraced"}}, "view.reference_model"),
    ],
)
def test_every_rejection_names_its_key(data, key):
    with pytest.raises(SceneError) as e:
        Scene(data)
    msg = str(e.value)
    assert msg.startswith(key + " = "), msg
    assert "\n" not in msg


def test_enum_rejection_lists_the_allowed_values():
    with pytest.raises(SceneError, match="'flat', 'gouraud', 'phong'"):
        parse_scene({"render": {"shading": "toon"}})


def test_update_reports_changes_and_merges_lists_by_index():
    s = Scene({"lights": [{}, {"kind": "point", "position": [0, 2, 2]}]})
    changed = s.update({"lights": [{}, {"color": [1.0, 0.0, 0.0]}]})
    assert changed == {"lights[1].color"}
    assert s.lights[1].kind.value == "point" and s.lights[1].position == (0.0, 2.0, 2.0)
    assert s.update({"camera": {"position": [0, 1, 5]}}) == {"camera.position"}
    assert s.update({"camera": {"position": [0, 1, 5]}}) == set()


def test_rejected_update_changes_nothing_and_notifies_nobody():
    s = Scene()
    seen = []
    s.connect(seen.append)
    before = s.config
    with pytest.raises(SceneError):
        s.update({"camera": {"view_angle": 10.0}, "material": {"ambient": -1}})
    assert s.config is before and seen == []
    s.update({"material": {"ambient": 0.2}})
    assert seen == [{"material.ambient"}]


def test_set_lights_adds_and_removes():
    s = Scene()
    s.set_lights([{}, {"kind": "point"}])
    assert len(s.lights) == 2
    s.set_lights([{"color": [0, 1, 0]}])
    assert len(s.lights) == 1 and s.lights[0].color == (0.0, 1.0, 0.0)
    with pytest.raises(SceneError, match="at least one light"):
        s.set_lights([])


def test_toml_round_trip(tmp_path):
    s = Scene(
        {
            "title": 'A "quoted" title',
            "description": "two\nlines",
            "mesh": {"source": "torus", "resolution": 24, "crease_angle": 60.0},
            "lights": [{}, {"kind": "point", "position": [0, 3, 1], "follow_camera": True}],
            "render": {"shading": "gouraud", "size": [320, 200], "illumination": "blinn-phong"},
            "view": {"mode": "triptych", "overlays": ["wireframe"], "profile": [0, 0.5, 1, 0.5]},
        }
    )
    path = tmp_path / "s.toml"
    path.write_text(s.to_toml())
    back = load_scene(path)
    assert back.config == s.config
    assert to_dict(back.config) == s.to_dict()


def test_scene_file_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[camera\nposition = 1")
    with pytest.raises(SceneError, match="invalid TOML"):
        load_scene(bad)
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "missing.toml")
    wrong = tmp_path / "wrong.toml"
    wrong.write_text('[camera]\nview_angle = "wide"\n')
    with pytest.raises(SceneError, match=r"^camera\.view_angle = 'wide': must be a number$"):
        load_scene(wrong)


def test_a_scene_of_a_path_or_a_number_says_what_it_takes(tmp_path):
    # Scene("lesson.toml") used to fail deep inside with an AttributeError
    with pytest.raises(TypeError, match=r"a dict in the schema or a SceneConfig \(a scene file: "
                       r"viewer\.load_scene\(path\)\)"):  # fmt: skip
        Scene(str(tmp_path / "lesson.toml"))
    with pytest.raises(TypeError, match=r"Scene\(42\): allowed: a dict"):
        Scene(42)  # type: ignore[arg-type]
    assert Scene(SceneConfig()).config == Scene({}).config


def test_relative_mesh_paths_resolve_against_the_scene_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "s.toml").write_text('[mesh]\nsource = "missing.obj"\n')
    with pytest.raises(SceneError, match=r"mesh\.source"):
        load_scene(tmp_path / "sub" / "s.toml")
