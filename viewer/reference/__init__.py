"""The pyvista (VTK) reference renderer: the same scene drawn by VTK, off screen.

``render_reference(scene, model=None)`` returns (H, W, 3) uint8 with the
software renderer's conventions (row 0 at the top). ``model`` is one of
:class:`RefModel` (``phong``, ``flat``, ``vtk-gouraud``, ``true-gouraud``);
:func:`describe` gives the one-line label that says what each computes and
when it equals ours. This is the package pyvista lives in: importing it
loads pyvista (through :mod:`.plotter`). Elsewhere pyvista is imported only
inside functions: by ``viewer/scene/sources.py`` to read mesh files and
pyvista's bundled example meshes, by ``viewer/decimate.py`` for VTK's
decimation and by ``viewer/bench.py`` to time VTK. See
``docs/VTK_REFERENCE.md`` for what VTK computes.
"""

from .mapping import (
    DEFAULT_FOR_SHADING,
    MAPPING,
    RefModel,
    VtkSetup,
    describe,
    gouraud_vertex_colors,
    resolve_model,
)
from .plotter import ReferenceRenderer, reference_renderer, render_reference

__all__ = [
    "DEFAULT_FOR_SHADING",
    "MAPPING",
    "RefModel",
    "ReferenceRenderer",
    "VtkSetup",
    "describe",
    "gouraud_vertex_colors",
    "reference_renderer",
    "render_reference",
    "resolve_model",
]
