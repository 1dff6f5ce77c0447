"""Helpers for the Qt tests: settling the scheduler, mouse drags in image coordinates, drops."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
from PySide6.QtCore import QMimeData, QPoint, QPointF, Qt, QUrl
from PySide6.QtGui import QDragEnterEvent, QDropEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication


def settle(window) -> None:
    """Process events until no frame or deferred render is pending."""
    for _ in range(200):
        QApplication.processEvents()
        if not window.scheduler.pending:
            QApplication.processEvents()
            if not window.scheduler.pending:
                return
        window.scheduler.flush()
    raise AssertionError("the scheduler never settled")


def software(window) -> np.ndarray:
    return np.array(window.page.viewports()[0].image_array())


def point(vp, x: float, y: float) -> QPoint:
    """The whole widget point whose image position is nearest (x, y), in the same pixel.

    A mouse event at integer widget point q reads the image at q mapped;
    rounding the mapped pixel centre fails on a tie (an image at a
    whole-pixel offset puts every centre at .5, and ``round`` goes to the
    even neighbour, the next pixel every other row), so the candidates
    around it are tried.
    """
    p = vp.from_image(x, y)
    best, best_d = None, None
    for qx in (math.floor(p.x()), math.floor(p.x()) + 1, math.floor(p.x()) - 1):
        for qy in (math.floor(p.y()), math.floor(p.y()) + 1, math.floor(p.y()) - 1):
            ix, iy = vp.to_image(QPointF(qx, qy))
            same = math.floor(ix) == math.floor(x) and math.floor(iy) == math.floor(y)
            d = (ix - x) ** 2 + (iy - y) ** 2 + (0.0 if same else 1e9)
            if best_d is None or d < best_d:
                best, best_d = QPoint(qx, qy), d
    return best


def drag(vp, start, end, steps=6, button=Qt.LeftButton, modifiers=Qt.NoModifier, each=None):
    """Press at ``start``, move in ``steps`` to ``end`` (widget points), release.

    ``each()`` is called after every move (e.g. to render the frame and check stats).
    """
    QTest.mousePress(vp, button, modifiers, start)
    for k in range(1, steps + 1):
        t = k / steps
        p = QPoint(round(start.x() + t * (end.x() - start.x())),
                   round(start.y() + t * (end.y() - start.y())))  # fmt: skip
        QTest.mouseMove(vp, p)
        if each is not None:
            each()
    QTest.mouseRelease(vp, button, modifiers, end)


def background_fraction(img: np.ndarray, background=(0, 0, 0)) -> float:
    return float(np.mean(np.all(img == np.asarray(background, np.uint8), axis=-1)))


def drop_file(window, path: Path) -> None:
    """Drag ``path`` from a file manager onto ``window`` and drop it (the enter is accepted)."""
    data = QMimeData()
    data.setUrls([QUrl.fromLocalFile(str(path))])
    with warnings.catch_warnings():  # Qt 6 marks the QPoint constructor deprecated
        warnings.simplefilter("ignore", DeprecationWarning)
        enter = QDragEnterEvent(QPoint(50, 50), Qt.CopyAction, data, Qt.LeftButton,
                                Qt.NoModifier)  # fmt: skip
    QApplication.sendEvent(window, enter)
    assert enter.isAccepted()
    drop = QDropEvent(QPointF(50, 50), Qt.CopyAction, data, Qt.LeftButton, Qt.NoModifier)
    QApplication.sendEvent(window, drop)
