"""The analytic ray cast: exact silhouettes, hand-computed colours, exact torus roots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer.render.analytic import TORUS_R, TORUS_r, ray_cast, render_analytic
from viewer.render.illumination import to_8bit
from viewer.scene import Scene, SceneError
from viewer.scene.schema import parse_scene

W, H = 64, 48


@pytest.fixture(autouse=True)
def _strict_floats():
    # a silent NaN or overflow anywhere in the ray cast fails the test
    with np.errstate(all="raise"):
        yield


@pytest.fixture
def make_scene():
    """Scene(dict) at the test's small size."""

    def make(**sections) -> Scene:
        sections.setdefault("render", {"size": [W, H]})
        return Scene(sections)

    return make


def pixel_ndc(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) ndc x, y of the pixel centres, written out independently of analytic.py."""
    c, r = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    return 2.0 * c / width - 1.0, 1.0 - 2.0 * r / height


def parallel_xy(width: int, height: int, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) view-plane x, y of the pixel centres for a parallel camera."""
    nx, ny = pixel_ndc(width, height)
    return nx * scale * width / height, ny * scale


def torus_f(p: np.ndarray) -> np.ndarray:
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    k = TORUS_R**2 - TORUS_r**2
    return (x * x + y * y + z * z + k) ** 2 - 4.0 * TORUS_R**2 * (x * x + z * z)


def torus_grad(p: np.ndarray) -> np.ndarray:
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    a = 4.0 * (x * x + y * y + z * z + TORUS_R**2 - TORUS_r**2)
    b = 8.0 * TORUS_R**2
    return np.stack([a * x - b * x, a * y, a * z - b * z], axis=-1)


def assert_mask_matches(mask: np.ndarray, signed: np.ndarray, eps: float = 1e-9) -> None:
    """mask == (signed <= 0), except within eps of the boundary; and no pixel that close."""
    assert not np.any(np.abs(signed) <= eps), "a pixel centre lies on the silhouette: move it"
    np.testing.assert_array_equal(mask, signed <= 0.0)


# ------------------------------------------------------------------ sphere
@pytest.mark.parametrize(
    "camera",
    [
        {},
        {"position": [1.0, 2.0, 4.0], "focal_point": [0.3, -0.2, 0.0], "view_angle": 40.0},
        {"position": [-3.0, 0.5, -2.5], "view_up": [0.2, 1.0, 0.0], "view_angle": 25.0},
    ],
)
def test_sphere_silhouette_is_the_exact_projected_disc(make_scene, camera):
    scene = make_scene(mesh={"source": "sphere"}, camera=camera)
    _, mask = render_analytic(scene)

    cam = scene.camera
    eye = np.array(cam.position)
    forward = np.array(cam.focal_point) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, cam.view_up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan = math.tan(math.radians(cam.view_angle) / 2.0)
    nx, ny = pixel_ndc(W, H)
    d = forward + (nx * tan * W / H)[..., None] * right + (ny * tan)[..., None] * up
    # distance from the centre (the origin) to the line eye + t d
    dist = np.linalg.norm(np.cross(-eye, d), axis=-1) / np.linalg.norm(d, axis=-1)

    assert mask.shape == (H, W) and mask.dtype == bool
    assert 0 < mask.sum() < W * H
    assert mask.sum() == np.count_nonzero(dist <= 1.0)
    assert_mask_matches(mask, dist - 1.0)


def hand_phong(P, N, L, C, ka, kd, ks, n, blinn=False):
    """The contract's equation for one white light, written out by hand."""
    V = -P / np.linalg.norm(P)
    NL = N @ L
    if blinn:
        Hv = (L + V) / np.linalg.norm(L + V)
        S = max(N @ Hv, 0.0) ** n
    else:
        R = 2.0 * NL * N - L
        S = max(R @ V, 0.0) ** n
    S = S if NL > 0.0 else 0.0
    intensity = ka * C + kd * max(NL, 0.0) * C + ks * S * np.ones(3)
    return np.rint(np.clip(intensity, 0.0, 1.0) * 255.0).astype(np.uint8)


