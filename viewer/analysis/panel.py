"""The difference panel as one picture: heat map, colour bar and figures (for export)."""

from __future__ import annotations

import numpy as np

from .metrics import Comparison, heatmap, legend


def diff_panel(
    c: Comparison, vmax: float | None = None, title: str = "software - VTK"
) -> np.ndarray:
    """(H + band, W, 3) uint8: the signed difference heat map above its legend and figures."""
    from PIL import Image, ImageDraw, ImageFont

    both = c.mask_a | c.mask_b
    vmax = float(vmax) if vmax else max(1.0, float(np.abs(c.signed[both]).max(initial=0.0)))
    top = heatmap(c.signed, vmax=vmax, signed=True, mask=both)
    w = top.shape[1]
    font = ImageFont.load_default()
    band = Image.new("RGB", (w, 58), (24, 24, 24))
    draw = ImageDraw.Draw(band)
    lg = legend(vmax, signed=True, width=max(16, min(256, w - 16)), height=10)
    band.paste(Image.fromarray(lg.strip), (8, 6))
    for pos, label in lg.ticks:
        x = 8 + int(pos * (lg.strip.shape[1] - 1))
        draw.text((x, 18), label, fill=(220, 220, 220), font=font, anchor="mt")
    s = c.inside
    draw.text(
        (8, 32),
        f"{title}: interior max {s.max:.0f}, mean {s.mean:.3f}, RMSE {s.rmse:.3f} levels",
        fill=(255, 255, 255),
        font=font,
    )
    draw.text(
        (8, 44),
        f"coverage differs on {c.coverage_mismatch} px ({100 * c.coverage_fraction:.3f}%)",
        fill=(255, 255, 255),
        font=font,
    )
    return np.concatenate([top, np.asarray(band)], axis=0)
