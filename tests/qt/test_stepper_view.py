"""The scan-conversion stepper view: its pixels are the renderer's, keys step, vertices drag.

The acceptance test renders the stepper's triangle with the software
renderer (screen-space interpolation: a parallel camera with one world unit
per pixel, as :func:`viewer.analysis.stepper.view_positions` describes) and
compares the colours the board fills its cells with, and what it paints
there, to the rendered pixels: within 1 level (the renderer's float32
against the stepper's float64, a value within 1e-6 of a rounding boundary).
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest

import viewer
from tests.conftest import write_obj
from tests.qt.helpers import settle
from viewer.analysis.stepper import view_positions
from viewer.analysis.stepper_setup import GRID
from viewer.qt.stepper.canvas import StepperCanvas

# lights in camera coordinates; the point light reaches the stepper as a directional
# light (from the focal point towards it), which the one-triangle scene is given
LIGHTING = {
    "lights": [
        {"kind": "directional", "position": [0.3, 0.5, 1.0], "follow_camera": True},
        {"kind": "point", "position": [4.0, 3.0, 2.0], "color": [0.7, 0.8, 1.0],
         "follow_camera": True},
    ],
    "material": {"color": [0.8, 0.45, 0.25], "ambient": 0.1, "diffuse": 0.7,
                 "specular": 0.6, "shininess": 12.0},
}  # fmt: skip
DEPTH = 5.0  # view_positions' default: the camera is this far in front of the triangle


def stepper_window(make_window, shading="gouraud"):
    w = make_window({**LIGHTING, "render": {"shading": shading}, "view": {"mode": "software"}})
    w.set_view_mode("stepper")
    settle(w)
    assert w.mode == "stepper"
    return w, w.page


def lights_of(conv) -> list[dict]:
    """The stepper's view-space lights as scene lights (directional, in camera coordinates)."""
    lights = conv.lighting.lights
    assert (lights.kind == 0).all()  # the point light came in as a directional one
    return [
        {"kind": "directional", "position": vec.tolist(), "focal_point": [0.0, 0.0, 0.0],
         "color": color.tolist(), "follow_camera": True}
        for vec, color in zip(lights.vec, lights.color, strict=True)
    ]  # fmt: skip


def rendered(tmp_path, conv, shading):
    """The software renderer's image of the stepper's triangle, and its coverage."""
    world = view_positions(conv.screen, GRID, DEPTH) + np.array([0.0, 0.0, DEPTH])
    order = [0, 1, 2]
    if np.cross(world[1] - world[0], world[2] - world[0])[2] < 0:
        order = [0, 2, 1]  # counter-clockwise from the camera: front facing, no flip
    path = write_obj(tmp_path / "tri.obj", world[order], [[0, 1, 2]], conv.normals[order])
    w, h = GRID
    scene = viewer.load_scene(
        {
            "mesh": {"source": str(path), "normals": "file"},
            "camera": {"position": [0.0, 0.0, DEPTH], "projection": "parallel",
                       "parallel_scale": h / 2.0, "clipping_range": [0.1, 20.0]},
            "lights": lights_of(conv),
            "material": LIGHTING["material"],
            "render": {"shading": shading, "perspective_correct": False, "size": [w, h]},
        }
    )  # fmt: skip
    r = viewer.Renderer(scene)
    img = r.render().astype(int)
    return img, r.frame.raster.gbuffer.mask


def painted_cells(canvas: StepperCanvas, conv) -> tuple[np.ndarray, np.ndarray]:
    """The painted colour at a point of each cell clear of lines, labels and dots; and where."""
    shot = canvas.image_array().astype(int)
    w, h = conv.grid
    out = np.full((h, w, 3), -1)
    ok = np.zeros((h, w), dtype=bool)
    a, b, c = conv.corners
    for row in range(h):
        for col in range(w):
            x, y = col + 0.25, row + 0.72  # off the centre dot, the grid lines
            d = min(_distance((x, y), p, q) for p, q in ((a, b), (b, c), (c, a)))
            if d < 0.2:
                continue  # the triangle's outline passes there
            pt = canvas.from_grid(x, y)
            out[row, col] = shot[round(pt.y()), round(pt.x())]
            ok[row, col] = True
    return out, ok


