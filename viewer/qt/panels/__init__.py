"""Dock panels: a registry (:func:`register_panel`) and the built-in panels.

Importing this package registers Shading, Geometry and normals, Lights and
Lesson, in that order, then the pixel inspector (right) and the intensity
profile (bottom); a later tool registers its own panel the same way before
the main window is made.
"""

from .base import PANELS, Panel, PanelContext, register_panel
from .geometry import GeometryPanel
from .inspector import InspectorPanel
from .lesson import LessonPanel
from .lights import LightsPanel
from .profile import ProfilePanel
from .shading import ShadingPanel

__all__ = [
    "PANELS",
    "GeometryPanel",
    "InspectorPanel",
    "LessonPanel",
    "LightsPanel",
    "Panel",
    "PanelContext",
    "ProfilePanel",
    "ShadingPanel",
    "register_panel",
]
