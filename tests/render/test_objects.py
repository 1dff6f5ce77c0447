"""Scenes of several objects: one G-buffer, each object its own transform and material.

The proofs: a one-element ``[[objects]]`` scene draws its classic twin bit for
bit; where two objects overlap the nearer wins and each pixel is shaded in its
own object's material (matching that object drawn alone); moving one object
transforms only that object again; hidden objects are not drawn; the hidden
side of each closed solid is skipped on its own terms.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import make_scene
from tests.render.test_presets_unchanged import BEFORE, SCENES
from viewer.render.pipeline import STAGES, Renderer
from viewer.scene import Scene, load_scene

MODELS = ("flat", "gouraud", "phong")
RED = {"color": [0.9, 0.1, 0.1], "shininess": 8.0}
BLUE = {"color": [0.1, 0.2, 0.9], "specular": 0.2}


def two_objects(**render) -> Scene:
    """A red sphere in front of (nearer the camera than) a blue torus to its right."""
    return Scene(
        {
            "render": {"size": [96, 72], **render},
            "camera": {"position": [0.0, 0.5, 6.0]},
            "lights": [{"position": [1.0, 2.0, 3.0]}, {"kind": "point", "position": [-2, 1, 4]}],
            "objects": [
                {"name": "ball", "mesh": {"resolution": 20}, "material": RED,
                 "transform": {"translate": [-0.4, 0.0, 1.0], "scale": [0.8, 0.8, 0.8]}},
                {"name": "ring", "mesh": {"source": "torus", "resolution": 20},
                 "material": BLUE, "transform": {"translate": [0.6, 0.0, 0.0],
                                                 "rotate": [70.0, 0.0, 0.0]}},
            ],
        }
    )  # fmt: skip


def alone(scene: Scene, keep: int) -> Scene:
    """The same scene with every object but ``keep`` hidden."""
    s = scene.copy()
    s.update({"objects": [{"visible": i == keep} for i in range(len(s.config.objects))]})
    return s


def as_objects(scene: Scene) -> Scene:
    """The classic scene's twin: its single object written as one [[objects]] table."""
    d = scene.to_dict()
    obj = {"mesh": d.pop("mesh"), "transform": d.pop("transform"), "material": d["material"]}
    return Scene({**d, "objects": [obj]}, base_dir=scene.base_dir)


@pytest.mark.parametrize("name", BEFORE)
def test_a_preset_as_one_object_draws_bit_for_bit_the_same(name):
    classic = load_scene(SCENES / name)
    classic.update({"render": {"size": [80, 60]}})
    twin = as_objects(classic)
    assert twin.config.has_objects and not classic.config.has_objects
    a, b = Renderer(classic), Renderer(twin)
    for model in MODELS:
        assert np.array_equal(a.render(model), b.render(model)), f"{name}: {model}"
        assert a.stats["triangles_rasterized"] == b.stats["triangles_rasterized"]


@pytest.mark.parametrize("model", MODELS)
def test_each_pixel_is_its_own_objects_shade(model):
    s = two_objects()
    r = Renderer(s)
    img = r.render(model)
    owner = r.frame.pixel_objects()
    assert {0, 1} <= set(np.unique(owner))
    for i in (0, 1):
        solo = Renderer(alone(s, i))
        solo_img = solo.render(model)
        mine = owner == i
        # an object's pixels are a subset of what it covers alone, shaded as alone
        # (within a level: the float32 unit of the scene's extent differs)
        assert not (mine & (solo.frame.raster.gbuffer.tri < 0)).any()
        diff = np.abs(img[mine].astype(int) - solo_img[mine])
        assert diff.max() <= 1
    # red where the ball is, blue where the ring is
    ball, ring = img[owner == 0].mean(axis=0), img[owner == 1].mean(axis=0)
    assert ball[0] > 2 * ball[2] and ring[2] > 2 * ring[0]


