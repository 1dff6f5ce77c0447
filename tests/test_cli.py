"""The command line: headless export, and one clear line with exit status 2 for bad input."""

import os
import stat
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from viewer.__main__ import main


def test_screenshot_writes_a_png_of_the_requested_size(tmp_path):
    out = tmp_path / "shot.png"
    assert main(["--screenshot", str(out), "--size", "120x80", "--shading", "gouraud"]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (80, 120, 3)
    assert (img.sum(axis=2) > 0).sum() > 1000


def test_an_exported_png_is_an_ordinary_file_not_a_private_one(tmp_path):
    # the atomic write goes through mkstemp, which makes files 0600; a screenshot for slides
    # is read by others (a web folder, a shared drive): 0666 less the umask, as open() does
    out = tmp_path / "shot.png"
    old = os.umask(0o022)
    try:
        assert main(["--screenshot", str(out), "--size", "32x24"]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_issue_20s_models_from_the_command_line(tmp_path, model):
    """Every shading model is a --shading choice; hybrid and fast Phong draw near Phong."""
    shots = {}
    for m in (model, "phong"):
        out = tmp_path / f"{m}.png"
        assert main(["--screenshot", str(out), "--size", "96x72", "--shading", m]) == 0
        shots[m] = np.asarray(Image.open(out)).astype(int)
    d = np.abs(shots[model] - shots["phong"])
    assert (shots["phong"].sum(axis=2) > 0).sum() > 1000
    assert d.max() <= (1 if model == "hybrid" else 40) and d.mean() < 1.0


def test_a_mesh_file_is_framed_by_the_camera(tmp_path):
    from tests.conftest import write_obj

    # a small triangle far from the origin still fills the view
    mesh = write_obj(tmp_path / "tri.obj", [[100, 100, 100], [100.1, 100, 100], [100, 100.1, 100]],
                     [[0, 1, 2]])  # fmt: skip
    out = tmp_path / "m.png"
    assert main([str(mesh), "--screenshot", str(out), "--size", "64x64"]) == 0
    assert (np.asarray(Image.open(out)).sum(axis=2) > 0).sum() > 200


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["nothing_here.toml"], "not found"),
        (["nothing_here.ply"], "no such scene or mesh file"),
        (["--size", "0x10"], "render.size"),
        (["--size", "big"], "--size"),
        (["--shading", "toon"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, args, needle):
    out = tmp_path / "never.png"
    p = subprocess.run(
        [sys.executable, "-m", "viewer", *args, "--screenshot", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], p.stderr
    assert not out.exists()


def test_bad_scene_file_names_the_key(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text('[material]\nshininess = "shiny"\n')
    out = tmp_path / "x.png"
    assert main([str(scene), "--screenshot", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "material.shininess = 'shiny'" in err and "\n" not in err
    assert not out.exists()


def test_unwritable_export_path_leaves_nothing(tmp_path, capsys):
    out = tmp_path / "missing_folder" / "x.png"
    assert main(["--screenshot", str(out), "--size", "32x32"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.rglob("*.png"))


@pytest.mark.parametrize("panel", ["reference", "diff", "side-by-side"])
def test_every_panel_exports(tmp_path, panel):
    out = tmp_path / f"{panel}.png"
    assert main(["--screenshot", str(out), "--size", "80x60", "--panel", panel]) == 0
    img = np.asarray(Image.open(out))
    if panel == "reference":
        assert img.shape == (60, 80, 3) and (img.sum(axis=2) > 0).sum() > 300
    elif panel == "side-by-side":
        assert img.shape[0] == 60 and img.shape[1] > 160
    else:
        assert img.shape[1] == 80 and img.shape[0] > 60
