"""The VTK reference draws our textured model: two passes summed, nearest and bilinear.

Our textured Phong against it on interior pixels (not at the silhouette,
more than a tenth of a texel from a texel edge): within 1 level. The
mipmapped difference is measured, not bounded to 1 (the GPU's level comes
from 2 x 2 pixel quads, ours from exact derivatives: docs/VTK_TEXTURES.md).
"""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from viewer.reference import describe, render_reference
from viewer.render.pipeline import Renderer
from viewer.render.texture import load_texture
from viewer.render.texturing import uv_image


def _scene(texture: str, filt: str, source: str = "sphere", **material) -> dict:
    return {
        "mesh": {"source": source, "resolution": 48},
        "camera": {"position": [0.0, 1.5, 4.5]},
        "lights": [
            {"position": [1.0, 1.0, 1.0]},
            {"position": [-2.0, 0.5, 1.0], "intensity": 0.4},
        ],
        "material": {"texture": texture, "texture_filter": filt, **material},
        "render": {"size": [160, 120]},
    }


def _eroded(mask: np.ndarray) -> np.ndarray:
    """The pixels of ``mask`` whose eight neighbours are in it too."""
    pad = np.pad(mask, 1)
    h, w = mask.shape
    out = mask.copy()
    for dr in (0, 1, 2):
        for dc in (0, 1, 2):
            out &= pad[dr : dr + h, dc : dc + w]
    return out


def _interior(r: Renderer, texels: tuple[int, int], scale, margin: float = 0.1) -> np.ndarray:
    """Covered pixels whose 3 x 3 neighbours are covered, away from texel edges."""
    tri = r.frame.raster.gbuffer.tri
    inside = _eroded(tri >= 0)
    uv = uv_image(tri, r.frame.texture.planes)
    h, w = texels
    x = np.nan_to_num(uv[..., 0]) * scale[0] * w
    y = np.nan_to_num(uv[..., 1]) * scale[1] * h
    # nearest: distance to a texel edge; bilinear: to a texel centre line (its kink)
    fx, fy = x - np.floor(x), y - np.floor(y)
    away = np.minimum(np.minimum(fx, 1 - fx), np.minimum(fy, 1 - fy)) > margin
    return inside & away


def _flat_footprint(r: Renderer, tex: np.ndarray, scale) -> np.ndarray:
    """Pixels where the 2 x 2 texels of the bilinear lookup are all the same."""
    uv = np.nan_to_num(uv_image(r.frame.raster.gbuffer.tri, r.frame.texture.planes))
    h, w = tex.shape[:2]
    x = (uv[..., 0] * scale[0]) % 1.0 * w - 0.5
    y = (1.0 - (uv[..., 1] * scale[1]) % 1.0) * h - 0.5
    c0, r0 = np.floor(x).astype(int) % w, np.floor(y).astype(int) % h
    c1, r1 = (c0 + 1) % w, (r0 + 1) % h
    a = tex[r0, c0]
    return np.all((tex[r0, c1] == a) & (tex[r1, c0] == a) & (tex[r1, c1] == a), axis=-1)


@pytest.mark.parametrize(
    ("filt", "texture", "source", "scale"),
    [
        ("nearest", "uv-grid", "sphere", (1.0, 1.0)),
        ("nearest", "checker", "torus", (2.0, 1.0)),
        ("nearest", "earth", "sphere", (1.0, 1.0)),
        ("bilinear", "uv-grid", "sphere", (1.0, 1.0)),
        ("bilinear", "checker", "torus", (2.0, 1.0)),
        # (a photograph has almost no four equal neighbours: the earth is measured below)
    ],
)
def test_textured_phong_matches_vtk_within_one_level(filt, texture, source, scale):
    scene = viewer.load_scene(_scene(texture, filt, source, texture_scale=list(scale)))
    r = Renderer(scene)
    ours = r.render()
    ref = render_reference(scene)
    tex = load_texture(texture).image
    mask = _interior(r, tex.shape[:2], scale)
    if filt == "bilinear":
        # away from texel edges, for bilinear: the four texels it blends are one colour
        # (where they differ, llvmpipe's 8-bit filter weights add up to a level: below)
        mask &= _flat_footprint(r, tex, scale)
    assert mask.sum() > 1500
    diff = np.abs(ours.astype(int) - ref)[mask]
    assert diff.max() <= 1, (diff.max(), (diff.max(axis=1) > 1).mean())


