"""Bad input: every file of the corpus in tests/data, bad export paths, absurd sizes.

The command-line contract: exit status 2, exactly one line on stderr that
says what is wrong (no traceback, no VTK chatter), nothing on stdout, and
no file written, not even a partial or temporary one. The model's
contract: a bad mesh loaded into an existing Scene raises SceneError and
leaves the scene (and what it renders) exactly as it was.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import viewer.render.pipeline as pipeline
from viewer.__main__ import main
from viewer.render.pipeline import Renderer
from viewer.scene import Scene, SceneError, load_scene

DATA = Path(__file__).resolve().parents[1] / "data"
CORPUS = sorted(p.name for p in DATA.iterdir() if p.is_file() and p.name != "README.md")
SCENES = [name for name in CORPUS if name.endswith(".toml")]
MESHES = [name for name in CORPUS if not name.endswith(".toml")]
RUNNER = Path(__file__).with_name("_corpus_runner.py")
PREFIX = "python -m viewer: error: "

# a few corpus files also go through a real `python -m viewer` process each
REAL_PROCESS = [
    "truncated_binary.ply",  # VTK's reader would crash the process on it
    "truncated_binary.stl",
    "garbage.stl",
    "nan_coordinates.obj",
    "index_out_of_range.vtk",
    "scene_invalid_toml.toml",
    "scene_unknown_key.toml",
    "scene_no_lights.toml",
]


def _run_corpus(names: list[str], out_root: Path) -> dict[str, dict]:
    """All of ``names`` through the runner, in two processes side by side."""
    jobs = [[str(DATA / n), str(out_root / n / "OUT.png")] for n in names]
    for _, out in jobs:
        Path(out).parent.mkdir(parents=True)
    halves = [jobs[0::2], jobs[1::2]]

    def launch(k: int) -> list[dict]:
        spec = out_root / f"jobs{k}.json"
        spec.write_text(json.dumps(halves[k]))
        p = subprocess.run(
            [sys.executable, str(RUNNER), str(spec)],
            capture_output=True, text=True, timeout=300, cwd=out_root,
        )  # fmt: skip
        assert p.returncode == 0, p.stderr[-2000:]
        return json.loads(p.stdout)

    with ThreadPoolExecutor(2) as pool:
        results = [r for part in pool.map(launch, range(2)) for r in part]
    outs = {arg: out for arg, out in jobs}
    return {Path(r["arg"]).name: {**r, "out": outs[r["arg"]]} for r in results}


@pytest.fixture(scope="module")
def corpus_results(tmp_path_factory):
    return _run_corpus(CORPUS, tmp_path_factory.mktemp("corpus"))


def _assert_one_clear_line(status, stdout: str, stderr: str) -> str:
    assert status == 2, f"exit status {status}; stderr: {stderr!r}"
    lines = stderr.splitlines()
    assert len(lines) == 1, f"{len(lines)} stderr lines: {stderr!r}"
    line = lines[0]
    assert line.startswith(PREFIX) and len(line) > len(PREFIX) + 10, line
    assert "Traceback" not in line and "vtk" not in line[: len(PREFIX) + 3]
    assert stdout == "", f"stdout: {stdout!r}"
    return line


def test_the_corpus_has_every_kind_of_bad_input():
    kinds = [
        "empty", "garbage", "truncated", "index_out_of_range", "nan_coordinates",
        "inf_coordinates", "only_points", "only_lines", "no_faces", "scene_unknown_key",
        "scene_wrong_type", "scene_invalid_toml",
    ]  # fmt: skip
    for kind in kinds:
        assert any(name.startswith(kind) for name in CORPUS), kind
    assert len(CORPUS) >= 80


@pytest.mark.parametrize("name", CORPUS)
def test_every_corpus_file_exits_2_with_one_line_and_writes_nothing(name, corpus_results):
    r = corpus_results[name]
    _assert_one_clear_line(r["status"], r["stdout"], r["stderr"])
    folder = Path(r["out"]).parent
    assert list(folder.iterdir()) == [], "an output (or a temporary) file was left"


@pytest.mark.parametrize("name", REAL_PROCESS)
def test_a_real_process_per_file_behaves_the_same(name, tmp_path):
    out = tmp_path / "OUT.png"
    p = subprocess.run(
        [sys.executable, "-m", "viewer", str(DATA / name), "--screenshot", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    _assert_one_clear_line(p.returncode, p.stdout, p.stderr)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------ the model keeps its state
@pytest.fixture(scope="module")
def good_scene():
    scene = Scene({"mesh": {"source": "torus", "resolution": 12}, "render": {"size": [48, 36]}})
    image = Renderer(scene).render().copy()
    return scene, image


@pytest.mark.parametrize("name", MESHES)
def test_a_bad_mesh_leaves_the_scene_unchanged(name, good_scene):
    scene, image = good_scene
    before = scene.config
    heard = []
    scene.connect(heard.append)
    try:
        with pytest.raises(SceneError) as e:
            scene.update({"mesh": {"source": str(DATA / name)}})
    finally:
        scene.disconnect(heard.append)
    assert "\n" not in str(e.value) and str(e.value).startswith("mesh.source = ")
    assert scene.config is before and heard == []
    assert np.array_equal(Renderer(scene).render(), image)


@pytest.mark.parametrize("name", SCENES)
def test_a_bad_scene_file_raises_one_line(name):
    with pytest.raises(SceneError) as e:
        load_scene(DATA / name)
    assert "\n" not in str(e.value)


def test_opening_a_bad_scene_into_a_scene_keeps_the_old_one(good_scene):
    scene, image = good_scene
    before = scene.config
    for name in SCENES:
        try:
            other = load_scene(DATA / name)
        except SceneError:
            continue
        with pytest.raises(SceneError):  # a scene that parses but whose mesh is bad
            scene.set_config(other.config, base_dir=DATA)
    assert scene.config is before and np.array_equal(Renderer(scene).render(), image)


# ------------------------------------------------------------ export paths and sizes
def _cli(args: list[str], capfd) -> tuple[int, str, str]:
    try:
        status = main(args)
    except SystemExit as e:  # argparse refuses before main() runs
        status = e.code
    out, err = capfd.readouterr()
    return status, out, err


def _nothing_written(folder: Path, *names: str) -> None:
    leftovers = [p.name for p in folder.rglob("*") if p.is_file()]
    assert sorted(leftovers) == sorted(names), leftovers


def test_export_into_a_path_whose_folder_is_a_file(tmp_path, capfd):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file, not a folder\n")
    status, out, err = _cli(["--screenshot", str(blocker / "x.png"), "--size", "16x16"], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert "export path" in line
    _nothing_written(tmp_path, "notes.txt")


def test_export_onto_an_existing_folder(tmp_path, capfd):
    target = tmp_path / "shot.png"
    target.mkdir()
    status, out, err = _cli(["--screenshot", str(target), "--size", "16x16"], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert "export path" in line and str(target) in line
    assert target.is_dir() and list(target.iterdir()) == []
    _nothing_written(tmp_path)


def test_export_where_nothing_may_be_created(capfd):
    # /proc accepts no new files, even for root
    status, out, err = _cli(["--screenshot", "/proc/stress-test.png", "--size", "16x16"], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert "export path '/proc/stress-test.png'" in line
    assert not Path("/proc/stress-test.png").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_export_into_a_read_only_folder(tmp_path, capfd):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        status, out, err = _cli(["--screenshot", str(folder / "x.png"), "--size", "16x16"], capfd)
        _assert_one_clear_line(status, out, err)
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o700)


@pytest.mark.parametrize(
    ("size", "needle"),
    [
        ("100000x100000", "render.size = [100000, 100000]"),
        ("16384x16385", "render.size = [16384, 16385]"),
        ("0x0", "render.size = [0, 0]"),
        ("-640x480", "render.size = [-640, 480]"),
        ("1e3x600", "--size '1e3x600'"),
        ("640x", "--size '640x'"),
        ("640x480x3", "--size '640x480x3'"),
    ],
)
def test_an_absurd_size_is_refused_before_anything_is_drawn(size, needle, tmp_path, capfd):
    out_png = tmp_path / "x.png"
    status, out, err = _cli(["--screenshot", str(out_png), f"--size={size}"], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert needle in line, line
    _nothing_written(tmp_path)


def test_a_frame_larger_than_free_memory_names_render_size(tmp_path, capfd, monkeypatch):
    """16384 x 16384 needs about 6 GB: with 4 GB free it is refused, cleanly."""
    monkeypatch.setattr(pipeline, "available_memory", lambda: 4 * 2**30)
    out_png = tmp_path / "x.png"
    status, out, err = _cli(["--screenshot", str(out_png), "--size", "16384x16384"], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert "render.size = [16384, 16384]" in line and "GB" in line and "available" in line
    _nothing_written(tmp_path)


def test_the_memory_guard_lets_ordinary_frames_through(monkeypatch):
    monkeypatch.setattr(pipeline, "available_memory", lambda: 64 * 2**20)  # 64 MB
    r = Renderer(Scene({"render": {"size": [640, 480]}}))  # ~7 MB
    assert r.render().shape == (480, 640, 3)
    r.scene.update({"render": {"size": [4096, 4096]}})  # ~400 MB
    with pytest.raises(SceneError, match=r"render\.size = \[4096, 4096\]"):
        r.render()
    monkeypatch.setattr(pipeline, "available_memory", lambda: None)  # unknown: no check
    assert pipeline.check_frame_memory(16384, 16384) is None


def test_a_folder_named_like_a_mesh(tmp_path, capfd):
    folder = tmp_path / "model.obj"
    folder.mkdir()
    status, out, err = _cli([str(folder), "--screenshot", str(tmp_path / "x.png")], capfd)
    line = _assert_one_clear_line(status, out, err)
    assert "is a directory" in line
    _nothing_written(tmp_path)
