"""Bad input in the app: every file of tests/data, through every way a file gets opened.

File > Open, File > Open mesh, a drop on the window and the command line
each open every file of the corpus over a good scene. Each must show one
dialog whose text is one line and names the file, and leave the scene,
its file path and the image on screen exactly as they were. Exports to
places that cannot be written, a disk that fills up halfway, sizes above
the schema's limit and frames the memory guard refuses show a dialog and
leave no file, not even a temporary one.
"""

from __future__ import annotations

import errno
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtWidgets import QApplication, QFileDialog

import viewer.render.pipeline as pipeline
from tests.qt.helpers import drop_file, settle, software
from viewer.qt.app import open_argument

DATA = Path(__file__).resolve().parents[1] / "data"
CORPUS = sorted(p for p in DATA.iterdir() if p.is_file() and p.name != "README.md")
GOOD = {"mesh": {"source": "torus", "resolution": 12}, "render": {"shading": "gouraud"}}


def _file_dialog(monkeypatch, path: Path) -> None:
    monkeypatch.setattr(
        QFileDialog, "getOpenFileName", staticmethod(lambda *a, **k: (str(path), ""))
    )


def _open_by(how: str, window, path: Path, monkeypatch) -> str | None:
    """Open ``path`` the way ``how`` says; the command line's message, if any."""
    if how == "file-open":
        _file_dialog(monkeypatch, path)
        window.open_dialog()
    elif how == "open-mesh":
        _file_dialog(monkeypatch, path)
        window.open_mesh_dialog()
    elif how == "drop":
        drop_file(window, path)
    else:
        return open_argument(window, str(path))
    return None


@pytest.mark.parametrize("how", ["file-open", "open-mesh", "drop", "command-line"])
def test_every_bad_file_shows_one_line_and_keeps_the_scene(make_window, errors, monkeypatch, how):
    w = make_window(GOOD)
    w.controller.set_display(wireframe=True)
    settle(w)
    cfg, image, path = w.controller.scene.config, software(w), w.controller.path
    recent = w.settings.recent_files()
    problems = []
    for f in CORPUS:
        errors.clear()
        message = _open_by(how, w, f, monkeypatch)
        settle(w)
        if len(errors) != 1:
            problems.append(f"{f.name}: {len(errors)} dialogs {errors}")
            continue
        title, text = errors[0]
        if f.name not in title or "\n" in text.strip() or len(text.strip()) < 10:
            problems.append(f"{f.name}: dialog {title!r} / {text!r}")
        if how == "command-line" and message != text:
            problems.append(f"{f.name}: the command line says {message!r}, the dialog {text!r}")
        if w.controller.scene.config != cfg or w.controller.path != path:
            problems.append(f"{f.name}: the scene changed")
        if not np.array_equal(software(w), image):
            problems.append(f"{f.name}: the image changed")
    assert not problems, "\n".join(problems)
    assert w.settings.recent_files() == recent  # a file that failed is not "recent"
    assert len(CORPUS) >= 80


@pytest.fixture
def run_main(monkeypatch, settings_path, errors):
    """run_main(argv) -> (status, window): ``python -m viewer ARGS`` without the event loop."""
    import viewer.qt.app as app_module
    import viewer.qt.main_window as mw
    from viewer.__main__ import main
    from viewer.qt.settings import Settings

    made = []
    real = app_module.make_window

    def make_window(*args, **kwargs):
        w = real(*args, **kwargs)
        made.append(w)
        return w

    monkeypatch.setattr(app_module, "make_window", make_window)
    monkeypatch.setattr(mw, "Settings", lambda: Settings(settings_path))  # not the user's
    monkeypatch.setattr(app_module, "leave_a_core_for_the_display", lambda: 1)
    monkeypatch.setattr(QApplication, "exec", lambda self: 0)

    def run(argv):
        status = main(argv)
        return status, made[-1]

    yield run
    for w in made:
        w.scheduler.stop()
        w.close()
        w.deleteLater()


def test_python_m_viewer_with_a_bad_file_opens_the_last_scene_and_says_why(
    run_main, errors, capsys, settings_path
):
    from viewer.qt.settings import Settings

    last = Settings(settings_path)
    last.save_last_scene('[mesh]\nsource = "cone"\n', ".", "")
    last.sync()
    status, w = run_main([str(DATA / "nan_coordinates.obj")])
    assert status == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("python -m viewer: error: ")
    assert "nan_coordinates.obj" in err[0]
    assert len(errors) == 1 and errors[0][1] in err[0]  # the same line, in a dialog
    assert w.controller.scene.config.mesh.source == "cone"  # the last session's scene


