"""Export pictures composed from rendered images: one composer for the CLI, the lessons and the app.

``python -m viewer --screenshot --panel P``, ``python -m viewer.lessons``
and the app's File > Export all hand their rendered images to
:func:`compose`, so one panel gives one picture whichever of the three
wrote it: the same labels, the same heat map, the same figures. No Qt and
no VTK here: the images arrive rendered (:mod:`viewer.pictures` renders
them for the three callers).

The panels (:data:`PANELS`):

``software`` / ``reference``
    the image itself, unlabelled (a clean picture for a slide);
``side-by-side``
    software | reference, each captioned with its panel's label;
``triptych``
    flat | Gouraud | Phong from one G-buffer, captioned;
``diff``
    the signed difference software - reference per pixel, the channel that
    differs most (:func:`viewer.analysis.metrics.compare`), on a **fixed**
    diverging scale of +-``diff_scale`` levels (:data:`DIFF_SCALE` by
    default; larger differences saturate). A fixed scale keeps one-level
    rounding noise faint: a scale fitted to each image would stretch a
    1-level difference to full red. Under the heat map: the colour bar with
    its ticks and :func:`diff_lines` (the scale, then the interior's
    maximum, how many of its pixels differ and the RMSE, then the coverage).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..imageio import caption, side_by_side, text_font, wrap_text
from ..scene.schema import Illumination, Projection, Shading
from .metrics import Comparison, compare, heatmap, legend

PANELS = ("software", "reference", "side-by-side", "diff", "triptych")
#: what each panel needs rendered: "software" (the scene's model), "reference", "triptych"
NEEDS = {
    "software": ("software",),
    "reference": ("reference",),
    "side-by-side": ("software", "reference"),
    "diff": ("software", "reference"),
    "triptych": ("triptych",),
}
TRIPTYCH = (Shading.FLAT, Shading.GOURAUD, Shading.PHONG)
#: The difference view's default colour scale, +- this many 8-bit levels.
DIFF_SCALE = 16.0
#: The scales offered in the app (levels); the default among them.
DIFF_SCALES = (2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 255.0)
DIFF_TITLE = "Difference · software - VTK"
OUTSIDE = (40, 40, 40)  # "background in both images" on the heat map


# ------------------------------------------------------------------ labels
def software_label(cfg, shading: Shading | None = None, prefix: str = "Software") -> str:
    """A software panel's label: "Software · Gouraud · perspective-correct" and friends.

    The parts are joined by " · " so that a narrow view can wrap the label
    between them rather than cut a word.
    """
    shading = shading or cfg.render.shading
    parts = [prefix, shading.label] if prefix else [shading.label]
    if shading is Shading.FAST_PHONG:  # the 1986 expansion is in screen space, always
        parts.append("parallel" if cfg.camera.projection is Projection.PARALLEL else "screen-space")
    elif shading is not Shading.FLAT:
        if cfg.camera.projection is Projection.PARALLEL:
            parts.append("parallel")
        else:
            parts.append(
                "perspective-correct" if cfg.render.perspective_correct else "screen-space"
            )
    if cfg.render.illumination is Illumination.BLINN_PHONG:
        parts.append("Blinn-Phong")
    if cfg.render.cull_backfaces:
        parts.append("culled")
    return " · ".join(parts)


# ------------------------------------------------------------ the inputs
@dataclass
class Shots:
    """The rendered images a panel is composed from (uint8 (H, W, 3) each).

    ``software_mask`` is the software G-buffer's coverage (True where a
    triangle is drawn): a black object pixel on a black background still
    counts as object. ``labels`` holds "software", "reference" and one per
    triptych model ("flat", "gouraud", "phong").
    """

    software: np.ndarray | None = None
    reference: np.ndarray | None = None
    triptych: tuple[np.ndarray, ...] | None = None
    software_mask: np.ndarray | None = None
    labels: dict[str, str] = field(default_factory=dict)


# ------------------------------------------------------------ difference
def comparison(shots: Shots, background) -> Comparison:
    """software - reference (:func:`viewer.analysis.metrics.compare`) of ``shots``."""
    if shots.software is None or shots.reference is None:
        raise ValueError("comparison: the shots need both the software and the reference image")
    return compare(
        shots.software, shots.reference, mask_a=shots.software_mask, background=background
    )


def diff_heat(cmp: Comparison, vmax: float = DIFF_SCALE) -> np.ndarray:
    """(H, W, 3) uint8: the signed heat map over +-``vmax``, background-in-both dark grey."""
    return heatmap(
        cmp.signed, vmax=float(vmax), signed=True, mask=cmp.mask_a | cmp.mask_b, outside=OUTSIDE
    )


def differing(cmp: Comparison) -> tuple[int, int]:
    """(interior pixels that differ in any channel, interior pixels)."""
    inside = cmp.absolute[cmp.interior]
    return int(np.count_nonzero(inside > 0.0)), int(inside.size)


def _levels(v: float) -> str:
    return f"{v:g} level" + ("" if v == 1 else "s")


def diff_lines(cmp: Comparison, vmax: float = DIFF_SCALE) -> list[str]:
    """The figures printed under every difference picture, on screen and exported.

    1. the scale, and which colour means what;
    2. the interior (pixels away from either silhouette): the largest
       difference, how many pixels differ at all, the RMSE;
    3. the coverage: pixels that are object in one image only.
    """
    i = cmp.inside
    n, total = differing(cmp)
    over = f" (beyond ±{vmax:g}: saturated)" if i.max > vmax else ""
    union = int(np.count_nonzero(cmp.mask_a | cmp.mask_b))
    share = 100.0 * cmp.coverage_mismatch / union if union else 0.0
    return [
        f"Colour scale fixed at ±{vmax:g} levels: red = software brighter, blue = VTK brighter",
        f"Interior ({total:,} px): max {_levels(i.max)}{over} · {n:,} px differ"
        f" · RMSE {i.rmse:.3f}",
        f"Coverage: {cmp.coverage_mismatch:,} px object in one image only ({share:.2f}%)",
    ]


def _legend_band(cmp: Comparison, vmax: float, width: int, scale: int) -> np.ndarray:
    """The colour bar, its ticks and :func:`diff_lines`, as rows of ``width`` pixels."""
    from PIL import Image, ImageDraw

    font = text_font(scale)
    pad, bar_h = 8 * scale, 14 * scale
    bar_w = max(8, width - 2 * pad)
    line_h = getattr(font, "size", 11) + 4 * scale
    lines = [ln for text in diff_lines(cmp, vmax) for ln in wrap_text(text, font, width - 2 * pad)]
    height = pad + bar_h + 2 * scale + line_h + pad // 2 + line_h * len(lines) + pad
    band = Image.new("RGB", (width, height), (30, 30, 30))
    draw = ImageDraw.Draw(band)
    lg = legend(vmax, signed=True, width=bar_w, height=bar_h)
    band.paste(Image.fromarray(lg.strip), (pad, pad))
    y = pad + bar_h + 2 * scale
    for pos, label in lg.ticks:
        x = pad + pos * (bar_w - 1)
        draw.line([(x, pad + bar_h), (x, y)], fill=(220, 220, 220), width=max(1, scale))
        anchor = "la" if pos == 0 else "ra" if pos == 1 else "ma"
        draw.text((x, y), label, fill=(220, 220, 220), font=font, anchor=anchor)
    y += line_h + pad // 2
    for ln in lines:
        draw.text((pad, y), ln, fill=(255, 255, 255), font=font)
        y += line_h
    return np.asarray(band)


def diff_picture(
    cmp: Comparison, vmax: float = DIFF_SCALE, title: str = DIFF_TITLE, scale: int = 1
) -> np.ndarray:
    """(H + band, W, 3) uint8: the captioned heat map above its colour bar and figures."""
    top = caption(diff_heat(cmp, vmax), title, scale)
    return np.concatenate([top, _legend_band(cmp, vmax, top.shape[1], scale)], axis=0)


# ------------------------------------------------------------ composing
def _need(shots: Shots, name: str, panel: str):
    value = getattr(shots, name)
    if value is None:
        raise ValueError(f"panel {panel!r} needs the {name} image")
    return value


def compose(
    panel: str,
    shots: Shots,
    background=(0.0, 0.0, 0.0),
    diff_scale: float = DIFF_SCALE,
    scale: int = 1,
) -> np.ndarray:
    """The (H, W, 3) uint8 picture of ``panel`` (see the module docstring).

    ``background`` is the scene's (for the difference's object masks),
    ``scale`` the text scale (2 for a 2x export, so captions keep their
    proportion).
    """
    if panel not in NEEDS:
        raise ValueError(f"export panel {panel!r}: must be one of {', '.join(PANELS)}")
    if panel in ("software", "reference"):
        return np.asarray(_need(shots, panel, panel))
    if panel == "triptych":
        images = _need(shots, "triptych", panel)
        names = [s.value for s in TRIPTYCH]
        return side_by_side(
            [
                caption(im, shots.labels.get(n, n.capitalize()), scale)
                for im, n in zip(images, names, strict=True)
            ]
        )
    sw, ref = _need(shots, "software", panel), _need(shots, "reference", panel)
    if panel == "side-by-side":
        return side_by_side(
            [
                caption(sw, shots.labels.get("software", "Software"), scale),
                caption(ref, shots.labels.get("reference", "Reference"), scale),
            ]
        )
    return diff_picture(comparison(shots, background), diff_scale, DIFF_TITLE, scale)
