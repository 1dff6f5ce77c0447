"""The difference view (Ctrl+4): software minus VTK on a fixed colour scale.

- :mod:`.page`: the page, the software view beside the heat map, the scale combo;
- :mod:`.legend`: the colour bar and the figures under it.
"""
