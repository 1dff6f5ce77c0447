"""The slope-break map: where the luminance's slope jumps across a triangle edge.

- :mod:`.overlay`: the map over each software view, computed once the hand rests.
"""
