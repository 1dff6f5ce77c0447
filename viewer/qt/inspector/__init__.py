"""The pixel inspector (I): a pixel's numbers, term by term, and its vectors over the views.

- :mod:`.tool`: click or drag to pick the pixel; N, L, R and V drawn at it;
- :mod:`.panel`: the Inspector dock (the illumination equation with this pixel's values).
"""
