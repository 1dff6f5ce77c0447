"""The benchmark runs end to end and writes its table, JSON and plot (no timing asserted)."""

import json
import subprocess
from pathlib import Path

import pytest

from viewer import bench, benchmodels


def test_quick_benchmark_writes_json_plot_and_table(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(bench, "QUICK_RESOLUTIONS", (10, 24))
    monkeypatch.setattr(bench, "QUICK_VIEWPORTS", ((96, 96),))
    plot = tmp_path / "plot.png"
    args = ["--quick", "--no-extras", "--repeats", "2", "--out", str(tmp_path), "--plot", str(plot)]
    assert bench.main(args) == 0
    report = json.loads((tmp_path / "bench.json").read_text())
    assert {"cpu", "cores", "numba", "vtk"} <= set(report["machine"])
    points = report["points"]
    # 2 resolutions x (4 software models + VTK)
    assert len(points) == 10
    assert {p["renderer"] for p in points} == {"software", "vtk"}
    for p in points:
        assert p["full_ms_min"] <= p["full_ms"] <= p["full_ms_max"]
        assert p["rmse"] >= 0 and 0 <= p["coverage_error"] <= 1
    # the finer mesh is closer to the ideal sphere for every model
    by = {(p["model"], p["renderer"], p["resolution"]): p["rmse"] for p in points}
    for model in ("flat", "gouraud", "phong"):
        assert by[(model, "software", 24)] < by[(model, "software", 10)]
    # VTK's Phong error equals ours within a fraction of a level: same triangles, same rule
    assert abs(by[("phong", "vtk", 24)] - by[("phong", "software", 24)]) < 0.1
    # the headline ratio, software and VTK frame for frame on one scene
    (case,) = report["paired_phong_20k"].values()
    assert case["triangles"] == 19880 and case["pairs"] == 41
    for kind in ("full", "relight"):
        r = case[kind]
        assert r["software_ms"] > 0 and r["vtk_ms"] > 0
        assert 0 < r["ratio_q1"] <= r["ratio"] <= r["ratio_q3"]
    assert plot.stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "renderer" in out and "machine:" in out and "paired, phong sphere 96x96" in out
    # a 96x96 run without extras measures none of the targets, and says so
    assert [t["met"] for t in report["targets"]] == [None] * len(bench.TARGETS)
    assert "targets" in out and "not measured in this run" in out
    # the figures after the table are summary.txt, word for word (PERFORMANCE.md quotes it)
    text = (tmp_path / "summary.txt").read_text()
    assert text.startswith("machine:") and text.strip() in out


def _report(full_512=(0.19, 0.18), relight=(0.07, 0.06), full_1280=(0.20, 0.17), big=32.0):
    """A bench.json-shaped report: paired ratios for sphere and torus, sweep ratios, extras."""
    paired, sweep = {}, {}
    for size, full, rel in (("512x512", full_512, relight), ("1280x720", full_1280, relight)):
        for src, f, r in zip(("sphere", "torus"), full, rel, strict=True):
            paired[f"{src} {size}"] = {"full": {"ratio": f}, "relight": {"ratio": r}}
            sweep[f"{src} 20000 tris {size}"] = {"full_ratio": f - 0.02, "relight_ratio": r - 0.01}
    return {
        "paired_phong_20k": paired,
        "ratios_phong_20k": sweep,
        "big_mesh": {"full_ms": big},
        "second_launch": {"warm_wall_s": 0.8, "app_first_frame_s": [1.2, 1.1]},
    }


def test_targets_judge_the_worse_source_by_the_paired_ratio():
    rows = {t["target"]: t for t in bench.targets(_report(full_512=(0.21, 0.18)))}
    assert len(rows) == len(bench.TARGETS)
    full = rows["full frame, Phong ~20k triangles, 512x512"]
    # the sphere's 0.21 decides, not the torus's 0.18, and the sweep's 0.19 is only shown
    assert full["measured"] == 0.21 and full["sweep"] == 0.19 and full["met"] is False
    assert rows["relight, Phong ~20k triangles, 512x512"]["met"] is True
    assert rows["full frame, Phong ~20k triangles, 1280x720"]["measured"] == 0.20
    assert rows["full frame, 1M triangles, 1280x720"]["met"] is True
    # the slower of headless (0.8 s) and the app's best run (1.1 s)
    launch = rows["second launch to first frame"]
    assert launch["measured"] == 1.1 and launch["met"] is True
    table = bench.targets_table(bench.targets(_report(full_512=(0.21, 0.18))))
    assert "0.210 (sweep 0.190)" in table and "MISSED" in table


def test_a_value_at_its_limit_meets_it_and_one_past_it_does_not():
    at = {t["target"]: t["met"] for t in bench.targets(_report(full_512=(0.2, 0.2), big=150.0))}
    assert at["full frame, Phong ~20k triangles, 512x512"] is True
    assert at["full frame, 1M triangles, 1280x720"] is True
    past = bench.targets(_report(full_512=(0.2004, 0.1), big=150.5))
    assert [t["met"] for t in past][:4] == [False, True, True, False]
    # a missed 0.2004 is not printed as 0.200
    assert "0.2004 (sweep 0.1804)" in bench.targets_table(past)


def test_targets_a_run_did_not_measure_are_not_judged():
    rows = bench.targets({"ratios_phong_20k": {}})
    assert all(t["measured"] is None and t["met"] is None for t in rows)
    table = bench.targets_table(rows)
    assert table.count("not measured in this run") == len(bench.TARGETS)
    assert "met" not in table.replace("measured", "")


def _git_status(root) -> str | None:
    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=all"],
            cwd=root, capture_output=True, text=True, check=True,
        )  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout


