"""The geometry and normals stages, and the world-space mesh both renderers draw.

Normals are computed in *object* space (where the mesh was modelled) and
carried to world and view space by the normal matrix, the inverse
transpose of the model's linear part. That is what the lecture teaches,
it lets a transform change skip the normals stage, and it lets lesson 10
swap in the (wrong) model matrix to show why.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..scene.mesh import Mesh, NormalMesh, build_normals
from ..scene.schema import MeshConfig, NormalMatrix, TransformConfig
from ..scene.sources import load_mesh
from .transform import model_matrix, normal_matrix, normalize


def geometry(config: MeshConfig, base_dir: Path) -> Mesh:
    """Stage 1: the object-space mesh of a source (cached by ``load_mesh``)."""
    return load_mesh(config, base_dir)


def normals(mesh: Mesh, config: MeshConfig) -> NormalMesh:
    """Stage 2: vertex normals, split at creases, in object space."""
    return build_normals(mesh, config.crease_angle, config.normal_weighting, config.normals)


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
    nm = normals(geometry(obj.mesh, scene.base_dir), obj.mesh)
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
