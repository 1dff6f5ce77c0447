"""Dock panels: a registry (:func:`register_panel`) and the four built-in panels.

Importing this package registers Shading, Geometry and normals, Lights and
Lesson, in that order; a later tool registers its own panel the same way
before the main window is made.
"""

from .base import PANELS, Panel, PanelContext, register_panel
from .geometry import GeometryPanel
from .lesson import LessonPanel
from .lights import LightsPanel
from .shading import ShadingPanel

__all__ = [
    "PANELS",
    "GeometryPanel",
    "LessonPanel",
    "LightsPanel",
    "Panel",
    "PanelContext",
    "ShadingPanel",
    "register_panel",
]