def test_python_m_viewer_with_a_good_file_opens_it(run_main, errors, tmp_path, capsys):
    from tests.conftest import write_obj

    mesh = write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    status, w = run_main([str(mesh), "--shading", "flat"])
    assert status == 0 and not errors and capsys.readouterr().err == ""
    cfg = w.controller.scene.config
    assert cfg.mesh.source == str(mesh.resolve()) and cfg.render.shading.value == "flat"


# ------------------------------------------------------------------ exports
def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


@pytest.mark.parametrize(
    "where",
    ["missing-folder", "under-a-file", "a-directory", "sys"],
)
def test_an_export_that_cannot_be_written_says_so(make_window, errors, tmp_path, where):
    w = make_window(GOOD)
    (tmp_path / "a-file").write_text("x")
    (tmp_path / "a-dir.png").mkdir()
    target = {
        "missing-folder": tmp_path / "nope" / "x.png",
        "under-a-file": tmp_path / "a-file" / "x.png",
        "a-directory": tmp_path / "a-dir.png",
        "sys": Path("/sys/shading-viewer-test.png"),  # refused even to root
    }[where]
    before = _leftovers(tmp_path)
    assert w.export(target, 1, "software") is None
    assert len(errors) == 1 and errors[0][0] == "Export failed"
    assert "\n" not in errors[0][1] and str(target) in errors[0][1]
    assert _leftovers(tmp_path) == before
    assert _leftovers(tmp_path / "a-dir.png") == []


def test_a_disk_that_fills_up_mid_export_leaves_nothing(make_window, errors, tmp_path, monkeypatch):
    from PIL import Image

    def full(self, fp, *args, **kwargs):
        if isinstance(fp, str | Path):
            Path(fp).write_bytes(b"\x89PNG half a file")
        else:
            fp.write(b"\x89PNG half a file")
        raise OSError(errno.ENOSPC, "No space left on device")

    w = make_window(GOOD)
    monkeypatch.setattr(Image.Image, "save", full)
    assert w.export(tmp_path / "shot.png", 1, "software") is None
    assert len(errors) == 1 and "No space left" in errors[0][1]
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("panel", ["software", "reference", "side-by-side", "diff"])
def test_an_export_scale_past_the_size_limit_is_refused(make_window, errors, tmp_path, panel):
    w = make_window(GOOD)
    image = software(w)
    assert w.export(tmp_path / "huge.png", 200, panel) is None
    assert len(errors) == 1 and "render.size" in errors[0][1]
    assert _leftovers(tmp_path) == []
    settle(w)
    assert np.array_equal(software(w), image)  # the window's own frame is untouched


def test_the_memory_guard_refuses_an_export_with_a_dialog(
    make_window, errors, tmp_path, monkeypatch
):
    w = make_window(GOOD)
    settle(w)
    image = software(w)
    width, height = w.controller.scene.config.render.size
    # room for the window's own frames, not for one four times as wide and high
    room = 4 * width * height * pipeline.FRAME_BYTES_PER_PIXEL
    monkeypatch.setattr(pipeline, "available_memory", lambda: room)
    for panel in ("software", "side-by-side", "diff"):
        errors.clear()
        assert w.export(tmp_path / f"{panel}.png", 4, panel) is None
        assert len(errors) == 1, panel
        assert "render.size" in errors[0][1] and "memory" in errors[0][1]
    assert _leftovers(tmp_path) == []
    settle(w)
    assert np.array_equal(software(w), image)
    assert w.export(tmp_path / "ok.png", 1, "software") is not None  # 1x still fits


def test_the_memory_guard_on_screen_says_so_and_recovers(make_window, errors, monkeypatch):
    w = make_window(GOOD)
    settle(w)
    image = software(w)
    monkeypatch.setattr(pipeline, "available_memory", lambda: 1000)  # not even a thumbnail
    w.resize(w.width() - 40, w.height() - 30)  # a new render size: the guard checks it
    settle(w)
    assert errors and all("render.size" in text for _title, text in errors)
    assert np.array_equal(software(w), image)  # the last good frame stays up
    monkeypatch.setattr(pipeline, "available_memory", lambda: None)  # memory is back
    errors.clear()
    w.resize(w.width() + 20, w.height() + 10)
    settle(w)
    assert not errors and software(w).shape[:2][::-1] == w.page.primary().render_size()


def test_bad_input_never_reaches_stderr_as_a_traceback(make_window, errors, capfd):
    w = make_window(GOOD)
    for name in ("truncated_binary.ply", "garbage.vtk", "scene_invalid_toml.toml"):
        w.open_path(DATA / name)
    settle(w)
    err = capfd.readouterr().err
    assert "Traceback" not in err, err
    assert len(errors) == 3