def _distance(pt, p, q) -> float:
    pt, p, q = (np.asarray(v, dtype=float) for v in (pt, p, q))
    t = np.clip(np.dot(pt - p, q - p) / np.dot(q - p, q - p), 0.0, 1.0)
    return float(np.linalg.norm(pt - (p + t * (q - p))))


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_the_final_grid_is_the_renderers_image(make_window, tmp_path, shading):
    _, page = stepper_window(make_window, shading)
    page.last()
    conv = page.conv
    assert conv.shading.value == shading
    img, mask = rendered(tmp_path, conv, shading)
    assert mask.sum() > 60  # a real triangle, not a sliver
    cells = page.canvas.cell_colors()
    assert np.array_equal(cells[..., 0] >= 0, mask), "the board covers other pixels"
    assert np.abs(cells - img)[mask].max() <= 1
    assert len(np.unique(img[mask], axis=0)) > 20  # shaded, not one colour
    # and the widget shows those colours: painted cells within 1 level too
    painted, clear = painted_cells(page.canvas, conv)
    sel = mask & clear
    assert sel.sum() > 0.7 * mask.sum()
    assert np.abs(painted - img)[sel].max() <= 1


def test_phong_finds_the_highlight_gouraud_misses(make_window, tmp_path):
    """The sphere patch puts the mirror direction inside the triangle, away from its vertices."""
    w, page = stepper_window(make_window, "gouraud")
    page.last()
    gouraud = page.canvas.cell_colors()
    QTest.keyClick(page.canvas, Qt.Key_G)
    settle(w)
    assert page.conv.shading.value == "phong"
    assert page.k == len(page.conv.steps) - 1  # still at the end
    phong = page.canvas.cell_colors()
    mask = page.conv.mask
    assert phong[mask].sum(axis=1).max() > gouraud[mask].sum(axis=1).max() + 60


def test_keys_step_forwards_and_backwards(make_window):
    _, page = stepper_window(make_window)
    canvas = page.canvas
    assert page.k == 0 and "vertex 1" in page.step_text.text()
    QTest.keyClick(canvas, Qt.Key_Right)
    assert page.k == 1 and "vertex 2" in page.step_text.text()
    for _ in range(3):
        QTest.keyClick(canvas, Qt.Key_Right)
    s = page.conv.steps[page.k]
    assert (s.kind, s.side) == ("edge", "Q")  # vertices, then P, then Q of the first scanline
    assert "Q" in page.step_text.text() and "Step <b>5</b>" in page.counter.text()
    QTest.keyClick(canvas, Qt.Key_Left)
    assert page.k == 3 and page.conv.steps[3].side == "P"
    QTest.keyClick(canvas, Qt.Key_End)
    assert page.k == len(page.conv.steps) - 1
    assert page.canvas.cell_colors()[page.conv.mask].min() >= 0  # every pixel written
    QTest.keyClick(canvas, Qt.Key_Home)
    assert page.k == 0 and page.canvas.cell_colors().max() < 0  # none yet
    QTest.keyClick(canvas, Qt.Key_Down)
    first_row = page.conv.steps[page.k].row
    assert page.conv.steps[page.k].kind == "edge" and first_row >= 0
    QTest.keyClick(canvas, Qt.Key_Down)
    assert page.conv.steps[page.k].row == first_row + 1
    QTest.keyClick(canvas, Qt.Key_Up)
    assert page.conv.steps[page.k].row == first_row
    # Space plays (a timer steps on), Space again pauses
    k = page.k
    QTest.keyClick(canvas, Qt.Key_Space)
    assert page.timer.isActive()
    for _ in range(50):  # 8 steps per second; wait for one, however busy the machine
        QTest.qWait(100)
        if page.k > k:
            break
    QTest.keyClick(canvas, Qt.Key_Space)
    assert not page.timer.isActive() and page.k > k


