"""The window's layout: docks fitted to the screen, and put back exactly after a detour.

Three rules keep the layout a teacher arranged:

* **A page never resizes the window.** Each view page sits in a
  :class:`PageHolder`, a scroll area whose minimum size is small: a
  :class:`QStackedWidget` is as large as its largest page, so without it
  the Mach-band page (about 1070x750 at its smallest) would widen the
  window and squeeze the docks for every page shown after it. A page
  larger than the space left scrolls instead.
* **Detours come back.** :meth:`DockLayout.snapshot` records the dock
  state and the window geometry; going to a page that has no scene (the
  Mach-band page hides the profile dock) and coming back, or presentation
  mode and back, restores that snapshot, dock sizes and tabs included.
* **Tab labels are never cut.** The tabs of the right-hand area run down
  its inner edge (a dock's width no longer has to hold five names side by
  side), the panel names are short, and no tab bar elides: one too short
  for its tabs scrolls them rather than cutting a word.

The first layout gives the views most of the window: the right-hand docks
get the width their content needs (at 1024x768 about a third of the
window), the profile and inspector docks stay closed until a tool or a
lesson asks for them, and F9 hides or shows the control panels at once.
"""

from __future__ import annotations

from dataclasses import dataclass

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QApplication, QFrame, QScrollArea, QTabBar, QTabWidget

#: a window at least this wide keeps room for the closed right-hand docks (see first_fit)
WIDE = 1100
#: the bottom docks' (the profile plot's) share of the window's height at first, in a window
#: at least WIDE_HEIGHT tall and in a shorter one (a 1280x800 or 1024x768 projector)
BOTTOM_SHARE, BOTTOM_SHARE_SHORT, WIDE_HEIGHT = 0.45, 0.36, 900
_SIDES = (Qt.RightDockWidgetArea, Qt.LeftDockWidgetArea)
#: a page's minimum size inside its holder: the holder scrolls below it
HOLDER_MINIMUM = (320, 240)


def bottom_height(window_height: int) -> int:
    """The height a bottom dock (the profile plot) opens with in a window this tall."""
    share = BOTTOM_SHARE if window_height >= WIDE_HEIGHT else BOTTOM_SHARE_SHORT
    return int(share * window_height)


class PageHolder(QScrollArea):
    """A view page in a scroll area: its own minimum size stops at the holder."""

    def __init__(self, page):
        super().__init__()
        self.page = page
        self.setWidgetResizable(True)
        self.setFrameShape(QFrame.NoFrame)
        self.setMinimumSize(*HOLDER_MINIMUM)
        self.setWidget(page)


@dataclass(frozen=True)
class DockPlace:
    """One dock in a snapshot: shown or not, and its size."""

    panel: object
    visible: bool
    width: int
    height: int


@dataclass(frozen=True)
class Snapshot:
    """The docks (which are shown, their sizes, the tab in front of each group) and the
    window's geometry at one moment."""

    docks: tuple[DockPlace, ...]
    front: tuple[str, ...]  # the title of each tab group's current tab
    pos: tuple[int, int]
    size: tuple[int, int]
    maximized: bool


