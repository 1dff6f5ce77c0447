"""Opening a file: large meshes are warned about and offered decimation, with progress.

Every open (File > Open, Open mesh, a recent file, a preset, a dropped file,
the command line) goes through :meth:`MeshOpener.open`, which, before the
controller touches the scene:

1. finds the mesh files the path names (the path itself, or a scene's
   ``mesh.source`` and every ``[[objects]]`` table's; a built-in source is
   never large), and for each of them:
2. loads it into the mesh cache of :mod:`viewer.scene.sources`, on a worker
   thread behind a busy dialog when the file is big (the controller's own
   load is then a cache hit);
3. above the threshold (:data:`THRESHOLD_KEY` in the settings, by default
   :data:`viewer.decimate.LARGE_MESH_TRIANGLES`) asks, in a
   :class:`LargeMeshDialog`, whether to decimate a copy (to a target the
   user picks) or open it as it is;
4. decimates the mesh it loaded (:func:`viewer.decimate.decimate`, then
   :func:`~viewer.decimate.save_mesh`: what ``decimate_file`` does, without
   reading the file a second time) on a worker thread, a
   :class:`QProgressDialog` showing how far it got; Cancel stops VTK and
   leaves the scene as it was;
5. opens the decimated binary PLY (written to :func:`cache_folder`, and
   reused while the source file is unchanged) as ``mesh.source``: of the
   scene, or of the object that named the file (the other objects, and the
   rest of that object, as the scene says).

A file that fails to load is handed to the controller anyway, which
reports it the usual way (one dialog, one line) and keeps the scene.

Why a thread: a PLY of a few million triangles takes seconds to read and
far longer to decimate, and VTK releases the GIL in both, so the GUI keeps
painting the dialog and hears Cancel. (An OBJ is read by
:mod:`viewer.scene.objfile` in a few numpy and regular-expression passes
over the whole file, each holding the GIL briefly: the dialog repaints
between them.) Only the
reading and the decimation run there; the scene, the renderers and every
widget are touched on the GUI thread alone. Whatever path opens a mesh
file, the controller frames it (:func:`viewer.scene.camera.frame_camera`),
the decimated copy too.
"""

from __future__ import annotations

import enum
import hashlib
import os
import tempfile
import threading
import time
import tomllib
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from PySide6.QtCore import QEventLoop, QStandardPaths, Qt, QTimer
from PySide6.QtWidgets import (
    QApplication,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QLabel,
    QProgressDialog,
    QSpinBox,
    QVBoxLayout,
)

from .. import decimate as dec
from ..scene.schema import NormalsMode, SceneError

THRESHOLD_KEY = "mesh/large_triangles"
TARGET_KEY = "mesh/decimate_target"
#: Mesh files larger than this load on a worker thread behind a busy dialog
#: (a 4 MB binary PLY is about 150k triangles, read too quickly to need one).
BACKGROUND_BYTES = 4_000_000
#: Decimated files kept in the cache folder (the oldest beyond it are removed).
MAX_CACHED = 8
SPIN_MAX = 2_000_000_000  # QSpinBox holds an int32


class Choice(enum.Enum):
    DECIMATE = "decimate"
    AS_IS = "as-is"
    CANCEL = "cancel"


def cache_folder() -> Path:
    """Where decimated meshes go: the user's cache folder, or the temporary folder."""
    base = QStandardPaths.writableLocation(QStandardPaths.CacheLocation)
    return Path(base or tempfile.gettempdir()) / "decimated"


def decimated_name(source: Path, target: int) -> str:
    """The cache file name of ``source`` decimated to ``target``: changes when the file does."""
    st = source.stat()
    key = hashlib.sha1(f"{source.resolve()}|{st.st_mtime_ns}|{st.st_size}".encode()).hexdigest()
    return f"{source.stem}-decimated-{target}-{key[:10]}.ply"


