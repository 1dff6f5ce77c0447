"""The live error against the ideal surface, for the sources that have one.

For a sphere, torus, plane, cylinder or prism scene, the images on show are
compared with the exact surface, ray-cast at the same size
(:func:`viewer.render.analytic.render_analytic`): the RMSE in 8-bit levels
over the *interior* (object in both, away from either silhouette,
:func:`viewer.analysis.metrics.interior_mask`), the figure the lesson tests
quote. The triptych shows one figure per model; the other views the one
model they draw.

A textured object is compared with the exactly textured ideal surface
(:func:`viewer.render.analytic_texture.render_analytic_textured`: the
texel at the exact (u, v), by the same filter), so lesson 19's error of
affine texture coordinates is this figure. A bump map has no ideal
surface here (nor has a projected mapping), so no figure is shown for it.

It is slow work (the ray cast takes several frames' time at a window's size), so it is
deferred like the VTK reference: it runs :data:`DELAY_MS` after the last
frame, never while a drag is held (a resolution slider, an orbit), and the
figures on show turn grey while they are out of date. The ideal image is
cached on everything it reads, so moving the resolution slider or
switching the model only re-compares.

On a first start the ray cast's kernel is compiled by the app's helper
after the first frame; the figures wait for it (they stay grey) instead
of compiling it on the GUI thread.

The figures go to the status bar and to the Lesson panel (its
``show_live_error``).
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtGui import QFont, QFontMetrics
from PySide6.QtWidgets import QLabel

from ...analysis.metrics import interior_mask, stats
from ...render.analytic import SOURCES, render_analytic
from ...render.analytic_texture import render_analytic_textured
from ...render.texture import load_texture
from ...scene.schema import SceneError, Shading, UVMapping
from .. import theme

DELAY_MS = 150
WAIT_FOR_KERNEL_MS = 500  # how often to look whether the helper has compiled the ray cast


class LiveError(QObject):
    """Computes and shows the error of the images on show against the ideal surface.

    Attributes
    ----------
    figures : dict[str, float]
        Shading model -> interior RMSE (levels) of the last computation.
    """

    updated = Signal(object)  # the figures dict (empty: nothing to show)

    def __init__(self, window):
        super().__init__(window)
        self.window = window
        self.controller = window.controller
        self.scheduler = window.scheduler
        self.figures: dict[str, float] = {}
        self.runs = 0  # comparisons made (for the tests)
        self.stale = False
        self._key = None  # what the figures on show were computed from
        self._ideal_key = None
        self._ideal: tuple[np.ndarray, np.ndarray] | None = None
        self.label = QLabel("")
        self.label.setTextFormat(Qt.RichText)
        self.label.setToolTip(
            "RMSE of the images on show against the ideal surface (ray-cast exactly), "
            "in 8-bit levels, over the interior (away from silhouettes)"
        )
        self.label.hide()
        window.statusBar().addWidget(self.label)  # after the stage times, before the counts
        self._timer = QTimer(self, singleShot=True, interval=DELAY_MS)
        self._timer.timeout.connect(self._run)
        self.scheduler.frame_done.connect(self._on_frame)

    # ---------------------------------------------------------- scheduling
    def supported(self) -> bool:
        cfg = self.controller.scene.config
        # the ideal surface is one built-in's: a scene of several objects has none yet
        if cfg.objects or cfg.mesh.source not in SOURCES or cfg.material.bump:
            return False
        # the exact (u, v) is the built-in's own parametrisation's
        return not cfg.material.textured or cfg.mesh.uv is UVMapping.AUTO

    def _images(self) -> dict[str, np.ndarray]:
        """Shading model -> the software image on show, for the current page."""
        page = self.window.page
        if page is None:
            return {}
        shading = self.controller.scene.config.render.shading.value
        out = {}
        for role, img in page.images().items():
            if img is None or not role.startswith("software"):
                continue
            out[role.split("-", 1)[1] if "-" in role else shading] = img
        return out

    def _current_key(self):
        return (self.controller.reference_version, self.window.mode)

    def _on_frame(self) -> None:
        if not self.supported():
            self._show({})
            return
        if self._current_key() != self._key:
            self._set_stale(True)
            self._timer.start()

    def _run(self) -> None:
        if self.scheduler.dragging or self.scheduler.pending:
            self._timer.start()  # not while the hand is on a control, nor a frame behind
            return
        if self._kernel_on_its_way():
            self._timer.start(WAIT_FOR_KERNEL_MS)
            return
        self.compute()

    def _kernel_on_its_way(self) -> bool:
        """On a first start the app's helper compiles the ray cast after the first frame
        (:func:`viewer.render.warmup.compile_rest`): wait for it rather than compile it
        here, which would freeze the window for seconds just after it opened."""
        helper = self.window.background_compile
        if helper is None or not helper.running:
            return False
        from ...render.warmup import ideal_surface_cached

        return not ideal_surface_cached()

    def flush(self) -> dict[str, float]:
        """Compute now if due (tests, exports); the figures."""
        if self._timer.isActive():
            self._timer.stop()
            self.compute()
        return self.figures

    # -------------------------------------------------------------- work
    def ideal(self) -> tuple[np.ndarray, np.ndarray]:
        """(image, mask) of the ideal surface for the scene as it is, cached."""
        c = self.controller.scene.config
        key = (
            c.mesh.source,
            c.transform,
            c.camera,
            c.lights,
            c.material,
            c.render.illumination,
            c.render.size,
            c.render.background,
        )
        if key != self._ideal_key:
            m = c.material
            if m.textured:
                texture = load_texture(m.texture, self.controller.scene.base_dir)
                filt = m.texture_filter.value
                self._ideal = render_analytic_textured(c, texture, filt, m.texture_scale)
            else:
                self._ideal = render_analytic(c)
            self._ideal_key = key
        return self._ideal

    def compute(self) -> dict[str, float]:
        self._key = self._current_key()
        images = self._images()
        ras = self.controller.renderer.frame.raster
        if not self.supported() or not images or ras is None:
            self._show({})
            return self.figures
        try:
            ideal, ideal_mask = self.ideal()
        except SceneError:
            self._show({})
            return self.figures
        mask = ras.gbuffer.mask
        figures = {}
        if mask.shape == ideal_mask.shape:
            interior = interior_mask(mask, ideal_mask)
            for model, img in images.items():
                if img.shape[:2] == mask.shape:
                    # the figure compare(img, ideal, ...).inside.rmse gives, on the interior only
                    d = img[interior].astype(np.float64) - ideal[interior]
                    figures[model] = stats(d).rmse
        self.runs += 1
        self._show(figures)
        return figures

    # -------------------------------------------------------------- show
    def text(self, html: bool = True) -> str:
        if not self.figures:
            return ""
        parts = [f"{Shading(m).label} <b>{v:.1f}</b>" for m, v in self.figures.items()]
        text = "vs ideal: " + " · ".join(parts)
        return text if html else text.replace("<b>", "").replace("</b>", "")

    def _keep_room(self) -> None:
        """Claim the width the figures need, as if all bold, so a crowded status bar
        (a 1024-pixel projector) shrinks the stage line, which can shorten itself,
        and never cuts a number."""
        bold = QFont(self.label.font())
        bold.setBold(True)
        need = QFontMetrics(bold).horizontalAdvance(self.text(html=False))
        frame = self.label.width() - self.label.contentsRect().width()
        self.label.setMinimumWidth(need + frame if need else 0)

    def _set_stale(self, stale: bool) -> None:
        self.stale = stale
        color = theme.MUTED if stale else theme.TEXT
        self.label.setStyleSheet(f"color: {color.name()};")

    def _show(self, figures: dict[str, float]) -> None:
        self.figures = figures
        self._set_stale(False)
        self.label.setText(self.text())
        self._keep_room()
        self.label.setVisible(bool(figures))
        self.updated.emit(dict(figures))
