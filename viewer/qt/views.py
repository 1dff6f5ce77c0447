"""View modes: what the central area shows, as a registry of pages.

A :class:`ViewMode` names a page factory; :data:`VIEW_MODES` holds them in
menu order and :func:`register_view_mode` adds more (the Mach-band
demonstration and the scan-conversion stepper of later issues plug in
here). A :class:`ViewPage` owns its viewports and renders in two parts
that the frame scheduler calls:

``render_frame()``
    the fast part, once per displayed frame while something changes;
    returns the software ``Renderer.stats`` of this frame and whether slow
    work is now due;
``render_deferred()``
    the slow part (the VTK reference, the difference heat map), held back
    while a drag is in progress.

The page's :meth:`~ViewPage.primary` viewport drives ``render.size``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QHBoxLayout, QSplitter, QVBoxLayout, QWidget

from ..analysis.panel import software_label  # the labels: one definition for the views
from ..pictures import reference_label  # and every exported picture
from ..scene.schema import Shading
from .viewport import ImageViewport


@dataclass
class ViewContext:
    """What a page needs: the controller, the scheduler and the shared gesture handlers."""

    controller: object
    scheduler: object
    navigation: object  # NavigationHandler, shared by every scene viewport
    overlays: object  # FrameOverlays of the controller's renderer
    handles: object  # LightHandles
    lessons: object = None  # LessonOverlays: the halfway lines, the clip vertices


@dataclass(frozen=True)
class ViewMode:
    name: str
    label: str  # menu text
    shortcut: str
    build: Callable[[ViewContext], ViewPage]
    tip: str = ""


VIEW_MODES: dict[str, ViewMode] = {}


def register_view_mode(mode: ViewMode) -> ViewMode:
    """Add (or replace) a view mode; it appears in View > Mode and in the settings."""
    VIEW_MODES[mode.name] = mode
    return mode


# ------------------------------------------------------------------- pages
class ViewPage(QWidget):
    """Base page: subclasses build viewports and implement the two render parts."""

    def __init__(self, ctx: ViewContext):
        super().__init__()
        self.ctx = ctx
        self.controller = ctx.controller
        self._viewports: list[ImageViewport] = []
        self._ref_version = -1  # the controller's reference_version last drawn here

    def reference_stale(self) -> bool:
        """Whether anything the VTK reference sees changed since this page drew it."""
        return self._ref_version != self.controller.reference_version

    def viewports(self) -> list[ImageViewport]:
        return self._viewports

    def primary(self) -> ImageViewport:
        return self._viewports[0]

    def render_frame(self) -> tuple[list[dict], bool]:
        return [], False

    def render_deferred(self) -> None:
        pass

    def images(self) -> dict[str, object]:
        """The arrays on show by role ("software", "reference", ...), for export."""
        return {}

    # ---------------------------------------------------------- builders
    def software_viewport(self, shading: Shading | None = None) -> ImageViewport:
        vp = ImageViewport(software_label(self.controller.scene.config, shading))
        vp.shading = shading
        vp.role = "software"  # the analysis tools attach to scene viewports by role
        vp.label_prefix = "" if shading is not None else "Software"  # the triptych says less
        vp.add_mouse_handler(self.ctx.navigation)
        vp.add_mouse_handler(self.ctx.handles)  # asked first: a press on a handle grabs it
        vp.add_overlay("edges", self.ctx.overlays.draw_edges, z=10)
        vp.add_overlay("normals", self.ctx.overlays.draw_normals, z=20)
        vp.add_overlay("lights", self.ctx.handles.draw, z=30)
        if self.ctx.lessons is not None:
            vp.add_overlay("lesson", self.ctx.lessons.draw, z=15)
        self._viewports.append(vp)
        return vp

    def reference_viewport(self) -> ImageViewport:
        vp = ImageViewport("VTK")
        vp.placeholder = "VTK reference: waiting for the first frame..."
        vp.role = "reference"
        vp.add_mouse_handler(self.ctx.navigation)
        vp.add_overlay("normals", self.ctx.overlays.draw_normals, z=20)
        if self.ctx.lessons is not None:
            vp.add_overlay("lesson", self.ctx.lessons.draw_reference, z=15)
        self._viewports.append(vp)
        return vp

    def _render_software(self, vp: ImageViewport) -> dict:
        r = self.controller.renderer
        vp.backdrop = QColor.fromRgbF(*self.controller.scene.config.render.background)
        vp.set_image(r.render(vp.shading))
        vp.set_label(software_label(self.controller.scene.config, vp.shading, vp.label_prefix))
        return dict(r.stats)

    def _render_reference(self, vp: ImageViewport):
        from ..reference import reference_renderer

        c = self.controller
        if not self.reference_stale() and vp.image_array() is not None:
            return vp.image_array()  # a view.* change or a repaint: nothing to draw
        self._ref_version = c.reference_version
        rr = reference_renderer(c.scene)
        img = rr.render(c.reference_model())
        label, caption = reference_label(c.scene.config, c.reference_model())
        vp.backdrop = QColor.fromRgbF(*c.scene.config.render.background)
        vp.set_image(img)
        vp.set_label(label, caption)
        c.reference_stats = dict(rr.stats)
        return img


class SoftwarePage(ViewPage):
    def __init__(self, ctx):
        super().__init__(ctx)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.software_viewport())

    def render_frame(self):
        return [self._render_software(self.primary())], False

    def images(self):
        return {"software": self.primary().image_array()}


class ReferencePage(ViewPage):
    def __init__(self, ctx):
        super().__init__(ctx)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.reference_viewport())

    def render_frame(self):
        d = self.controller.display
        stats = []
        if d.vertex_normals or d.face_normals:  # the overlay needs the view geometry
            self.controller.renderer.render()
            stats.append(dict(self.controller.renderer.stats))
        self.primary().update()
        return stats, True

    def render_deferred(self):
        self._render_reference(self.primary())

    def images(self):
        return {"reference": self.primary().image_array()}


class SideBySidePage(ViewPage):
    def __init__(self, ctx):
        super().__init__(ctx)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.splitter = QSplitter(Qt.Horizontal)
        self.splitter.setChildrenCollapsible(False)
        self.splitter.addWidget(self.software_viewport())
        self.splitter.addWidget(self.reference_viewport())
        self.splitter.setSizes([1, 1])
        lay.addWidget(self.splitter)

    def render_frame(self):
        stats = self._render_software(self._viewports[0])
        self._viewports[1].update()  # its normals overlay follows the new frame
        return [stats], True

    def render_deferred(self):
        self._render_reference(self._viewports[1])

    def images(self):
        return {
            "software": self._viewports[0].image_array(),
            "reference": self._viewports[1].image_array(),
        }


class TriptychPage(ViewPage):
    """Flat, Gouraud and Phong at once, shaded from the same G-buffer."""

    def __init__(self, ctx):
        super().__init__(ctx)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(3)
        for s in (Shading.FLAT, Shading.GOURAUD, Shading.PHONG):
            lay.addWidget(self.software_viewport(s), 1)

    def render_frame(self):
        return [self._render_software(vp) for vp in self._viewports], False

    def images(self):
        return {f"software-{vp.shading.value}": vp.image_array() for vp in self._viewports}


def _register_builtin_modes() -> None:
    from .difference import DifferencePage

    for mode in (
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
    ):
        register_view_mode(mode)
    # the Mach-band view plots with pyqtgraph (0.2-0.3 s to import): its module is
    # imported when the mode is first chosen, not when the window opens
    register_view_mode(
        ViewMode(
            "machband",
            "Mach bands (the illusion)",
            "Ctrl+6",
            _machband_page,
            "The stepped strip and the ramp to a plateau, with perceived-brightness curves",
        )
    )
    from . import stepper_view  # noqa: F401  registers "stepper", the scan-conversion stepper


def _machband_page(ctx: ViewContext) -> ViewPage:
    from .machband_view import MachBandPage

    return MachBandPage(ctx)


_register_builtin_modes()
