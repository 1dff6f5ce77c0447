"""The window in a lecture hall: layouts that survive detours, small screens, presentation mode.

Each test reproduces a layout bug of issue 16 and measures the fix: the
dock sizes and the tab labels before and after a mode switch or a
presentation-mode round trip, the views' share of a 1024x768 window, the
status bar's text against its width, the docks a lesson opens with.
"""

import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QFont, QFontMetrics
from PySide6.QtWidgets import QApplication, QLabel, QTabBar

from tests.qt.helpers import settle
from viewer.qt import theme
from viewer.qt.lesson.panel import LessonPanel
from viewer.qt.panels import LightsPanel, ShadingPanel
from viewer.qt.profile.panel import ProfilePanel
from viewer.qt.statusbar import FitLabel, plain_text, stages_variants

#: a lesson with a profile line, as 04_mach_bands.toml has
PROFILED = {
    "title": "Bands",
    "description": "Look at the **profile**.",
    "mesh": {"source": "cylinder", "resolution": 12},
    "render": {"shading": "gouraud"},
    "view": {"profile": [0.1, 0.5, 0.9, 0.5]},
}
PLAIN = 'title = "Plain"\ndescription = "No profile line here."\n[mesh]\nsource = "torus"\n'
SCREENS = [(1280, 800), (1024, 768)]


def layout_key(w) -> tuple:
    """What a teacher sees of the layout: the window, each dock, every tab bar."""
    docks = {  # the size of a dock behind another tab is stale until raised: not compared
        type(p).__name__: (p.isVisible(), w.dockWidgetArea(p))
        + ((p.width(), p.height()) if not p.visibleRegion().isEmpty() else ())
        for p in w.panels
    }
    bars = [
        ([bar.tabText(i) for i in range(bar.count())], bar.currentIndex())
        for bar in w.findChildren(QTabBar)
        if bar.isVisible()
    ]
    return (w.width(), w.height()), docks, sorted(bars)


def fit_screen(w, size) -> None:
    """The window as the app opens it on a screen of ``size``: 96% x 94%, docks fitted."""
    w.resize(int(0.96 * size[0]), int(0.94 * size[1]))
    settle(w)
    w.layout_.first_fit()
    settle(w)


def tabs_whole(w) -> list[str]:
    """Every visible dock tab whose label is not shown whole (empty: all are)."""
    bad = []
    for bar in w.findChildren(QTabBar):
        if not bar.isVisible():
            continue
        fm = QFontMetrics(bar.font())
        vertical = bar.shape() in (QTabBar.RoundedWest, QTabBar.RoundedEast)
        for i in range(bar.count()):
            r = bar.tabRect(i)
            text = bar.tabText(i)
            length, end, room = (
                (r.height(), r.bottom(), bar.height())
                if vertical
                else (r.width(), r.right(), bar.width())
            )
            if (
                bar.elideMode() != Qt.ElideNone
                or end > room
                or length < (fm.horizontalAdvance(text))
            ):
                bad.append(text)
    return bad


def test_a_mode_switch_detour_restores_docks_tabs_and_window(make_window):
    w = make_window(PROFILED)
    fit_screen(w, (1600, 1000))
    assert w.panel(ProfilePanel).isVisible()  # the lesson placed a line
    before = layout_key(w)
    w.set_view_mode("machband")  # its page is large and has no scene: the profile dock goes
    settle(w)
    assert (w.width(), w.height()) == before[0]  # the page did not widen the window
    assert not w.panel(ProfilePanel).isVisible()
    w.set_view_mode("side-by-side")
    settle(w)
    assert layout_key(w) == before
    assert not tabs_whole(w)


@pytest.mark.parametrize("mode", ["software", "diff", "triptych", "stepper"])
def test_every_mode_switch_keeps_the_layout(make_window, mode):
    w = make_window(PROFILED)
    fit_screen(w, (1280, 800))
    before = layout_key(w)
    w.set_view_mode(mode)
    settle(w)
    w.set_view_mode("side-by-side")
    settle(w)
    assert layout_key(w) == before


