"""Scenes of several objects: one geometry for the rasterizer, and who owns each triangle.

Each object runs the first three stages on its own (its mesh, its normals,
its vertices through its own model matrix into the one camera), and the
renderer keeps those results per object, keyed by the values they were
made from, so moving one object transforms only that object again. The
raster stage then needs one list of vertices and triangles: the visible
objects' view geometries are concatenated in draw order, each object's
triangle indices offset by the vertices before it (:func:`combine`).

Who owns what is kept as offsets. With d drawn objects and
``vertex_start`` (d + 1,), object i owns the vertices
``vertex_start[i]:vertex_start[i + 1]`` and likewise the original
triangles by ``triangle_start``; ``triangle_object`` (m,) names the scene
index of each original triangle's object, so a pixel's object is
``triangle_object[clipped.source[gbuffer.tri]]``: one more lookup after
the G-buffer's triangle id, as a GPU's per-draw constant would be.

A scene of one object needs none of this: its view geometry is the
object's own, unchanged, so it draws exactly what it always drew.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..scene.mesh import Mesh, NormalMesh
from ..scene.schema import ObjectConfig
from .memo import readonly
from .transform import model_matrix, normal_matrix
from .vertex import ViewGeometry


@dataclass(frozen=True, eq=False)
class SceneObjects:
    """Which object each vertex and triangle of the drawn geometry belongs to.

    Objects are named by their scene index (in ``SceneConfig.effective_objects``);
    ``drawn`` lists the visible ones in draw order, and the offsets and
    ``triangle_object`` refer to the concatenated geometry of :func:`combine`.
    It depends on geometry only (made by the transform stage): the names and
    materials, which the shade stage reads, are the frame's.
    """

    drawn: tuple[int, ...]
    vertex_start: np.ndarray  # (d + 1,) int64
    triangle_start: np.ndarray  # (d + 1,) int64
    triangle_object: np.ndarray  # (m,) int32 scene index of each original triangle's object

    @property
    def single(self) -> bool:
        """One object drawn: the geometry is that object's own (nothing concatenated)."""
        return len(self.drawn) == 1

    @functools.cached_property
    def vertex_object(self) -> np.ndarray:
        """(k,) int32 the scene index of each original vertex's object."""
        counts = np.diff(self.vertex_start)
        out = np.repeat(np.asarray(self.drawn, np.int32), counts)
        readonly(out)
        return out

    def of_vertices(self, ids: np.ndarray, new_source: np.ndarray) -> np.ndarray:
        """The object of each extended vertex id (original, then clip-made ones)."""
        k = self.vertex_start[-1]
        ids = np.asarray(ids)
        out = np.empty(ids.shape, np.int32)
        orig = ids < k
        out[orig] = self.vertex_object[ids[orig]]
        out[~orig] = self.triangle_object[new_source[ids[~orig] - k]]
        return out


def scene_objects(drawn: list[int], views: list[ViewGeometry]) -> SceneObjects:
    """The ownership record of ``views`` (the drawn objects' ViewGeometry, in order)."""
    vs = np.zeros(len(views) + 1, np.int64)
    ts = np.zeros(len(views) + 1, np.int64)
    vs[1:] = np.cumsum([v.P.shape[0] for v in views])
    ts[1:] = np.cumsum([v.triangles.shape[0] for v in views])
    tri_obj = np.repeat(np.asarray(drawn, np.int32), np.diff(ts))
    readonly(vs, ts, tri_obj)
    return SceneObjects(tuple(drawn), vs, ts, tri_obj)


def combine(views: list[ViewGeometry]) -> ViewGeometry:
    """One ViewGeometry of several: vertices and triangles in order, indices offset.

    The camera (``proj``, ``parallel``) is the same for all; ``extent`` is the
    largest and ``near`` the least (the whole scene beyond the near plane
    only if every object is).
    """
    if len(views) == 1:
        return views[0]
    first = views[0]
    starts = np.cumsum([0] + [v.P.shape[0] for v in views[:-1]])
    out = ViewGeometry(
        np.concatenate([v.P for v in views]),
        np.concatenate([v.N for v in views]),
        np.concatenate([v.clip for v in views]),
        np.concatenate([v.codes for v in views]),
        np.concatenate([v.front for v in views]),
        first.parallel,
        np.concatenate([v.triangles + np.int32(s) for v, s in zip(views, starts, strict=True)]),
        first.proj,
        max(v.extent for v in views),
        min(v.near for v in views) if views else np.inf,
    )
    readonly(out.P, out.N, out.clip, out.codes, out.front, out.triangles)
    return out


def combine_meshes(
    objects: tuple[ObjectConfig, ...],
    drawn: list[int],
    meshes: list[Mesh],
    normal_meshes: list[NormalMesh],
) -> tuple[Mesh, NormalMesh]:
    """The drawn objects as one Mesh and NormalMesh in *world* space, for the analysis tools.

    Object spaces differ from object to object, so their positions are only
    comparable once each object's model matrix has placed them (the
    silhouette finds shared edges by position). Triangle and vertex order
    is that of :func:`combine`: ``normal_mesh.triangles`` indexes the
    combined view geometry's vertices.
    """
    pos, tris, npos, ntris, nrm, src = [], [], [], [], [], []
    k = kn = 0
    for i, mesh, nm in zip(drawn, meshes, normal_meshes, strict=True):
        m = model_matrix(objects[i].transform)
        a, t = m[:3, :3], m[:3, 3]
        g = normal_matrix(a)
        pos.append(mesh.positions @ a.T + t)
        tris.append(mesh.triangles + k)
        npos.append(nm.positions @ a.T + t)
        ntris.append(nm.triangles + kn)
        n = nm.normals @ g.T
        length = np.linalg.norm(n, axis=1, keepdims=True)
        nrm.append(np.divide(n, length, out=np.zeros_like(n), where=length > 0))
        src.append(nm.source_vertex + k)
        k += mesh.positions.shape[0]
        kn += nm.positions.shape[0]
    mesh = Mesh(np.concatenate(pos), np.concatenate(tris), name="scene", closed=False)
    normal_mesh = NormalMesh(
        np.concatenate(npos), np.concatenate(ntris), np.concatenate(nrm), np.concatenate(src)
    )
    return mesh, normal_mesh
