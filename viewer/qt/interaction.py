"""Mouse gestures -> :mod:`viewer.scene.navigation` -> ``controller.apply``.

One shared camera: every viewport that shows the scene carries the same
:class:`NavigationHandler`, so dragging in any panel moves all of them.

=====================================  ==========================================
gesture                                effect
=====================================  ==========================================
left drag                              orbit about the focal point
right drag, middle drag, Shift+left    pan
wheel                                  dolly
double-click, R                        reset the camera to the scene's own
Ctrl+left drag (anywhere)              move the selected light (directional:
                                       turn it on a sphere; point: view plane)
Ctrl+wheel                             selected point light nearer / farther
=====================================  ==========================================

A left drag that starts on a light handle moves that light instead; the
handles are their own feature, :mod:`viewer.qt.lights.handles`, and are
asked first.

Deltas are measured in *image* pixels (the renderer's screen space), so a
scaled panel navigates at the same rate as the primary one. Every drag
tells the scheduler it is in progress, which holds the reference back
until the hand rests.
"""

from __future__ import annotations

from PySide6.QtCore import Qt

from ..scene import navigation as nav


class ImageDrag:
    """One drag in a viewport, measured in image pixels, that the scheduler knows lasts.

    Shared by every gesture that follows the mouse: the camera's and the
    light handles'. :meth:`step` gives how far the cursor went since the
    last move, in the renderer's screen space.
    """

    def __init__(self, scheduler):
        self.scheduler = scheduler
        self._last: tuple[float, float] | None = None  # the cursor at the last move

    def begin(self, vp, event, cursor) -> None:
        self._last = vp.to_image(event.position())
        self.scheduler.begin_interaction()
        vp.setCursor(cursor)

    def step(self, vp, event) -> tuple[float, float]:
        """(dx, dy) in image pixels since the last step: (0, 0) if the cursor stayed."""
        assert self._last is not None, "step() outside a drag"
        x, y = vp.to_image(event.position())
        dx, dy = x - self._last[0], y - self._last[1]
        self._last = (x, y)
        return dx, dy

    def end(self, vp) -> None:
        self._last = None
        vp.unsetCursor()
        self.scheduler.end_interaction()


def move_light(controller, index: int, dx: float, dy: float) -> None:
    """Ctrl+drag or a handle drag: a directional light turns, a point light slides."""
    cfg = controller.scene.config
    size = tuple(cfg.render.size)
    controller.apply(nav.rotate_light(index, cfg.lights[index], cfg.camera, dx, dy, size))


class NavigationHandler:
    """Camera orbit / pan / dolly / reset and Ctrl+drag lights, for any scene viewport."""

    def __init__(self, controller, scheduler):
        self.controller = controller
        self.scheduler = scheduler
        self._mode: str | None = None
        self._drag = ImageDrag(scheduler)

    def press(self, vp, event) -> bool:
        button, mods = event.button(), event.modifiers()
        if button == Qt.LeftButton and mods & Qt.ControlModifier:
            mode = "light"
        elif button == Qt.LeftButton and mods & Qt.ShiftModifier:
            mode = "pan"
        elif button in (Qt.RightButton, Qt.MiddleButton):
            mode = "pan"
        elif button == Qt.LeftButton:
            mode = "orbit"
        else:
            return False
        self._mode = mode
        self._drag.begin(vp, event, Qt.ClosedHandCursor if mode != "light" else Qt.CrossCursor)
        return True

    def move(self, vp, event) -> bool:
        if self._mode is None:
            return False
        dx, dy = self._drag.step(vp, event)
        if dx == 0.0 and dy == 0.0:
            return True
        if self._mode == "light":
            move_light(self.controller, self.controller.selected_light, dx, dy)
            return True
        cfg = self.controller.scene.config
        size = tuple(cfg.render.size)
        if self._mode == "orbit":
            self.controller.apply(nav.orbit_pixels(cfg.camera, dx, dy, size))
        else:
            self.controller.apply(nav.pan(cfg.camera, dx, dy, size))
        return True

    def release(self, vp, _event) -> bool:
        if self._mode is None:
            return False
        self._mode = None
        self._drag.end(vp)
        return True

    def wheel(self, _vp, event) -> bool:
        steps = event.angleDelta().y() / 120.0
        if steps == 0.0:
            return False
        cfg = self.controller.scene.config
        self.scheduler.touch()
        if event.modifiers() & Qt.ControlModifier:
            i = self.controller.selected_light
            self.controller.apply(nav.light_depth(i, cfg.lights[i], cfg.camera, steps))
        else:
            self.controller.apply(nav.dolly_steps(cfg.camera, steps))
        return True

    def double_click(self, _vp, event) -> bool:
        if event.button() != Qt.LeftButton:
            return False
        self.controller.reset_camera()
        return True
