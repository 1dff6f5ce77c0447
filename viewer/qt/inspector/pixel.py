"""The inspected pixel: which one, its :class:`~viewer.analysis.inspector.Inspection`, its VTK twin.

The pixel is kept as the centre of a pixel in fractions of the image
(and the shading model the view showed), so it stays on the same place
of the surface when the image is resized. It is evaluated again after
every frame whose inputs changed (:meth:`InspectedPixel.refresh`, so it
follows a light drag), from the G-buffer of the controller's renderer
by :meth:`~viewer.render.pipeline.Renderer.shade_as`, which leaves its
frame and stats as they are. The VTK reference's pixel
under it is read from the page when it shows the current scene in full,
else rendered once the frame settled (:meth:`InspectedPixel.fill_reference`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, Signal

from ...analysis.keys import scene_key
from ...scene.schema import Shading

if TYPE_CHECKING:
    from ...analysis.inspector import Inspection
    from ..controller import SceneController
    from ..views import ViewPage


class InspectedPixel(QObject):
    """The pixel inspector's state, one per window.

    Signals
    -------
    changed()
        A new :attr:`inspection` (another pixel, the same one re-evaluated, or none).
    picked()
        A pixel was chosen (the window shows the Inspector dock).
    """

    changed = Signal()
    picked = Signal()

    def __init__(
        self,
        controller: SceneController,
        page: Callable[[], ViewPage | None],
        repaint: Callable[[], None],
        parent: QObject | None = None,
    ):
        super().__init__(parent)
        self.controller = controller
        self.page = page  # the page on show
        self.repaint = repaint  # the scene views, which draw the pixel's vectors
        #: the inspected pixel: its centre as fractions of the image, and the model it showed
        self.pixel: tuple[float, float, Shading | None] | None = None
        self.inspection: Inspection | None = None
        self.inspect_ms = 0.0
        self._inspected_key = None
        self._reference_key = None

    def size(self) -> tuple[int, int]:
        return tuple(self.controller.scene.config.render.size)

    def inspect(self, col: int, row: int, shading: Shading | None = None) -> None:
        """Inspect image pixel (``col``, ``row``) of the model ``shading`` (None: the scene's)."""
        w, h = self.size()
        self.pixel = ((col + 0.5) / w, (row + 0.5) / h, shading)
        self._inspected_key = None
        self._reference_key = None
        self.refresh()
        self.picked.emit()

    def clear(self) -> None:
        self.pixel = None
        self.inspection = None
        self.changed.emit()
        self.repaint()

    def position(self) -> tuple[int, int] | None:
        """The inspected pixel (column, row) at the current image size."""
        if self.pixel is None:
            return None
        w, h = self.size()
        return min(int(self.pixel[0] * w), w - 1), min(int(self.pixel[1] * h), h - 1)

    def refresh(self) -> None:
        """Evaluate the inspected pixel again if anything it depends on changed."""
        from ...analysis.inspector import inspect

        pos = self.position()
        if pos is None:
            return
        cfg = self.controller.scene.config
        shading = self.pixel[2]
        key = (scene_key(cfg), pos, shading)
        if key == self._inspected_key:
            return
        r = self.controller.renderer
        t0 = time.perf_counter()
        try:
            insp = inspect(r, pos[0], pos[1], shading)
        except ValueError:
            return  # the image is being resized: the next frame tries again
        self.inspect_ms = 1e3 * (time.perf_counter() - t0)
        self._inspected_key = key
        old = self.inspection
        if old is not None and self._reference_key == (scene_key(cfg), pos, insp.shading):
            insp.reference_pixel = old.reference_pixel
        self.inspection = insp
        self._reference_from_page()
        self.changed.emit()
        self.repaint()

    def _reference_image(self):
        """The VTK image on show, if the page has one of the current scene."""
        page = self.page()
        if page is None or not hasattr(page, "reference_stale") or page.reference_stale():
            return None
        return page.reference_image()

    def _reference_from_page(self) -> bool:
        insp = self.inspection
        if insp is None:
            return False
        img = self._reference_image()
        if img is None or img.shape[:2] != self.size()[::-1]:
            return False
        insp.reference_pixel = img[insp.y, insp.x].copy()
        self._reference_key = (
            scene_key(self.controller.scene.config),
            (insp.x, insp.y),
            insp.shading,
        )
        return True

    def _reference_model(self, insp) -> str | None:
        """VTK's model for the inspected pixel: the display's choice, or, when it follows
        the shading, the default for the model of the view clicked (in the triptych the
        Phong view's pixel is compared with VTK's Phong, not the scene's Gouraud)."""
        from ...reference.mapping import DEFAULT_FOR_SHADING

        chosen = self.controller.reference_model()
        if chosen is not None or insp.shading is self.controller.scene.config.render.shading:
            return chosen
        return DEFAULT_FOR_SHADING[insp.shading].value

    def fill_reference(self) -> None:
        """After the frame settled: the VTK pixel under the inspected one (renders if need be)."""
        insp = self.inspection
        if insp is None:
            return
        key = (scene_key(self.controller.scene.config), (insp.x, insp.y), insp.shading)
        if key == self._reference_key:
            return
        if not self._reference_from_page():
            from ...reference import reference_renderer

            try:
                img = reference_renderer(self.controller.scene).render(self._reference_model(insp))
            except (RuntimeError, ValueError, MemoryError):
                return
            if img.shape[:2] != self.size()[::-1]:
                return
            insp.reference_pixel = img[insp.y, insp.x].copy()
            self._reference_key = key
        self.changed.emit()
