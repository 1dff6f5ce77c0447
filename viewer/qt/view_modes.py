"""The registry of view modes: View > Mode, Ctrl+1 ... Ctrl+7, and the settings' names.

:data:`VIEW_MODES` holds the :class:`~viewer.qt.views.ViewMode` entries in
menu order; :func:`register_view_mode` adds (or replaces) one. The built-in
modes are registered here, below the pages they build, so every page
module imports :mod:`.views` and nothing imports back.
"""

from __future__ import annotations

from .difference.page import DifferencePage
from .stepper.page import STEPPER_MODE
from .views import (
    QuadPage,
    ReferencePage,
    SideBySidePage,
    SoftwarePage,
    TriptychPage,
    ViewContext,
    ViewMode,
    ViewPage,
)

VIEW_MODES: dict[str, ViewMode] = {}


def register_view_mode(mode: ViewMode) -> ViewMode:
    """Add (or replace) a view mode; it appears in View > Mode and in the settings."""
    VIEW_MODES[mode.name] = mode
    return mode


def _machband_page(ctx: ViewContext) -> ViewPage:
    # the Mach-band view plots with pyqtgraph (slow to import): its module is
    # imported when the mode is first chosen, not when the window opens
    from .machband.page import MachBandPage

    return MachBandPage(ctx)


for _mode in (
    ViewMode(
        "side-by-side",
        "Side by side",
        "Ctrl+1",
        SideBySidePage,
        "Software renderer and VTK reference, one shared camera",
    ),
    ViewMode("software", "Software only", "Ctrl+2", SoftwarePage, "The software renderer"),
    ViewMode("reference", "Reference only", "Ctrl+3", ReferencePage, "The VTK reference"),
    ViewMode(
        "diff",
        "Difference heat map",
        "Ctrl+4",
        DifferencePage,
        "Software minus VTK, per pixel, with error figures",
    ),
    ViewMode(
        "triptych",
        "Flat · Gouraud · Phong",
        "Ctrl+5",
        TriptychPage,
        "The three shading models from one G-buffer",
    ),
    ViewMode(
        "machband",
        "Mach bands (the illusion)",
        "Ctrl+6",
        _machband_page,
        "The stepped strip and the ramp to a plateau, with perceived-brightness curves",
    ),
    STEPPER_MODE,
    ViewMode(
        "quad",
        "Gouraud · Phong · Hybrid · Fast Phong",
        "Ctrl+8",
        QuadPage,
        "Phong and the three ways to approximate it, from one G-buffer",
    ),
):
    register_view_mode(_mode)
