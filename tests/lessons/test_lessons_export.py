"""``python -m viewer.lessons``: every preset to PNG, a gallery page, clean failures."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from viewer.assets import SCENES
from viewer.lessons import PANELS, first_sentence, main, merge_section

GAP = 4  # imageio.side_by_side's separator


def images_in(page: Path) -> list[Path]:
    return [page.parent / m for m in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text())]


def test_export_writes_the_panels_and_a_gallery(tmp_path, capsys):
    out = tmp_path / "slides"
    rc = main(["--out", str(out), "--pattern", "0[1-4]_*.toml", "--size", "96x72"])
    assert rc == 0
    names = [p.stem for p in sorted(SCENES.glob("0[1-4]_*.toml"))]
    for name in names:
        for panel in ("software", "reference", "side-by-side"):
            assert (out / f"{name}-{panel}.png").is_file()
    # the triptych only where the preset opens in it (01..03 do, 04 does not)
    assert [n for n in names if (out / f"{n}-triptych.png").exists()] == names[:3]
    assert np.asarray(Image.open(out / f"{names[0]}-software.png")).shape == (72, 96, 3)
    assert np.asarray(Image.open(out / f"{names[0]}-side-by-side.png")).shape == (
        72,
        2 * 96 + GAP,
        3,
    )
    triptych = np.asarray(Image.open(out / f"{names[0]}-triptych.png"))
    assert triptych.shape == (72, 3 * 96 + 2 * GAP, 3)

    page = out / "GALLERY.md"
    text = page.read_text()
    assert text.startswith("# Gallery\n\n## Lessons\n")
    assert len(re.findall(r"^### \d+\. ", text, flags=re.M)) == len(names)
    shown = images_in(page)
    assert [p.name for p in shown] == [
        f"{names[0]}-triptych.png",
        f"{names[1]}-triptych.png",
        f"{names[2]}-triptych.png",
        f"{names[3]}-side-by-side.png",
    ]
    assert all(p.is_file() for p in shown)
    # one sentence per preset: the first of its description
    from viewer import load_scene

    for name in names:
        sentence = first_sentence(load_scene(SCENES / f"{name}.toml").config.description)
        assert f"{sentence} (`{name}.toml`)" in text
    err = capsys.readouterr().err
    assert re.search(r"\[ 1/4\] 01_three_models: software, reference, side-by-side, triptych", err)
    assert "4 presets in" in err


def test_gallery_only_and_a_separate_page(tmp_path):
    out, docs = tmp_path / "shots", tmp_path / "docs"
    docs.mkdir()
    page = docs / "GALLERY.md"
    page.write_text(
        "# Gallery\n\n## Intro\n\nhello\n\n## Lessons\n\nold\n\n## Mach bands\n\nkeep\n"
    )
    argv = ["--out", str(out), "--gallery", str(page), "--pattern", "1[12]_*.toml"]
    assert main([*argv, "--size", "64x48", "--gallery-only"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "11_silhouette-side-by-side.png",
        "12_phong_vs_blinn-side-by-side.png",
    ]
    text = page.read_text()
    assert "## Intro\n\nhello\n" in text and text.rstrip().endswith("## Mach bands\n\nkeep")
    assert "old" not in text
    assert all(p.resolve().is_file() for p in images_in(page))
    assert "](../shots/11_silhouette-side-by-side.png)" in text


def test_every_preset_without_the_reference(tmp_path):
    out = tmp_path / "all"
    assert main(["--out", str(out), "--size", "48x36", "--no-reference"]) == 0
    presets = sorted(SCENES.glob("*.toml"))
    shown = images_in(out / "GALLERY.md")
    assert len(shown) == len(presets) and all(p.is_file() for p in shown)
    assert not list(out.glob("*-reference.png"))
    assert {p.name.rsplit("-", 1)[-1] for p in out.glob("*.png")} <= {
        f"{panel.split('-')[-1]}.png" for panel in PANELS
    }


def test_merge_section():
    section = "## Lessons\n\nnew\n"
    assert merge_section(None, section) == "# Gallery\n\n" + section
    assert (
        merge_section("# Doc\n\n## Other\n\nx\n", section) == "# Doc\n\n## Other\n\nx\n\n" + section
    )
    # a level-3 heading inside the section belongs to it; the next level-2 ends it
    old = "# Doc\n\n## Lessons\n\nold\n\n### 1. a\n\n## After\n\ny\n"
    assert merge_section(old, section) == "# Doc\n\n## Lessons\n\nnew\n\n## After\n\ny\n"


def test_first_sentence_is_plain_text():
    md = "A **bold** claim with `code` and a [link](http://x), about 4.5 units. Then more."
    assert first_sentence(md) == "A bold claim with code and a link, about 4.5 units."
    assert first_sentence("One sentence only") == "One sentence only"


def write_scenes(folder: Path, bad: str) -> Path:
    folder.mkdir()
    (folder / "01_good.toml").write_text('title = "fine"\n')
    (folder / "02_bad.toml").write_text(bad)
    return folder


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--scenes", "{tmp}/nowhere"], "no such folder"),
        (["--pattern", "nothing*.toml"], "no preset matches"),
        (["--size", "0x10"], "--size 0x10"),
        (["--size", "big"], "must look like 480x360"),
        (["--scenes", "{bad_toml}"], "02_bad.toml"),
        (["--scenes", "{bad_value}"], "camera.view_angle"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, message):
    bad_toml = write_scenes(tmp_path / "bad_toml", "[mesh\nsource = 1\n")
    bad_value = write_scenes(tmp_path / "bad_value", "[camera]\nview_angle = 200.0\n")
    argv = [a.format(tmp=tmp_path, bad_toml=bad_toml, bad_value=bad_value) for a in argv]
    out = tmp_path / "out"
    assert exit_code(["--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not out.exists()


def exit_code(argv) -> int:
    """main's status, whether returned or raised by argparse as SystemExit."""
    try:
        return main(argv)
    except SystemExit as e:
        return int(e.code)


