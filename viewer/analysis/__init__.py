"""Analysis of renderings: difference images and error figures (numpy only, no Qt, no VTK)."""

from .metrics import Comparison, Legend, Stats, compare, heatmap, interior_mask, legend, object_mask

__all__ = [
    "Comparison",
    "Legend",
    "Stats",
    "compare",
    "heatmap",
    "interior_mask",
    "legend",
    "object_mask",
]