def test_presentation_round_trip_restores_the_layout_exactly(make_window):
    w = make_window(PROFILED)
    fit_screen(w, (1280, 800))
    w.panel(LightsPanel).raise_()
    settle(w)
    before = layout_key(w)
    w.set_presentation(True)
    settle(w)
    # a projector: the views fill the screen; no dock, menu, toolbar or status bar
    assert not any(p.isVisible() for p in w.panels)
    assert not w.menuBar().isVisible() and not w.statusBar().isVisible()
    assert not w.tools.mode.toolbar.isVisible()
    assert w.stack.width() >= w.width() - 2 and w.stack.height() >= w.height() - 2
    assert QApplication.font().pointSizeF() == pytest.approx(
        theme.BASE_POINT_SIZE * theme.PRESENTATION_SCALE
    )
    assert theme.line_width(2.0) == 2.0 * theme.PRESENTATION_LINES  # thicker overlays
    w.toggle_lesson_sheet(True)  # L: the lesson's text, large, beside the views
    settle(w)
    assert w.lesson_sheet.isVisible() and "Bands" in w.lesson_sheet.text.toPlainText()
    assert w.lesson_sheet.point_size() >= QApplication.font().pointSizeF()
    bar = w.lesson_sheet.text.verticalScrollBar()
    assert bar.maximum() == 0  # the whole text, no scrolling
    w.set_presentation(False)
    settle(w)
    assert not w.lesson_sheet.isVisible()  # as before F11
    assert layout_key(w) == before
    assert theme.line_width(2.0) == 2.0
    assert not tabs_whole(w)


def test_the_lesson_sheet_takes_the_panels_place_and_gives_it_back(make_window):
    w = make_window(PROFILED)
    fit_screen(w, (1280, 800))
    before = layout_key(w)
    views = w.stack.width()
    w.toggle_lesson_sheet(True)  # L
    settle(w)
    assert w.lesson_sheet.isVisible() and not w.layout_.panels_shown()
    assert w.stack.width() >= views - 2  # the views keep their width
    assert w.actions_["lesson_sheet"].isChecked()
    w.toggle_lesson_sheet(False)
    settle(w)
    assert layout_key(w) == before


def test_f9_hides_and_shows_the_control_panels(make_window):
    w = make_window(PROFILED)
    shown = [type(p).__name__ for p in w.panels if p.isVisible()]
    views = w.stack.width()
    w.toggle_panels()
    settle(w)
    left = [type(p).__name__ for p in w.panels if p.isVisible()]
    assert left == ["ProfilePanel"]  # the lesson's plot stays; the controls go
    assert w.stack.width() > views + 300  # the views get their width
    assert not w.actions_["panels"].isChecked()
    w.toggle_panels()
    assert [type(p).__name__ for p in w.panels if p.isVisible()] == shown
    assert w.actions_["panels"].isChecked()


@pytest.mark.parametrize("size", SCREENS)
def test_small_screens_give_the_views_most_of_the_window(make_window, size):
    w = make_window()
    fit_screen(w, size)
    views = w.stack.width()
    # issue 16 measured the docks at 60% of a 1024x768 window; now they take what their
    # content needs (1024x768: the views 572 of 983 px, 1280x800: 757 of 1228)
    assert views >= 0.55 * w.width(), (views, w.width())
    assert not tabs_whole(w)
    # no view title is cut: each line of each label fits its view
    for vp in w.page.viewports():
        font = QFont(vp.font())
        font.setPointSizeF(font.pointSizeF() * 1.1)
        font.setWeight(QFont.DemiBold)
        fm = QFontMetrics(font)
        room = vp.width() - 16 - 12
        lines = vp.label_lines(fm, room)
        assert " · ".join(lines).replace("- · ", "-") == vp.label  # every word, whole
        assert all(fm.horizontalAdvance(ln) <= room for ln in lines), (lines, room)


def test_a_view_title_wraps_between_phrases_never_inside_a_word(make_window):
    w = make_window({"render": {"shading": "gouraud"}})
    vp = w.page.viewports()[0]
    fm = QFontMetrics(vp.font())
    room = fm.horizontalAdvance("Software · Gouraud") + 2
    assert vp.label_lines(fm, room) == ["Software · Gouraud", "perspective-correct"]
    narrow = fm.horizontalAdvance("perspective-") + 2
    assert vp.label_lines(fm, narrow) == ["Software", "Gouraud", "perspective-", "correct"]


