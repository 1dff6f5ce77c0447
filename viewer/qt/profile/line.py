"""The profile line: where it lies (``view.profile``), and the profile last sampled along it.

The line is stored in the scene as fractions of the image (x0, y0, x1,
y1), so a lesson opens with it placed and it survives a resize; here it
is read and written in image pixels. The profile dock samples it after
each frame (:attr:`ProfileLine.profile`), and the plot's hover point
(:attr:`ProfileLine.cursor`) is drawn on the views by the profile tool.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ...analysis.profile import Profile
    from ..controller import SceneController
    from ..scheduler import FrameScheduler


class ProfileLine:
    """The window's profile line and what was sampled along it."""

    def __init__(
        self, controller: SceneController, scheduler: FrameScheduler, repaint: Callable[[], None]
    ):
        self.controller = controller
        self.scheduler = scheduler
        self.repaint = repaint  # the scene views, which draw the line
        self.profile: Profile | None = None  # the last Profile sampled by the profile dock
        self.cursor: tuple[float, float] | None = None  # the plot's hover point, image px

    def size(self) -> tuple[int, int]:
        return tuple(self.controller.scene.config.render.size)

    def pixels(self) -> tuple[float, float, float, float] | None:
        """The placed line in image pixels (x0, y0, x1, y1), or None."""
        f = self.controller.scene.config.view.profile
        if not f:
            return None
        w, h = self.size()
        return (f[0] * w, f[1] * h, f[2] * w, f[3] * h)

    def place(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Place the line (image pixels; clamped to the image), as ``view.profile``."""
        w, h = self.size()
        fr = [round(min(max(v / s, 0.0), 1.0), 6) for v, s in ((x0, w), (y0, h), (x1, w), (y1, h))]
        ok = self.controller.apply({"view": {"profile": fr}})
        self.scheduler.request()  # view.* renders nothing; the dock resamples after the frame
        return ok

    def scanline(self, row: int) -> bool:
        """The line through the centres of image row ``row``, one sample per pixel."""
        from ...analysis.profile import scanline

        w, h = self.size()
        (x0, y0), (x1, y1) = scanline((w, h), min(max(int(row), 0), h - 1))
        return self.place(x0, y0, x1, y1)

    def clear(self) -> None:
        self.controller.apply({"view": {"profile": []}})
        self.profile = None
        self.cursor = None
        self.repaint()