@pytest.mark.parametrize("illumination", ["phong", "blinn-phong"])
def test_centre_pixel_colour_is_the_formula_by_hand(make_scene, illumination):
    # odd size: the centre pixel's ray is the view axis and hits (0, 0, 1)
    scene = make_scene(
        mesh={"source": "sphere"},
        render={"size": [65, 49], "illumination": illumination},
        material={"color": [0.8, 0.3, 0.2], "ambient": 0.1, "diffuse": 0.7, "specular": 0.5},
    )
    image, mask = render_analytic(scene)
    assert mask[24, 32]
    P = np.array([0.0, 0.0, -4.0])  # view space: eye at z = 5
    N = np.array([0.0, 0.0, 1.0])
    L = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)  # directional from (1, 1, 1) to 0
    expected = hand_phong(
        P, N, L, np.array([0.8, 0.3, 0.2]), 0.1, 0.7, 0.5, 32.0, illumination == "blinn-phong"
    )
    np.testing.assert_array_equal(image[24, 32], expected)


def test_off_centre_pixel_with_a_point_light_by_hand(make_scene):
    scene = make_scene(
        mesh={"source": "sphere"},
        lights=[{"kind": "point", "position": [2.0, 1.5, 4.0]}],
        material={"shininess": 8.0},
    )
    image, mask = render_analytic(scene)
    r, c = 18, 37
    tan = math.tan(math.radians(15.0))
    d = np.array([(2 * (c + 0.5) / W - 1) * tan * W / H, (1 - 2 * (r + 0.5) / H) * tan, -1.0])
    d /= np.linalg.norm(d)
    eye = np.array([0.0, 0.0, 5.0])  # the camera basis is the identity here
    b = d @ eye
    t = -b - math.sqrt(b * b - (eye @ eye - 1.0))  # near root of |eye + t d|^2 = 1
    P_world = eye + t * d
    L = np.array([2.0, 1.5, 4.0]) - P_world
    expected = hand_phong(
        P_world - eye, P_world, L / np.linalg.norm(L), np.array([0.8, 0.3, 0.2]), 0.1, 0.7, 0.5, 8
    )
    assert mask[r, c]
    np.testing.assert_array_equal(image[r, c], expected)


def test_background_where_nothing_is_hit(make_scene):
    scene = make_scene(
        mesh={"source": "sphere"}, render={"size": [W, H], "background": [0.2, 0.4, 0.6]}
    )
    image, mask = render_analytic(scene)
    background = to_8bit(np.array([0.2, 0.4, 0.6]))
    assert (~mask).sum() > 0 and (image[~mask] == background).all()
    assert image.shape == (H, W, 3) and image.dtype == np.uint8


