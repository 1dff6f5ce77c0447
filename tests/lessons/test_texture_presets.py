"""The texture and bump lessons (19 ... 24): each claim of a text, measured on the image.

As in ``test_presets.py``: 160 x 120, 8-bit levels, tolerances with their
reasons. "Interior" here is the covered pixels two or three pixels inside
the outline (a binary erosion by the 4-neighbour cross), where shading, not coverage,
is compared.
"""

from __future__ import annotations

import numpy as np

import viewer
from tests.render.test_occlusion import erode
from viewer.assets import SCENES
from viewer.render.analytic_texture import render_analytic_textured
from viewer.render.texture import load_texture

SIZE = (160, 120)


def count_regions(mask: np.ndarray) -> int:
    """How many 4-connected regions ``mask`` has (a flood fill from each unvisited pixel)."""
    seen = np.zeros(mask.shape, bool)
    h, w = mask.shape
    n = 0
    for r0, c0 in zip(*np.nonzero(mask), strict=True):
        if seen[r0, c0]:
            continue
        n += 1
        seen[r0, c0] = True
        stack = [(r0, c0)]
        while stack:
            r, c = stack.pop()
            for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if 0 <= rr < h and 0 <= cc < w and mask[rr, cc] and not seen[rr, cc]:
                    seen[rr, cc] = True
                    stack.append((rr, cc))
    return n


def load(pattern: str, size=SIZE):
    (path,) = SCENES.glob(pattern)
    scene = viewer.load_scene(path)
    scene.update({"render": {"size": list(size)}})
    return scene


def render(scene, material=None, shading=None):
    """(image, coverage mask) of ``scene`` with ``material`` keys changed."""
    if material:
        scene.update({"material": material})
    r = viewer.Renderer(scene)
    img = r.render(shading).astype(int)
    return img, r.frame.raster.gbuffer.mask.copy()


def test_19_affine_texture_coordinates_are_far_from_the_exact_floor():
    """Screen-space (u, v) misplaces the checkerboard; perspective-correct (u, v) is exact.

    Against the exactly textured ideal floor (``render_analytic_textured``:
    the texel at the ray-cast (u, v), the same bilinear filter), over the
    pixels both cover (8676): RMSE 123 levels affine, half of them off by
    more than 64 levels (a light square where a dark one belongs); 0.12
    perspective-correct (the rasterizer's 1/256-pixel snapping moves a few
    texel edges by a pixel).
    """
    scene = load("19_*.toml")
    cfg = scene.config
    assert not cfg.render.perspective_correct and cfg.material.texture == "checker"
    m = cfg.material
    tex = load_texture(m.texture)
    ideal, hit = render_analytic_textured(cfg, tex, m.texture_filter.value, m.texture_scale)
    errors = {}
    for correct in (False, True):
        scene.update({"render": {"perspective_correct": correct}})
        img, mask = render(scene)
        both = mask & hit
        assert both.sum() > 3000
        d = img[both] - ideal[both].astype(int)
        errors[correct] = (np.sqrt((d**2).mean()), (np.abs(d).max(axis=-1) > 64).mean())
    assert errors[False][0] > 100 and errors[False][1] > 0.4
    assert errors[True][0] < 1.0 and errors[True][1] < 0.001


