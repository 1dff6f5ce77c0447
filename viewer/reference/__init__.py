"""The pyvista (VTK) reference renderer: the same scene drawn by VTK, off screen.

``render_reference(scene, model=None)`` returns (H, W, 3) uint8 with the
software renderer's conventions (row 0 at the top). ``model`` is one of
:class:`RefModel` (``phong``, ``flat``, ``vtk-gouraud``, ``true-gouraud``);
:func:`describe` gives the one-line label that says what each computes and
when it equals ours. This is the only package (with mesh file loading) that
imports pyvista.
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
