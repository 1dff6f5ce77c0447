"""The benchmark's part for issue 20's models: hybrid and fast Phong beside exact Phong.

:mod:`viewer.bench` times them in the same round robin as the other models
(same scenes, same seconds of the machine). This module measures what is
particular to them and reports it:

* the error against **exact Phong** on the same G-buffer (RMSE and max over
  the covered pixels, every channel), beside the error against the ideal
  surface that every model gets;
* the **pixels per triangle** (covered pixels over visible triangles), the
  quantity that decides whether hybrid's per-triangle bound pays: the
  issue's speed target is "faster than Phong where triangles cover more
  than about 20 pixels";
* hybrid's share of pixels interpolated;
* each time as a ratio to our Phong's, and to VTK's Phong, of the same
  configuration.

Nothing here is timed on its own and nothing is asserted: the figures are
reported as measured, the misses too.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

PX_PER_TRIANGLE = 20.0  # the issue's threshold for hybrid's speed target
HYBRID_RMSE = 0.5  # the issue's error target for hybrid, levels RMSE against Phong
BREAKDOWN = 1.0  # levels RMSE against Phong: where fast Phong's expansion is called broken


def against_phong(renderer, image: np.ndarray) -> tuple:
    """(RMSE, max) of ``image`` against Phong on the renderer's G-buffer, the pixels per
    visible triangle, and hybrid's share of pixels interpolated (None for other models)."""
    phong = renderer.shade_as("phong").image
    gb = renderer.frame.raster.gbuffer
    covered = gb.tri >= 0
    n = int(covered.sum())
    if n == 0:
        return 0.0, 0.0, 0.0, None
    d = image.astype(np.float64)[covered] - phong.astype(np.float64)[covered]
    rmse, worst = float(np.sqrt(np.mean(d * d))), float(np.abs(d).max())
    px = n / max(int(gb.n_visible), 1)
    stats = renderer.stats
    share = stats["pixels_interpolated"] / n if "pixels_interpolated" in stats else None
    return rmse, worst, px, share


def _match(points, p, renderer: str, model: str):
    for q in points:
        if (q.renderer, q.model, q.source, q.resolution, q.width, q.height) == (
            renderer, model, p.source, p.resolution, p.width, p.height,
        ):  # fmt: skip
            return q
    return None


def report(points: list, between: list) -> dict:
    """The section ``fast_models`` of bench.json: the points, each beside Phong and VTK,
    and what the sweep found against the issue's targets."""
    rows = []
    for p in between:
        phong, vtk = _match(points, p, "software", "phong"), _match(points, p, "vtk", "phong")
        rows.append(
            {
                **asdict(p),
                "full_vs_phong": p.full_ms / phong.full_ms if phong else None,
                "relight_vs_phong": p.relight_ms / phong.relight_ms if phong else None,
                "full_vs_vtk": p.full_ms / vtk.full_ms if vtk else None,
                "phong_full_ms": phong.full_ms if phong else None,
                "phong_relight_ms": phong.relight_ms if phong else None,
            }
        )
    return {"rows": rows, "findings": findings(rows)}


def findings(rows: list[dict]) -> dict:
    """Hybrid against its targets, fast Phong's breakdown, from the rows of :func:`report`."""
    hy = [r for r in rows if r["model"] == "hybrid"]
    fp = [r for r in rows if r["model"] == "fast-phong"]
    large = [r for r in hy if (r["px_per_triangle"] or 0.0) > PX_PER_TRIANGLE]
    out: dict = {
        "hybrid_worst_rmse_vs_phong": max((r["phong_rmse"] for r in hy), default=None),
        "hybrid_worst_max_vs_phong": max((r["phong_max"] for r in hy), default=None),
        "hybrid_configurations_over_20_px": len(large),
        "hybrid_full_faster_over_20_px": sum(
            1 for r in large if r["full_vs_phong"] is not None and r["full_vs_phong"] < 1.0
        ),
        "hybrid_relight_faster_over_20_px": sum(
            1 for r in large if r["relight_vs_phong"] is not None and r["relight_vs_phong"] < 1.0
        ),
        "hybrid_full_faster_anywhere": sorted(
            (r["source"], r["resolution"], f"{r['width']}x{r['height']}")
            for r in hy
            if r["full_vs_phong"] is not None and r["full_vs_phong"] < 1.0
        ),
    }
    broken = [r for r in fp if r["phong_rmse"] > BREAKDOWN]
    out["fast_phong_rmse_vs_phong"] = [
        min((r["phong_rmse"] for r in fp), default=None),
        max((r["phong_rmse"] for r in fp), default=None),
    ]
    out["fast_phong_broken"] = sorted(
        (r["source"], r["resolution"], f"{r['width']}x{r['height']}", round(r["px_per_triangle"]))
        for r in broken
    )
    out["fast_phong_least_px_broken"] = min((r["px_per_triangle"] for r in broken), default=None)
    fine = [r["px_per_triangle"] for r in fp if r["phong_rmse"] <= BREAKDOWN]
    out["fast_phong_most_px_within"] = max(fine, default=None)
    return out


