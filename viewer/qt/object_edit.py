"""Editing one object of a scene of several: routing, names, and where a new one goes.

The app's panels were written for a scene of one object and send
partials such as ``{"material": {"color": ...}}``. :func:`route` sends
those sections to the object the user selected instead: in a scene with
``[[objects]]`` the partial becomes ``{"objects": [{}, ..., {"material":
...}]}`` (``scene.update`` merges lists by index, so the ``{}`` leave the
objects before it alone). A classic scene, without ``[[objects]]``, gets
the partial exactly as it was sent: its single object *is* the top-level
``[mesh]``, ``[transform]`` and ``[material]``.

A new object is placed where it is seen: beside the scene (its floors
aside: they are ground, not subject), on the camera's right, at the
height of the scene's centre; a floor goes under everything. The camera
then steps back along its own direction until the whole scene fits
(:func:`fit_camera`), so nothing is added out of sight.
"""

from __future__ import annotations

import math

import numpy as np

from ..render.transform import model_matrix
from ..scene.camera import FILL, bounding_sphere
from ..scene.navigation import basis
from ..scene.schema import SceneConfig, to_dict

#: the sections of a partial that belong to an object
OBJECT_SECTIONS = ("mesh", "transform", "material")

#: the built-in sources the Objects panel offers to add (its menu, in this order)
ADDABLE = ("sphere", "cube", "floor", "torus", "teapot", "cylinder", "cone", "icosphere")

#: space left between the scene and a new object, in units of the new object's radius
GAP = 0.5


def route(partial: dict, config: SceneConfig, index: int) -> dict:
    """``partial`` with its mesh, transform and material sent to object ``index``.

    Unchanged for a scene without ``[[objects]]``, or without those sections.
    """
    if not config.has_objects or not any(k in partial for k in OBJECT_SECTIONS):
        return partial
    out = {k: v for k, v in partial.items() if k not in OBJECT_SECTIONS}
    mine = {k: partial[k] for k in OBJECT_SECTIONS if k in partial}
    # a caller that edits objects itself as well: its tables, with these merged in
    objects = [dict(t) for t in partial.get("objects", ())]
    objects += [{} for _ in range(index + 1 - len(objects))]
    objects[index] = {**objects[index], **mine}
    out["objects"] = objects
    return out


def object_tables(config: SceneConfig) -> list[dict]:
    """Every object as a schema table (for ``scene.set_objects``)."""
    return [to_dict(o) for o in config.effective_objects]


def unique_name(base: str, taken: set[str]) -> str:
    """``base``, or ``base 2``, ``base 3``, ... : the first not in ``taken``."""
    if base not in taken:
        return base
    n = 2
    while f"{base} {n}" in taken:
        n += 1
    return f"{base} {n}"


#: sources that are ground, not subject: a new object goes beside the rest, not beside these
GROUNDS = ("floor", "plane")


def world_positions(
    config: SceneConfig, base_dir, visible_only: bool = True, subjects: bool = False
) -> np.ndarray:
    """(n, 3) the vertices of the scene's objects, each placed by its transform.

    ``subjects``: leave out the floors and planes (unless there is nothing else),
    which are large and flat: what a new object is put beside, and what the
    camera must see, is the rest.
    """
    from ..scene.sources import load_mesh  # cached: the renderer has loaded them already

    objects = [o for o in config.effective_objects if o.visible or not visible_only]
    if subjects and any(o.mesh.source not in GROUNDS for o in objects):
        objects = [o for o in objects if o.mesh.source not in GROUNDS]
    parts = []
    for obj in objects:
        mesh = load_mesh(obj.mesh, base_dir)
        m = model_matrix(obj.transform)
        parts.append(mesh.positions @ m[:3, :3].T + m[:3, 3])
    return np.concatenate(parts) if parts else np.zeros((0, 3))


def _ground_right(config: SceneConfig) -> np.ndarray:
    """The camera's right direction laid flat on the ground (y = 0), unit length."""
    rows, _eye = basis(config.camera)
    right = rows[0].copy()
    right[1] = 0.0  # along the ground, even when the camera looks down
    norm = float(np.linalg.norm(right))
    return right / norm if norm > 1e-9 else np.array([1.0, 0.0, 0.0])


def beside(index: int, config: SceneConfig, base_dir) -> dict:
    """The ``transform`` of a copy of object ``index``, moved one width to the right.

    A copy in the very place of its original would not be seen; one
    bounding-sphere diameter along the camera's right sets it clear of it.
    """
    from ..scene.sources import load_mesh

    obj = config.effective_objects[index]
    m = model_matrix(obj.transform)
    world = load_mesh(obj.mesh, base_dir).positions @ m[:3, :3].T
    _centre, radius = bounding_sphere(world)
    step = _ground_right(config) * (2.0 + GAP) * radius
    return {**to_dict(obj.transform), "translate": [float(x) for x in m[:3, 3] + step]}


def placement(source: str, config: SceneConfig, base_dir) -> dict:
    """The ``transform`` table of a new object of built-in ``source``, seen beside the rest.

    Built-ins are about radius 1 at the origin (``viewer.scene.sources``);
    the floor is the plane y = 0, put at the lowest point of the scene.
    """
    points = world_positions(config, base_dir, subjects=True)
    if not len(points):
        return {"translate": [0.0, 0.0, 0.0]}
    centre, radius = bounding_sphere(points)
    if source == "floor":
        low = float(world_positions(config, base_dir)[:, 1].min())
        return {"translate": [float(centre[0]), low, float(centre[2])]}
    right = _ground_right(config)
    new_radius = 1.25 if source == "teapot" else 1.0
    spot = centre + right * (radius + (1.0 + GAP) * new_radius)
    return {"translate": [float(x) for x in spot]}


def fit_camera(config: SceneConfig, base_dir) -> dict:
    """A camera section that sees every visible object (floors aside), looking as it does.

    The focal point moves to the centre of the scene's bounding sphere and
    the eye backs off along the view direction to the distance
    :math:`d = r / \\sin(\\alpha / 2) / \\mathrm{FILL}` at which the sphere
    fills ``FILL`` of the view height (as :func:`viewer.scene.camera.frame_camera`,
    without turning the camera to +z). Never closer than the camera was.
    """
    cam = config.camera
    points = world_positions(config, base_dir, subjects=True)
    if not len(points):
        return {}
    centre, radius = bounding_sphere(points)
    rows, eye = basis(cam)
    back = rows[2]
    now = float(np.linalg.norm(np.asarray(cam.focal_point) - eye))
    dist = max(radius / math.sin(math.radians(cam.view_angle) / 2.0) / FILL, now)
    position = centre + back * dist
    near = max(dist - 4.0 * radius, dist * 1e-3)
    return {
        "position": [float(x) for x in position],
        "focal_point": [float(x) for x in centre],
        "clipping_range": [near, dist + 4.0 * radius],
        "parallel_scale": max(radius / FILL, cam.parallel_scale),
    }