def status_labels(w) -> list[QLabel]:
    return [lab for lab in w.statusBar().findChildren(QLabel) if lab.isVisible() and lab.text()]


@pytest.mark.parametrize("size", SCREENS)
def test_the_status_bar_is_never_cut(make_window, size):
    w = make_window()
    w.resize(*size)
    settle(w)
    w.controller.apply({"lights": [{"position": [2.0, 1.0, 3.0]}]})  # a frame that redoes shade
    settle(w)
    labels = status_labels(w)
    assert w.status.stages in labels and w.status.counts in labels
    for lab in labels:
        if isinstance(lab, FitLabel):
            assert lab.fits(), (lab.shown_text(), lab.width())
        else:  # "VTK 40 ms", "idle", the live error: measured as if all bold
            bold = QFont(lab.font())
            bold.setBold(True)
            need = QFontMetrics(bold).horizontalAdvance(plain_text(lab.text()))
            assert lab.contentsRect().width() >= need, (lab.text(), lab.width())
    # at 1280 the stage line still names what ran, not only the total
    if size[0] >= 1280:
        assert "shade" in w.status.stages.shown_text()


def test_a_first_frame_that_compiles_says_so():
    stats = {
        "stages_run": ["geometry", "normals", "transform", "raster", "shade"],
        "ms": {"normals": 1062.0, "shade": 9900.0, "total": 11040.0},
    }
    first = stages_variants(stats, first=True)
    assert first[0] == "<b>first frame: 11 s</b>, compiling kernels (once per install)"
    assert all("compiling" in v for v in first)
    assert "1062" not in " ".join(first)  # no stage time nobody can read
    later = stages_variants({**stats, "ms": {"total": 250.0, "shade": 250.0}})
    assert later[0].endswith("<b>250.0 ms</b>") and "compiling" not in " ".join(later)


def test_a_fit_label_shortens_by_whole_phrases(qtbot):
    lab = FitLabel()
    qtbot.addWidget(lab)
    lab.show()
    variants = ["alpha <b>1.0</b> · beta <b>2.0</b> = <b>3.0 ms</b>", "frame <b>3.0 ms</b>"]
    lab.set_variants(variants)
    full, short = (lab.text_width(v) for v in variants)
    lab.resize(full, 20)
    assert lab.text() == variants[0] and lab.fits()
    lab.resize(full - 1, 20)
    assert lab.text() == variants[1] and lab.fits()
    assert lab.minimumSizeHint().width() == short


def test_a_scene_without_a_profile_line_closes_the_profile_dock(make_window, tmp_path):
    w = make_window(PROFILED)
    dock = w.panel(ProfilePanel)
    assert dock.isVisible()
    plain = tmp_path / "plain.toml"
    plain.write_text(PLAIN)
    assert w.open_path(plain)
    settle(w)
    assert not dock.isVisible()  # it did not ask for it
    with_line = tmp_path / "line.toml"
    with_line.write_text(PLAIN + "[view]\nprofile = [0.1, 0.5, 0.9, 0.5]\n")
    assert w.open_path(with_line)
    settle(w)
    assert dock.isVisible()


def test_a_lesson_opens_on_the_lesson_tab(make_window, tmp_path):
    from viewer.qt.app import open_argument

    w = make_window()
    w.panel(ShadingPanel).raise_()
    settle(w)
    lesson = w.panel(LessonPanel)
    assert lesson.visibleRegion().isEmpty()  # behind the Shading tab
    plain = tmp_path / "plain.toml"
    plain.write_text(PLAIN)
    assert open_argument(w, str(plain)) is None  # as `python -m viewer plain.toml` does
    settle(w)
    assert not lesson.visibleRegion().isEmpty()
    assert "No profile line here" in lesson.text.toPlainText()
    # and from the presets list
    w.panel(ShadingPanel).raise_()
    lesson.folder = tmp_path
    lesson.refresh_presets()
    lesson.list.setCurrentRow(0)
    lesson.open_button.click()
    settle(w)
    assert not lesson.visibleRegion().isEmpty()
