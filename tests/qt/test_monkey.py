"""A GUI monkey test: hundreds of seeded random interactions, no exception, no memory growth.

A :class:`Monkey` drives a small window the way a restless student would:
sliders and spin boxes, check boxes and radio buttons, combo boxes, every
button of the docks, the keyboard shortcuts (1/2/3, R, W, E, B, N, H,
Ctrl+1.., F11), drags in every viewport with each button (Ctrl: the
light; Shift: pan), light handles grabbed, wheel notches (Ctrl: a point
light's depth), double clicks, hovers, lesson presets, built-in sources
and mesh files (one of them "large", so the decimation dialog comes up
and is answered at random, and a few broken ones), view modes, window
resizes down to 1x1 (which Qt clamps to the window's minimum) and render
sizes down to 1x1, docks hidden and raised, Save and reopen, and exports
of every panel at 1x and 2x to ``tmp_path``.

It fails on

- any exception raised in a slot or an event handler (``sys.excepthook``,
  which PySide6 calls for them) or by an interaction itself;
- any dialog that reports a failure of the app rather than of the input:
  "Rendering failed", "The VTK reference failed", an export to a good
  path that failed;
- resident memory that keeps climbing: more than :data:`RSS_LIMIT` of
  growth over the second half of :data:`RANDOM` random interactions
  (a leak climbs all along; a cache filling up, or kernels loaded from
  numba's cache the first time a model or filter is picked, level off),
  or more than :data:`RSS_CEILING` from the end of the warm-up (about 70
  interactions: every kind once, then every preset, source, view mode
  and export, so that caches, kernels and view pages exist) to the end.
  Each reading is taken in one state (:meth:`Monkey.canonical`) after
  ``gc.collect()`` and ``malloc_trim``. Measured: in the whole suite the
  run grows a few MB; alone (nothing loaded before it) it grows 75-100
  MB over its first 400 interactions, then stays level.

Every blocking dialog is answered at once (file, colour and message
boxes, ``QDialog.exec``), so nothing waits for a human. The numba kernels
run on one thread, as in the stress suite: on a loaded two-core machine
a parallel call can wait a whole scheduler slice for its second thread.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
import random
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QColor, QWheelEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import (
    QAbstractSlider,
    QAbstractSpinBox,
    QApplication,
    QCheckBox,
    QColorDialog,
    QComboBox,
    QDialog,
    QDoubleSpinBox,
    QFileDialog,
    QMessageBox,
    QPushButton,
    QRadioButton,
    QSpinBox,
)

import viewer.qt.large_mesh as lm
from tests.qt.helpers import drag, settle
from viewer.qt.export import EXPORT_PANELS
from viewer.qt.lesson.panel import LessonPanel
from viewer.qt.panels import GeometryPanel, LightsPanel
from viewer.qt.view_modes import VIEW_MODES

SEED = int(os.environ.get("MONKEY_SEED", 20240607))
TRACE = os.environ.get("MONKEY_TRACE", "")  # "1": each step on stderr; "rss": with the RSS
RANDOM = int(os.environ.get("MONKEY_RANDOM", 800))  # after the warm-up (about 70)
RSS_LIMIT = 25 * 2**20  # over the second half of the random run
RSS_CEILING = 150 * 2**20  # over the whole random run
WINDOW = (900, 560)
DATA = Path(__file__).resolve().parents[1] / "data"
BAD_FILES = ("garbage.ply", "nan_coordinates.obj", "scene_unknown_key.toml", "empty.stl")
#: titles of dialogs that mean the app failed, not the input
APP_FAILURES = ("Rendering failed", "The VTK reference failed")
KEYS = (Qt.Key_1, Qt.Key_2, Qt.Key_3, Qt.Key_R, Qt.Key_W, Qt.Key_E, Qt.Key_B, Qt.Key_N, Qt.Key_H)
MAX_RESOLUTION = 20  # small meshes (a teapot of 13k triangles): leaks, not the rasterizer


def rss() -> int:
    """This process's resident set size in bytes, after a full collection.

    The app may raise glibc's trim threshold (:mod:`viewer.render.memory`; a
    test in the same process may have), so freed frame buffers can stay in the
    heap and the RSS would be the peak of the whole run; ``malloc_trim`` hands
    them back first, so what is left is what is still allocated.
    """
    gc.collect()
    try:
        ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS in /proc/self/status")


@pytest.fixture
def one_numba_thread():
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


@pytest.fixture
def mesh_files(tmp_path):
    """Small mesh files, one of them above the large-mesh threshold the test sets."""
    from tests.conftest import write_obj
    from viewer.decimate import save_mesh
    from viewer.scene.sources import cylinder, sphere, torus

    folder = tmp_path / "meshes"
    folder.mkdir()
    tri = write_obj(folder / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    files = [
        tri,
        save_mesh(torus(10), folder / "torus.ply"),
        save_mesh(cylinder(9), folder / "cylinder.ply"),
        save_mesh(sphere(30), folder / "large.ply"),  # 840 triangles: "large" here
    ]
    return files, [DATA / name for name in BAD_FILES]


class Monkey:
    """Seeded random interactions with one MainWindow; records what went wrong."""

    def __init__(self, window, seed: int, tmp_path: Path, files, bad_files, errors):
        self.w = window
        self.rng = random.Random(seed)
        self.tmp = tmp_path
        self.files = files
        self.bad_files = bad_files
        self.errors = errors  # QMessageBox.warning calls, recorded by the fixture
        self.failures: list[str] = []
        self.counts: Counter[str] = Counter()
        self.step = 0
        self.current = ""
        self.actions = {
            "slider": (6, self.slider),
            "spin": (3, self.spin),
            "toggle": (5, self.toggle),
            "combo": (4, self.combo),
            "button": (3, self.button),
            "key": (6, self.key),
            "drag": (9, self.drag),
            "wheel": (4, self.wheel),
            "double_click": (1, self.double_click),
            "hover": (2, self.hover),
            "preset": (3, self.preset),
            "source": (3, self.source),
            "mesh_file": (2, self.mesh_file),
            "bad_file": (1, self.bad_file),
            "view_mode": (4, self.view_mode),
            "resize": (3, self.resize),
            "presentation": (1, self.presentation),
            "tiny_render": (1, self.tiny_render),
            "dock": (2, self.dock),
            "light_select": (1, self.light_select),
            "save_reopen": (1, self.save_reopen),
            "export": (2, self.export),
            "bad_export": (1, self.bad_export),
        }

    # --------------------------------------------------------------- driving
    def run(self, n: int) -> None:
        names = list(self.actions)
        weights = [self.actions[k][0] for k in names]
        for _ in range(n):
            self.do(self.rng.choices(names, weights)[0])

    def warm_up(self) -> None:
        """Every kind of interaction once, then every preset, source, view mode and export.

        What the random run can reach must exist before the first reading:
        the meshes in the sources' caches, the view pages, the numba kernels
        of each shading model, a VTK pipeline per reference model.
        """
        for kind in self.actions:
            self.do(kind)
        for row in range(self.w.panel(LessonPanel).list.count()):
            self.do("preset", row)
        for i in range(self.w.panel(GeometryPanel).source.count()):
            self.do("source", i)
        for name in VIEW_MODES:
            self.do("view_mode", name)
        for panel, _text in EXPORT_PANELS:
            for scale in (1, 2):
                self.do("export", panel, scale)

    def canonical(self) -> None:
        """The same state before each memory reading: one scene, every dock, every page drawn.

        What the app holds depends on its state: each view page keeps its last
        images at the size they were drawn, a hidden dock widens the viewports,
        a teapot outweighs a triangle. Readings in one state compare like with
        like, so the difference is what the interactions left behind.
        """
        w = self.w
        if w.presenting:
            w.set_presentation(False)
        for panel in w.panels:
            panel.setFloating(False)
            panel.show()
        w.resize(*WINDOW)
        w.controller.open_source("sphere")
        w.controller.apply({"mesh": {"resolution": 16}})
        w.controller.set_lights([{}])
        for name in VIEW_MODES:
            w.set_view_mode(name)
            settle(w)
        w.set_view_mode("side-by-side")
        settle(w)

    def do(self, kind: str, *args) -> None:
        self.step += 1
        self.current = kind
        self.counts[kind] += 1
        seen = len(self.errors)
        if TRACE:  # MONKEY_TRACE=1: each step on stderr, to find a crash that kills the process
            mb = rss() / 2**20 if TRACE == "rss" else 0.0
            print(
                f"step {self.step}: {kind} in {self.w.mode} {mb:.0f} MB",
                file=sys.__stderr__,
                flush=True,
            )
        try:
            self.actions[kind][1](*args)
            if self.rng.random() < 0.75:
                settle(self.w)
            else:  # the next interaction lands while a frame is still pending
                QApplication.processEvents()
        except Exception:
            self.fail(f"raised\n{traceback.format_exc()}")
        for title, text in self.errors[seen:]:
            if title in APP_FAILURES:
                self.fail(f"dialog {title!r}: {text}")

    def fail(self, what: str) -> None:
        self.failures.append(f"step {self.step} ({self.current}): {what}")

    def excepthook(self, kind, value, tb) -> None:
        self.fail("exception in a slot\n" + "".join(traceback.format_exception(kind, value, tb)))

    # ------------------------------------------------------------- widgets
    def _docked(self, cls) -> list:
        """Visible, enabled widgets of ``cls`` in the docks (what a user can reach)."""
        out = []
        for panel in self.w.panels:
            if panel.isVisible():
                out += [x for x in panel.findChildren(cls) if x.isVisible() and x.isEnabled()]
        return out

    def _is_resolution(self, widget) -> bool:
        res = self.w.panel(GeometryPanel).resolution
        return widget is res.slider or widget is res.spin

    def slider(self) -> None:
        sliders = self._docked(QAbstractSlider)
        sliders = [s for s in sliders if s.orientation() == Qt.Horizontal or s.maximum() > 0]
        if not sliders:
            return
        s = self.rng.choice(sliders)
        lo, hi = s.minimum(), s.maximum()
        if self._is_resolution(s):
            hi = min(hi, MAX_RESOLUTION - 3)
        s.sliderPressed.emit()  # a held slider: the reference waits
        for _ in range(self.rng.randint(1, 5)):
            s.setValue(self.rng.randint(lo, max(lo, hi)))
            QApplication.processEvents()
        s.sliderReleased.emit()

    def spin(self) -> None:
        spins = [
            x for x in self._docked(QAbstractSpinBox) if isinstance(x, QSpinBox | QDoubleSpinBox)
        ]
        if not spins:
            return
        s = self.rng.choice(spins)
        lo, hi = s.minimum(), s.maximum()
        if self._is_resolution(s):
            hi = min(hi, MAX_RESOLUTION)
        if self.rng.random() < 0.6:  # near the current value, the usual nudge
            span = 0.1 * (hi - lo)
            v = min(hi, max(lo, s.value() + self.rng.uniform(-span, span)))
        else:
            v = self.rng.uniform(lo, hi)
        s.setValue(round(v) if isinstance(s, QSpinBox) else v)

    def toggle(self) -> None:
        boxes = self._docked(QCheckBox) + self._docked(QRadioButton)
        if boxes:
            self.rng.choice(boxes).click()

    def combo(self) -> None:
        combos = [c for c in self._docked(QComboBox) if c.count() > 0]
        if not combos:
            return
        c = self.rng.choice(combos)
        i = self.rng.randrange(c.count())
        c.setCurrentIndex(i)
        c.activated.emit(i)  # what a user's pick emits (setCurrentIndex alone does not)

    def button(self) -> None:
        buttons = self._docked(QPushButton)
        if buttons:
            self.rng.choice(buttons).click()

    def key(self) -> None:
        if self.rng.random() < 0.2:
            QTest.keyClick(self.w, Qt.Key(Qt.Key_1 + self.rng.randrange(len(VIEW_MODES))),
                           Qt.ControlModifier)  # fmt: skip
        else:
            QTest.keyClick(self.w, self.rng.choice(KEYS))

    def _viewport(self):
        vps = self.w.page.viewports() if self.w.page else []
        vps = [vp for vp in vps if vp.isVisible() and vp.width() > 0]
        return self.rng.choice(vps) if vps else None

    def _point(self, vp) -> QPoint:
        return QPoint(
            self.rng.randrange(max(1, vp.width())), self.rng.randrange(max(1, vp.height()))
        )

    def drag(self) -> None:
        vp = self._viewport()
        if vp is None:
            return
        button = self.rng.choice([Qt.LeftButton] * 3 + [Qt.RightButton, Qt.MiddleButton])
        mods = self.rng.choice([Qt.NoModifier] * 2 + [Qt.ControlModifier, Qt.ShiftModifier])
        start = self._point(vp)
        if self.rng.random() < 0.3 and hasattr(self.w, "view_context"):  # grab a light handle
            handles = self.w.view_context.handles.handles()
            if handles:
                h = self.rng.choice(handles)
                start = vp.from_image(h.x, h.y).toPoint()
                mods = Qt.NoModifier
                button = Qt.LeftButton
        end = start + QPoint(self.rng.randint(-150, 150), self.rng.randint(-150, 150))
        drag(vp, start, end, steps=self.rng.randint(1, 8), button=button, modifiers=mods)

    def wheel(self) -> None:
        vp = self._viewport()
        if vp is None:
            return
        pos = QPointF(self._point(vp))
        mods = Qt.ControlModifier if self.rng.random() < 0.3 else Qt.NoModifier
        delta = QPoint(0, 120 * self.rng.choice([-3, -2, -1, 1, 2, 3]))
        for _ in range(self.rng.randint(1, 4)):
            ev = QWheelEvent(pos, vp.mapToGlobal(pos), QPoint(), delta, Qt.NoButton, mods,
                             Qt.NoScrollPhase, False)  # fmt: skip
            QApplication.sendEvent(vp, ev)

    def double_click(self) -> None:
        vp = self._viewport()
        if vp is not None:
            QTest.mouseDClick(vp, Qt.LeftButton, Qt.NoModifier, self._point(vp))

    def hover(self) -> None:
        vp = self._viewport()
        if vp is not None:
            for _ in range(3):
                QTest.mouseMove(vp, self._point(vp))

    # ----------------------------------------------------------- scenes
    def preset(self, row: int | None = None) -> None:
        lesson = self.w.panel(LessonPanel)
        if lesson.list.count():
            lesson.list.setCurrentRow(
                self.rng.randrange(lesson.list.count()) if row is None else row
            )
            lesson.open_button.click()

    def source(self, i: int | None = None) -> None:
        combo = self.w.panel(GeometryPanel).source
        i = self.rng.randrange(combo.count()) if i is None else i
        combo.setCurrentIndex(i)
        combo.activated.emit(i)
        res = self.w.controller.scene.config.mesh.resolution
        if res > MAX_RESOLUTION:
            self.w.controller.apply({"mesh": {"resolution": MAX_RESOLUTION}})

    def mesh_file(self) -> None:
        self.w.open_path(self.rng.choice(self.files))

    def bad_file(self) -> None:
        seen = len(self.errors)
        cfg = self.w.controller.scene.config
        if self.w.open_path(self.rng.choice(self.bad_files)):
            self.fail("a bad file opened")
        if len(self.errors) != seen + 1:
            self.fail(f"{len(self.errors) - seen} dialogs for a bad file")
        if self.w.controller.scene.config != cfg:
            self.fail("a bad file changed the scene")

    def view_mode(self, name: str | None = None) -> None:
        name = name or self.rng.choice(list(VIEW_MODES))
        self.w.actions_[f"mode:{name}"].trigger()

    def resize(self) -> None:
        w, h = self.rng.choice([(1, 1), (2, 3), (60, 40), (320, 200), (640, 420), WINDOW])
        self.w.resize(w, h)
        QApplication.processEvents()
        if self.rng.random() < 0.5:
            self.w.resize(*WINDOW)

    def presentation(self) -> None:
        """F11: full screen with larger type (every widget re-polished), or back."""
        QTest.keyClick(self.w, Qt.Key_F11)

    def tiny_render(self) -> None:
        """The primary viewport reports 1x1 (a docked panel squeezed shut), then its own size."""
        c = self.w.controller
        c.request_size(self.rng.randint(1, 3), self.rng.randint(1, 3))
        self.w.scheduler.request()
        settle(self.w)
        if self.w.page is not None:
            c.request_size(*self.w.page.primary().render_size())
            self.w.scheduler.request()

    def dock(self) -> None:
        panel = self.rng.choice(self.w.panels)
        if self.rng.random() < 0.3:
            panel.toggleViewAction().trigger()
        else:
            panel.show()
            panel.raise_()

    def light_select(self) -> None:
        lights = self.w.panel(LightsPanel).list
        if lights.count():
            lights.setCurrentRow(self.rng.randrange(lights.count()))

    def save_reopen(self) -> None:
        path = self.tmp / f"scene-{self.step}.toml"
        seen = len(self.errors)
        # False without a dialog: the scene names the "large" mesh and the question was cancelled
        if self.w.save_scene(path) and not self.w.open_path(path) and self.errors[seen:]:
            self.fail(f"a saved scene did not reopen: {self.errors[seen:]}")
        path.unlink(missing_ok=True)

    def export(self, panel: str | None = None, scale: int | None = None) -> None:
        panel = panel or self.rng.choice([p for p, _ in EXPORT_PANELS])
        scale = scale or self.rng.choice([1, 1, 2])
        path = self.tmp / f"export-{self.step}.png"
        seen = len(self.errors)
        out = self.w.export(path, scale, panel)
        if out is None:
            self.fail(f"export of {panel} at {scale}x failed: {self.errors[seen:]}")
        else:
            out.unlink()

    def bad_export(self) -> None:
        seen = len(self.errors)
        if self.w.export(self.tmp / "missing" / "x.png", 1, "software") is not None:
            self.fail("an export to a missing folder succeeded")
        if len(self.errors) != seen + 1:
            self.fail("an export to a missing folder showed no dialog")


#: Qt virtual methods a Python widget may override; the guard wraps each override
EVENT_METHODS = (
    "event", "mousePressEvent", "mouseMoveEvent", "mouseReleaseEvent", "mouseDoubleClickEvent",
    "wheelEvent", "keyPressEvent", "keyReleaseEvent", "paintEvent", "resizeEvent", "showEvent",
    "hideEvent", "closeEvent", "dragEnterEvent", "dropEvent", "enterEvent", "leaveEvent",
    "contextMenuEvent", "timerEvent",
)  # fmt: skip


def _subclasses(cls) -> list[type]:
    out = []
    for sub in cls.__subclasses__():
        out += [sub, *_subclasses(sub)]
    return out


def _guard_event_handlers(monkeypatch, fail) -> None:
    """Every event handler the app overrides records its exception instead of raising it.

    An exception escaping a Python override goes back through shiboken, which
    hands it to the Python code that sent the event (QTest) or, from the event
    loop, to ``sys.excepthook``; a second one pending in the same call can
    crash the process inside shiboken, so the test would end in a segfault
    instead of a report.
    """
    from PySide6.QtWidgets import QWidget

    import viewer.qt  # noqa: F401  (every widget class of the app is defined by now)

    for cls in {c for c in _subclasses(QWidget) if c.__module__.startswith("viewer.")}:
        for name in EVENT_METHODS:
            real = cls.__dict__.get(name)
            if real is None:
                continue

            def guarded(self, *args, _real=real, _where=f"{cls.__name__}.{name}"):
                try:
                    return _real(self, *args)
                except Exception:
                    fail(f"exception in {_where}\n{traceback.format_exc()}")
                    return None

            monkeypatch.setattr(cls, name, guarded)


def _answer_every_dialog(monkeypatch, rng: random.Random, tmp_path: Path, files) -> None:
    """File, colour and message boxes answered at once; QDialog.exec returns Rejected."""
    pick = lambda *_a, **_k: (str(rng.choice(files)), "")  # noqa: E731
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(pick))
    save = lambda *_a, **_k: (str(tmp_path / f"saved-{rng.randrange(10**6)}.dat"), "")  # noqa: E731
    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(save))
    monkeypatch.setattr(
        QFileDialog, "getExistingDirectory", staticmethod(lambda *_a, **_k: str(tmp_path))
    )
    colour = lambda *_a, **_k: QColor.fromRgbF(rng.random(), rng.random(), rng.random())  # noqa: E731
    monkeypatch.setattr(QColorDialog, "getColor", staticmethod(colour))
    for name in ("about", "information", "critical", "question"):
        monkeypatch.setattr(QMessageBox, name, staticmethod(lambda *_a, **_k: QMessageBox.Ok))
    monkeypatch.setattr(QDialog, "exec", lambda self: QDialog.Rejected)

    def ask(_parent, _name, n, threshold, _target):
        choice = rng.choice([lm.Choice.DECIMATE, lm.Choice.AS_IS, lm.Choice.CANCEL])
        return choice, rng.choice([100, 300, n // 2]), threshold

    monkeypatch.setattr(lm.LargeMeshDialog, "ask", staticmethod(ask))


def test_monkey(make_window, errors, monkeypatch, tmp_path, mesh_files, one_numba_thread):
    files, bad_files = mesh_files
    t0 = time.perf_counter()
    monkeys: list[Monkey] = []
    early: list[str] = []  # an exception before the monkey exists (making the window)
    _guard_event_handlers(
        monkeypatch, lambda what: (monkeys[0].fail if monkeys else early.append)(what)
    )
    w = make_window({"mesh": {"source": "sphere", "resolution": 16}})
    w.resize(*WINDOW)
    w.settings.set(lm.THRESHOLD_KEY, 500)  # large.ply is "large"; the others are not
    w.opener.folder = tmp_path / "decimated"
    exports = tmp_path / "exports"
    exports.mkdir()
    monkey = Monkey(w, SEED, exports, files, bad_files, errors)
    monkeys.append(monkey)
    _answer_every_dialog(monkeypatch, random.Random(SEED + 1), exports, files)
    monkeypatch.setattr(sys, "excepthook", monkey.excepthook)
    settle(w)
    assert not early, early

    monkey.warm_up()
    warm = monkey.step
    monkey.canonical()
    before = rss()
    series = [before]  # every 100 interactions: a leak climbs, a cache filling up levels off
    for done in range(0, RANDOM, 100):
        monkey.run(min(100, RANDOM - done))
        monkey.canonical()
        series.append(rss())
    after = series[-1]
    seconds = time.perf_counter() - t0

    growth = after - before
    summary = (
        f"monkey: {monkey.step} interactions ({warm} warm-up) in {seconds:.0f} s, "
        f"{len(monkey.failures)} failures, "
        f"RSS {before / 2**20:.0f} -> {after / 2**20:.0f} MB ({growth / 2**20:+.1f} MB), "
        f"every 100: {' '.join(f'{m / 2**20:.0f}' for m in series)} MB; "
        f"{len(errors)} input dialogs; "
        + ", ".join(f"{k} {v}" for k, v in sorted(monkey.counts.items()))
    )
    print(summary)
    assert monkey.step >= 500 + warm
    assert w.page.primary().image_array() is not None  # still drawing
    assert not monkey.failures, summary + "\n\n" + "\n\n".join(monkey.failures[:20])
    half = len(series) // 2
    assert after - series[half] < RSS_LIMIT, summary  # levelled off: no leak
    assert growth < RSS_CEILING, summary
