"""Flat, Gouraud and Phong against the contract's equation, on small images."""

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.render.analytic import ray_cast
from viewer.render.illumination import shade, to_8bit, view_lights
from viewer.render.pipeline import Renderer

SMALL = [96, 72]


def interior(mask):
    """Pixels whose 8 neighbours are covered too (silhouette pixels excluded)."""
    m = mask.copy()
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = False
    out = m.copy()
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            out &= np.roll(np.roll(mask, dr, 0), dc, 1)
    return out


def test_flat_gives_exactly_one_colour_per_triangle(strict_numpy):
    s = make_scene(mesh={"resolution": 12}, render={"shading": "flat", "size": SMALL},
                   lights=[{"kind": "point", "position": [1, 2, 3]}])  # fmt: skip
    r = Renderer(s)
    img = r.render()
    tri = r.frame.raster.gbuffer.tri
    src = r.frame.raster.clipped.source
    for t in np.unique(tri[tri >= 0]):
        colours = np.unique(img[tri == t], axis=0)
        assert len(colours) == 1
    # and the colour is the contract's equation at the centroid with the face normal
    v = r.frame.view
    lights = view_lights(s.lights, s.camera)
    for t in np.unique(tri[tri >= 0])[:20]:
        o = src[t]
        expect = to_8bit(shade(v.centroids[o], v.face_normals[o], lights, s.material, "phong"))
        got = img[tri == t][0]
        assert np.abs(got.astype(int) - expect).max() <= 1


@pytest.mark.parametrize("perspective_correct", [True, False])
def test_gouraud_is_the_barycentric_mix_of_vertex_colours(perspective_correct, strict_numpy):
    s = make_scene(
        mesh={"resolution": 10},
        camera={"position": [0.5, 0.8, 3.0]},
        lights=[{"kind": "point", "position": [1.5, 1.0, 2.0]}],
        render={"shading": "gouraud", "size": SMALL, "perspective_correct": perspective_correct},
    )
    r = Renderer(s)
    img = r.render().astype(int)
    ras = r.frame.raster
    front, back = r.frame.vertex_colors
    gb = ras.gbuffer
    rows, cols = np.nonzero(gb.tri >= 0)
    t = gb.tri[rows, cols]
    ids = ras.clipped.triangles[t]  # (p, 3)
    b = np.stack(
        [1.0 - gb.b1[rows, cols] - gb.b2[rows, cols], gb.b1[rows, cols], gb.b2[rows, cols]], 1
    )
    if perspective_correct:
        b = b * ras.inv_w[ids]
        b /= b.sum(axis=1, keepdims=True)
    vc = np.where(ras.front[t][:, None, None], front[ids], back[ids])  # (p, 3, 3)
    expect = to_8bit(np.einsum("pc,pck->pk", b, vc))
    assert np.abs(img[rows, cols] - expect).max() <= 1
    # the vertex colours themselves are the equation at the vertex with its normal
    lights = view_lights(s.lights, s.camera)
    lit = np.unique(ids[ras.front[t]])
    ref = np.clip(shade(ras.P[lit], ras.N[lit], lights, s.material, "phong"), 0, 1)
    np.testing.assert_allclose(front[lit], ref, atol=1e-6)


def _plane_scene(**render):
    return make_scene(
        mesh={"source": "plane", "resolution": 3},
        transform={"rotate": [-50.0, 20.0, 0.0]},
        camera={"position": [0.4, 0.6, 3.0]},
        lights=[{"kind": "point", "position": [0.3, 0.5, 0.7], "color": [1.0, 0.9, 0.8]}],
        material={"shininess": 20.0, "specular": 0.8, "specular_color": [0.9, 0.9, 1.0]},
        render={"size": SMALL, **render},
    )


@pytest.mark.parametrize("illumination", ["phong", "blinn-phong"])
def test_phong_on_a_plane_equals_the_equation_per_pixel(illumination, strict_numpy):
    s = _plane_scene(shading="phong", illumination=illumination)
    img = Renderer(s).render().astype(int)
    hits = ray_cast(s)  # exact ray-plane intersection at every pixel centre
    lights = view_lights(s.lights, s.camera)
    expect = to_8bit(shade(hits.p_view, hits.n_view, lights, s.material, illumination))
    inner = interior(hits.hit) & interior(img.sum(axis=2) > 0)
    assert inner.sum() > 1000
    assert np.abs(img[inner] - expect[inner]).max() <= 1


def test_phong_and_blinn_phong_differ_where_they_must():
    a = Renderer(_plane_scene(illumination="phong")).render().astype(int)
    b = Renderer(_plane_scene(illumination="blinn-phong")).render().astype(int)
    assert np.abs(a - b).max() > 20  # the highlights differ in size and place
    s0 = _plane_scene(illumination="phong")
    s0.update({"material": {"specular": 0.0}})
    s1 = _plane_scene(illumination="blinn-phong")
    s1.update({"material": {"specular": 0.0}})
    assert (Renderer(s0).render() == Renderer(s1).render()).all()  # only S differs


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_zero_light_intensity_leaves_ambient_only(shading):
    s = make_scene(
        mesh={"resolution": 12},
        lights=[{"intensity": 0.0}],
        material={"ambient": 0.3, "color": [0.5, 0.4, 1.0]},
        render={"shading": shading, "size": SMALL},
    )
    img = Renderer(s).render()
    covered = img.sum(axis=2) > 0
    assert covered.sum() > 500
    expect = to_8bit(0.3 * np.array([0.5, 0.4, 1.0]))
    assert (img[covered] == expect).all()


def _gouraud_plane(rotate, perspective_correct):
    return make_scene(
        mesh={"source": "plane", "resolution": 1},
        transform={"rotate": rotate, "scale": [1.5, 1.5, 1.0]},
        camera={"position": [0.0, 0.0, 3.0]},
        lights=[{"kind": "point", "position": [1.2, 1.2, 0.4]}],
        material={"specular": 0.0},
        render={"shading": "gouraud", "size": SMALL, "perspective_correct": perspective_correct},
    )


def test_screen_space_and_perspective_correct_agree_on_a_plane_parallel_to_the_screen():
    a = Renderer(_gouraud_plane([0, 0, 0], True)).render().astype(int)
    b = Renderer(_gouraud_plane([0, 0, 0], False)).render().astype(int)
    assert np.abs(a - b).max() <= 1


def test_screen_space_and_perspective_correct_differ_on_a_receding_plane():
    a = Renderer(_gouraud_plane([-70, 0, 0], True)).render().astype(int)
    b = Renderer(_gouraud_plane([-70, 0, 0], False)).render().astype(int)
    assert np.abs(a - b).max() >= 8
