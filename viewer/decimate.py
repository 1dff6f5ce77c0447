"""Decimating large meshes: what the app offers above a size, with progress, no Qt.

A mesh above :data:`LARGE_MESH_TRIANGLES` triangles still renders, but
every camera move re-rasterizes all of it, far slower than a drag needs,
so the app warns and offers to decimate. :func:`decimate` runs VTK's quadric decimation, the filter
behind ``pyvista.PolyData.decimate`` with pyvista's default settings (no
volume preservation, no attribute error metric), driven directly so that
its progress events reach a callback. The callback gets the fraction done
in [0, 1] and may return False to cancel, which raises
:class:`DecimationCancelled` and leaves the input untouched.

:func:`decimate_file` loads, decimates and writes the result as a binary
PLY (atomically: a temporary file renamed into place), so the app can
point ``mesh.source`` at it like any other file.

The decimated mesh has no ``file_normals`` and no ``corner_normals``: both
belong to vertices that decimation removed or moved, so only
``mesh.normals = "computed"`` applies to it. The file's texture
coordinates are carried over (:func:`carried_uv`): each new vertex takes
the (u, v) of the closest point of the original surface, interpolated in
the triangle it lies in, and :func:`save_mesh` writes them per corner, so
a textured object looks the same on the copy.

pyvista (VTK) is imported only when a function here is called. The module
sits beside the scene package rather than in it because ``viewer.scene`` and
``viewer.render`` import no VTK (mesh *loading* in ``sources.py`` is the one
exception: ``docs/ARCHITECTURE.md``, "Layers and the rule between them").
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .imageio import ExportError, atomic_write
from .scene.mesh import Mesh, is_solid
from .scene.schema import SceneError

# The app warns and offers decimation above this many triangles. Change it here,
# or pass ``threshold=`` to needs_decimation (the app may keep its own setting).
LARGE_MESH_TRIANGLES = 1_000_000
# What the app offers to decimate to: few enough triangles that a camera move stays
# interactive
DEFAULT_TARGET_TRIANGLES = 250_000

Progress = Callable[[float], bool | None]


class DecimationCancelled(Exception):
    """The progress callback returned False; nothing was produced."""


def needs_decimation(mesh: Mesh | int, threshold: int | None = None) -> bool:
    """True when ``mesh`` (or a triangle count) is above ``threshold`` triangles.

    ``threshold`` defaults to :data:`LARGE_MESH_TRIANGLES`, read at call time.
    """
    n = mesh if isinstance(mesh, int) else mesh.n_triangles
    limit = LARGE_MESH_TRIANGLES if threshold is None else threshold
    return n > limit


def target_reduction(n_triangles: int, target_triangles: int) -> float:
    """The fraction of triangles to remove to keep about ``target_triangles``, in [0, 1)."""
    if target_triangles < 1:
        raise SceneError(f"decimation target = {target_triangles!r}: must be at least 1 triangle")
    if n_triangles <= target_triangles:
        return 0.0
    return 1.0 - target_triangles / n_triangles


def _report(progress: Progress | None, fraction: float) -> None:
    if progress is not None and progress(min(max(float(fraction), 0.0), 1.0)) is False:
        raise DecimationCancelled


def decimate(
    mesh: Mesh,
    target_triangles: int = DEFAULT_TARGET_TRIANGLES,
    progress: Progress | None = None,
) -> Mesh:
    """A copy of ``mesh`` with about ``target_triangles`` triangles (quadric decimation).

    Parameters
    ----------
    mesh : Mesh
        Not modified.
    target_triangles : int
        About how many triangles to keep; a mesh already at or below it is
        returned as is (``progress`` still hears 0 and 1).
    progress : callable, optional
        Called with the fraction done, 0.0 first and 1.0 last, increasing;
        returning False cancels.

    Raises
    ------
    DecimationCancelled
        The callback returned False.
    SceneError
        A target below one triangle, or a decimation that left no triangles.
    """
    reduction = target_reduction(mesh.n_triangles, target_triangles)
    _report(progress, 0.0)
    if reduction == 0.0:
        _report(progress, 1.0)
        return mesh

    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkFiltersCore import vtkQuadricDecimation

    poly = _polydata(mesh.positions, mesh.triangles)

    alg = vtkQuadricDecimation()
    alg.SetTargetReduction(reduction)
    alg.SetVolumePreservation(False)
    alg.SetAttributeErrorMetric(False)
    alg.SetInputData(poly)
    state = {"cancelled": False, "last": 0.0}

    def on_progress(caller, _event) -> None:
        if state["cancelled"]:
            return  # VTK still reports once more as it stops
        # VTK reports from 0 to 1; keep the callback's sequence increasing, 1.0 comes last
        fraction = max(state["last"], 0.99 * caller.GetProgress())
        state["last"] = fraction
        try:
            _report(progress, fraction)
        except DecimationCancelled:
            state["cancelled"] = True
            caller.SetAbortExecute(True)

    if progress is not None:
        alg.AddObserver(vtkCommand.ProgressEvent, on_progress)
    alg.Update()
    if state["cancelled"]:
        raise DecimationCancelled

    out = alg.GetOutput()
    points = vtk_to_numpy(out.GetPoints().GetData()).astype(np.float64) if out.GetPoints() else None
    polys = out.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    if points is None or not np.all(np.diff(offsets) == 3) or conn.size == 0:
        raise SceneError(
            f"decimating {mesh.name or 'the mesh'} to {target_triangles} triangles left "
            "no triangles; allowed: a larger target"
        )
    triangles = conn.reshape(-1, 3)
    name = f"{mesh.name} (decimated)" if mesh.name else "decimated"
    uv = carried_uv(mesh, points, triangles, surface=poly)
    result = Mesh(points, triangles, name=name, closed=is_solid(points, triangles),
                  file_corner_uv=uv)  # fmt: skip
    _report(progress, 1.0)
    return result


def carried_uv(
    mesh: Mesh, points: np.ndarray, triangles: np.ndarray, surface=None
) -> np.ndarray | None:
    """(k, 3, 2) the texture coordinates of ``mesh`` carried to a decimated copy, or None.

    Decimation moves vertices off the original ones, so a new vertex's (u, v)
    is that of the closest point of the original surface (VTK's cell locator):
    its barycentric weights in that triangle times the triangle's corner (u, v).

    A vertex on a UV seam (u = 0 and u = 1 at one position) takes one side's;
    so each corner of a new triangle is moved by whole repeats to within half
    a repeat of its first corner (repeat addressing: the same texels for
    whole ``texture_scale``), and a seam does not smear the texture across a
    triangle. A copy whose triangles span more than half the texture is then
    wrong there, which a decimation to a few hundred thousand triangles of a
    textured scan does not make. ``surface``: ``mesh`` as VTK's PolyData, if
    the caller has it (:func:`decimate` does), else it is built here.
    """
    if mesh.file_corner_uv is None:
        return None
    if surface is None:
        surface = _polydata(mesh.positions, mesh.triangles)
    cell, closest = surface.find_closest_cell(points, return_closest_point=True)
    cell = np.atleast_1d(cell)
    closest = np.atleast_2d(closest)
    corners = mesh.positions[mesh.triangles[cell]]  # (n, 3, 3)
    w = _barycentric(closest, corners)
    vertex_uv = np.einsum("nc,ncd->nd", w, mesh.file_corner_uv[cell])
    uv = vertex_uv[triangles]  # (k, 3, 2)
    uv[:, 1:] -= np.round(uv[:, 1:] - uv[:, :1])
    return uv


def _polydata(positions: np.ndarray, triangles: np.ndarray):
    """VTK's PolyData of the triangles (k, 3) over ``positions`` (n, 3)."""
    import pyvista as pv

    cells = np.hstack([np.full((len(triangles), 1), 3, np.int64), triangles]).ravel()
    return pv.PolyData(positions, cells)


def _barycentric(p: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(n, 3) the weights of points ``p`` (n, 3) in triangles ``corners`` (n, 3, 3), from
    the normal equations of p - a = s (b - a) + t (c - a); (1, 0, 0) for a degenerate one."""
    a = corners[:, 0]
    e1, e2, d = corners[:, 1] - a, corners[:, 2] - a, p - a
    d11, d12, d22 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
    r1, r2 = (d * e1).sum(1), (d * e2).sum(1)
    det = d11 * d22 - d12 * d12
    ok = det > 1e-300
    safe = np.where(ok, det, 1.0)
    s = np.where(ok, (d22 * r1 - d12 * r2) / safe, 0.0)
    t = np.where(ok, (d11 * r2 - d12 * r1) / safe, 0.0)
    w = np.stack([1.0 - s - t, s, t], axis=1)
    return np.clip(w, 0.0, 1.0) / np.clip(w, 0.0, 1.0).sum(1, keepdims=True)


def save_mesh(mesh: Mesh, path: str | Path) -> Path:
    """Write ``mesh`` as a binary PLY, atomically (nothing partial is ever left at ``path``).

    With ``file_corner_uv`` each triangle gets three points of its own, each
    with its corner's (u, v) (PLY's u, v are per point; a seam needs two at one
    position): the reader takes them per corner and welds the positions
    again (``sources._tcoords``). float32, as VTK's PLY writer requires.
    """

    path = Path(path)
    n = mesh.n_triangles
    if mesh.file_corner_uv is None:
        poly = _polydata(mesh.positions, mesh.triangles)
    else:
        corners = mesh.positions[mesh.triangles].reshape(-1, 3)
        poly = _polydata(corners, np.arange(3 * n).reshape(n, 3))
        poly.active_texture_coordinates = mesh.file_corner_uv.reshape(-1, 2).astype(np.float32)
    try:
        return atomic_write(path, lambda tmp: poly.save(tmp, binary=True))
    except ExportError as e:
        raise SceneError(f"decimated mesh {str(path)!r}: cannot write there ({e})") from None


def decimate_file(
    source: str | Path,
    out: str | Path,
    target_triangles: int = DEFAULT_TARGET_TRIANGLES,
    progress: Progress | None = None,
) -> Path:
    """Load a mesh file, decimate it and write it to ``out`` (binary PLY); return ``out``.

    Progress: loading is the first 10%, decimation up to 95%, writing the
    rest. Loading errors are the usual SceneError of ``mesh.source``.
    """
    from .scene.sources import load_file

    _report(progress, 0.0)
    mesh = load_file(source)
    _report(progress, 0.1)

    def scaled(fraction: float) -> bool | None:
        return None if progress is None else progress(0.1 + 0.85 * fraction)

    small = decimate(mesh, target_triangles, scaled)
    path = save_mesh(small, out)
    _report(progress, 1.0)
    return path