def test_the_nearer_object_wins_the_pixel():
    s = two_objects()
    r = Renderer(s)
    r.render()
    owner = r.frame.pixel_objects()
    ball = Renderer(alone(s, 0))
    ball.render()
    ring = Renderer(alone(s, 1))
    ring.render()
    both = (ball.frame.raster.gbuffer.tri >= 0) & (ring.frame.raster.gbuffer.tri >= 0)
    assert both.sum() > 50  # they overlap on screen
    # the ball is in front (translated towards the camera): it wins every shared pixel
    assert (owner[both] == 0).all()
    union = (ball.frame.raster.gbuffer.tri >= 0) | (ring.frame.raster.gbuffer.tri >= 0)
    assert np.array_equal(owner >= 0, union)


def test_frame_names_the_object_of_a_pixel():
    s = two_objects()
    r = Renderer(s)
    r.render()
    owner = r.frame.pixel_objects()
    rows, cols = np.nonzero(owner == 1)
    assert r.frame.object_at(int(rows[0]), int(cols[0])) == 1
    assert r.frame.object_names == ("ball", "ring")
    assert r.frame.object_at(0, 0) == -1  # the background
    assert not owner.flags.writeable


def test_moving_one_object_transforms_only_that_object():
    s = two_objects()
    r = Renderer(s)
    r.render()
    assert [o["stages_run"] for o in r.stats["objects"]] == [list(STAGES[:3])] * 2
    s.update({"objects": [{}, {"transform": {"translate": [0.7, 0.1, 0.0]}}]})
    r.render()
    assert r.stats["stages_run"] == ["transform", "raster", "shade"]
    assert [o["stages_run"] for o in r.stats["objects"]] == [[], ["transform"]]
    s.update({"objects": [{"mesh": {"resolution": 24}}]})
    r.render()
    assert r.stats["stages_run"] == list(STAGES)
    assert [o["stages_run"] for o in r.stats["objects"]] == [list(STAGES[:3]), []]
    s.update({"objects": [{}, {"material": {"color": [0.0, 1.0, 0.0]}}]})
    r.render()
    assert r.stats["stages_run"] == ["shade"]
    # a camera move transforms every object
    s.update({"camera": {"position": [0.5, 0.5, 6.0]}})
    r.render()
    assert [o["stages_run"] for o in r.stats["objects"]] == [["transform"]] * 2


def test_a_material_change_of_one_object_reshades_only():
    s = two_objects()
    r = Renderer(s)
    before = r.render().copy()
    owner = r.frame.pixel_objects()
    s.update({"objects": [{}, {"material": {"color": [0.0, 1.0, 0.0]}}]})
    after = r.render()
    assert r.stats["stages_run"] == ["shade"]
    assert np.array_equal(before[owner == 0], after[owner == 0])
    assert not np.array_equal(before[owner == 1], after[owner == 1])
    assert np.array_equal(after, Renderer(s.copy()).render())


@pytest.mark.parametrize("model", MODELS)
def test_a_hidden_object_is_not_drawn(model):
    s = two_objects()
    s.update({"objects": [{}, {"visible": False}]})
    r = Renderer(s)
    img = r.render(model)
    only = Scene({**s.to_dict(), "objects": [s.to_dict()["objects"][0]]})
    assert np.array_equal(img, Renderer(only).render(model))
    ring = r.stats["objects"][1]
    assert not ring["drawn"] and ring["covered_pixels"] == 0 and ring["triangles"] > 0
    assert ring["stages_run"] == ["geometry", "normals"]


def test_nothing_visible_draws_the_background():
    s = two_objects(background=[0.2, 0.4, 0.6])
    s.update({"objects": [{"visible": False}, {"visible": False}]})
    r = Renderer(s)
    img = r.render()
    assert (img == [51, 102, 153]).all() and r.stats["covered_pixels"] == 0


def test_per_object_counts_add_up():
    s = two_objects()
    r = Renderer(s)
    r.render()
    objs = r.stats["objects"]
    assert [o["name"] for o in objs] == ["ball", "ring"]
    assert sum(o["covered_pixels"] for o in objs) == r.stats["covered_pixels"]
    assert sum(o["triangles_visible"] for o in objs) == r.stats["triangles_visible"]
    assert sum(o["triangles"] for o in objs) == r.stats["triangles"]
    assert sum(o["triangles_culled_hidden"] for o in objs) == r.stats["triangles_culled_hidden"]
    assert all(o["covered_pixels"] > 0 and o["drawn"] for o in objs)


