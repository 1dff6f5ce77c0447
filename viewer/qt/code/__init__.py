"""The Code dock: the textbook renderer's source behind the picture and the inspected pixel.

:mod:`.panel` is the dock (registered with the other panels on import),
:mod:`.editor` the read-only code view with its line numbers, marks and
values, :mod:`.highlight` the Python syntax highlighter. The pure half,
which functions to show and which of their lines a pixel ran, is
:mod:`viewer.analysis.codetrace`.
"""

from .panel import CodePanel

__all__ = ["CodePanel"]
