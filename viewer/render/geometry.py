"""The geometry and normals stages, and the world-space mesh both renderers draw.

Normals are computed in *object* space (where the mesh was modelled) and
carried to world and view space by the normal matrix, the inverse
transpose of the model's linear part. That is what the lecture teaches,
it lets a transform change skip the normals stage, and it lets lesson 10
swap in the (wrong) model matrix to show why.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from ..scene.mesh import Mesh, NormalMesh, build_normals
from ..scene.schema import MeshConfig, NormalMatrix, NormalsMode, ObjectConfig, TransformConfig
from ..scene.sources import load_mesh
from .transform import model_matrix, normal_matrix, normalize


def geometry(config: MeshConfig, base_dir: Path) -> Mesh:
    """Stage 1: the object-space mesh of a source (cached by ``load_mesh``)."""
    return load_mesh(config, base_dir)


def displacement_key(obj: ObjectConfig) -> tuple | None:
    """What ``material.displace`` makes the geometry depend on; None when not displaced."""
    m = obj.material
    if not m.displaced:
        return None
    return (m.bump, m.bump_height, m.texture_scale, obj.mesh.uv)


def object_mesh(obj: ObjectConfig, base_dir: Path) -> Mesh:
    """Stage 1 for one object: its mesh, moved by its height field when ``displace = true``."""
    mesh = geometry(obj.mesh, base_dir)
    key = displacement_key(obj)
    if key is None:
        return mesh
    return _displaced(obj.mesh, key, str(base_dir), mesh)


@functools.lru_cache(maxsize=8)
def _displaced(config: MeshConfig, key: tuple, base_dir: str, mesh: Mesh) -> Mesh:
    r"""The mesh with every vertex moved along its normal by :math:`h = b f(s_u u, s_v v)`.

    True geometry, the surface bump mapping imitates (``material.displace``):
    the normals are the mesh's own, unsplit (crease angle 180), so the surface
    stays closed; the texture coordinates are the undisplaced mesh's (kept as
    the mesh's corner uv, so a texture sits where it sat). The normals stage
    then computes the moved surface's normals (``"analytic"`` ones would be
    the undisplaced surface's: computed instead, see :func:`normals`).
    """
    from ..scene.uv import corner_uv
    from .bumpfield import displace, field

    bump, height, scale, uv_mode = key
    uv = corner_uv(mesh, config.source, config.resolution, uv_mode.value)
    f = field(bump, base_dir)
    if uv is None or f is None:  # the scene refuses both; nothing to move
        return mesh
    smooth = build_normals(mesh, 180.0, config.normal_weighting, "computed")
    moved = displace(mesh.positions, smooth.normals, mesh.triangles, uv, f, height, scale)
    return dataclasses.replace(
        mesh, positions=moved, file_normals=None, corner_normals=None,
        file_corner_normals=None, file_corner_uv=uv,
    )  # fmt: skip


def normals(mesh: Mesh, config: MeshConfig, displaced: bool = False) -> NormalMesh:
    """Stage 2: vertex normals, split at creases, in object space.

    A ``displaced`` mesh (:func:`object_mesh`) has no file or analytic normals:
    its normals are computed, whatever ``mesh.normals`` says.
    """
    mode = NormalsMode.COMPUTED if displaced else config.normals
    return build_normals(mesh, config.crease_angle, config.normal_weighting, mode)


def to_world(
    nm: NormalMesh,
    transform: TransformConfig,
    mode: NormalMatrix = NormalMatrix.INVERSE_TRANSPOSE,
    renormalize: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """World positions (k, 3) and normals (k, 3) float64 under the model transform."""
    m = model_matrix(transform)
    positions = nm.positions @ m[:3, :3].T + m[:3, 3]
    n = nm.normals @ normal_matrix(m[:3, :3], mode).T
    return positions, normalize(n) if renormalize else n


def world_mesh(scene, true_normals: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The triangles the software renderer draws, in world space.

    Returns positions (k, 3) float64, triangles (m, 3) int32 and normals
    (k, 3) float64: what the VTK reference is given, so both renderers
    shade identical normals. ``true_normals`` ignores the lecture's wrong
    settings (``render.normal_matrix = "model"``, ``render.renormalize =
    false``) and maps the normals as a real pipeline does, by the inverse
    transpose to unit length: the reference shows the right answer beside
    the software panel's mistake (lessons 10 and 17).
    """
    return object_world_mesh(scene, 0, true_normals)


def object_world_mesh(
    scene, index: int, true_normals: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`world_mesh` of object ``index`` of the scene (``effective_objects``)."""
    cfg = scene.config
    obj = cfg.effective_objects[index]
    displaced = displacement_key(obj) is not None
    nm = normals(object_mesh(obj, scene.base_dir), obj.mesh, displaced)
    if true_normals:
        p, n = to_world(nm, obj.transform)
    else:
        p, n = to_world(nm, obj.transform, cfg.render.normal_matrix, cfg.render.renormalize)
    return p, nm.triangles, n


def scene_world_mesh(scene) -> tuple[np.ndarray, np.ndarray]:
    """Every visible object's positions (k, 3) and triangles (m, 3) in world space, as one.

    What framing the camera on a whole scene needs
    (``viewer.scene.camera.frame_camera(*scene_world_mesh(scene))``): the
    objects as their transforms place them. No object visible: the first one.
    """
    objects = scene.config.effective_objects
    drawn = [i for i, o in enumerate(objects) if o.visible] or [0]
    positions, triangles, start = [], [], 0
    for i in drawn:
        p, t, _ = object_world_mesh(scene, i, true_normals=True)
        positions.append(p)
        triangles.append(t + start)
        start += p.shape[0]
    return np.concatenate(positions), np.concatenate(triangles)