def test_each_closed_solid_skips_its_own_hidden_side():
    # a mirrored sphere (its hidden side is the winding's front), a torus, and an open
    # plane behind them (both of its sides drawn): three facings in one raster stage
    s = Scene(
        {
            "render": {"size": [96, 72]},
            "camera": {"position": [0.0, 0.0, 7.0]},
            "objects": [
                {"mesh": {"resolution": 20}, "transform": {"scale": [-0.7, 0.7, 0.7],
                                                           "translate": [-1.0, 0.0, 0.5]}},
                {"mesh": {"source": "torus", "resolution": 16},
                 "transform": {"translate": [1.0, 0.0, 0.0], "rotate": [60.0, 0.0, 0.0]}},
                {"mesh": {"source": "plane", "resolution": 4},
                 "transform": {"translate": [0.0, 0.0, -1.0], "scale": [3.0, 2.0, 1.0],
                               "rotate": [0.0, 180.0, 0.0]}},
            ],
        }
    )  # fmt: skip
    a = Renderer(s)
    img_a = a.render().copy()
    assert [a.hidden_side(i) for i in range(3)] == [True, False, None]
    b = Renderer(s)
    b.occlusion_culling = False
    img_b = b.render()
    hidden = [o["triangles_culled_hidden"] for o in a.stats["objects"]]
    assert hidden[0] > 0 and hidden[1] > 0 and hidden[2] == 0
    assert a.stats["triangles_culled_hidden"] == sum(hidden)
    assert np.array_equal(a.frame.raster.gbuffer.tri >= 0, b.frame.raster.gbuffer.tri >= 0)
    assert np.array_equal(a.frame.pixel_objects(), b.frame.pixel_objects())
    differ = (img_a != img_b).any(axis=2)
    assert differ.sum() <= 4  # at most a depth tie where front and back meet at a silhouette


def test_the_first_stages_keep_each_objects_cache_across_reorders():
    s = two_objects()
    r = Renderer(s)
    r.render()
    objs = s.to_dict()["objects"]
    s.set_objects([objs[1], objs[0]])  # the same two objects, drawn in the other order
    img = r.render()
    assert [o["stages_run"] for o in r.stats["objects"]] == [[], []]
    assert np.array_equal(img, Renderer(s.copy()).render())


def test_a_classic_scene_reports_one_object():
    r = Renderer(make_scene(render={"size": [48, 40]}))
    r.render()
    (obj,) = r.stats["objects"]
    assert obj["name"] == "object 1" and obj["covered_pixels"] == r.stats["covered_pixels"]
    assert r.frame.object_names == ("object 1",)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("hide", [None, 0])
def test_the_fast_renderer_draws_the_textbooks_scene_of_objects(model, hide):
    from tests.render.test_textbook import compare
    from viewer.render import textbook as tb

    s = two_objects(size=[64, 48], shading=model)
    s.add_object({"mesh": {"source": "floor", "resolution": 3},
                  "transform": {"translate": [0.0, -1.0, 0.0]},
                  "material": {"color": [0.7, 0.7, 0.6]}})  # fmt: skip
    if hide is not None:
        s.update({"objects": [{"visible": i != hide} for i in range(3)]})
    counts = compare(s)  # same pixels, same triangle per pixel, colours within one level
    assert counts["covered"] > 500
    pic = tb.draw(s)
    r = Renderer(s)
    r.render()
    same = pic.source == np.append(r.frame.raster.clipped.source, -1)[r.frame.raster.gbuffer.tri]
    assert np.array_equal(pic.object[same], r.frame.pixel_objects()[same])
    assert set(np.unique(pic.object)) == ({-1, 1, 2} if hide == 0 else {-1, 0, 1, 2})