def test_everything_the_benchmark_writes_goes_into_its_out_folder(tmp_path, monkeypatch):
    root = Path(bench.__file__).resolve().parent.parent
    before = _git_status(root)
    if before is None:
        pytest.skip("not a git checkout")
    monkeypatch.chdir(root)  # where a user runs it from
    monkeypatch.setattr(bench, "QUICK_RESOLUTIONS", (10,))
    monkeypatch.setattr(bench, "QUICK_VIEWPORTS", ((64, 64),))
    out = tmp_path / "out"
    assert (
        bench.main(["--quick", "--no-extras", "--no-vtk", "--repeats", "1", "--out", str(out)]) == 0
    )
    assert sorted(p.name for p in out.iterdir()) == [
        "bench.json",
        "cost_of_appearance.png",
        "summary.txt",
    ]
    assert _git_status(root) == before  # nothing tracked changed, nothing new appeared


def test_the_first_start_is_reported_and_judged():
    report = {
        "first_start": {
            "runs": 3, "headless_cold_first_line_s": 0.7, "headless_cold_image_s": 12.0,
            "headless_warm_image_s": 1.1, "app_cold_indicator_s": 0.9,
            "app_cold_first_frame_s": 16.0, "app_warm_first_frame_s": 1.6,
            "steps": {"the rasterizer": 7.5, "the vertex stage": 4.2},
        }
    }  # fmt: skip
    rows = {t["target"]: t for t in bench.targets(report)}
    first_output = rows["first start: first output (empty cache)"]
    assert first_output["measured"] == 0.9 and first_output["met"] is True  # the app's
    first_image = rows["first start: first image (empty cache)"]
    assert first_image["measured"] == 16.0 and first_image["met"] is False  # the app's again
    table = bench.first_start_table(report["first_start"])
    assert "median of 3" in table and "image written 12.00 s" in table
    assert "first frame painted 16.00 s" in table and "second start 1.60 s" in table
    assert "the rasterizer 7.5, the vertex stage 4.2" in table
    lines = ["python -m viewer: first start", "python -m viewer:   [2/5] the vertex stage (4.1 s)"]
    assert bench._step_seconds(lines) == {"the vertex stage": 4.1}


