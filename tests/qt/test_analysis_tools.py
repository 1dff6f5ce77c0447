"""Issue 5 in the app: the profile dock, the Profile and Inspect tools, the slope-break map,
the Mach-band view and the exports."""

import time

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtGui import QImage
from PySide6.QtTest import QTest

from tests.qt.helpers import drag, point, settle
from viewer.analysis.keys import scene_key
from viewer.qt.inspector.panel import InspectorPanel
from viewer.qt.profile.panel import ProfilePanel
from viewer.qt.viewport import qimage_to_array
from viewer.reference import reference_renderer

CYLINDER = {
    "mesh": {"source": "cylinder", "resolution": 12, "crease_angle": 60.0},
    "camera": {"position": [0.0, 0.0, 6.0]},
    "lights": [{"kind": "directional", "position": [1.0, 0.3, 0.7]}],
    "material": {"color": [0.8, 0.8, 0.8], "ambient": 0.05, "diffuse": 0.9, "specular": 0.0},
    "render": {"shading": "gouraud"},
    "view": {"mode": "side-by-side", "profile": [0.2, 0.5, 0.8, 0.5]},
}


def painted(vp) -> np.ndarray:
    return qimage_to_array(vp.grab().toImage().convertToFormat(QImage.Format_RGB888))


def curve_data(panel, shading="gouraud") -> np.ndarray:
    from viewer.scene.schema import Shading

    _x, y = panel.curves[Shading(shading)].getData()
    return np.array(y)


def test_the_profile_opens_placed_and_follows_a_light_drag(make_window, qtbot):
    w = make_window(CYLINDER)
    panel = w.panel(ProfilePanel)
    assert panel.isVisible() and panel.profile is not None  # view.profile: open and placed
    p = panel.profile
    assert p.n > 100 and len(p.edges) >= 6
    # edges at the vertical lines, the three models, and the perceived curve on show
    assert sum(line.isVisible() for line in panel.edge_lines.lines) == len(p.edges)
    assert {m.value for m in p.curves} == {"flat", "gouraud", "phong"}
    assert len(panel.perceived_curve.getData()[1]) == p.n
    before = curve_data(panel)
    np.testing.assert_array_equal(before, p.curves[p.shading].luminance)

    vp = w.page.primary()
    frames, curves = [], []

    def each():
        time.sleep(0.035)  # during a drag the plot follows at most every 30 ms
        if w.scheduler.flush_frame():
            frames.append(w.last_stats[0]["stages_run"])
            curves.append(curve_data(panel))
            # the analysis ran shade stages; the renderer's stats still describe the frame
            assert w.controller.renderer.stats["stages_run"] == frames[-1]

    c = vp.rect().center()
    updates = panel.updates
    drag(vp, c, c + QPoint(-90, 20), steps=5, modifiers=Qt.ControlModifier, each=each)
    settle(w)
    assert len(frames) == 5 and panel.updates - updates >= 5
    assert all(run == ["shade"] for run in frames)  # no raster: the G-buffer is reused
    for a, b in zip([before, *curves], curves, strict=False):
        assert not np.array_equal(a, b)  # the plot followed every frame of the drag
    # frames faster than that skip the plot, and it catches up once they stop
    drag(vp, c, c + QPoint(60, -10), steps=4, modifiers=Qt.ControlModifier,
         each=w.scheduler.flush_frame)  # fmt: skip
    qtbot.waitUntil(lambda: not w.scheduler.pending and not panel.catching_up)
    settle(w)
    np.testing.assert_array_equal(curve_data(panel), panel.profile.curves[p.shading].luminance)
    assert panel.sampled_scene_key == scene_key(w.controller.scene.config)


