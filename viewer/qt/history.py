"""Undo and redo for the scene's edits: a stack of configurations.

The scene's configuration is a frozen :class:`~viewer.scene.SceneConfig`,
so a step of history is simply the configuration *before* an edit and the
dotted keys the edit changed. Undo puts the old configuration back, redo
the newer one.

Two kinds of change are not edits and are never recorded: the camera
(orbiting, panning and dollying are navigation; ``R`` resets it) and
``render.size`` (the window's size). Undoing an edit keeps the camera and
the size as they are now, unless the edit itself moved the camera (the
projection switch, an added object that made the camera step back).

A slider drag sends many values of one key; they are one step: a change
of the same keys as the last step merges into it, until :meth:`seal`
(called when a slider is released) or a change of other keys ends it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..scene.schema import SceneConfig

#: the longest history kept (older steps are forgotten)
MAX_STEPS = 200


def is_edit(key: str) -> bool:
    """Whether a changed dotted key is an edit (not navigation nor the window's size)."""
    return not (key.startswith("camera.") or key == "render.size")


@dataclass
class Step:
    """One edit: the configuration before it, and the keys it changed."""

    before: SceneConfig
    keys: frozenset[str]
    sealed: bool = False


class History:
    """The undo and redo stacks of one scene."""

    def __init__(self):
        self.undo_steps: list[Step] = []
        self.redo_steps: list[Step] = []

    def record(self, before: SceneConfig, changed: set[str]) -> None:
        """After a change from ``before``: a new step, or merged into the open last one."""
        keys = frozenset(changed)
        if not any(is_edit(k) for k in keys):
            return
        self.redo_steps.clear()
        last = self.undo_steps[-1] if self.undo_steps else None
        if last is not None and not last.sealed and last.keys == keys:
            return  # the same control still moving: the step keeps its first "before"
        if last is not None:
            last.sealed = True
        self.undo_steps.append(Step(before, keys))
        del self.undo_steps[:-MAX_STEPS]

    def seal(self) -> None:
        """End the open step: the next change is a step of its own."""
        if self.undo_steps:
            self.undo_steps[-1].sealed = True

    def clear(self) -> None:
        self.undo_steps.clear()
        self.redo_steps.clear()

    def undo(self, now: SceneConfig) -> SceneConfig | None:
        """The configuration to go back to from ``now`` (None: nothing to undo)."""
        return self._move(self.undo_steps, self.redo_steps, now)

    def redo(self, now: SceneConfig) -> SceneConfig | None:
        """The configuration an undo left (None: nothing to redo)."""
        return self._move(self.redo_steps, self.undo_steps, now)

    @staticmethod
    def _move(source: list[Step], target: list[Step], now: SceneConfig) -> SceneConfig | None:
        if not source:
            return None
        step = source.pop()
        target.append(Step(now, step.keys, sealed=True))
        return keep_view(step.before, now, step.keys)


def keep_view(config: SceneConfig, now: SceneConfig, keys: frozenset[str]) -> SceneConfig:
    """``config`` with the camera and render size of ``now`` (the camera only if the
    step did not change it)."""
    camera = config.camera if any(k.startswith("camera.") for k in keys) else now.camera
    render = replace(config.render, size=now.render.size)
    return replace(config, camera=camera, render=render)