class DockLayout:
    """The main window's dock arrangement: first fit, snapshots, tab bars."""

    def __init__(self, window):
        self.window = window
        # the side areas' tabs run down their inner edge: five names whole in any width
        window.setTabPosition(Qt.RightDockWidgetArea, QTabWidget.West)
        window.setTabPosition(Qt.LeftDockWidgetArea, QTabWidget.East)
        window.setTabPosition(Qt.BottomDockWidgetArea, QTabWidget.North)
        self.hidden_by_user: list | None = None  # the docks F9 put away, to show again
        self._before_hiding: Snapshot | None = None

    # ------------------------------------------------------------- snapshots
    def snapshot(self) -> Snapshot:
        w = self.window
        docks = tuple(DockPlace(p, p.isVisible(), p.width(), p.height()) for p in w.panels)
        front = tuple(
            bar.tabText(bar.currentIndex())
            for bar in w.findChildren(QTabBar)
            if bar.isVisible() and bar.count()
        )
        pos = w.pos()
        return Snapshot(docks, front, (pos.x(), pos.y()), (w.width(), w.height()), w.isMaximized())

    def restore(self, snap: Snapshot, geometry: bool = True) -> None:
        """Put the docks (and, with ``geometry``, the window) back as :meth:`snapshot` found them.

        The docks are shown or hidden and resized one by one rather than
        through ``restoreState`` (which leaves a stale copy of each tab bar
        behind); the window's position and size are set directly
        (``restoreGeometry`` adds the frame again where no window manager
        runs).
        """
        w = self.window
        for p in w.panels:
            p.fit_width()  # the minimum widths at today's type size, before the sizes
        if geometry and snap.maximized:
            w.showMaximized()
        elif geometry and not getattr(w, "presenting", False):
            w.resize(*snap.size)
            w.move(*snap.pos)
            for _ in range(20):  # leaving full screen settles asynchronously: wait for it
                QApplication.processEvents()
                if (w.width(), w.height()) == snap.size:
                    break
        for d in snap.docks:
            d.panel.setVisible(d.visible)
        self.resize_as(snap)

    def resize_as(self, snap: Snapshot) -> None:
        """The docks on show now get the sizes, and each tab group the front tab, they had
        in ``snap`` (visibility is left as it is)."""
        w = self.window
        QApplication.processEvents()  # the docks in the layout before sizing them
        was = {d.panel: d for d in snap.docks if d.visible}
        shown = [was[p] for p in w.panels if p in was and p.isVisible() and not p.isFloating()]
        placed: set = set()
        reps = []
        for d in shown:  # one size per tab group: its front tab's (the others' are stale)
            if d.panel in placed:
                continue
            group = [d] + [e for e in shown if e.panel in w.tabifiedDockWidgets(d.panel)]
            placed.update(e.panel for e in group)
            reps.append(next((e for e in group if e.panel.windowTitle() in snap.front), d))
        # heights first: sizing the bottom area re-spreads the width beside it, not the
        # other way round
        reps.sort(key=lambda e: w.dockWidgetArea(e.panel) in _SIDES)
        for _ in range(2):
            for rep in reps:
                self._resize_dock(rep)
        for title in snap.front:
            for d in shown:
                if d.panel.windowTitle() == title:
                    d.panel.raise_()
        self.polish_tabs()

    def _resize_dock(self, place: DockPlace) -> None:
        """Give a dock the size it had: the size ``resizeDocks`` takes is its area's (a tab
        bar, a separator included), so measure and correct once."""
        w = self.window
        side = w.dockWidgetArea(place.panel) in _SIDES
        orientation = Qt.Horizontal if side else Qt.Vertical
        target = place.width if side else place.height
        size = target
        for _ in range(3):
            w.resizeDocks([place.panel], [size], orientation)
            QApplication.processEvents()
            now = place.panel.width() if side else place.panel.height()
            if now == target:
                return
            size += target - now

    # ------------------------------------------------------------ first fit
    def first_fit(self) -> None:
        """The right-hand docks as narrow as their content allows, the profile dock (if a
        lesson opened it) a share of the height; the views get the rest.

        In a window of :data:`WIDE` pixels or more the width is the widest
        content among the right-hand panels, the closed ones included (the
        inspector): opening one later does not narrow the views under the
        cursor that just clicked a pixel. A narrower window (a 1024x768
        projector) gives the views that room until the inspector is opened.
        """
        w = self.window
        right = [
            p for p in self._docked(Qt.RightDockWidgetArea) if p.isVisible() or w.width() >= WIDE
        ]
        bottom = [p for p in self._docked(Qt.BottomDockWidgetArea) if p.isVisible()]
        if bottom:  # the profile plot: less of a short window's height, the views need it
            w.resizeDocks(bottom, [bottom_height(w.height())] * len(bottom), Qt.Vertical)
        width = max((p.fit_width() for p in right), default=0)
        shown = [p for p in right if p.isVisible()]
        if shown:
            front = next((p for p in shown if not p.visibleRegion().isEmpty()), shown[0])
            self._resize_dock(DockPlace(front, True, width, front.height()))
        self.polish_tabs()

    def _docked(self, area) -> list:
        """The panels docked (not floating) in ``area``, shown or not."""
        w = self.window
        return [p for p in w.panels if not p.isFloating() and w.dockWidgetArea(p) == area]

    def polish_tabs(self) -> None:
        """Every dock tab bar: labels whole (no eliding), scrolling if need be (the look:
        :mod:`viewer.qt.theme`)."""
        for bar in self.window.findChildren(QTabBar):
            if bar.property("dock_tabs_polished"):
                continue
            bar.setElideMode(Qt.ElideNone)
            bar.setUsesScrollButtons(True)
            bar.setExpanding(False)
            bar.setProperty("dock_tabs_polished", True)

    def tab_labels(self) -> list[list[str]]:
        """The text of every visible dock tab bar (for tests and for the eye)."""
        return [
            [bar.tabText(i) for i in range(bar.count())]
            for bar in self.window.findChildren(QTabBar)
            if bar.isVisible()
        ]

    # ------------------------------------------------------------- F9 toggle
    def docked_panels(self) -> list:
        return [p for p in self.window.panels if p.isVisible()]

    def toggle_panels(self) -> bool:
        """Hide the control panels (Shading, Geometry, Lights, Lesson), or show again the
        ones hidden so; True if now shown.

        A tool's dock (the profile plot, the inspector) stays: on a small
        screen F9 leaves the views and the plot the lesson is about. With
        nothing to show again (every panel closed by hand), the control
        panels come back.
        """
        if self.hidden_by_user is None:
            shown = [p for p in self.docked_panels() if not p.on_demand]
            if shown:
                self._before_hiding = self.snapshot()
                self.hidden_by_user = shown
                for p in shown:
                    p.hide()
                return False
            self.hidden_by_user = [p for p in self.window.panels if not p.on_demand]
        for p in self.hidden_by_user:
            p.fit_width()
            p.show()
        self.hidden_by_user = None
        snap, self._before_hiding = self._before_hiding, None
        if snap is not None:
            self.resize_as(snap)  # back at their widths, not wherever Qt puts them
            QTimer.singleShot(0, lambda: self.resize_as(snap))  # and after the relayout
        self.polish_tabs()
        return True

    def panels_shown(self) -> bool:
        """Whether any control panel is on screen (the F9 action's check mark)."""
        return any(p.isVisible() and not p.on_demand for p in self.window.panels)