def test_a_scene_of_objects_with_and_without_textures():
    table = {
        "objects": [
            {"mesh": {"source": "floor"}, "transform": {"translate": [0.0, -1.0, 0.0]},
             "material": {"texture": "checker", "texture_filter": "nearest",
                          "texture_scale": [4.0, 4.0], "specular": 0.3}},
            {"material": {"color": [0.2, 0.5, 0.9]}},
        ],
        "camera": {"position": [0.0, 1.5, 6.0]},
        "render": {"size": [160, 120]},
    }  # fmt: skip
    scene = viewer.load_scene(table)
    r = Renderer(scene)
    ours = r.render()
    ref = render_reference(scene)
    pix = r.frame.pixel_objects()
    ball = _eroded(pix == 1)
    assert np.abs(ours.astype(int) - ref)[ball].max() <= 1
    floor = _interior(r, (256, 256), (4.0, 4.0)) & (pix == 0)
    assert floor.sum() > 1000
    assert np.abs(ours.astype(int) - ref)[floor].max() <= 1


def test_caption_says_two_passes_and_the_displaced_surface():
    tex = viewer.load_scene(_scene("checker", "nearest"))
    assert "two VTK passes summed" in describe("phong", tex)
    bump = viewer.load_scene({"material": {"bump": "bumps"}})
    assert "displaced surface" in describe("phong", bump)
    assert "displaced" not in describe("phong", viewer.load_scene({}))


def test_an_untextured_scene_draws_as_before_after_a_textured_one():
    scene = viewer.load_scene(_scene("checker", "nearest"))
    first = render_reference(scene).copy()
    scene.update({"material": {"texture": ""}})
    plain = render_reference(scene)
    fresh = render_reference(viewer.load_scene(scene.to_dict()))
    assert np.array_equal(plain, fresh)
    assert not np.array_equal(first, plain)


def test_bilinear_at_texel_edges_and_mipmap_are_close():
    # what the 1-level bound leaves out, measured: bilinear where the texels differ
    # (llvmpipe filters 8-bit texels with 8-bit weights) and mipmapping (the GPU's
    # level from 2 x 2 pixel quads, ours exact: docs/VTK_TEXTURES.md)
    for texture, filt, worst, share in (
        ("uv-grid", "bilinear", 2, 0.01),
        ("checker", "bilinear", 3, 0.01),
        ("earth", "bilinear", 2, 0.01),
        ("uv-grid", "mipmap", 6, 0.05),
        ("earth", "mipmap", 6, 0.10),
    ):
        scene = viewer.load_scene(_scene(texture, filt))
        r = Renderer(scene)
        ours = r.render()
        ref = render_reference(scene)
        mask = _eroded(r.frame.raster.gbuffer.tri >= 0)
        diff = np.abs(ours.astype(int) - ref)[mask].max(axis=1)
        assert diff.max() <= worst, (texture, filt, diff.max())
        assert (diff > 1).mean() < share, (texture, filt, (diff > 1).mean())


def test_a_bump_maps_reference_is_the_finely_displaced_surface():
    """The reference of a bump-mapped sphere of 24 segments is the displaced sphere of 384:
    our Phong of that surface within 1 level inside (measured: 1 pixel of 6480 at 2, where
    VTK and we pick different ones of the sub-pixel triangles), and its silhouette is wavy
    where the coarse displaced one is too coarse to show the bumps."""
    from viewer.reference.plotter import DISPLACED_RESOLUTION

    base = {"mesh": {"source": "sphere", "resolution": 24},
            "material": {"bump": "bumps", "bump_height": 0.04, "texture_scale": [4.0, 2.0]},
            "render": {"size": [160, 120]}}  # fmt: skip
    ref = render_reference(viewer.load_scene(base))
    fine = dict(base, mesh={"source": "sphere", "resolution": DISPLACED_RESOLUTION["sphere"]})
    fine["material"] = {**base["material"], "displace": True}
    r = Renderer(viewer.load_scene(fine))
    ours = r.render()
    inside = _eroded(r.frame.raster.gbuffer.tri >= 0)
    diff = np.abs(ours.astype(int) - ref).max(axis=-1)[inside]
    assert diff.max() <= 2 and np.mean(diff > 1) < 0.001
    coarse = dict(base, material={**base["material"], "displace": True})
    rc = Renderer(viewer.load_scene(coarse))
    rc.render()
    covered_ref = (ref != np.asarray(ref[0, 0])).any(axis=-1)
    assert ((rc.frame.raster.gbuffer.tri >= 0) != covered_ref).sum() > 50
    assert "finely tessellated" in describe("phong", viewer.load_scene(base))
    # flat and Gouraud picture the mesh's faces and vertices: their reference keeps it
    for shading in ("flat", "gouraud"):
        scene = viewer.load_scene(dict(base, render={**base["render"], "shading": shading}))
        coarse_ref = viewer.load_scene(dict(coarse, render=scene.to_dict()["render"]))
        assert np.array_equal(render_reference(scene), render_reference(coarse_ref))
        model = "flat" if shading == "flat" else "true-gouraud"
        assert "on the scene's mesh" in describe(model, scene)
