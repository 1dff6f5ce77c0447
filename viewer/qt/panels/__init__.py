"""Dock panels: a registry (:func:`register_panel`) and the scene's own panels.

Importing this package registers Shading, Geometry and normals, Texture,
Objects and Lights. The features' docks live with their feature (the Lesson dock in
:mod:`viewer.qt.lesson`, the inspector in :mod:`viewer.qt.inspector`, the
profile in :mod:`viewer.qt.profile`) and import :mod:`.base` from here;
:mod:`viewer.qt.docks` imports them all for the main window.
"""

from .base import PANELS, Panel, PanelContext, register_panel
from .geometry import GeometryPanel
from .lights import LightsPanel
from .objects import ObjectsPanel
from .shading import ShadingPanel
from .texture import TexturePanel

__all__ = [
    "PANELS",
    "GeometryPanel",
    "LightsPanel",
    "ObjectsPanel",
    "Panel",
    "PanelContext",
    "ShadingPanel",
    "TexturePanel",
    "register_panel",
]