def test_parallel_sphere_is_a_disc_of_parallel_scale_size(make_scene):
    scale = 2.1
    scene = make_scene(
        mesh={"source": "sphere"}, camera={"projection": "parallel", "parallel_scale": scale}
    )
    _, mask = render_analytic(scene)
    x, y = parallel_xy(W, H, scale)
    assert_mask_matches(mask, x * x + y * y - 1.0)
    # the disc's height is 2 / (2 * parallel_scale) of the image height
    assert abs(mask[:, W // 2].sum() - H / scale) <= 1.0


def test_camera_inside_the_sphere_sees_the_inside(make_scene):
    scene = make_scene(
        mesh={"source": "sphere"},
        camera={"position": [0.0, 0.0, 0.3], "focal_point": [0.0, 0.0, -1.0], "view_angle": 60},
        render={"size": [W, H]},
    )
    image, mask = render_analytic(scene)
    hits = ray_cast(scene)
    assert mask.all()
    for a in (hits.depth, hits.p_view, hits.n_view, hits.p_object, hits.n_object):
        assert np.isfinite(a).all()
    # the far wall, its normal flipped to face the eye (it points away outside-in)
    np.testing.assert_allclose(np.linalg.norm(hits.p_object, axis=-1), 1.0, atol=1e-12)
    assert (hits.depth >= 0.7 - 1e-12).all() and (hits.depth <= 1.3 + 1e-12).all()
    V = -hits.p_view / np.linalg.norm(hits.p_view, axis=-1, keepdims=True)
    assert (np.sum(hits.n_view * V, axis=-1) > 0.0).all()
    assert np.unique(image.reshape(-1, 3), axis=0).shape[0] > 10  # shaded, not flat


def test_near_plane_through_the_sphere_shows_the_first_hit_beyond_it(make_scene):
    # near = 5 cuts the sphere at its centre: the visible surface is the back half
    scene = make_scene(
        mesh={"source": "sphere"},
        camera={"clipping_range": [5.0, 100.0]},
        render={"size": [65, 49]},
    )
    hits = ray_cast(scene)
    assert hits.hit[24, 32]
    assert hits.depth[24, 32] == pytest.approx(6.0, abs=1e-12)
    assert hits.hit.sum() > 0 and (hits.depth[hits.hit] >= 5.0).all()
    # far < 4 (the front of the sphere): nothing at all
    scene = make_scene(mesh={"source": "sphere"}, camera={"clipping_range": [0.1, 3.9]})
    assert not render_analytic(scene)[1].any()


# --------------------------------------------------------------- transform
def test_scale_2_1_1_covers_an_ellipse_wider_than_tall(make_scene):
    scene = make_scene(mesh={"source": "sphere"}, transform={"scale": [2.0, 1.0, 1.0]})
    _, mask = render_analytic(scene)
    cols = np.flatnonzero(mask.any(axis=0))
    rows = np.flatnonzero(mask.any(axis=1))
    assert cols.size > 1.5 * rows.size

    scale = 2.3
    scene = make_scene(
        mesh={"source": "sphere"},
        transform={"scale": [2.0, 1.0, 1.0]},
        camera={"projection": "parallel", "parallel_scale": scale},
    )
    hits = ray_cast(scene)
    x, y = parallel_xy(W, H, scale)
    assert_mask_matches(hits.hit, (x / 2.0) ** 2 + y * y - 1.0)
    # the true normal of x^2/4 + y^2 + z^2 = 1 is (x/4, y, z), not the scaled (2x, y, z)
    p = hits.p_view[hits.hit] + [0.0, 0.0, 5.0]  # view = world shifted by the eye here
    expected = p * [0.25, 1.0, 1.0]
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    np.testing.assert_allclose(hits.n_view[hits.hit], expected, atol=1e-12)


def test_moving_scene_and_camera_together_changes_nothing(make_scene):
    base = {
        "mesh": {"source": "torus"},
        "transform": {"scale": [1.0, 1.5, 0.8], "rotate": [30.0, 20.0, 10.0]},
        "camera": {"position": [1.0, 2.0, 4.0], "focal_point": [0.0, 0.0, 0.0]},
    }
    shift = np.array([3.0, -2.0, 7.0])
    moved = {
        "mesh": base["mesh"],
        "transform": {**base["transform"], "translate": list(shift)},
        "camera": {
            "position": list(np.array(base["camera"]["position"]) + shift),
            "focal_point": list(np.array(base["camera"]["focal_point"]) + shift),
        },
    }
    image_a, mask_a = render_analytic(make_scene(**base))
    image_b, mask_b = render_analytic(make_scene(**moved))
    assert mask_a.any()
    np.testing.assert_array_equal(mask_a, mask_b)
    np.testing.assert_array_equal(image_a, image_b)


def test_normal_matrix_setting_does_not_change_the_ground_truth(make_scene):
    common = {"mesh": {"source": "sphere"}, "transform": {"scale": [2.0, 0.5, 1.0]}}
    a = render_analytic(make_scene(**common, render={"size": [W, H], "normal_matrix": "model"}))
    b = render_analytic(make_scene(**common))
    np.testing.assert_array_equal(a[0], b[0])


# ------------------------------------------------------------------- torus
def test_torus_seen_along_its_axis_has_a_hole(make_scene):
    scene = make_scene(
        mesh={"source": "torus"},
        camera={"position": [0.0, 5.0, 0.0], "view_up": [0.0, 0.0, -1.0]},
    )
    _, mask = render_analytic(scene)
    assert not mask[H // 2 - 2 : H // 2 + 2, W // 2 - 2 : W // 2 + 2].any()
    assert mask[H // 2, :].sum() > 0 and mask.sum() > 0.1 * W * H
    # the ring is there on both sides of the hole, left, right, above and below
    assert mask[H // 2, : W // 2].any() and mask[H // 2, W // 2 :].any()
    assert mask[: H // 2, W // 2].any() and mask[H // 2 :, W // 2].any()


def test_torus_parallel_from_above_is_the_exact_annulus(make_scene):
    scale = 1.55
    scene = make_scene(
        mesh={"source": "torus"},
        camera={
            "position": [0.0, 5.0, 0.0],
            "view_up": [0.0, 0.0, -1.0],
            "projection": "parallel",
            "parallel_scale": scale,
        },
    )
    _, mask = render_analytic(scene)
    x, y = parallel_xy(W, H, scale)
    rho = np.hypot(x, y)
    # inside the annulus R - r <= rho <= R + r: negative
    assert_mask_matches(mask, np.abs(rho - TORUS_R) - TORUS_r)


def test_torus_edge_on_silhouette_is_exact_even_where_rays_graze(make_scene):
    # side view, parallel: a ray at (x, y) hits iff |y| <= r and |x| <= R + sqrt(r^2 - y^2).
    # Near that boundary the ray crosses the tube along a vanishingly short chord:
    # a thin pair of roots that sampling would skip.
    scale = 0.77
    width, height = 301, 151
    scene = make_scene(
        mesh={"source": "torus"},
        camera={"projection": "parallel", "parallel_scale": scale},
        render={"size": [width, height]},
    )
    _, mask = render_analytic(scene)
    x, y = parallel_xy(width, height, scale)
    reach = TORUS_R + np.sqrt(np.clip(TORUS_r**2 - y * y, 0.0, None))
    signed = np.where(np.abs(y) <= TORUS_r, np.abs(x) - reach, np.abs(y) - TORUS_r)
    assert_mask_matches(mask, signed, eps=1e-12)


@pytest.mark.parametrize(
    "transform, camera",
    [
        ({}, {"position": [0.0, 2.0, 5.0]}),
        ({}, {"position": [0.0, 0.41, 6.0], "focal_point": [0.0, 0.39, 0.0]}),  # grazing the top
        ({}, {"position": [1.2, 0.0, 0.0], "focal_point": [1.2, 0.0, -1.0]}),  # inside the tube
        (
            {"scale": [1.5, 0.7, 1.0], "rotate": [40.0, 10.0, -25.0], "translate": [0.3, 0, 1]},
            {"position": [2.0, 3.0, 5.0], "projection": "parallel", "parallel_scale": 1.8},
        ),
    ],
)
def test_torus_hits_lie_on_the_surface(make_scene, transform, camera):
    scene = make_scene(mesh={"source": "torus"}, transform=transform, camera=camera)
    hits = ray_cast(scene)
    p = hits.p_object[hits.hit]
    assert p.shape[0] > 50
    assert np.abs(torus_f(p)).max() < 1e-9
    g = torus_grad(p)
    g /= np.linalg.norm(g, axis=-1, keepdims=True)
    np.testing.assert_allclose(hits.n_object[hits.hit], g, atol=1e-9)
    near, far = scene.camera.clipping_range
    assert (hits.depth[hits.hit] >= near).all() and (hits.depth[hits.hit] <= far).all()
    np.testing.assert_allclose(hits.p_view[hits.hit][:, 2], -hits.depth[hits.hit], atol=1e-9)
    assert np.isfinite(hits.n_view).all() and np.isfinite(hits.p_view).all()


def test_torus_first_hit_is_never_behind_a_densely_sampled_one(make_scene):
    # brute force: sample the implicit function along each ray; wherever the
    # samples find a sign change, the analytic cast must hit, and no farther
    scene = make_scene(
        mesh={"source": "torus"},
        camera={"position": [0.5, 0.45, 4.0], "focal_point": [0.0, 0.1, 0.0]},
        render={"size": [40, 30]},
    )
    hits = ray_cast(scene)
    cam = scene.camera
    eye = np.array(cam.position)
    forward = -eye + cam.focal_point
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, cam.view_up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan = math.tan(math.radians(cam.view_angle) / 2.0)
    nx, ny = pixel_ndc(40, 30)
    d = forward + (nx * tan * 40 / 30)[..., None] * right + (ny * tan)[..., None] * up
    depth = np.linspace(2.0, 6.0, 4001)  # view depth: d has unit forward component
    f = torus_f(eye + depth[:, None, None, None] * d)  # (samples, H, W)
    inside = f <= 0.0
    sampled_hit = inside.any(axis=0)
    first = depth[np.argmax(inside, axis=0)]
    assert sampled_hit.sum() > 100
    assert hits.hit[sampled_hit].all()
    assert (hits.depth[sampled_hit] <= first[sampled_hit] + 1e-12).all()


# -------------------------------------------------------- plane, cylinder
def test_plane_facing_is_the_square_and_edge_on_is_nothing(make_scene):
    scale = 1.3
    scene = make_scene(
        mesh={"source": "plane"}, camera={"projection": "parallel", "parallel_scale": scale}
    )
    _, mask = render_analytic(scene)
    x, y = parallel_xy(W, H, scale)
    assert_mask_matches(mask, np.maximum(np.abs(x), np.abs(y)) - 1.0)
    edge_on = make_scene(
        mesh={"source": "plane"},
        camera={"position": [5.0, 0.0, 0.0], "projection": "parallel"},
    )
    assert not render_analytic(edge_on)[1].any()


def test_plane_back_face_is_lit_like_the_front(make_scene):
    # a headlight (follows the camera): two-sided lighting makes both sides look the same
    light = [{"position": [0.3, 0.2, 1.0], "focal_point": [0, 0, 0], "follow_camera": True}]
    cam = {"projection": "parallel", "parallel_scale": 1.5}
    front = make_scene(mesh={"source": "plane"}, camera=cam, lights=light)
    back = make_scene(
        mesh={"source": "plane"}, camera={**cam, "position": [0.0, 0.0, -5.0]}, lights=light
    )
    image_f, mask_f = render_analytic(front)
    image_b, mask_b = render_analytic(back)
    np.testing.assert_array_equal(mask_f, mask_b[:, ::-1])
    np.testing.assert_array_equal(image_f[mask_f], image_b[mask_b])
    assert (image_f[mask_f] > to_8bit(np.array([0.1 * 0.8, 0.1 * 0.3, 0.1 * 0.2]))).any()


def test_cylinder_side_and_top_silhouettes(make_scene):
    scale = 1.3
    side = make_scene(
        mesh={"source": "cylinder"}, camera={"projection": "parallel", "parallel_scale": scale}
    )
    hits = ray_cast(side)
    x, y = parallel_xy(W, H, scale)
    assert_mask_matches(hits.hit, np.maximum(np.abs(x), np.abs(y)) - 1.0)
    np.testing.assert_allclose(hits.n_object[hits.hit][:, 1], 0.0)  # all side, no cap

    top = make_scene(
        mesh={"source": "cylinder"},
        camera={
            "position": [0.0, 5.0, 0.0],
            "view_up": [0.0, 0.0, -1.0],
            "projection": "parallel",
            "parallel_scale": scale,
        },
    )
    hits = ray_cast(top)
    assert_mask_matches(hits.hit, x * x + y * y - 1.0)
    top_normals = hits.n_object[hits.hit]
    np.testing.assert_allclose(top_normals, np.broadcast_to([0.0, 1.0, 0.0], top_normals.shape))
    np.testing.assert_allclose(hits.depth[hits.hit], 4.0)


def test_cylinder_hits_lie_on_the_surface(make_scene):
    scene = make_scene(mesh={"source": "cylinder"}, camera={"position": [2.0, 3.0, 4.0]})
    hits = ray_cast(scene)
    p = hits.p_object[hits.hit]
    rho = np.hypot(p[:, 0], p[:, 2])
    on_side = np.abs(rho - 1.0) < 1e-12
    on_cap = (np.abs(np.abs(p[:, 1]) - 1.0) < 1e-12) & (rho <= 1.0 + 1e-12)
    assert (on_side | on_cap).all() and on_side.any() and on_cap.any()
    assert (np.abs(p[:, 1]) <= 1.0 + 1e-12).all()


# ------------------------------------------------------------------ errors
def test_unknown_source_is_a_scene_error():
    config = parse_scene({"mesh": {"source": "teapot"}, "render": {"size": [8, 8]}})
    with pytest.raises(SceneError, match=r"mesh.source = 'teapot': render_analytic knows only"):
        render_analytic(config)
