"""The benchmark runs end to end and writes its table, JSON and plot (no timing asserted)."""

import json

from viewer import bench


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
