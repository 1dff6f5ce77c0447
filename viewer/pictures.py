"""Render what an export picture needs and compose it: shared by the CLI, the lessons and the app.

:func:`export_picture` is the one path from a scene to the PNG of a panel
(software, reference, side by side, difference, triptych) for
``python -m viewer --screenshot``, ``python -m viewer.lessons`` and the
app's File > Export; the composing itself (labels, heat map, figures) is
:func:`viewer.analysis.panel.compose`. The labels are the ones the app's
views show (:func:`reference_label`, :func:`viewer.analysis.panel.software_label`).

The reference model: the one asked for, else the scene's
``view.reference_model`` unless that is "auto", else the model that
matches ``render.shading`` (:func:`viewer.reference.resolve_model`).
"""

from __future__ import annotations

import numpy as np

from .analysis.panel import DIFF_SCALE, NEEDS, TRIPTYCH, Shots, compose, software_label


def chosen_model(scene, reference_model: str | None = None):
    """The reference model (a ``RefModel``) a picture of ``scene`` uses (see the docstring)."""
    from .reference import resolve_model

    if reference_model is None:
        view = scene.config.view.reference_model.value
        reference_model = None if view == "auto" else view
    return resolve_model(scene, reference_model)


def reference_label(cfg, model) -> tuple[str, str]:
    """The reference panel's label and its caption (what VTK computes, caveats)."""
    from .reference.mapping import MAPPING, describe, resolve_model

    m = resolve_model(cfg, model)
    return f"Reference · {MAPPING[m].label}", describe(m, cfg)


def scaled(scene, scale: int):
    """``scene`` with ``render.size`` times ``scale`` (a copy; the scene itself at 1)."""
    if scale == 1:
        return scene
    w, h = scene.config.render.size
    s = scene.copy()
    s.update({"render": {"size": [w * scale, h * scale]}})
    return s


def render_shots(scene, needs, reference_model: str | None = None, renderer=None) -> Shots:
    """Render the images named in ``needs`` ("software", "reference", "triptych").

    ``renderer`` (the app's, at scale 1) is reused for the scene's own
    model, so the exported software image is the frame on screen; the
    triptych always gets a fresh renderer (its other models would replace
    the frame the app shows).
    """
    from .render.pipeline import Renderer

    cfg = scene.config
    shots = Shots(labels={"software": software_label(cfg)})
    if "software" in needs:
        r = renderer if renderer is not None else Renderer(scene)
        shots.software = np.array(r.render())
        shots.software_mask = np.array(r.frame.raster.gbuffer.mask)
    if "reference" in needs:
        from .reference import render_reference

        model = chosen_model(scene, reference_model)
        shots.reference = np.array(render_reference(scene, model.value))
        shots.labels["reference"] = reference_label(cfg, model.value)[0]
    if "triptych" in needs:
        r = Renderer(scene)
        shots.triptych = tuple(np.array(r.render(s)) for s in TRIPTYCH)
        for s in TRIPTYCH:
            shots.labels[s.value] = software_label(cfg, s, prefix="")
    return shots


def export_picture(
    scene,
    panel: str,
    reference_model: str | None = None,
    scale: int = 1,
    renderer=None,
    diff_scale: float = DIFF_SCALE,
) -> np.ndarray:
    """The (H, W, 3) uint8 picture of ``panel`` at ``scale`` times ``render.size``.

    At 2x or 4x the scene is drawn again at that size (the pixels are
    rendered, not scaled up) and the captions grow with it.
    """
    if panel not in NEEDS:
        compose(panel, Shots())  # raises the ValueError that lists the panels
    big = scaled(scene, scale)
    shots = render_shots(big, NEEDS[panel], reference_model, renderer if scale == 1 else None)
    return compose(panel, shots, big.config.render.background, diff_scale, scale)