def test_20_only_the_mipmap_greys_the_distant_checkerboard():
    """Far away, nearest and bilinear sample a few of the many texels a pixel covers.

    In the far third of the floor's rows the checker's squares are smaller
    than a pixel: the picture there should be the squares' average grey.
    Measured standard deviation of green over those 3484 pixels: nearest 99
    levels, bilinear 98 (the moiré: light and dark at random), mipmapped 3.1
    (the grey of the averaged levels), all three with the same mean, 124.
    """
    scene = load("20_*.toml")
    assert scene.config.material.texture_filter.value == "nearest"
    spread, mean = {}, {}
    for f in ("nearest", "bilinear", "mipmap"):
        img, mask = render(scene, {"texture_filter": f})
        rows = np.flatnonzero(mask.any(axis=1))
        far = mask.copy()
        far[rows.min() + (rows.max() - rows.min()) // 3 :] = False
        assert far.sum() > 1000
        green = img[..., 1][far]
        spread[f], mean[f] = green.std(), green.mean()
    assert spread["nearest"] > 80 and spread["bilinear"] > 80
    assert spread["mipmap"] < 5
    assert max(mean.values()) - min(mean.values()) < 3  # the same grey on average


def test_21_bumps_change_the_shading_not_the_outline():
    """The orange: the coverage is the smooth sphere's bit for bit; the shading is not.

    Measured: the same covered pixels; inside, the bumped sphere is 7
    levels from the smooth one on average (20 at the 95th percentile); its
    highlight (blue > 120, the white specular on orange) is 10 separate
    glints where the smooth sphere's is one spot.
    """
    scene = load("21_*.toml")
    m = scene.config.material
    assert m.bumped and scene.config.render.shading.value == "phong"
    bumped, mask_b = render(scene)
    smooth, mask_s = render(scene, {"bump": ""})
    assert np.array_equal(mask_b, mask_s)
    inside = erode(mask_s, 2)
    d = np.abs(bumped - smooth).max(axis=-1)[inside]
    assert d.mean() > 4 and np.percentile(d, 95) > 12
    glints = {k: count_regions(img[..., 2] > 120) for k, img in (("b", bumped), ("s", smooth))}
    assert glints["s"] == 1 and glints["b"] >= 5


def test_22_the_displaced_silhouette_is_wavy_the_bumped_one_is_not():
    """Bump mapping keeps the smooth outline; displacement by the same field moves it.

    Measured: the bumped sphere covers exactly the smooth sphere's pixels;
    the displaced one differs from it at 364 pixels, all at the rim. Inside
    (3 pixels in from both outlines) the bumped shading is 1.8 levels from
    the displaced surface's on average, against 5.1 for the smooth sphere:
    bump mapping gets the inside right and only the inside.
    """
    scene = load("22_*.toml")
    assert scene.config.material.bumped
    bumped, mask_b = render(scene)
    displaced, mask_d = render(scene, {"displace": True})
    smooth, mask_s = render(scene, {"displace": False, "bump": ""})
    assert np.array_equal(mask_b, mask_s)
    assert (mask_d ^ mask_s).sum() > 200
    inside = erode(mask_b & mask_d, 3)
    to_true = np.abs(bumped - displaced).max(axis=-1)[inside].mean()
    smooth_to_true = np.abs(smooth - displaced).max(axis=-1)[inside].mean()
    assert to_true < 2.5 and smooth_to_true > 2 * to_true


def test_23_the_bump_map_vanishes_under_gouraud():
    """Bumps smaller than a triangle fall between Gouraud's vertices.

    The same bumps (on and off) under each model, over the covered pixels:
    Phong changes by 19.6 levels on average (150 at most), Gouraud by 0.03
    (2 at most: a few vertices land on a dome's flank), flat by exactly 0
    (no bump under flat shading).
    """
    scene = load("23_*.toml")
    assert scene.config.render.shading.value == "gouraud" and scene.config.material.bumped
    change = {}
    for model in ("flat", "gouraud", "phong"):
        bumped, mask = render(scene, {"bump": "bumps"}, model)
        smooth, _ = render(scene, {"bump": ""}, model)
        change[model] = np.abs(bumped - smooth).max(axis=-1)[mask]
    assert change["flat"].max() == 0
    assert change["gouraud"].mean() < 0.5 and change["gouraud"].max() <= 8
    assert change["phong"].mean() > 10
    assert change["phong"].mean() > 20 * change["gouraud"].mean()


def test_24_each_object_is_drawn_with_its_own_material():
    """Four objects in one z-buffer, each pixel lit with its own object's material.

    Measured over each object's pixels (``Frame.pixel_objects``): the red
    sphere's mean is (142, 19, 19) over 611 pixels, the green cube's
    (26, 84, 32) over 772, the brick teapot's the bricks' red-brown
    (94, 49, 38) over 931, and the floor's 10512 are the checker's greys
    from 23 to 253 with all three channels equal at every pixel.
    """
    scene = load("24_*.toml")
    cfg = scene.config
    assert [o.name for o in cfg.objects] == ["floor", "red sphere", "green cube", "brick teapot"]
    r = viewer.Renderer(scene)
    img = r.render().astype(int)
    owner = np.asarray(r.frame.pixel_objects())
    means = {}
    for i, obj in enumerate(cfg.objects):
        sel = owner == i
        assert sel.sum() > 300, obj.name  # every object is in view
        means[obj.name] = img[sel].mean(axis=0)
    red, green, teapot = means["red sphere"], means["green cube"], means["brick teapot"]
    assert red[0] > 2 * red[1] and red[0] > 2 * red[2]
    assert green[1] > 1.5 * green[0] and green[1] > 1.5 * green[2]
    assert teapot[0] > teapot[1] > teapot[2]
    floor = img[owner == 0]
    assert np.ptp(floor, axis=-1).max() <= 1
    assert floor[:, 1].min() < 60 and floor[:, 1].max() > 180  # dark and light squares
    # in the narrowest panel (square) the floor runs out of the picture, the objects do not
    square = load("24_*.toml", (120, 120))
    r = viewer.Renderer(square)
    r.render()
    on_it = np.asarray(r.frame.pixel_objects()) > 0
    assert on_it.any()
    assert not (on_it[0].any() or on_it[-1].any() or on_it[:, 0].any() or on_it[:, -1].any())