def run_with_progress(
    parent,
    label: str,
    work: Callable[[Callable[[float], bool]], object],
    cancellable: bool = False,
):
    """``work(progress)`` on a worker thread, a modal progress dialog on top; its result.

    ``progress(fraction)`` (fraction in [0, 1]) moves the bar and returns
    False once the user pressed Cancel; without ``cancellable`` the dialog
    is a busy indicator with no Cancel button. An exception raised by
    ``work`` is raised here, on the GUI thread.
    """
    state = {"fraction": None, "cancelled": False}
    out: dict = {}

    def progress(fraction: float) -> bool:
        state["fraction"] = fraction
        return not state["cancelled"]

    def run() -> None:
        try:
            out["value"] = work(progress)
        except BaseException as e:  # handed to the GUI thread
            out["error"] = e

    dlg = QProgressDialog(label, "Cancel" if cancellable else "", 0, 1000 if cancellable else 0,
                          parent)  # fmt: skip
    dlg.setWindowTitle("Shading Viewer")
    dlg.setWindowModality(Qt.WindowModal)
    dlg.setMinimumDuration(0)
    dlg.setAutoClose(False)
    dlg.setAutoReset(False)
    if not cancellable:
        dlg.setCancelButton(None)

    def on_cancel() -> None:
        if cancellable and not state["cancelled"]:
            state["cancelled"] = True
            # VTK stops at its next progress event: say so until the worker returns
            dlg.setLabelText("Cancelling...")
            dlg.show()

    dlg.canceled.connect(on_cancel)
    dlg.setValue(0)
    dlg.show()
    worker = threading.Thread(target=run, name="shading-viewer-load", daemon=True)
    loop = QEventLoop()
    timer = QTimer(interval=30)

    def tick() -> None:
        if cancellable and state["fraction"] is not None and not state["cancelled"]:
            dlg.setValue(round(1000 * state["fraction"]))
        if not worker.is_alive():
            loop.quit()

    timer.timeout.connect(tick)
    QApplication.setOverrideCursor(Qt.BusyCursor)
    try:
        worker.start()
        timer.start()
        if worker.is_alive():
            loop.exec()
        worker.join()
    finally:
        timer.stop()
        QApplication.restoreOverrideCursor()
        dlg.canceled.disconnect(on_cancel)
        dlg.close()
        dlg.deleteLater()
    if "error" in out:
        raise out["error"]
    return out["value"]


class LargeMeshDialog(QDialog):
    """The "this mesh is large" question: decimate a copy, open it as it is, or cancel."""

    def __init__(self, parent, name: str, n_triangles: int, threshold: int, target: int):
        super().__init__(parent)
        self.setWindowTitle("Large mesh")
        self.setMinimumWidth(480)  # the explanation in a few lines, not a column
        self.choice = Choice.CANCEL
        lay = QVBoxLayout(self)
        text = QLabel(
            f"<p><b>{name}</b> has {n_triangles:,} triangles, more than {threshold:,}.</p>"
            "<p>It renders, but every camera move rasterizes all of them again, so "
            "orbits and light drags will stutter. A decimated copy (VTK's quadric "
            "decimation; the file itself is not changed) stays interactive.</p>"
        )
        text.setWordWrap(True)
        lay.addWidget(text)
        form = QFormLayout()
        self.target = QSpinBox()
        self.target.setRange(1, max(1, min(n_triangles - 1, SPIN_MAX)))
        self.target.setSingleStep(10_000)
        self.target.setGroupSeparatorShown(True)
        self.target.setSuffix(" triangles")
        self.target.setValue(max(1, min(target, n_triangles - 1)))
        form.addRow("Decimate to", self.target)
        self.threshold = QSpinBox()
        self.threshold.setRange(1, SPIN_MAX)
        self.threshold.setSingleStep(100_000)
        self.threshold.setGroupSeparatorShown(True)
        self.threshold.setSuffix(" triangles")
        self.threshold.setValue(min(threshold, SPIN_MAX))
        self.threshold.setToolTip("Meshes above this size are announced with this dialog")
        form.addRow("Warn above", self.threshold)
        lay.addLayout(form)
        buttons = QDialogButtonBox()
        self.decimate_button = buttons.addButton("Decimate", QDialogButtonBox.AcceptRole)
        self.as_is_button = buttons.addButton("Open as it is", QDialogButtonBox.AcceptRole)
        buttons.addButton(QDialogButtonBox.Cancel)
        self.decimate_button.setDefault(True)
        self.decimate_button.clicked.connect(lambda: self._done(Choice.DECIMATE))
        self.as_is_button.clicked.connect(lambda: self._done(Choice.AS_IS))
        buttons.rejected.connect(self.reject)
        lay.addWidget(buttons)

    def _done(self, choice: Choice) -> None:
        self.choice = choice
        self.accept()

    @classmethod
    def ask(
        cls, parent, name: str, n_triangles: int, threshold: int, target: int
    ) -> tuple[Choice, int, int]:
        """(choice, target, threshold) as the user left them (tests replace this)."""
        dlg = cls(parent, name, n_triangles, threshold, target)
        try:
            dlg.exec()
            return dlg.choice, dlg.target.value(), dlg.threshold.value()
        finally:
            dlg.deleteLater()


