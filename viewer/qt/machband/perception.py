"""The lateral-inhibition model the Mach-band view and the profile dock plot with, shared.

One :class:`PerceptionSettings` per controller (:func:`perception_for`):
the Mach-band view's sliders change it, and the profile dock's
perceived-brightness curve follows.
"""

from __future__ import annotations

import weakref

from PySide6.QtCore import QObject, Signal

from ...analysis.perception import DEFAULT, LateralInhibition


class PerceptionSettings(QObject):
    """The lateral-inhibition model the plots use (one per controller, shared)."""

    changed = Signal()

    def __init__(self, model: LateralInhibition = DEFAULT):
        super().__init__()
        self._model = model

    @property
    def model(self) -> LateralInhibition:
        return self._model

    def set(self, **values) -> None:
        """Change ``centre``, ``surround`` or ``strength``; the surround stays the wider.

        Values a slider can reach on its way are made valid rather than
        refused: a centre at or past the surround pushes the surround out
        (and the other way round), the strength stays below 1.
        """
        m = self._model
        v = {"centre": m.centre, "surround": m.surround, "strength": m.strength}
        v.update({k: float(x) for k, x in values.items()})
        v["centre"] = max(0.0, v["centre"])
        v["strength"] = min(max(v["strength"], 0.0), 0.99)
        if v["surround"] <= v["centre"]:
            if "centre" in values:
                v["surround"] = v["centre"] + 0.5
            else:
                v["centre"] = max(0.0, v["surround"] - 0.5)
                v["surround"] = max(v["surround"], 0.5)
        new = LateralInhibition(**v)
        if new != m:
            self._model = new
            self.changed.emit()


_PERCEPTION: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def perception_for(controller) -> PerceptionSettings:
    """The :class:`PerceptionSettings` of ``controller`` (made on first use)."""
    s = _PERCEPTION.get(controller)
    if s is None:
        s = _PERCEPTION[controller] = PerceptionSettings()
    return s