def test_the_sweep_reports_hybrid_and_fast_phong_beside_phong(tmp_path, monkeypatch, capsys):
    """Issue 20's models: timed in the sweep, each row beside Phong and VTK, both errors."""
    monkeypatch.setattr(bench, "QUICK_RESOLUTIONS", (10, 40))
    monkeypatch.setattr(bench, "QUICK_VIEWPORTS", ((96, 96),))
    args = ["--quick", "--no-extras", "--repeats", "1", "--out", str(tmp_path)]
    assert bench.main(args) == 0
    section = json.loads((tmp_path / "bench.json").read_text())["fast_models"]
    rows = section["rows"]
    assert sorted((r["model"], r["resolution"]) for r in rows) == [
        ("fast-phong", 10), ("fast-phong", 40), ("hybrid", 10), ("hybrid", 40)
    ]  # fmt: skip
    for r in rows:
        assert r["full_vs_phong"] > 0 and r["relight_vs_phong"] > 0 and r["full_vs_vtk"] > 0
        assert r["px_per_triangle"] > 1 and r["rmse"] > 0  # against the ideal surface too
        if r["model"] == "hybrid":
            assert r["phong_rmse"] <= 0.5 and r["phong_max"] <= 1
            assert 0.0 <= r["interpolated"] <= 1.0
        else:
            assert r["phong_rmse"] > 0 and r["interpolated"] is None
    f = section["findings"]
    assert f["hybrid_worst_rmse_vs_phong"] <= 0.5
    # the coarse fast Phong is further from Phong than the fine one: its expansion at work
    fp = {r["resolution"]: r["phong_rmse"] for r in rows if r["model"] == "fast-phong"}
    assert fp[10] > fp[40]
    # paired with Phong frame for frame (a quick run: one tessellation)
    paired = section["paired"]
    assert set(paired) == {"hybrid sphere res 10 512x512", "fast-phong sphere res 10 512x512"}
    for p in paired.values():
        for kind in ("full", "relight"):
            assert 0 < p[kind]["ratio_q1"] <= p[kind]["ratio"] <= p[kind]["ratio_q3"]
    out = capsys.readouterr().out
    assert "issue 20: hybrid and fast Phong beside Phong" in out
    assert "paired with Phong, hybrid sphere res 10 512x512" in out
    assert "hybrid against exact Phong: RMSE at most" in out and "fast Phong against" in out


def test_the_findings_count_where_hybrid_beats_phong_and_fast_phong_breaks():
    def row(model, px, full, relight, err, res):
        return {"model": model, "px_per_triangle": px, "full_vs_phong": full,
                "relight_vs_phong": relight, "phong_rmse": err, "phong_max": 1.0,
                "source": "sphere", "resolution": res, "width": 512, "height": 512}  # fmt: skip

    rows = [
        row("hybrid", 300.0, 1.2, 1.5, 0.1, 24),
        row("hybrid", 40.0, 0.8, 1.1, 0.2, 64),
        row("hybrid", 5.0, 0.7, 0.9, 0.05, 200),
        row("fast-phong", 300.0, 0.5, 0.5, 3.0, 24),
        row("fast-phong", 5.0, 0.5, 0.5, 0.3, 200),
    ]
    f = benchmodels.findings(rows)
    assert f["hybrid_configurations_over_20_px"] == 2
    assert f["hybrid_full_faster_over_20_px"] == 1 and f["hybrid_relight_faster_over_20_px"] == 0
    assert f["hybrid_worst_rmse_vs_phong"] == 0.2
    assert f["fast_phong_broken"] == [("sphere", 24, "512x512", 300)]
    assert f["fast_phong_rmse_vs_phong"] == [0.3, 3.0]


def test_the_textured_scenes_are_paired_with_vtks_textured_frame():
    from viewer import benchtex

    report = benchtex.textured(repeats=3, size=(64, 64))
    assert set(report) == {"sphere", "floor", "sphere bump-mapped"}
    assert report["sphere"]["triangles"] == 19880
    for name, r in report.items():
        kinds = ("relight",) if name.endswith("bump-mapped") else ("full", "relight")
        for kind in kinds:
            k = r[kind]
            assert k["software_ms"] > 0 and k["vtk_ms"] > 0 and k["reference_two_pass_ms"] > 0
            assert 0 < k["ratio_q1"] <= k["ratio"] <= k["ratio_q3"]
    lines = benchtex.lines(report)
    assert len(lines) == 5 and all("x (" in line for line in lines)
    judged = {t["target"]: t for t in bench.targets({"textured": report})}
    bumped = judged["bump-mapped relight, Phong, 512x512"]
    assert bumped["measured"] == report["sphere bump-mapped"]["relight"]["ratio"]
    full = judged["textured full frame, Phong, 512x512"]["measured"]
    assert full == max(report["sphere"]["full"]["ratio"], report["floor"]["full"]["ratio"])


def test_pair_ratios_are_the_median_of_the_per_pair_ratios():
    from viewer.benchtex import pair_ratios

    # pair 3 is slow on both sides (the machine stalled): the per-pair ratio stays 2
    ours, theirs = [2.0, 4.0, 60.0, 8.0], [1.0, 2.0, 30.0, 2.0]
    r = pair_ratios(ours, theirs, "a_ms", "b_ms")
    assert r["a_ms"] == 6.0 and r["b_ms"] == 2.0
    assert r["ratio"] == 2.0 and r["ratio_q1"] == 2.0 and r["ratio_q3"] == 2.5
