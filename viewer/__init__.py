"""Shading Viewer: flat, Gouraud and Phong shading, a software renderer beside VTK.

The public API (see docs/ARCHITECTURE.md, "Contract: Python API")::

    import viewer
    scene = viewer.load_scene("assets/scenes/02_gouraud_misses_highlight.toml")
    img = viewer.render(scene)            # (H, W, 3) uint8, row 0 at the top
    txt = viewer.render_textbook(scene)   # the same picture, plain numpy: the oracle
    ref = viewer.render_reference(scene)  # pyvista off screen, same conventions
    ideal, mask = viewer.render_analytic(scene)  # the ideal surface, ray-cast
    r = viewer.Renderer(scene); r.render(); r.stats

Heavy modules (numba kernels, pyvista) load on first use, so
``import viewer`` stays cheap.
"""

from __future__ import annotations

from typing import Any

from . import render  # callable package: viewer.render(scene), see viewer/render/__init__.py
from .scene import Scene, SceneError, load_scene

__all__ = [
    "Renderer",
    "Scene",
    "SceneError",
    "load_scene",
    "render",
    "render_analytic",
    "render_reference",
    "render_textbook",
]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    if name == "Renderer":
        from .render.pipeline import Renderer

        return Renderer
    if name == "render_analytic":
        from .render.analytic import render_analytic

        return render_analytic
    if name == "render_reference":
        from .reference import render_reference

        return render_reference
    if name == "render_textbook":
        from .render.textbook import render_textbook

        return render_textbook
    raise AttributeError(f"module 'viewer' has no attribute {name!r}")
