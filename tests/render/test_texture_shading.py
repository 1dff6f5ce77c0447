"""Textures in the software renderer: where the stages run, exact pixels, perspective."""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from viewer.render.analytic_texture import exact_uv
from viewer.render.pipeline import Renderer
from viewer.render.texture.procedural import DARK, LIGHT
from viewer.render.texturing import uv_image

MODELS = ("flat", "gouraud", "phong")


def _face_on(shading: str, filt: str = "nearest", size: int = 64) -> dict:
    # the plane [-1, 1]^2 exactly fills a parallel view: pixel (r, c) sees
    # u = (c + 1/2) / size, v = 1 - (r + 1/2) / size
    return {
        "mesh": {"source": "plane", "resolution": 4},
        "camera": {"projection": "parallel", "parallel_scale": 1.0},
        "material": {
            "texture": "checker",
            "texture_filter": filt,
            "ambient": 1.0,
            "diffuse": 0.0,
            "specular": 0.0,
            "color": [0.3, 0.6, 0.9],
        },
        "render": {"size": [size, size], "shading": shading},
    }


@pytest.mark.parametrize("shading", MODELS)
@pytest.mark.parametrize("filt", ["nearest", "bilinear", "mipmap"])
def test_checker_face_on_shows_its_two_colours_at_texel_centres(shading, filt):
    img = viewer.render(viewer.load_scene(_face_on(shading, filt)))
    # the checker has 8 squares a side: 8 pixels each here; skip each square's edge pixels
    idx = np.arange(64)
    inner = (idx % 8 != 0) & (idx % 8 != 7)
    rows, cols = np.meshgrid(idx[inner], idx[inner], indexing="ij")
    light = ((63 - rows) // 8 + cols // 8) % 2 == 0  # the square at u = v = 0 is light
    # the texel as the texture holds it (float32), times ka = 1: the pixel is 255 T rounded
    # (a texel of 0.9 is 229.49999 in float32 arithmetic: either neighbour is a rounding)
    t = np.where(light[..., None], np.float32(LIGHT[0]), np.float32(DARK[0])).astype(float)
    assert np.abs(img[rows, cols] - 255.0 * t).max() <= 0.5 + 1e-4


def test_untextured_scene_pays_nothing():
    table = {"render": {"size": [96, 72]}}
    r = Renderer(viewer.load_scene(table))
    r.render()
    assert r.frame.texture is None and r.frame.raster.textures == {}
    plain = viewer.load_scene(table)
    assert np.array_equal(viewer.render(plain), r.frame.image)


def _stages(r: Renderer, scene, change) -> list[str]:
    scene.update(change)
    r.render()
    return r.stats["stages_run"]


@pytest.mark.parametrize("shading", MODELS)
def test_texture_changes_run_the_shade_stage_only(shading):
    scene = viewer.load_scene(
        {"material": {"texture": "uv-grid"}, "render": {"size": [96, 72], "shading": shading}}
    )
    r = Renderer(scene)
    r.render()
    first = r.frame.texture
    assert _stages(r, scene, {"lights": [{"position": [0.0, 2.0, 1.0]}]}) == ["shade"]
    assert r.frame.texture is first  # a light move reuses the texels
    for change in (
        {"material": {"texture": "checker"}},
        {"material": {"texture_filter": "bilinear"}},
        {"material": {"texture_scale": [2.0, 3.0]}},
        {"mesh": {"uv": "spherical"}},
        {"material": {"texture": ""}},
    ):
        assert _stages(r, scene, change) == ["shade"], change
    assert r.frame.texture is None


def test_each_object_its_own_texture_or_none():
    objects = [
        {"mesh": {"source": "floor"}, "transform": {"translate": [0, -1, 0]},
         "material": {"texture": "checker", "color": [1.0, 0.0, 0.0]}},
        {"material": {"color": [0.2, 0.4, 0.9]}},
    ]  # fmt: skip
    scene = viewer.load_scene(
        {"objects": objects, "camera": {"position": [0, 1.5, 6]}, "render": {"size": [120, 90]}}
    )
    r = Renderer(scene)
    img = r.render()
    pix = r.frame.pixel_objects()
    floor, ball = img[pix == 0].astype(int), img[pix == 1].astype(int)
    # the floor is grey (the checker replaces its red); the ball keeps its own blue
    assert np.abs(floor[:, 0] - floor[:, 1]).max() <= 1
    assert (ball[:, 2] >= ball[:, 0]).all()
    # the ball untextured in a textured scene: what it is on its own, within a level
    alone = viewer.load_scene({**scene.to_dict(), "objects": [{}, objects[1]]})
    alone.update({"objects": [{"visible": False}]})
    ref = viewer.render(alone)
    both = pix == 1
    assert np.abs(ref[both].astype(int) - img[both]).max() <= 1


def _floor(persp: bool) -> dict:
    return {
        "mesh": {"source": "plane", "resolution": 1},
        "transform": {"rotate": [-90.0, 0.0, 0.0], "scale": [2.0, 2.0, 2.0]},
        "camera": {"position": [0.0, 0.5, 2.4], "focal_point": [0.0, 0.0, 0.0]},
        "material": {"texture": "checker", "texture_filter": "nearest"},
        "render": {"size": [128, 96], "perspective_correct": persp},
    }


def test_perspective_correct_uv_is_the_exact_uv_and_affine_is_not():
    exact = exact_uv(viewer.load_scene(_floor(True)))
    errors = {}
    for persp in (True, False):
        r = Renderer(viewer.load_scene(_floor(persp)))
        r.render()
        uv = uv_image(r.frame.raster.gbuffer.tri, r.frame.texture.planes)
        both = exact.hit & np.isfinite(uv[..., 0])
        assert both.sum() > 2000
        errors[persp] = np.abs(uv[both] - exact.uv[both]).max()
    # the rasterizer's weights come from corners snapped to 1/256 pixel: (u, v) is exact
    # to that (here under 2e-4, 5 % of one of the checker's 256 texels)
    assert errors[True] < 2e-4
    assert errors[False] > 0.02  # the lecture's distortion, in texture units


def test_affine_and_perspective_images_differ_on_a_receding_floor():
    a = viewer.render(viewer.load_scene(_floor(True)))
    b = viewer.render(viewer.load_scene(_floor(False)))
    differ = np.any(a != b, axis=2)
    assert differ.mean() > 0.05


def test_clipped_corners_carry_their_uv():
    # the near plane cuts the floor: the new corners' (u, v) come from their triangle's
    table = _floor(True)
    table["camera"] = {"position": [0.0, 0.3, 0.5], "focal_point": [0.0, 0.0, -1.0],
                       "clipping_range": [0.6, 100.0]}  # fmt: skip
    r = Renderer(viewer.load_scene(table))
    r.render()
    assert r.stats["triangles_clipped"] > 0
    exact = exact_uv(viewer.load_scene(table))
    uv = uv_image(r.frame.raster.gbuffer.tri, r.frame.texture.planes)
    both = exact.hit & np.isfinite(uv[..., 0])
    assert both.sum() > 1000
    assert np.abs(uv[both] - exact.uv[both]).max() < 2e-4


@pytest.mark.parametrize("shading", MODELS)
def test_a_constant_texture_draws_what_that_material_colour_draws(shading, tmp_path):
    # T replaces C in ambient and diffuse, Cs stays: so a texture of one colour T is the
    # untextured material of colour T (within a level: the sums are ordered differently)
    from PIL import Image

    Image.fromarray(np.full((4, 4, 3), (200, 120, 40), np.uint8)).save(tmp_path / "t.png")
    t = [200 / 255, 120 / 255, 40 / 255]
    table = {
        "mesh": {"source": "torus", "resolution": 24},
        "camera": {"position": [0.0, 2.0, 4.0]},
        "material": {"texture": str(tmp_path / "t.png"), "specular": 0.4, "diffuse": 0.6},
        "render": {"size": [96, 72], "shading": shading},
    }
    textured = viewer.render(viewer.load_scene(table))
    plain = viewer.load_scene({**table, "material": {**table["material"], "texture": "",
                                                     "color": t}})  # fmt: skip
    ref = viewer.render(plain)
    assert np.abs(textured.astype(int) - ref).max() <= 1
    assert np.any(textured != viewer.render(viewer.load_scene({**table, "material": {}})))
