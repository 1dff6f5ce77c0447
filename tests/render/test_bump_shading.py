"""Bump mapping in the renderer: per pixel (Phong), per vertex (Gouraud), never flat;
``displace = true`` as true geometry, the surface bump mapping imitates."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import viewer
from viewer.render.pipeline import Renderer


def _scene(shading="phong", resolution=160, **material) -> dict:
    return {
        "mesh": {"source": "sphere", "resolution": resolution},
        "material": {"bump": "bumps", "bump_height": 0.03, "texture_scale": [2.0, 1.0],
                     **material},
        "render": {"size": [160, 160], "shading": shading},
    }  # fmt: skip


def _eroded(mask: np.ndarray, k: int = 1) -> np.ndarray:
    for _ in range(k):
        pad = np.pad(mask, 1)
        h, w = mask.shape
        mask = mask & pad[:-2, 1:-1][:h, :w] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    return mask


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_a_flat_height_field_changes_nothing(shading, tmp_path):
    Image.fromarray(np.full((8, 8, 3), 140, np.uint8)).save(tmp_path / "flat.png")
    flat = viewer.render(viewer.load_scene(_scene(shading, 32, bump=str(tmp_path / "flat.png"))))
    zero = viewer.render(viewer.load_scene(_scene(shading, 32, bump_height=0.0)))
    plain = viewer.render(viewer.load_scene(_scene(shading, 32, bump="")))
    assert np.array_equal(flat, zero)  # no slope: the normal bit for bit
    assert np.abs(flat.astype(int) - plain).max() <= 1  # A + S against one sum: a rounding


def test_flat_shading_ignores_the_bump():
    bumped = viewer.render(viewer.load_scene(_scene("flat", 32)))
    plain = viewer.render(viewer.load_scene(_scene("flat", 32, bump="")))
    assert np.array_equal(bumped, plain)


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_the_bump_shows(shading):
    bumped = viewer.render(viewer.load_scene(_scene(shading)))
    plain = viewer.render(viewer.load_scene(_scene(shading, bump="")))
    assert np.abs(bumped.astype(int) - plain).max(axis=2).mean() > 2


def test_bump_and_displacement_agree_inside_and_differ_at_the_silhouette():
    # at ~25k triangles the displaced sphere is the true bumpy surface; bump mapping
    # shades the smooth sphere's pixels with its normals
    shaded = {}
    for name, extra in (("bump", {}), ("displaced", {"displace": True}), ("smooth", {"bump": ""})):
        r = Renderer(viewer.load_scene(_scene(**extra)))
        img = r.render()
        shaded[name] = (img, r.frame.raster.gbuffer.tri >= 0)
    (bump, m_bump), (disp, m_disp), (_, m_smooth) = (
        shaded["bump"], shaded["displaced"], shaded["smooth"])  # fmt: skip
    # the silhouette: bump mapping keeps the smooth outline, displacement does not
    assert np.array_equal(m_bump, m_smooth)
    assert (m_bump ^ m_disp).sum() > 200
    # inside (two pixels from either outline): the same shading, to a few levels
    inside = _eroded(m_bump & m_disp, 2)
    d = np.abs(bump.astype(int) - disp).max(axis=2)[inside]
    assert d.mean() < 4.0, d.mean()
    assert np.percentile(d, 95) < 16, np.percentile(d, 95)


def test_bump_stages_and_reuse():
    scene = viewer.load_scene(_scene(resolution=32))
    r = Renderer(scene)
    r.render()
    runs = []
    for k in range(3):
        scene.update({"lights": [{"position": [1.0, 2.0 + k, 1.0]}]})
        r.render()
        runs.append((r.stats["stages_run"], r.stats["phong_geometry"]))
    assert runs == [(["shade"], "interpolated, kept"), (["shade"], "reused"),
                    (["shade"], "reused")]  # fmt: skip
    scene.update({"material": {"bump_height": 0.05}})
    r.render()
    assert r.stats["stages_run"] == ["shade"]
    assert r.stats["phong_geometry"] == "interpolated"  # the kept normals were the old bump's
    scene.update({"material": {"displace": True}})
    r.render()
    assert r.stats["stages_run"] == ["geometry", "normals", "transform", "raster", "shade"]


def test_the_reference_of_a_bump_map_is_the_displaced_surface():
    from viewer.reference import render_reference
    from viewer.reference.plotter import DISPLACED_RESOLUTION

    bumped = render_reference(viewer.load_scene(_scene(resolution=48)))
    # displaced at the reference's fine tessellation, not the scene's 48 segments
    fine = DISPLACED_RESOLUTION["sphere"]
    displaced = render_reference(viewer.load_scene(_scene(resolution=fine, displace=True)))
    smooth = render_reference(viewer.load_scene(_scene(resolution=48, bump="")))
    assert np.array_equal(bumped, displaced)
    assert not np.array_equal(bumped, smooth)
