"""Camera and light navigation: pure math, checked by projecting what moved."""

import math

import numpy as np
import pytest

from viewer.render.transform import camera_basis
from viewer.scene import navigation as nav
from viewer.scene.schema import (
    CameraConfig,
    LightConfig,
    LightKind,
    Projection,
    SceneConfig,
    parse_scene,
)

SIZE = (800, 600)
CAM = CameraConfig(position=(1.0, 2.0, 6.0), focal_point=(0.2, -0.1, 0.3), view_up=(0.1, 1.0, 0.0))
CAMERAS = [CameraConfig(), CAM, parse_scene({"camera": {"projection": "parallel"}}).camera]


def apply(partial: dict, config: SceneConfig | None = None) -> SceneConfig:
    """Validate a partial dict as the app does (Scene.update merges it the same way)."""
    return parse_scene(partial, base=config or SceneConfig(camera=CAM))


def focal_distance(cam: CameraConfig) -> float:
    return float(np.linalg.norm(np.subtract(cam.focal_point, cam.position)))


@pytest.mark.parametrize("cam", CAMERAS)
def test_basis_is_the_renderers(cam):
    rot, eye = nav.basis(cam)
    rot2, eye2 = camera_basis(cam)
    np.testing.assert_allclose(rot, rot2, atol=1e-12)
    np.testing.assert_allclose(eye, eye2)


@pytest.mark.parametrize("cam", CAMERAS)
def test_project_and_pick_ray_agree(cam):
    rng = np.random.default_rng(1)
    pts = rng.uniform(-1.0, 1.0, (20, 3))
    screen, depth = nav.project(cam, SIZE, pts)
    assert np.all(depth > 0)
    for p, (x, y) in zip(pts, screen, strict=True):
        origin, d = nav.pick_ray(cam, SIZE, x, y)
        assert math.isclose(np.linalg.norm(d), 1.0)
        # p lies on the ray: its distance from the ray is zero
        off = (p - origin) - ((p - origin) @ d) * d
        assert np.linalg.norm(off) < 1e-9


def test_focal_point_projects_to_the_centre():
    screen, _ = nav.project(CAM, SIZE, [CAM.focal_point])
    np.testing.assert_allclose(screen[0], [400.0, 300.0], atol=1e-9)


def test_points_behind_the_eye_do_not_project():
    screen, depth = nav.project(CameraConfig(), SIZE, [[0.0, 0.0, 6.0]])
    assert depth[0] < 0 and np.all(np.isnan(screen))


@pytest.mark.parametrize("cam", CAMERAS)
def test_orbit_keeps_distance_and_an_orthonormal_up(cam):
    new = apply(nav.orbit(cam, 33.0, -71.0), SceneConfig(camera=cam)).camera
    assert math.isclose(focal_distance(new), focal_distance(cam), rel_tol=1e-12)
    d = np.subtract(new.focal_point, new.position)
    assert abs(np.dot(d, new.view_up)) < 1e-9
    assert new.focal_point == cam.focal_point


def test_orbit_full_turn_returns_and_passes_the_poles():
    cam = CAM
    for _ in range(36):
        cam = apply(nav.orbit(cam, 0.0, 10.0), SceneConfig(camera=cam)).camera
    np.testing.assert_allclose(cam.position, CAM.position, atol=1e-9)
    rot, _ = nav.basis(cam)
    np.testing.assert_allclose(rot, nav.basis(CAM)[0], atol=1e-9)