def test_dragging_a_vertex_rebuilds_and_keeps_the_place(make_window):
    _, page = stepper_window(make_window)
    # stand on a pixel in the middle of the triangle
    k = next(j for j, s in enumerate(page.conv.steps) if s.kind == "pixel" and s.row == 8)
    page.show_step(k)
    before = page.conv
    row, col = before.steps[k].row, before.steps[k].col
    canvas = page.canvas
    start = canvas.from_grid(*before.screen[1])
    end = canvas.from_grid(before.screen[1][0] + 1.5, before.screen[1][1] + 2.0)
    QTest.mousePress(canvas, Qt.LeftButton, Qt.NoModifier, start.toPoint())
    for t in (0.3, 0.6, 1.0):
        QTest.mouseMove(canvas, (start + t * (end - start)).toPoint())
    QTest.mouseRelease(canvas, Qt.LeftButton, Qt.NoModifier, end.toPoint())
    after = page.conv
    assert after is not before
    moved = canvas.to_grid(end)
    assert np.allclose(after.screen[1], moved, atol=1 / 16 + 1e-9)  # on the 1/16 snap
    assert np.array_equal(after.screen[[0, 2]], before.screen[[0, 2]])
    assert not np.array_equal(after.mask, before.mask)  # coverage recomputed
    assert len(after.steps) != len(before.steps)
    s = after.steps[page.k]
    assert (s.kind, s.row, s.col) == ("pixel", row, col)  # the same pixel, still covered
    assert canvas.conv is after


def test_the_stepper_follows_the_scene_and_leaves_it_alone(make_window):
    w, page = stepper_window(make_window)
    size = w.controller.scene.config.render.size
    page.last()
    dull = page.canvas.cell_colors()
    w.controller.apply({"material": {"color": [0.2, 0.8, 0.3]}})  # the Shading panel's colour
    settle(w)
    assert page.k == len(page.conv.steps) - 1
    green = page.canvas.cell_colors()
    assert green[..., 1].max() > dull[..., 1].max()
    assert w.controller.scene.config.render.size == size  # the stepper asks for no size
    assert w.actions_["mode:stepper"].isChecked()


def test_a_point_light_shines_from_where_it_stands(make_window):
    """Relative to the focal point, in view space: the board is far larger than the scene."""
    _, page = stepper_window(make_window)
    lights = page.lighting.lights
    focal = np.array([0.0, 0.0, -5.0])  # the default camera, 5 units from its focal point
    expected = np.array([4.0, 3.0, 2.0]) - focal
    assert np.allclose(lights.vec[1], expected / np.linalg.norm(expected))
    assert np.allclose(lights.vec[0], np.array([0.3, 0.5, 1.0]) / np.linalg.norm([0.3, 0.5, 1.0]))


def test_g_switches_the_stepper_alone(make_window):
    """G in the stepper steps the other model; the main window's shading model stays."""
    w, page = stepper_window(make_window, "gouraud")
    scene_model = w.controller.scene.config.render.shading
    changed = []
    w.controller.changed.connect(changed.append)
    for expected in ("phong", "gouraud", "phong"):
        QTest.keyClick(page.canvas, Qt.Key_G)
        settle(w)
        assert page.conv.shading.value == expected
        assert page.model_button.text().startswith(expected.capitalize())
        assert w.controller.scene.config.render.shading is scene_model
    assert w.actions_["gouraud"].isChecked()  # the menus still show the scene's model
    assert changed == []  # the scene was not touched at all
    # choosing a model for the scene (the Shading panel, keys 1-3) is followed again
    w.controller.apply({"render": {"shading": "gouraud"}})  # no change: G's choice stays
    settle(w)
    assert page.conv.shading.value == "phong"
    w.controller.apply({"render": {"shading": "flat"}})
    settle(w)
    assert page.conv.shading.value == "gouraud"  # flat is stepped as Gouraud
    w.controller.apply({"render": {"shading": "phong"}})
    settle(w)
    assert page.conv.shading.value == "phong"