def _pointing_at(decimated: dict) -> dict:
    """The scene edit that points each decimated mesh's object at its copy (computed
    normals: the file's belong to vertices decimation removed)."""

    def table(small: Path) -> dict:
        return {"mesh": {"source": str(small), "normals": NormalsMode.COMPUTED.value}}

    out: dict = {}
    if None in decimated:
        out.update(table(decimated[None]))
    indices = [i for i in decimated if i is not None]
    if indices:
        objects: list[dict] = [{} for _ in range(max(indices) + 1)]
        for i in indices:
            objects[i] = table(decimated[i])
        out["objects"] = objects
    return out


class MeshOpener:
    """Opens files for a MainWindow, announcing large meshes (see the module docstring)."""

    def __init__(self, window):
        self.window = window
        self.controller = window.controller
        self.settings = window.settings
        self.folder: Path = cache_folder()  # tests point it at a temporary folder
        self._busy = False
        #: (source, triangles in, triangles out, seconds) of the last decimation
        self.last_decimation: tuple[str, int, int, float] | None = None

    # ------------------------------------------------------------ settings
    def threshold(self) -> int:
        """Meshes above this many triangles are announced (the settings, else the default)."""
        return max(1, self.settings.get(THRESHOLD_KEY, dec.LARGE_MESH_TRIANGLES, int))

    def target(self, n_triangles: int) -> int:
        value = self.settings.get(TARGET_KEY, dec.DEFAULT_TARGET_TRIANGLES, int)
        return max(1, min(value, n_triangles - 1))

    # ---------------------------------------------------------------- open
    def open(self, path) -> bool:
        """Open a scene or mesh file; False if it failed (reported) or the user cancelled."""
        if self._busy:  # a drop or a shortcut while a dialog of ours is up
            return False
        self._busy = True
        try:
            return self._open(Path(path))
        finally:
            self._busy = False

    def _open(self, path: Path) -> bool:
        is_scene = path.suffix.lower() == ".toml"
        named = self._scene_mesh_files(path) if is_scene else [(None, path)]
        files = [(index, source) for index, source in named if source.is_file()]
        if not files:
            return self.controller.open(path)  # built-ins only, or an error it reports
        decimated: dict[int | None, Path] = {}  # object index (None: [mesh]) -> its copy
        busy = None  # what the busy dialog says, when a file is big enough to need one
        for index, source in files:
            try:
                mesh = self._load(source)
            except (SceneError, OSError, ValueError, RuntimeError):
                return self.controller.open(path)  # fails again, and says why, the usual way
            n = mesh.n_triangles
            opening = f"Opening {source.name}: {n:,} triangles..."
            if not dec.needs_decimation(n, self.threshold()):
                if source.stat().st_size > BACKGROUND_BYTES:
                    busy = busy or opening
                continue
            choice, target, threshold = LargeMeshDialog.ask(
                self.window, source.name, n, self.threshold(), self.target(n)
            )
            self.settings.set(THRESHOLD_KEY, int(threshold))
            if choice is Choice.CANCEL:
                return False
            if choice is Choice.AS_IS:
                busy = busy or opening
                continue
            self.settings.set(TARGET_KEY, int(target))
            small = self._decimate(source, mesh, int(target))
            if small is None:
                return False
            decimated[index] = small
        if not decimated:
            return self._open_busy(path, busy) if busy else self.controller.open(path)
        if not is_scene:
            return self.controller.open(decimated[None])
        if not self.controller.open(path):
            return False
        return self.controller.apply(
            _pointing_at(decimated),
            title=f"Cannot use the decimated {', '.join(p.name for _, p in files)}",
        )

    def _scene_mesh_files(self, path: Path) -> list[tuple[int | None, Path]]:
        """The mesh files a scene names: (object index, or None for its ``[mesh]``, path).

        Built-ins are left out; an unreadable scene names none (opening it says why).
        """
        from ..scene.sources import BUILTINS

        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            return []
        tables: list[tuple[int | None, object]] = [(None, data.get("mesh"))]
        objects = data.get("objects")
        if isinstance(objects, list):
            tables += [(i, o.get("mesh")) for i, o in enumerate(objects) if isinstance(o, dict)]
        out = []
        for index, mesh in tables:
            src = mesh.get("source") if isinstance(mesh, dict) else None
            if not isinstance(src, str) or not src or src in BUILTINS:
                continue
            p = Path(os.path.expanduser(src))
            out.append((index, p if p.is_absolute() else path.parent / p))
        return out

    def _load(self, source: Path):
        """The mesh of ``source``, through the cache the controller reads; big files threaded."""
        from ..scene.sources import load_mesh

        cfg = replace(
            self.controller.scene.config.mesh,
            source=str(source.resolve()),
            normals=NormalsMode.COMPUTED,
        )
        if source.stat().st_size <= BACKGROUND_BYTES:
            return load_mesh(cfg)
        self.window.scheduler.flush()  # nothing of ours renders while the worker reads
        return run_with_progress(
            self.window, f"Loading {source.name}...", lambda _progress: load_mesh(cfg)
        )

    def _open_busy(self, path: Path, label: str) -> bool:
        """Open ``path`` and draw its first frame behind a busy cursor and dialog."""
        dlg = QProgressDialog(label, "", 0, 0, self.window)
        dlg.setWindowTitle("Shading Viewer")
        dlg.setCancelButton(None)
        dlg.setWindowModality(Qt.WindowModal)
        dlg.setMinimumDuration(0)
        dlg.show()
        QApplication.processEvents(QEventLoop.ExcludeUserInputEvents)  # paint it once
        QApplication.setOverrideCursor(Qt.BusyCursor)
        try:
            ok = self.controller.open(path)
            if ok:
                self.window.scheduler.flush_frame()  # the heavy first frame, under the cursor
            return ok
        finally:
            QApplication.restoreOverrideCursor()
            dlg.close()
            dlg.deleteLater()

    def _decimate(self, source: Path, mesh, target: int) -> Path | None:
        """The decimated copy of ``source`` in the cache folder; None if cancelled or failed.

        ``mesh`` is the one already loaded: ``decimate_file`` would read the
        file again, and a second copy of a mesh this large would raise the
        peak memory by as much again.
        """
        n = mesh.n_triangles
        title = f"Cannot decimate {source.name}"
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            out = self.folder / decimated_name(source, target)
        except OSError as e:
            self.window.show_error(title, f"{self.folder}: {e.strerror or e}")
            return None
        if out.is_file():  # made before from this very file (written atomically: complete)
            return out
        self.window.scheduler.flush()
        t0 = time.perf_counter()
        try:
            run_with_progress(
                self.window,
                f"Decimating {source.name}: {n:,} to about {target:,} triangles...",
                lambda progress: dec.save_mesh(dec.decimate(mesh, target, progress), out),
                cancellable=True,
            )
        except dec.DecimationCancelled:
            self.window.statusBar().showMessage(f"Decimation of {source.name} cancelled", 5000)
            return None
        except SceneError as e:
            self.window.show_error(title, str(e))
            return None
        except (OSError, ValueError, RuntimeError, MemoryError) as e:
            self.window.show_error(title, f"{type(e).__name__}: {e}")
            return None
        seconds = time.perf_counter() - t0
        self.last_decimation = (str(source), n, target, seconds)
        self.window.statusBar().showMessage(
            f"Decimated {source.name}: {n:,} to about {target:,} triangles in {seconds:.1f} s",
            8000,
        )
        self._prune(keep=out)
        return out

    def _prune(self, keep: Path) -> None:
        """Remove the oldest decimated files beyond :data:`MAX_CACHED` (not the one in use)."""
        try:
            files = sorted(self.folder.glob("*-decimated-*.ply"), key=lambda p: p.stat().st_mtime)
        except OSError:
            return
        in_use = {keep.resolve(), Path(self.controller.scene.config.mesh.source).resolve()}
        for old in files[: max(0, len(files) - MAX_CACHED)]:
            if old.resolve() not in in_use:
                old.unlink(missing_ok=True)
