"""Every dock of the main window: importing this module registers them all.

:data:`~viewer.qt.panels.base.PANELS` holds the classes in dock order
(their ``order``): Shading, Geometry and normals, Texture, Objects, Lights
and Lesson on the right, then the pixel inspector (right), the intensity profile and the
Code dock (bottom). A later tool registers its own panel with
:func:`~viewer.qt.panels.base.register_panel` and is imported here.
"""

from .code import CodePanel
from .inspector.panel import InspectorPanel
from .lesson.panel import LessonPanel
from .panels import GeometryPanel, LightsPanel, ObjectsPanel, ShadingPanel, TexturePanel
from .panels.base import PANELS, Panel, PanelContext
from .profile.panel import ProfilePanel

__all__ = [
    "PANELS",
    "CodePanel",
    "GeometryPanel",
    "InspectorPanel",
    "LessonPanel",
    "LightsPanel",
    "ObjectsPanel",
    "Panel",
    "PanelContext",
    "ProfilePanel",
    "ShadingPanel",
    "TexturePanel",
]
