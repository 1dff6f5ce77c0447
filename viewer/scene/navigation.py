r"""Camera and light navigation: pure math on the scene model (no Qt, no VTK).

Every function takes frozen configs (and, for the screen-space ones, the
viewport size in pixels) and returns a *partial dict* in the scene schema,
ready for :meth:`viewer.scene.Scene.update`. Nothing here keeps state, so
the GUI, a scripted benchmark and the tests all drive the same code.

Conventions are VTK's (and :mod:`viewer.render.transform`'s): the camera
looks from ``position`` at ``focal_point``; its basis has rows
(right, up, back); screen x goes right and y goes *down*, in pixels, pixel
(c, r) centred at (c + 0.5, r + 0.5).

Camera
    :func:`orbit` rotates the eye about the focal point (azimuth about the
    view-up axis, elevation about the right axis), turning ``view_up`` with
    it, so the orbit passes over the poles without flipping (a trackball,
    as VTK's ``vtkInteractorStyleTrackballCamera``). :func:`pan` translates
    eye and focal point together so the focal plane follows the cursor.
    :func:`dolly` moves the eye towards the focal point (or shrinks the
    parallel scale). :func:`set_projection` switches perspective and
    parallel projection with the same framing. :func:`reset` goes back to a
    stored camera.

Lights
    A directional light travels from ``position`` to ``focal_point``; the
    app drags its *direction* on a sphere about the focal point
    (:func:`rotate_light` for relative Ctrl+drags, :func:`aim_light` to put
    the handle under the cursor). A point light moves in the plane through
    it parallel to the screen (:func:`move_light`, :func:`place_light`) and
    along the view direction (:func:`light_depth`). ``follow_camera``
    lights are stored in view coordinates; the functions convert both ways,
    so the dicts they return are always in the light's own frame.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from .schema import CameraConfig, LightConfig, LightKind, Projection

#: Degrees of orbit per viewport height of mouse travel.
ORBIT_DEGREES_PER_HEIGHT = 180.0
#: Degrees of light rotation per viewport height of mouse travel.
LIGHT_DEGREES_PER_HEIGHT = 180.0
#: Dolly factor per wheel step (one notch = 120 eighths of a degree in Qt).
DOLLY_PER_STEP = 1.1

Size = tuple[int, int]


# ----------------------------------------------------------------- helpers
def _v(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0.0 else v


def _list(v: np.ndarray) -> list[float]:
    return [float(x) for x in v]


def basis(camera: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
    """(3, 3) rows (right, up, back) of the view axes in world space, and the eye (3,).

    ``view_up`` is re-orthogonalised against the view direction, as VTK
    does; the same matrix as :func:`viewer.render.transform.camera_basis`.
    """
    eye = _v(camera.position)
    forward = _unit(_v(camera.focal_point) - eye)
    right = _unit(np.cross(forward, _v(camera.view_up)))
    up = np.cross(right, forward)
    return np.stack([right, up, -forward]), eye


def rotation(axis: np.ndarray, degrees: float) -> np.ndarray:
    """(3, 3) right-handed rotation by ``degrees`` about the unit ``axis`` (Rodrigues)."""
    k = _unit(_v(axis))
    t = math.radians(degrees)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(t) * K + (1.0 - math.cos(t)) * (K @ K)


def camera_dict(camera: CameraConfig) -> dict:
    """The whole camera section as a schema dict (for :func:`reset`, saving)."""
    out = {}
    for f in fields(camera):
        v = getattr(camera, f.name)
        if isinstance(v, Projection):
            v = v.value
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return {"camera": out}


def distance(camera: CameraConfig) -> float:
    """Eye to focal point."""
    return float(np.linalg.norm(_v(camera.focal_point) - _v(camera.position)))


def world_per_pixel(camera: CameraConfig, height: int, depth: float | None = None) -> float:
    """World length of one pixel at view ``depth`` (default: the focal point's depth)."""
    if camera.projection is Projection.PARALLEL:
        return 2.0 * camera.parallel_scale / height
    d = distance(camera) if depth is None else abs(depth)
    return 2.0 * d * math.tan(math.radians(camera.view_angle) / 2.0) / height


# ------------------------------------------------------------------ camera
def orbit(camera: CameraConfig, azimuth: float, elevation: float) -> dict:
    """Rotate the eye about the focal point: ``azimuth`` about view-up, then ``elevation``.

    Degrees; a positive azimuth moves the eye to the right, a positive
    elevation moves it up. ``view_up`` turns with the eye, so the basis
    stays orthonormal and nothing flips at the poles.
    """
    rot, eye = basis(camera)
    right, up = rot[0], rot[1]
    focal = _v(camera.focal_point)
    r = rotation(up, azimuth)
    r = rotation(r @ right, -elevation) @ r
    offset = r @ (eye - focal)
    return {"camera": {"position": _list(focal + offset), "view_up": _list(r @ up)}}


def orbit_pixels(camera: CameraConfig, dx: float, dy: float, size: Size) -> dict:
    """:func:`orbit` for a mouse move of (dx, dy) pixels (y down): the scene follows the cursor."""
    k = ORBIT_DEGREES_PER_HEIGHT / size[1]
    return orbit(camera, -dx * k, dy * k)


def pan(camera: CameraConfig, dx: float, dy: float, size: Size) -> dict:
    """Translate eye and focal point so the focal plane moves (dx, dy) pixels (y down)."""
    rot, eye = basis(camera)
    s = world_per_pixel(camera, size[1])
    shift = -dx * s * rot[0] + dy * s * rot[1]
    return {
        "camera": {
            "position": _list(eye + shift),
            "focal_point": _list(_v(camera.focal_point) + shift),
        }
    }


def dolly(camera: CameraConfig, factor: float) -> dict:
    """Move the eye towards the focal point by ``factor`` (> 1 is closer, < 1 farther).

    Perspective: the distance is divided by ``factor``; the near plane
    stays where it is (so the eye can enter an object and show near-plane
    clipping), and the far plane keeps at least its margin behind the focal
    point. Parallel: ``parallel_scale`` is divided by ``factor``.
    """
    if not (factor > 0.0 and math.isfinite(factor)):
        raise ValueError(f"dolly factor {factor!r}: must be a positive finite number")
    if camera.projection is Projection.PARALLEL:
        return {"camera": {"parallel_scale": camera.parallel_scale / factor}}
    focal, eye = _v(camera.focal_point), _v(camera.position)
    d = distance(camera)
    # never reach the focal point: the view direction would vanish
    d_new = max(d / factor, 1e-9 * max(1.0, float(np.linalg.norm(focal))))
    near, far = camera.clipping_range
    far_new = max(far, far - d + d_new, near * 1.001)
    pos = focal + (eye - focal) * (d_new / d)
    return {"camera": {"position": _list(pos), "clipping_range": [near, far_new]}}


def dolly_steps(camera: CameraConfig, steps: float) -> dict:
    """:func:`dolly` for ``steps`` wheel notches (positive = towards the scene)."""
    return dolly(camera, DOLLY_PER_STEP**steps)


def set_projection(camera: CameraConfig, projection: Projection | str) -> dict:
    """Switch perspective / parallel, keeping the framing of the focal plane.

    The focal plane's half-height is :math:`d \tan(\theta / 2)` in
    perspective (d the eye's distance to the focal point, theta the view
    angle) and ``parallel_scale`` in parallel projection. To parallel: the
    scale becomes that half-height, the eye stays (it is the local viewer of
    the illumination model). To perspective: the view angle stays, and the
    eye moves along the view axis to the distance whose half-height is the
    scale; the clipping range moves with it. A round trip returns the same
    camera up to rounding.
    """
    projection = Projection.parse("camera.projection", projection)
    if projection is camera.projection:
        return {}
    tan_half = math.tan(math.radians(camera.view_angle) / 2.0)
    d = distance(camera)
    if projection is Projection.PARALLEL:
        return {"camera": {"projection": projection.value, "parallel_scale": d * tan_half}}
    d_new = camera.parallel_scale / tan_half
    focal, eye = _v(camera.focal_point), _v(camera.position)
    near, far = camera.clipping_range
    shift = d_new - d
    near_new = near + shift if near + shift > 0.0 else near * d_new / d
    far_new = max(far + shift, near_new * 1.001)
    return {
        "camera": {
            "projection": projection.value,
            "position": _list(focal + (eye - focal) * (d_new / d)),
            "clipping_range": [near_new, far_new],
        }
    }


def reset(home: CameraConfig) -> dict:
    """Back to the ``home`` camera (the one the scene was opened with)."""
    return camera_dict(home)


# ------------------------------------------------------------------ screen
def project(camera: CameraConfig, size: Size, points) -> tuple[np.ndarray, np.ndarray]:
    """World points (n, 3) -> screen pixels (n, 2) (y down) and view depth (n,) (> 0 in front).

    Points at or behind the eye in perspective get NaN screen coordinates.
    """
    rot, eye = basis(camera)
    p = (_v(points).reshape(-1, 3) - eye) @ rot.T  # (n, 3) view space
    w, h = size
    depth = -p[:, 2]
    if camera.projection is Projection.PARALLEL:
        half_h = camera.parallel_scale
        ndc = p[:, :2] / np.array([half_h * w / h, half_h])
    else:
        t = math.tan(math.radians(camera.view_angle) / 2.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = p[:, :2] / (np.maximum(depth, 0.0)[:, None] * np.array([t * w / h, t]))
        ndc[depth <= 0.0] = np.nan
    screen = np.stack([(ndc[:, 0] + 1.0) * 0.5 * w, (1.0 - ndc[:, 1]) * 0.5 * h], axis=1)
    return screen, depth


def pick_ray(camera: CameraConfig, size: Size, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
    """The world ray (origin (3,), unit direction (3,)) through screen point (x, y)."""
    rot, eye = basis(camera)
    w, h = size
    nx, ny = 2.0 * x / w - 1.0, 1.0 - 2.0 * y / h
    if camera.projection is Projection.PARALLEL:
        s = camera.parallel_scale
        origin = eye + nx * s * (w / h) * rot[0] + ny * s * rot[1]
        return origin, -rot[2]
    t = math.tan(math.radians(camera.view_angle) / 2.0)
    d = nx * t * (w / h) * rot[0] + ny * t * rot[1] - rot[2]
    return eye, _unit(d)


# ------------------------------------------------------------------ lights
def light_world(light: LightConfig, camera: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
    """A light's position and focal point in world coordinates."""
    pos, foc = _v(light.position), _v(light.focal_point)
    if light.follow_camera:
        rot, eye = basis(camera)
        pos, foc = eye + rot.T @ pos, eye + rot.T @ foc
    return pos, foc


def _light_dict(index: int, light: LightConfig, camera: CameraConfig, pos: np.ndarray) -> dict:
    """A partial dict moving light ``index`` to world ``pos`` (lists merge by index).

    Only ``position`` changes; the focal point stays. A ``follow_camera``
    light is written back in view coordinates.
    """
    if light.follow_camera:
        rot, eye = basis(camera)
        pos = rot @ (pos - eye)
    return {"lights": [{} for _ in range(index)] + [{"position": _list(pos)}]}


def light_direction(light: LightConfig, camera: CameraConfig) -> np.ndarray:
    """Unit world vector from the light's focal point towards it (L for a directional light)."""
    pos, foc = light_world(light, camera)
    return _unit(pos - foc)


def handle_position(light: LightConfig, camera: CameraConfig, radius: float) -> np.ndarray:
    """Where the app draws a light's handle, in world coordinates.

    Directional: on the sphere of ``radius`` about the light's focal point,
    in the direction the light comes from. Point: the light itself.
    """
    pos, foc = light_world(light, camera)
    if light.kind is LightKind.DIRECTIONAL:
        return foc + radius * _unit(pos - foc)
    return pos


def rotate_light(
    index: int, light: LightConfig, camera: CameraConfig, dx: float, dy: float, size: Size
) -> dict:
    """Ctrl+drag: turn a directional light's direction by a mouse move (dx, dy) pixels.

    The direction rotates about the camera's up axis (horizontal moves)
    and right axis (vertical moves), through the light's focal point, so
    the light follows the cursor; its distance is kept. A point light is
    moved in the view plane instead (:func:`move_light`).
    """
    if light.kind is LightKind.POINT:
        return move_light(index, light, camera, dx, dy, size)
    rot, _ = basis(camera)
    pos, foc = light_world(light, camera)
    k = LIGHT_DEGREES_PER_HEIGHT / size[1]
    r = rotation(rot[0], dy * k) @ rotation(rot[1], dx * k)
    return _light_dict(index, light, camera, foc + r @ (pos - foc))


def aim_light(
    index: int,
    light: LightConfig,
    camera: CameraConfig,
    size: Size,
    x: float,
    y: float,
    radius: float,
    front: bool = True,
) -> dict:
    """Grab a handle: turn a directional light so its handle lies under screen point (x, y).

    The pick ray meets the handle sphere (centre the light's focal point,
    ``radius``) twice; ``front`` takes the point nearer the eye (the
    hemisphere facing the viewer), else the far one. A ray that misses
    takes the sphere point closest to it (the rim as seen).
    """
    if light.kind is LightKind.POINT:
        return place_light(index, light, camera, size, x, y)
    pos, foc = light_world(light, camera)
    origin, d = pick_ray(camera, size, x, y)
    oc = origin - foc
    b = float(d @ oc)
    disc = b * b - (float(oc @ oc) - radius * radius)
    if disc >= 0.0:
        t = -b - math.sqrt(disc) if front else -b + math.sqrt(disc)
        u = _unit(origin + t * d - foc)
    else:
        u = _unit(origin - b * d - foc)  # closest point of the ray to the centre
    return _light_dict(index, light, camera, foc + u * float(np.linalg.norm(pos - foc)))


def move_light(
    index: int, light: LightConfig, camera: CameraConfig, dx: float, dy: float, size: Size
) -> dict:
    """Move a point light (dx, dy) pixels in the plane through it parallel to the screen."""
    rot, eye = basis(camera)
    pos = light_world(light, camera)[0]
    depth = float(-(rot @ (pos - eye))[2])
    s = world_per_pixel(camera, size[1], depth if depth > 0 else distance(camera))
    shift = dx * s * rot[0] - dy * s * rot[1]
    return _light_dict(index, light, camera, pos + shift)


def place_light(
    index: int, light: LightConfig, camera: CameraConfig, size: Size, x: float, y: float
) -> dict:
    """Move a point light, keeping its depth, so it projects to screen point (x, y)."""
    rot = basis(camera)[0]
    pos = light_world(light, camera)[0]
    origin, d = pick_ray(camera, size, x, y)
    back = rot[2]
    denom = float(d @ back)
    if abs(denom) < 1e-12:
        return {}
    t = float((pos - origin) @ back) / denom
    return _light_dict(index, light, camera, origin + t * d)


def light_depth(index: int, light: LightConfig, camera: CameraConfig, steps: float) -> dict:
    """Ctrl+wheel: move a point light along the view direction, 10% of the view distance a step.

    Positive ``steps`` move it away from the eye. A directional light moves
    along its own direction instead (it changes no pixel, but keeps the
    gesture harmless).
    """
    rot, _ = basis(camera)
    pos, foc = light_world(light, camera)
    step = 0.1 * distance(camera) * steps
    if light.kind is LightKind.DIRECTIONAL:
        return _light_dict(index, light, camera, pos + step * _unit(pos - foc))
    return _light_dict(index, light, camera, pos - step * rot[2])
