"""Issue 20's figures so far, on the textbook pipeline (slow: small sizes only).

    PYTHONPATH=$PWD python docs/issue20_measure.py hybrid 160
    PYTHONPATH=$PWD python docs/issue20_measure.py tightness
    PYTHONPATH=$PWD python docs/issue20_measure.py fast-phong 96
    PYTHONPATH=$PWD python docs/issue20_measure.py composite 512 512

To be replaced by the benchmark's sweep (``python -m viewer.bench``) once the
two models are in the fast renderer (docs/ISSUE20_PROGRESS.md).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from tests.conftest import make_scene
from tests.render.test_hybrid import departure
from viewer.render import textbook as tb
from viewer.render.bounds import frame_bounds
from viewer.render.fastphong import draw_fast_phong
from viewer.render.hybrid import THRESHOLD, draw_hybrid
from viewer.render.pipeline import Renderer


def levels(a: np.ndarray, b: np.ndarray, covered: np.ndarray) -> tuple[float, float]:
    """RMSE and max of a - b over the covered pixels, in 8-bit levels."""
    d = a.astype(float) - b.astype(float)
    return float(np.sqrt(np.mean(d[covered] ** 2))), float(np.abs(d[covered]).max())


def hybrid(size: int) -> None:
    """Hybrid against the textbook's exact Phong: RMSE, and what was interpolated."""
    for kind in ("sphere", "torus"):
        for res in (12, 24, 48, 96):
            s = make_scene(mesh={"source": kind, "resolution": res}, render={"size": [size, size]})
            ph, hy = tb.draw(s), draw_hybrid(s)
            cov = ph.ids >= 0
            drawn = np.unique(ph.ids[cov])
            rmse, worst = levels(hy.picture.image, ph.image, cov)
            print(
                f"{kind:6s} res {res:3d}: {len(ph.triangles):5d} tris, drawn {drawn.size:5d}, "
                f"px/tri {cov.sum() / drawn.size:6.1f}, interpolated: "
                f"{hy.interpolated[drawn].mean():6.1%} of tris, "
                f"{hy.interpolated[ph.ids[cov]].mean():6.1%} of px; RMSE {rmse:.3f} max {worst:.0f}"
            )


def tightness() -> None:
    """Hybrid's bound over the departure measured on a barycentric grid, per lit triangle."""
    for res in (24, 48):
        s = make_scene(mesh={"source": "sphere", "resolution": res}, render={"size": [96, 96]})
        hy = draw_hybrid(s)
        lights = tb.lights_in_view(s.config.lights, *tb.look_at(s.config.camera))
        c = s.config
        ratios = []
        for k in np.unique(hy.picture.ids[hy.picture.ids >= 0]):
            b, t = hy.bounds[k], hy.picture.triangles[k]
            if b.reason != "bounded" or b.levels == 0.0:
                continue
            N = t.N if t.front else -t.N
            real = departure(t.P, N, lights, c.material, c.render.illumination, k=24)
            ratios.append(b.levels / max(real, 1e-12))
        q10, q50, q90 = np.percentile(ratios, [10, 50, 90])
        print(
            f"sphere {res}: {len(ratios)} bounded lit triangles; bound / measured: "
            f"median {q50:.2f}, 10% {q10:.2f}, 90% {q90:.1f}, min {min(ratios):.2f}"
        )


def fast_phong(size: int) -> None:
    """Fast Phong against exact screen-space Phong, by tessellation and exponent."""
    for ill in ("phong", "blinn-phong"):
        for kind in ("sphere", "torus"):
            for res in (12, 24, 48, 96):
                for n in (8, 32, 200):
                    s = make_scene(
                        mesh={"source": kind, "resolution": res},
                        render={"size": [size, size], "perspective_correct": False,
                                "illumination": ill},
                        material={"shininess": float(n)},
                    )  # fmt: skip
                    ph, fp = tb.draw(s), draw_fast_phong(s)
                    cov = ph.ids >= 0
                    rmse, worst = levels(fp.image, ph.image, cov)
                    px = cov.sum() / np.unique(ph.ids[cov]).size
                    print(
                        f"{ill:11s} {kind:6s} res {res:3d} n {n:3d}: px/tri {px:6.1f} "
                        f"RMSE {rmse:6.2f} max {worst:4.0f}",
                        flush=True,
                    )


def composite(width: int, height: int) -> None:
    """Hybrid's picture on the fast renderer, composed from its Gouraud and Phong shades.

    The vectorised bound picks, per clipped triangle, Gouraud's picture (the
    exact model at the corners, interpolated) or Phong's: the picture the
    fast hybrid will draw, without its speed. Times are one run each, on a
    shared machine: indicative only.
    """
    for kind in ("sphere", "torus"):
        for res in (4, 8, 16, 32, 64, 128, 316):
            s = make_scene(
                mesh={"source": kind, "resolution": res}, render={"size": [width, height]}
            )
            r = Renderer(s)
            gouraud = r.render("gouraud")
            t0 = time.perf_counter()
            phong = r.shade_as("phong").image
            ms_phong = (time.perf_counter() - t0) * 1e3
            ras = r.frame.raster
            t0 = time.perf_counter()
            bound, _ = frame_bounds(r.frame, s.config)
            ms_bound = (time.perf_counter() - t0) * 1e3
            interp = bound < THRESHOLD
            tri = ras.gbuffer.tri
            cov = tri >= 0
            use = np.zeros_like(cov)
            use[cov] = interp[tri[cov]]
            rmse, worst = levels(np.where(use[..., None], gouraud, phong), phong, cov)
            vis = ras.visible
            print(
                f"{kind:6s} res {res:3d}: {r.stats['triangles']:6d} tris, "
                f"px/tri {cov.sum() / max(vis.sum(), 1):7.1f}, interpolated "
                f"{interp[vis].mean():6.1%} of tris {use[cov].mean():6.1%} of px, "
                f"RMSE {rmse:.3f} max {worst:.0f}; bound {ms_bound:6.1f} ms (numpy), "
                f"Phong shade {ms_phong:6.1f} ms",
                flush=True,
            )


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "hybrid"
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 96
    if what == "hybrid":
        hybrid(size)
    elif what == "tightness":
        tightness()
    elif what == "composite":
        composite(size, int(sys.argv[3]) if len(sys.argv) > 3 else size)
    else:
        fast_phong(size)