def _f(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def table(section: dict) -> str:
    """The rows beside Phong: times, ratios and the two errors."""
    head = (
        f"{'model':<11}{'source':<7}{'tris':>8}{'size':>10}{'px/tri':>8}{'full ms':>9}"
        f"{'xPhong':>7}{'relight':>9}{'xPhong':>7}{'xVTK':>6}{'vsPhong':>8}{'max':>5}"
        f"{'vsIdeal':>8}{'interp':>7}"
    )
    lines = ["issue 20: hybrid and fast Phong beside Phong (RMSE in levels)", head,
             "-" * len(head)]  # fmt: skip
    for r in section["rows"]:
        share = None if r["interpolated"] is None else 100.0 * r["interpolated"]
        size = f"{r['width']}x{r['height']}"
        lines.append(
            f"{r['model']:<11}{r['source']:<7}{r['triangles']:>8}"
            f"{size:>10}{_f(r['px_per_triangle'], '.1f'):>8}"
            f"{r['full_ms']:>9.2f}{_f(r['full_vs_phong'], '.2f'):>7}{r['relight_ms']:>9.2f}"
            f"{_f(r['relight_vs_phong'], '.2f'):>7}{_f(r['full_vs_vtk'], '.2f'):>6}"
            f"{_f(r['phong_rmse'], '.2f'):>8}{_f(r['phong_max'], '.0f'):>5}{r['rmse']:>8.2f}"
            f"{_f(share, '.0f') + ('%' if share is not None else ''):>7}"
        )
    return "\n".join(lines)


def summary(section: dict) -> list[str]:
    """The headline lines of the section, for the run's summary."""
    f = section["findings"]
    if f["hybrid_worst_rmse_vs_phong"] is None:
        return []
    n = f["hybrid_configurations_over_20_px"]
    met = f["hybrid_worst_rmse_vs_phong"] <= HYBRID_RMSE
    lines = [
        f"hybrid against exact Phong: RMSE at most {f['hybrid_worst_rmse_vs_phong']:.2f} levels "
        f"(max {f['hybrid_worst_max_vs_phong']:.0f}) over the sweep: target <= {HYBRID_RMSE} "
        f"{'met' if met else 'MISSED'}",
        f"hybrid faster than Phong where triangles cover > {PX_PER_TRIANGLE:g} px: full frame "
        f"in {f['hybrid_full_faster_over_20_px']} of {n} configurations, relight in "
        f"{f['hybrid_relight_faster_over_20_px']} of {n}",
    ]
    for key, p in section.get("paired", {}).items():
        share = f", {100 * p['interpolated']:.0f}% interpolated" if "interpolated" in p else ""
        lines.append(
            f"paired with Phong, {key} ({p['triangles']} tris, {p['px_per_triangle']:.0f} px/tri"
            f"{share}): full {p['full']['ratio']:.2f}x ({p['full']['ratio_q1']:.2f}-"
            f"{p['full']['ratio_q3']:.2f}), relight {p['relight']['ratio']:.2f}x "
            f"({p['relight']['ratio_q1']:.2f}-{p['relight']['ratio_q3']:.2f})"
        )
    lo, hi = f["fast_phong_rmse_vs_phong"]
    if lo is not None:
        broken = f["fast_phong_broken"]
        least, most = f["fast_phong_least_px_broken"], f["fast_phong_most_px_within"]
        line = f"fast Phong against exact Phong: RMSE {lo:.2f} to {hi:.2f} levels; "
        if broken:
            line += (
                f"over {BREAKDOWN:g} level (the expansion breaks down) in {len(broken)} "
                f"configurations, each with {least:.0f} px per triangle or more"
            )
        else:
            line += f"within {BREAKDOWN:g} level everywhere"
        if most is not None:
            line += f"; within {BREAKDOWN:g} level up to {most:.0f} px per triangle"
        lines.append(line)
    return lines