def test_the_profile_tool_draws_the_line_and_a_click_picks_a_scanline(make_window):
    w = make_window({"mesh": {"resolution": 24}, "render": {"shading": "gouraud"}})
    panel = w.panel(ProfilePanel)
    vp = w.page.primary()
    cam = w.controller.scene.config.camera
    QTest.keyClick(w, Qt.Key_P)
    assert w.tools.mode.tool == "profile" and panel.isVisible()
    settle(w)  # the dock opened under the views: they render smaller
    width, height = w.controller.scene.config.render.size
    a, b = (0.15 * width, 0.3 * height), (0.85 * width, 0.6 * height)
    drag(vp, point(vp, *a), point(vp, *b), steps=8)
    settle(w)
    assert w.controller.scene.config.camera == cam  # the drag drew, it did not orbit
    x0, y0, x1, y1 = w.tools.line.pixels()
    assert np.allclose([x0, y0, x1, y1], [*a, *b], atol=1.5)
    assert panel.profile is not None and panel.profile.n > 0.6 * width
    # the line is painted: along it the widget differs from the image under it
    shown, image = painted(vp), vp.image_array()
    differs = 0
    for t in np.linspace(0.05, 0.95, 40):
        x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        q = point(vp, x, y)
        differs += int(np.any(np.abs(shown[q.y(), q.x()].astype(int) - image[int(y), int(x)]) > 30))
    assert differs >= 36
    # one click: the scanline through that row, one sample per pixel
    q = point(vp, 0.5 * width, int(0.4 * height) + 0.5)
    row = int(vp.to_image(QPointF(q))[1])  # the row under the (whole-pixel) widget point
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, q)
    settle(w)
    prof = panel.profile
    assert prof.n == width and np.all(prof.row == row)
    QTest.keyClick(w, Qt.Key_Escape)
    assert w.tools.mode.tool == "navigate"


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_the_inspector_reproduces_the_rendered_pixel(make_window, shading):
    scene = {"mesh": {"resolution": 16}, "render": {"shading": shading}}
    scene["material"] = {"specular": 0.6, "shininess": 20.0}
    w = make_window(scene)
    panel = w.panel(InspectorPanel)
    vp, ref_vp = w.page.viewports()
    QTest.keyClick(w, Qt.Key_I)
    width, height = w.controller.scene.config.render.size
    x, y = int(0.45 * width), int(0.42 * height)
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, point(vp, x + 0.5, y + 0.5))
    settle(w)
    w.tools.flush()  # the reference pixel is read once the frame has settled
    insp = w.tools.inspector.inspection
    assert (insp.x, insp.y) == (x, y) and insp.covered and panel.isVisible()
    image = vp.image_array()
    np.testing.assert_array_equal(insp.rendered, image[y, x])
    assert np.max(np.abs(insp.color_8bit.astype(int) - image[y, x])) <= 1
    np.testing.assert_array_equal(insp.reference_pixel, ref_vp.image_array()[y, x])
    # the dock shows those values, side by side, and every row of the inspection
    sw_text = panel.swatches["software"][1].text()
    assert ", ".join(str(int(v)) for v in image[y, x]) in sw_text
    assert ", ".join(str(int(v)) for v in insp.reference_pixel) in panel.swatches["VTK"][1].text()
    assert "✓" in panel.notes.text()
    assert len(panel.value_items) == len(insp.as_rows())
    assert any(item.text(1) == f"{x}, {y}" for item in panel.value_items)
    if shading == "gouraud":
        how = panel.how.text()
        assert "Gouraud" in how and f"{insp.gouraud.weights[0]:.3f}" in how
    # the vectors are drawn at the pixel: the widget differs from the image around it
    shown = painted(vp)
    q = point(vp, x + 0.5, y + 0.5)
    patch = shown[q.y() - 30 : q.y() + 30, q.x() - 30 : q.x() + 30].astype(int)
    under = image[y - 30 : y + 30, x - 30 : x + 30].astype(int)
    assert np.mean(np.any(np.abs(patch - under) > 40, axis=-1)) > 0.03
    # a light drag re-evaluates the pinned pixel
    old = insp.pixel.lights[0].L.copy()
    w.controller.apply({"lights": [{"position": [-1.0, 1.0, 1.0]}]})
    settle(w)
    assert not np.allclose(w.tools.inspector.inspection.pixel.lights[0].L, old)


