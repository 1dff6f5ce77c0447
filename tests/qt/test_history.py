"""Undo history and the routing of object edits, without a window."""

from viewer.qt.history import History, keep_view
from viewer.qt.object_edit import route, unique_name
from viewer.scene import Scene
from viewer.scene.schema import parse_scene

TWO = {"objects": [{"name": "a"}, {"name": "b", "mesh": {"source": "cube"}}]}


def test_route_leaves_a_classic_scene_alone():
    cfg = parse_scene({})
    partial = {"material": {"color": [1.0, 0.0, 0.0]}, "render": {"shading": "flat"}}
    assert route(partial, cfg, 0) is partial


def test_route_sends_the_object_sections_to_the_selected_object():
    cfg = parse_scene(TWO)
    partial = {
        "material": {"ambient": 0.2},
        "transform": {"scale": [2.0, 2.0, 2.0]},
        "camera": {"view_angle": 40.0},
    }
    assert route(partial, cfg, 1) == {
        "camera": {"view_angle": 40.0},
        "objects": [{}, {"material": {"ambient": 0.2}, "transform": {"scale": [2.0, 2.0, 2.0]}}],
    }
    assert route({"render": {"shading": "flat"}}, cfg, 1) == {"render": {"shading": "flat"}}
    # a caller's own object tables are kept, the routed sections merged into them
    both = route({"mesh": {"resolution": 8}, "objects": [{"visible": False}]}, cfg, 1)
    assert both == {"objects": [{"visible": False}, {"mesh": {"resolution": 8}}]}
    scene = Scene(TWO)
    scene.update(route({"material": {"ambient": 0.2}}, scene.config, 1))
    assert scene.config.objects[1].material.ambient == 0.2
    assert scene.config.objects[0].material == scene.config.material


def test_unique_names_count_up():
    assert unique_name("cube", {"sphere"}) == "cube"
    assert unique_name("cube", {"cube", "cube 2"}) == "cube 3"


def test_a_drag_is_one_step_and_navigation_is_none():
    scene = Scene({})
    h = History()
    first = scene.config
    for v in (0.1, 0.2, 0.3):
        before = scene.config
        h.record(before, scene.update({"material": {"ambient": v}}))
    assert len(h.undo_steps) == 1 and h.undo_steps[0].before == first
    before = scene.config
    h.record(before, scene.update({"camera": {"position": [0.0, 1.0, 5.0]}}))
    h.record(before, scene.update({"render": {"size": [100, 80]}}))
    assert len(h.undo_steps) == 1  # neither the camera nor the window's size is an edit
    h.seal()
    before = scene.config
    h.record(before, scene.update({"material": {"ambient": 0.4}}))
    assert len(h.undo_steps) == 2  # sealed: the same slider again is a step of its own
    back = h.undo(scene.config)
    assert back.material.ambient == 0.3
    assert back.camera == scene.config.camera and back.render.size == (100, 80)
    scene.set_config(back)
    again = h.redo(scene.config)
    assert again.material.ambient == 0.4
    assert h.undo(scene.config) is not None and h.undo(back) is not None
    assert h.undo(first) is None


def test_an_edit_that_moved_the_camera_puts_it_back():
    scene = Scene({})
    before = scene.config
    scene.update({"camera": {"projection": "parallel"}})
    moved = scene.config
    scene.update({"camera": {"position": [3.0, 0.0, 0.0]}})
    keys = frozenset({"camera.projection", "camera.parallel_scale"})
    assert keep_view(before, scene.config, keys).camera == before.camera
    assert keep_view(moved, scene.config, frozenset({"material.color"})).camera == (
        scene.config.camera
    )
