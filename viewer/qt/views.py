"""View pages: what the central area shows, and the four pages of the scene itself.

A :class:`ViewMode` names a page factory; :mod:`.view_modes` holds them in
menu order (:data:`~viewer.qt.view_modes.VIEW_MODES`) and registers the
built-in ones, including the pages of their own features (the difference
heat map, the Mach-band view, the scan-conversion stepper), which import
this module and are imported by that one. A :class:`ViewPage` owns its
viewports and renders in two parts that the frame scheduler calls:

``render_frame()``
    the fast part, once per displayed frame while something changes;
    returns the software ``Renderer.stats`` of this frame and whether slow
    work is now due;
``render_deferred()``
    the slow part (the VTK reference, the difference heat map); while a
    drag is in progress the scheduler asks for a *preview* of it
    (``scheduler.previewing``): VTK at reduced resolution, scaled up and
    marked in the panel's label (:mod:`viewer.analysis.preview`), drawn in full once the
    hand rests.

The page's :meth:`~ViewPage.primary` viewport drives ``render.size``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QColor, QPen
from PySide6.QtWidgets import QGridLayout, QHBoxLayout, QSplitter, QVBoxLayout, QWidget

from ..analysis.panel import software_label  # the labels: one definition for the views
from ..analysis.preview import STALE_NOTE, preview_note, preview_size, resample
from ..pictures import reference_label  # and every exported picture
from ..scene.schema import Shading, untextured_only
from . import theme
from .viewport import ImageViewport

if TYPE_CHECKING:
    from .contexts import LessonLayer, LightHandleLayer, MouseHandler, SceneOverlays
    from .controller import SceneController
    from .scheduler import FrameScheduler


@dataclass
class ViewContext:
    """What a page needs: the controller, the scheduler and the shared gesture handlers."""

    controller: SceneController
    scheduler: FrameScheduler
    navigation: MouseHandler  # NavigationHandler, shared by every scene viewport
    overlays: SceneOverlays  # FrameOverlays of the controller's renderer
    handles: LightHandleLayer  # LightHandles
    lessons: LessonLayer | None = None  # LessonOverlays: the halfway lines, the clip vertices


@dataclass(frozen=True)
class ViewMode:
    name: str
    label: str  # menu text
    shortcut: str
    build: Callable[[ViewContext], ViewPage]
    tip: str = ""


# ------------------------------------------------------------------- pages
class ViewPage(QWidget):
    """Base page: subclasses build viewports and implement the two render parts."""

    def __init__(self, ctx: ViewContext):
        super().__init__()
        self.ctx = ctx
        self.controller = ctx.controller
        self._viewports: list[ImageViewport] = []
        self._ref_version = -1  # the controller's reference_version last drawn here in full
        self._shown_version = -1  # ... last drawn here, in full or as a preview
        #: the size VTK drew the reference on show at, while it is a preview (else None)
        self.preview_size: tuple[int, int] | None = None
        self.marked_stale = False  # the reference on show is marked stale (no preview)

    @property
    def shown_version(self) -> int:
        """The controller's ``reference_version`` last drawn here, in full or as a preview
        (-1 before the first)."""
        return self._shown_version

    def reference_stale(self) -> bool:
        """Whether the VTK reference on show is not the current scene in full resolution."""
        return self._ref_version != self.controller.reference_version

    @property
    def previewing(self) -> bool:
        """Whether the scheduler asks :meth:`render_deferred` for a preview."""
        return bool(getattr(self.ctx.scheduler, "previewing", False))

    def preview_factor(self) -> int:
        """The factor a preview is drawn at now; 1 when the full reference is asked for."""
        return self.ctx.scheduler.preview.factor if self.previewing else 1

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

    def reference_image(self):
        """The VTK image this page shows or computed from (None: none), for the inspector."""
        return self.images().get("reference")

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
        vp.add_overlay("preview", self._draw_preview_mark, z=40)
        if self.ctx.lessons is not None:
            vp.add_overlay("lesson", self.ctx.lessons.draw_reference, z=15)
        self._viewports.append(vp)
        return vp

    def _draw_preview_mark(self, p, vp: ImageViewport) -> None:
        """A dashed frame round a preview; a veil over a reference marked stale."""
        size = vp.image_size()
        if size is None or not (self.preview_size or self.marked_stale):
            return
        rect = QRectF(0.5, 0.5, size[0] - 1.0, size[1] - 1.0)
        if self.marked_stale:
            p.fillRect(rect, QColor(0, 0, 0, 110))
        pen = QPen(theme.ACCENT, 3.0, Qt.DashLine)
        pen.setCosmetic(True)
        p.setPen(pen)
        p.setBrush(Qt.NoBrush)
        p.drawRect(rect)

    def _mark_reference(self, vp: ImageViewport, label: str | None = None) -> None:
        """During a drag that draws no preview, say the reference on show is stale.

        ``label``: the panel's own label (None: the reference's).
        """
        sch = self.ctx.scheduler
        stale = (
            sch.interacting
            and not sch.preview.previews
            and self._shown_version != self.controller.reference_version
            and vp.image_array() is not None
        )
        if stale != self.marked_stale:
            self.marked_stale = stale
            caption = None
            if label is None:
                cfg, model = self.controller.scene.config, self.controller.reference_model()
                label, caption = reference_label(cfg, model)
            vp.set_label(f"{label} · {STALE_NOTE}" if stale else label, caption)
            vp.update()

    def _render_software(self, vp: ImageViewport) -> dict:
        r = self.controller.renderer
        vp.backdrop = QColor.fromRgbF(*self.controller.scene.config.render.background)
        cfg = self.controller.scene.config
        why = untextured_only(cfg, vp.shading) if vp.shading is not None else None
        if why is not None:  # the quad view's hybrid or fast Phong on a textured scene
            w, h = cfg.render.size
            vp.set_image(np.zeros((h, w, 3), np.uint8))
            vp.set_label(f"{vp.shading.label}: untextured scenes only")
            return dict(r.stats)
        vp.set_image(r.render(vp.shading))
        vp.set_label(software_label(cfg, vp.shading, vp.label_prefix))
        return dict(r.stats)

    def _render_reference(self, vp: ImageViewport):
        """Draw the reference into ``vp``: in full, or as a preview when one is asked for."""
        c = self.controller
        factor = self.preview_factor()
        shown = self._shown_version == c.reference_version and vp.image_array() is not None
        if shown and (factor > 1 or self.preview_size is None):
            return vp.image_array()  # a view.* change or a repaint: nothing to draw
        t0 = time.perf_counter()
        img, rendered = self._reference_image(factor)
        size = tuple(c.scene.config.render.size)
        label, caption = reference_label(c.scene.config, c.reference_model())
        vp.backdrop = QColor.fromRgbF(*c.scene.config.render.background)
        if factor > 1:
            vp.set_image(resample(img, size))
            vp.set_label(f"{label} · {preview_note(factor)}", caption)
        else:
            vp.set_image(img)
            vp.set_label(label, caption)
        self._note_drawn(factor, img, rendered, t0)
        return vp.image_array()

    def _reference_image(self, factor: int):
        """(VTK's image at 1/factor of the render size, whether it was drawn as in a drag).

        The second is False for an image VTK had already, and for one it drew
        after building the mesh.
        """
        from ..reference import reference_renderer

        c = self.controller
        rr = reference_renderer(c.scene)
        before = rr.stats["renders"], rr.stats["rebuilds"]
        size = None if factor == 1 else preview_size(tuple(c.scene.config.render.size), factor)
        img = rr.render(c.reference_model(), size=size)
        c.reference_stats = dict(rr.stats)
        # a frame that built the mesh says nothing about what a drag's frames cost
        drawn = rr.stats["renders"] > before[0] and rr.stats["rebuilds"] == before[1]
        return img, drawn

    def _note_drawn(self, factor: int, img, rendered: bool, t0: float) -> None:
        """Book-keeping after the reference was drawn: versions, preview size, its cost."""
        version = self.controller.reference_version
        self._shown_version = version
        if factor == 1:
            self._ref_version = version  # a full image, even when drawn for a preview
        self.preview_size = (img.shape[1], img.shape[0]) if factor > 1 else None
        self.marked_stale = False
        if rendered:  # its cost is what a preview at this factor costs
            ms = 1e3 * (time.perf_counter() - t0)
            self.ctx.scheduler.preview.record(factor, ms, self._cost_key())

    def _cost_key(self) -> tuple:
        """What a reference frame's cost depends on: size, mesh, model, and this page's work."""
        c = self.controller
        view = c.renderer.frame.view
        vertices = None if view is None else len(view.P)
        size = tuple(c.scene.config.render.size)
        return size, vertices, c.reference_model(), type(self).__name__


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
        self._mark_reference(self.primary())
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
        self._mark_reference(self._viewports[1])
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


class QuadPage(TriptychPage):
    """Gouraud and Phong above, and issue 20's two models between them below, from one
    G-buffer: what each approximation of Phong keeps and what it costs."""

    MODELS = ((Shading.GOURAUD, Shading.PHONG), (Shading.HYBRID, Shading.FAST_PHONG))

    def __init__(self, ctx):
        ViewPage.__init__(self, ctx)
        lay = QGridLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(3)
        for i, row in enumerate(self.MODELS):
            for j, s in enumerate(row):
                lay.addWidget(self.software_viewport(s), i, j)