def test_orbit_directions_follow_the_cursor():
    # a drag to the right moves the eye to the left (the scene turns right)
    base = SceneConfig()
    new = apply(nav.orbit_pixels(CameraConfig(), 50.0, 0.0, SIZE), base).camera
    assert new.position[0] < 0.0
    # a drag down moves the eye up
    new = apply(nav.orbit_pixels(CameraConfig(), 0.0, 50.0, SIZE), base).camera
    assert new.position[1] > 0.0
    # one viewport height of travel is ORBIT_DEGREES_PER_HEIGHT
    new = apply(nav.orbit_pixels(CameraConfig(), 0.0, SIZE[1] / 2, SIZE), base).camera
    np.testing.assert_allclose(new.position, [0.0, 5.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("cam", CAMERAS)
def test_pan_moves_the_focal_plane_with_the_cursor(cam):
    new = apply(nav.pan(cam, 30.0, -12.0, SIZE), SceneConfig(camera=cam)).camera
    # a point of the old focal plane now projects 30 px right and 12 px up
    screen, _ = nav.project(new, SIZE, [cam.focal_point])
    np.testing.assert_allclose(screen[0], [430.0, 288.0], atol=1e-6)
    assert math.isclose(focal_distance(new), focal_distance(cam), rel_tol=1e-12)


def test_dolly_perspective_divides_the_distance_and_keeps_the_far_margin():
    cam = CameraConfig(clipping_range=(0.1, 10.0))
    base = SceneConfig(camera=cam)
    new = apply(nav.dolly(cam, 2.0), base).camera
    assert math.isclose(focal_distance(new), 2.5)
    assert new.clipping_range[0] == 0.1
    out = apply(nav.dolly(cam, 0.25), base).camera
    assert math.isclose(focal_distance(out), 20.0)
    # the far plane keeps its 5-unit margin behind the focal point
    assert math.isclose(out.clipping_range[1], 25.0)


def test_dolly_in_never_reaches_the_focal_point():
    new = apply(nav.dolly(CameraConfig(), 1e30), SceneConfig()).camera
    assert focal_distance(new) > 0.0


def test_dolly_parallel_scales():
    cam = parse_scene({"camera": {"projection": "parallel", "parallel_scale": 2.0}}).camera
    assert nav.dolly(cam, 4.0) == {"camera": {"parallel_scale": 0.5}}
    assert math.isclose(
        nav.dolly_steps(cam, 2)["camera"]["parallel_scale"], 2.0 / nav.DOLLY_PER_STEP**2
    )
    with pytest.raises(ValueError, match="dolly factor"):
        nav.dolly(cam, 0.0)


def test_reset_restores_every_camera_key():
    moved = apply(nav.orbit(CAM, 40.0, 20.0), SceneConfig(camera=CAM))
    assert apply(nav.reset(CAM), moved).camera == CAM


# ------------------------------------------------------------------ lights
def light_config(light: LightConfig, cam: CameraConfig = CAM, index: int = 0) -> SceneConfig:
    lights = (*(LightConfig() for _ in range(index)), light)
    return SceneConfig(camera=cam, lights=lights)


def test_rotate_light_keeps_its_distance_and_follows_the_cursor():
    light = LightConfig(position=(0.0, 0.0, 3.0))
    cfg = light_config(light, CameraConfig())
    new = apply(nav.rotate_light(0, light, cfg.camera, 40.0, 0.0, SIZE), cfg).lights[0]
    assert math.isclose(np.linalg.norm(new.position), 3.0)
    assert new.position[0] > 0.0  # dragged right: comes from the right
    new = apply(nav.rotate_light(0, light, cfg.camera, 0.0, 40.0, SIZE), cfg).lights[0]
    assert new.position[1] < 0.0  # dragged down: comes from below
    assert new.focal_point == light.focal_point


def test_lists_merge_by_index_so_only_the_dragged_light_moves():
    light = LightConfig(position=(0.0, 2.0, 2.0))
    cfg = light_config(light, index=2)
    new = apply(nav.rotate_light(2, light, CAM, 10.0, 5.0, SIZE), cfg)
    assert new.lights[:2] == cfg.lights[:2]
    assert new.lights[2].position != light.position


@pytest.mark.parametrize("front", [True, False])
def test_aim_light_puts_the_handle_under_the_cursor(front):
    light = LightConfig(position=(1.0, 1.0, 1.0))
    radius = 1.5
    partial = nav.aim_light(0, light, CAM, SIZE, 450.0, 260.0, radius, front)
    new = apply(partial, light_config(light)).lights[0]
    handle = nav.handle_position(new, CAM, radius)
    screen, _ = nav.project(CAM, SIZE, [handle])
    np.testing.assert_allclose(screen[0], [450.0, 260.0], atol=1e-6)
    # the front handle is nearer the eye than the focal point; the back one farther
    nearer = np.linalg.norm(handle - CAM.position) < np.linalg.norm(
        np.subtract(CAM.focal_point, CAM.position)
    )
    assert nearer == front
    assert math.isclose(np.linalg.norm(np.subtract(new.position, new.focal_point)), math.sqrt(3))


def test_aim_light_off_the_sphere_takes_the_rim():
    light = LightConfig()
    partial = nav.aim_light(0, light, CameraConfig(), SIZE, 790.0, 300.0, 0.5)
    new = apply(partial, light_config(light, CameraConfig())).lights[0]
    d = nav.light_direction(new, CameraConfig())
    # the rim as seen from the eye: perpendicular to the ray towards it, pointing right
    assert d[0] > 0.9 and abs(d[1]) < 1e-9


def test_point_light_moves_in_the_view_plane_and_in_depth():
    light = LightConfig(kind=LightKind.POINT, position=(0.5, 0.5, 1.0))
    cfg = light_config(light)
    s0, z0 = nav.project(CAM, SIZE, [light.position])
    new = apply(nav.move_light(0, light, CAM, 25.0, -10.0, SIZE), cfg).lights[0]
    s1, z1 = nav.project(CAM, SIZE, [new.position])
    np.testing.assert_allclose(s1[0], s0[0] + [25.0, -10.0], atol=1e-6)
    assert math.isclose(z1[0], z0[0])
    # Ctrl+drag on a point light is the same move
    assert nav.rotate_light(0, light, CAM, 25.0, -10.0, SIZE) == nav.move_light(
        0, light, CAM, 25.0, -10.0, SIZE
    )
    placed = apply(nav.place_light(0, light, CAM, SIZE, 100.0, 500.0), cfg).lights[0]
    s2, z2 = nav.project(CAM, SIZE, [placed.position])
    np.testing.assert_allclose(s2[0], [100.0, 500.0], atol=1e-6)
    assert math.isclose(z2[0], z0[0])
    deeper = apply(nav.light_depth(0, light, CAM, 2.0), cfg).lights[0]
    _, z3 = nav.project(CAM, SIZE, [deeper.position])
    assert math.isclose(z3[0] - z0[0], 0.2 * focal_distance(CAM))


def test_follow_camera_lights_stay_in_view_coordinates():
    light = LightConfig(position=(0.0, 0.0, 1.0), follow_camera=True)
    cfg = light_config(light)
    new = apply(nav.rotate_light(0, light, CAM, 30.0, 0.0, SIZE), cfg).lights[0]
    # in view coordinates a drag right turns the light towards +x, whatever the camera
    assert new.position[0] > 0.0 and abs(new.position[1]) < 1e-9
    # and its world direction is what the same drag gives a world-space light
    pos, foc = nav.light_world(light, CAM)
    world = LightConfig(position=tuple(pos), focal_point=tuple(foc))
    moved = apply(nav.rotate_light(0, world, CAM, 30.0, 0.0, SIZE), light_config(world)).lights[0]
    np.testing.assert_allclose(
        nav.light_direction(new, CAM), nav.light_direction(moved, CAM), atol=1e-12
    )


def _apply(cam: CameraConfig, partial: dict) -> CameraConfig:
    return parse_scene(partial, base=SceneConfig(camera=cam)).camera


@pytest.mark.parametrize("view_angle", [10.0, 30.0, 90.0])
def test_switching_projection_keeps_the_focal_planes_framing(view_angle):
    """Points of the focal plane stay on the same pixels; a round trip gives the camera back."""
    cam = CameraConfig(
        position=(1.0, 2.0, 6.0), focal_point=(0.5, 0.0, 0.0), view_angle=view_angle,
        clipping_range=(0.5, 40.0),
    )  # fmt: skip
    par = _apply(cam, nav.set_projection(cam, "parallel"))
    assert par.projection.value == "parallel" and par.position == cam.position
    focal = np.asarray(cam.focal_point)
    rot, _ = camera_basis(cam)
    for offset in (0.3 * rot[0] + 0.2 * rot[1], -0.5 * rot[1]):
        a, _ = nav.project(cam, (160, 120), (focal + offset)[None])
        b, _ = nav.project(par, (160, 120), (focal + offset)[None])
        assert np.abs(a - b).max() < 1e-9  # the focal plane: same pixels exactly
    back = _apply(par, nav.set_projection(par, "perspective"))
    assert back.projection.value == "perspective"
    assert np.allclose(back.position, cam.position, atol=1e-12)
    assert np.allclose(back.clipping_range, cam.clipping_range, atol=1e-12)
    assert nav.set_projection(back, "perspective") == {}  # already there: nothing changes


def test_to_perspective_moves_the_eye_to_the_scales_distance():
    """From parallel with scale s the eye goes to s / tan(theta / 2), clipping range along."""
    cam = CameraConfig(
        position=(0.0, 0.0, 5.0), projection=Projection.PARALLEL, parallel_scale=1.25,
        clipping_range=(4.5, 20.0),
    )  # fmt: skip
    persp = _apply(cam, nav.set_projection(cam, "perspective"))
    d = 1.25 / math.tan(math.radians(15.0))
    assert persp.position == pytest.approx((0.0, 0.0, d))
    assert persp.clipping_range == pytest.approx((4.5 + d - 5.0, 20.0 + d - 5.0))
    assert nav.world_per_pixel(persp, 100) == pytest.approx(nav.world_per_pixel(cam, 100))
    close = _apply(cam, {"camera": {"clipping_range": [0.1, 20.0], "parallel_scale": 0.01}})
    near = _apply(close, nav.set_projection(close, "perspective")).clipping_range[0]
    assert 0.0 < near < persp.position[2]  # a near plane shifted past the eye is scaled instead