def test_out_must_be_a_folder(tmp_path, capsys):
    target = tmp_path / "file.png"
    target.write_bytes(b"x")
    assert main(["--out", str(target), "--pattern", "01_*.toml"]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert target.read_bytes() == b"x"


def test_command_line_entry_point(tmp_path):
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "viewer.lessons",
            "--out",
            str(tmp_path / "o"),
            "--scenes",
            "/nonexistent",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "python -m viewer.lessons: error: --scenes '/nonexistent': no such folder"
    ]


def test_a_vtk_failure_is_one_line_and_status_1(tmp_path, capsys, monkeypatch):
    import viewer.reference

    def broken(scene, model=None):
        raise RuntimeError("no EGL\ncontext")

    monkeypatch.setattr(viewer.reference, "render_reference", broken)
    assert main(["--out", str(tmp_path / "o"), "--pattern", "01_*.toml", "--size", "32x24"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (
        "python -m viewer.lessons: error: 01_three_models.toml: the VTK reference failed "
        "(no EGL context); --no-reference skips it"
    )


@pytest.mark.parametrize("panel", ["side-by-side", "triptych"])
def test_the_lessons_pictures_are_the_clis(tmp_path, panel):
    """One composer: the lessons exporter writes what ``--screenshot --panel`` writes."""
    from viewer.__main__ import main as cli
    from viewer.lessons import load_presets, render_panels

    path = SCENES / "01_three_models.toml"  # a triptych lesson: it has both panels
    (preset,) = load_presets([path], (120, 90))
    ours = render_panels(preset)[panel]
    out = tmp_path / f"{panel}.png"
    argv = [str(path), "--screenshot", str(out), "--panel", panel, "--size", "120x90"]
    assert cli(argv) == 0
    np.testing.assert_array_equal(ours, np.asarray(Image.open(out)))


def test_the_kernels_are_prepared_before_the_first_preset(tmp_path, monkeypatch):
    """On a cold cache the exporter says so and compiles first, like python -m viewer:
    it renders every preset inside renderer_prepared, for all three models."""
    from contextlib import contextmanager

    import viewer.lessons
    import viewer.startup

    seen: list[str] = []

    @contextmanager
    def prepared(models, prog="python -m viewer"):
        seen.append(f"prepare {sorted(models)} for {prog}")
        yield
        seen.append("done")

    real = viewer.lessons.render_panels

    def render_panels(preset, **kwargs):
        seen.append(f"render {preset.name}")
        return real(preset, **kwargs)

    monkeypatch.setattr(viewer.startup, "renderer_prepared", prepared)
    monkeypatch.setattr(viewer.lessons, "render_panels", render_panels)
    assert main(["--out", str(tmp_path), "--pattern", "0[12]_*.toml", "--size", "48x36",
                 "--no-reference"]) == 0  # fmt: skip
    assert seen[0] == "prepare ['flat', 'gouraud', 'phong'] for python -m viewer.lessons"
    assert [s.split()[0] for s in seen[1:]] == ["render", "render", "done"]
