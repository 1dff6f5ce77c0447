"""What a cached analysis result depends on.

The analysis tools keep results (an inspected pixel, a slope-break map, a
sampled profile) until the scene changes in a way that changes them.
These keys are tuples of the scene's frozen config sections, so two
equal keys mean the same inputs, whatever objects hold them.
"""

from __future__ import annotations


def scene_key(cfg) -> tuple:
    """Everything an image depends on (not ``view.*``, title or description).

    The objects (each one's mesh, transform, material and visibility; a
    scene without ``[[objects]]`` has one, made of its top-level sections).
    """
    return (cfg.effective_objects, cfg.camera, cfg.lights, cfg.render)


def geometry_key(cfg) -> tuple:
    """Everything the G-buffer depends on: a map keyed by this lines up with the image."""
    r = cfg.render
    placed = tuple((o.mesh, o.transform, o.visible) for o in cfg.effective_objects)
    return (placed, cfg.camera, r.size, r.cull_backfaces, r.normal_matrix)
