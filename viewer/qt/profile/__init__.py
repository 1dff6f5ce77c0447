"""The profile tool (P): a line over the views, and the dock that plots the luminance along it.

- :mod:`.tool`: the line drawn, moved and snapped on the software and reference views;
- :mod:`.panel`: the Profile dock (luminance and its slope along the line, per model);
- :mod:`.plots`: the dock's pyqtgraph plot area, built when the dock is first shown.
"""