def test_a_click_in_the_reference_view_inspects_the_same_pixel(make_window):
    w = make_window({"mesh": {"resolution": 16}, "render": {"shading": "phong"}})
    _vp, ref_vp = w.page.viewports()
    w.tools.mode.set("inspect")
    width, height = w.controller.scene.config.render.size
    q = point(ref_vp, width // 2 + 0.5, height // 2 + 0.5)
    # the pixel under that point: the reference view may scale its image by a hair (one
    # pixel narrower than the software view), so not every pixel has a whole widget point
    x, y = ref_vp.pixel_at(QPointF(q))
    assert abs(x - width // 2) <= 1 and abs(y - height // 2) <= 1
    QTest.mouseClick(ref_vp, Qt.LeftButton, Qt.NoModifier, q)
    settle(w)
    w.tools.flush()
    insp = w.tools.inspector.inspection
    assert (insp.x, insp.y) == (x, y)
    assert np.max(np.abs(insp.rendered.astype(int) - insp.reference_pixel.astype(int))) <= 2


def test_a_page_without_the_reference_gets_its_vtk_pixel_with_no_new_frame(make_window, qtbot):
    # the triptych shows no VTK image: the pixel is rendered once settled, even if no
    # frame follows the click (a click renders nothing)
    w = make_window({"mesh": {"resolution": 16}, "view": {"mode": "triptych"}})
    vp = w.page.viewports()[2]
    w.tools.mode.set("inspect")
    settle(w)
    w.tools.flush()  # nothing left for a timer to do: the frame before has settled
    frames = w.scheduler.frames
    width, height = w.controller.scene.config.render.size
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, point(vp, width // 2 + 0.5, height // 2))
    insp = w.tools.inspector.inspection
    assert insp is not None and insp.reference_pixel is None
    qtbot.waitUntil(lambda: insp.reference_pixel is not None, timeout=10000)
    assert w.scheduler.frames == frames
    ref = reference_renderer(w.controller.scene).render(w.controller.reference_model())
    assert np.array_equal(insp.reference_pixel, ref[insp.y, insp.x])


def test_the_triptych_compares_each_view_with_vtk_drawing_the_same_model(make_window, qtbot):
    # lesson 02 opens Gouraud in the triptych: a pixel of its Phong view is compared with
    # VTK's Phong, not with the scene's Gouraud reference (that was 207 levels "apart")
    w = make_window(
        {"mesh": {"resolution": 16}, "render": {"shading": "gouraud"}, "view": {"mode": "triptych"}}
    )
    vp = w.page.viewports()[2]
    w.tools.mode.set("inspect")
    settle(w)
    scene = w.controller.scene
    phong, gouraud = (reference_renderer(scene).render(m) for m in ("phong", "true-gouraud"))
    apart = np.abs(phong.astype(int) - gouraud.astype(int)).sum(axis=-1)
    y, x = np.unravel_index(np.argmax(apart), apart.shape)  # in the highlight
    assert apart[y, x] > 60
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, point(vp, x + 0.5, y + 0.5))
    insp = w.tools.inspector.inspection
    assert insp.shading.value == "phong" and (insp.x, insp.y) == (x, y)
    qtbot.waitUntil(lambda: insp.reference_pixel is not None, timeout=10000)
    assert np.array_equal(insp.reference_pixel, phong[y, x])
    assert np.max(np.abs(insp.rendered.astype(int) - insp.reference_pixel.astype(int))) <= 2


def test_the_slope_break_map_is_computed_after_the_frame_not_during_a_drag(make_window):
    w = make_window({**CYLINDER, "view": {"mode": "software"}})
    vp = w.page.primary()
    layer = w.tools.slope_breaks
    plain = painted(vp)
    QTest.keyClick(w, Qt.Key_K)
    assert "slope-breaks" in w.controller.scene.config.view.overlays
    assert w.actions_["slope_breaks"].isChecked()
    settle(w)
    w.tools.flush()
    assert layer.last_ms and not layer.stale()
    assert np.mean(np.any(painted(vp) != plain, axis=-1)) > 0.005  # the edges light up
    computed = dict(layer.last_ms)
    c = vp.rect().center()

    def each():
        w.scheduler.flush_frame()
        # the settle timer firing mid-drag, just after a move, must wait: touch()
        # dates the move now, so a slow frame on a loaded machine cannot make the
        # hand look at rest
        w.scheduler.touch()
        w.tools.settle_if_at_rest()
        assert layer.last_ms == computed

    drag(vp, c, c + QPoint(40, 0), steps=3, modifiers=Qt.ControlModifier, each=each)
    assert layer.stale()  # the light moved: the map is out of date ...
    settle(w)
    w.tools.flush()
    assert not layer.stale()  # ... until the hand rests


def test_exports_write_files(make_window, tmp_path):
    w = make_window(CYLINDER)
    png = w.panel(ProfilePanel).export_png(tmp_path / "profile.png")
    assert png is not None and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = QImage(str(png))
    assert img.width() >= 1.9 * w.panel(ProfilePanel).glw.width()
    csv = w.panel(ProfilePanel).export_csv(tmp_path / "profile.csv")
    text = csv.read_text()
    assert "gouraud_luminance" in text and "flat_perceived" in text and "edge_kind" in text
    w.tools.inspector.inspect(*[s // 2 for s in w.controller.scene.config.render.size])
    settle(w)
    out = w.panel(InspectorPanel).export_csv(tmp_path / "pixel.csv")
    assert out.read_text().startswith("group,quantity,value\n") and "N.L" in out.read_text()
    w.set_view_mode("machband")
    settle(w)
    files = w.page.export_csv(tmp_path)
    assert [f.name for f in files] == ["mach-stepped-strip.csv", "mach-ramp-plateau.csv"]
    assert w.page.export_png(tmp_path / "mach.png").stat().st_size > 1000
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".export-")]  # atomic
    for key in ("export_profile_png", "export_profile_csv", "export_inspection_csv"):
        assert key in w.actions_ and w.actions_[key] in w.menuBar().actions()[0].menu().actions()


def test_the_mach_band_view_shows_both_stimuli_and_their_bands(make_window):
    w = make_window(mode="machband")
    page = w.page
    strip, ramp = page.viewports()
    assert strip.image_size() == strip.render_size()  # drawn 1:1
    s_img, r_img = strip.image_array(), ramp.image_array()
    assert len(np.unique(s_img[0, :, 0])) == page.steps.value()
    assert len(np.unique(r_img[0, :, 0])) > 50
    x, lum = page.ramp.lum.getData()
    _x, per = page.ramp.per.getData()
    np.testing.assert_array_equal(lum, page.ramp.stimulus.luminance)
    xa, xb = page.ramp.stimulus.features
    assert per[(x > xb) & (x < xb + 40)].max() > lum.max() + 1.0  # the bright band
    assert per[(x > xa - 40) & (x < xa)].min() < lum.min() - 1.0  # the dark band

    # a wider inhibition widens the bands
    def band_width(p):
        return int(np.count_nonzero(p[x > xb] > lum.max() + 0.5))

    narrow = band_width(per)
    w.tools.perception.set(surround=20.0)
    _x, wide = page.ramp.per.getData()
    assert band_width(wide) > narrow
