"""The software pipeline: transform, clip, rasterize, shade. numpy + numba, no Qt, no VTK."""
