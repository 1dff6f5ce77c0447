"""Issue 20 in the app: hybrid and fast Phong in the panel, the keys, the menus, the quad
view, the reference's caption, the profile, the inspector and the hybrid-methods overlay."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage
from PySide6.QtTest import QTest

from tests.qt.helpers import point, settle, software
from viewer.qt.hybridmap import INTERPOLATED, PER_PIXEL, methods
from viewer.qt.inspector.panel import InspectorPanel
from viewer.qt.panels.shading import ShadingPanel
from viewer.qt.profile.panel import ProfilePanel
from viewer.qt.viewport import qimage_to_array
from viewer.render.bounds import THRESHOLD
from viewer.render.pipeline import Renderer
from viewer.scene import Scene
from viewer.scene.schema import Shading

TORUS = {
    "mesh": {"source": "torus", "resolution": 40},
    "material": {"specular": 0.6, "shininess": 24.0},
    "render": {"size": [320, 240]},
}


def painted(vp) -> np.ndarray:
    return qimage_to_array(vp.grab().toImage().convertToFormat(QImage.Format_RGB888))


def test_keys_4_and_5_the_panel_and_the_menu_choose_hybrid_and_fast_phong(make_window):
    w = make_window(TORUS)
    w.page.viewports()[0].setFocus()
    panel = w.panel(ShadingPanel)
    for key, model in ((Qt.Key_4, Shading.HYBRID), (Qt.Key_5, Shading.FAST_PHONG)):
        QTest.keyClick(w, key)
        settle(w)
        assert w.controller.scene.config.render.shading is model
        assert panel.shading_buttons[model].isChecked()
        assert w.actions_[model.value].isChecked()
        want = Renderer(Scene(w.controller.scene.to_dict())).render(model)
        np.testing.assert_array_equal(software(w), want)
        # VTK has neither model: the reference is Phong, and its caption says so
        ref = w.page.viewports()[1]
        assert "Phong" in ref.label and "exact per-pixel Phong" in ref.caption
        assert model.label in w.page.viewports()[0].label
    panel.shading_buttons[Shading.PHONG].click()
    assert w.controller.scene.config.render.shading is Shading.PHONG
    panel.shading_buttons[Shading.HYBRID].click()
    assert w.controller.scene.config.render.shading is Shading.HYBRID
    shading_menu = next(a.menu() for a in w.menuBar().actions() if "Shading" in a.text())
    texts = [a.text() for a in shading_menu.actions()]
    assert any("ybrid" in t for t in texts) and any("Fast Phong" in t for t in texts)


def test_the_quad_view_draws_phong_and_its_three_approximations(make_window):
    w = make_window(TORUS)
    QTest.keyClick(w, Qt.Key_8, Qt.ControlModifier)
    settle(w)
    assert w.mode == "quad"
    vps = w.page.viewports()
    shown = [vp.shading for vp in vps]
    assert shown == [Shading.GOURAUD, Shading.PHONG, Shading.HYBRID, Shading.FAST_PHONG]
    r = w.controller.renderer
    for vp in vps:
        np.testing.assert_array_equal(vp.image_array(), r.shade_as(vp.shading).image)
    assert "screen-space" in vps[3].label  # the 1986 expansion ignores perspective
    phong = vps[1].image_array().astype(int)
    covered = r.frame.raster.gbuffer.tri >= 0
    assert np.abs(vps[2].image_array().astype(int) - phong)[covered].max() <= 1
    # hybrid's methods tint the hybrid view only: the others stay to be compared
    before = [painted(vp) for vp in vps]
    w.tools.hybrid_methods.toggle(True)
    settle(w)
    after = [painted(vp) for vp in vps]
    changed = [bool(np.any(a != b)) for a, b in zip(after, before, strict=True)]
    assert changed == [False, False, True, False]


def test_the_hybrid_methods_overlay_tints_each_triangle_by_its_method(make_window, qtbot):
    scene = dict(TORUS, render={**TORUS["render"], "shading": "hybrid"})
    w = make_window({**scene, "view": {"mode": "software"}})
    layer = w.tools.hybrid_methods
    vp = w.page.viewports()[0]
    plain = painted(vp)
    QTest.keyClick(w, Qt.Key_M)  # View > Hybrid's methods
    settle(w)
    assert "hybrid-methods" in w.controller.scene.config.view.overlays
    assert layer.enabled and w.actions_["hybrid_methods"].isChecked()
    f = w.controller.renderer.frame
    levels, reasons = f.bounds
    tri = f.raster.gbuffer.tri
    covered = tri >= 0
    m = layer.method_map()
    assert np.array_equal(m[covered], methods(levels, reasons)[tri[covered]])
    assert np.all(m[~covered] == -1)
    assert np.array_equal(m[covered] == INTERPOLATED, levels[tri[covered]] < THRESHOLD)
    assert {INTERPOLATED, PER_PIXEL} <= set(np.unique(m[covered]).tolist())
    # the legend's shares: of the covered pixels, the interpolated ones are the shade stage's
    assert layer.shares.sum() == pytest.approx(1.0)
    assert layer.shares[INTERPOLATED] * covered.sum() == pytest.approx(
        f.shade_counts["pixels_interpolated"]
    )
    tinted = painted(vp)
    assert np.mean(np.any(tinted != plain, axis=-1)) > 0.1  # the tints are on screen
    np.testing.assert_array_equal(software(w), vp.image_array())  # and not in the image
    # with Phong on show, the tints are what hybrid would choose on the same G-buffer
    w.controller.apply({"render": {"shading": "phong"}})
    settle(w)
    again = layer.method_map()
    assert np.array_equal(again, m)
    w.controller.apply({"render": {"shading": "hybrid"}})
    QTest.keyClick(w, Qt.Key_M)
    settle(w)
    assert "hybrid-methods" not in w.controller.scene.config.view.overlays
    np.testing.assert_array_equal(painted(vp), plain)


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_the_inspector_dock_says_how_the_pixel_was_drawn(make_window, model):
    scene = dict(TORUS, render={**TORUS["render"], "shading": model})
    w = make_window(scene)
    panel = w.panel(InspectorPanel)
    vp = w.page.viewports()[0]
    QTest.keyClick(w, Qt.Key_I)
    rows, cols = np.nonzero(w.controller.renderer.frame.raster.gbuffer.tri >= 0)
    y, x = int(rows[rows.size // 3]), int(cols[rows.size // 3])
    QTest.mouseClick(vp, Qt.LeftButton, Qt.NoModifier, point(vp, x + 0.5, y + 0.5))
    settle(w)
    insp = w.tools.inspector.inspection
    assert insp.covered and insp.shading.value == model
    assert np.abs(insp.color_8bit.astype(int) - vp.image_array()[y, x]).max() <= 1
    how = panel.how.text()
    assert len(panel.value_items) == len(insp.as_rows())
    if model == "hybrid":
        assert "Hybrid" in how and insp.hybrid.method in how and insp.hybrid.why in how
    else:
        assert "Fast Phong" in how and "forward differences" in how
    assert Shading(model).label in panel.header.text()


def test_the_profile_offers_both_models_off_by_default(make_window):
    scene = dict(TORUS, view={"mode": "side-by-side", "profile": [0.1, 0.45, 0.9, 0.45]})
    w = make_window(scene)
    panel = w.panel(ProfilePanel)
    settle(w)
    assert not panel.models[Shading.HYBRID].isChecked()
    assert not panel.models[Shading.FAST_PHONG].isChecked()
    assert set(panel.profile.curves) == {Shading.FLAT, Shading.GOURAUD, Shading.PHONG}
    panel.models[Shading.HYBRID].setChecked(True)
    panel.models[Shading.FAST_PHONG].setChecked(True)
    panel.refresh(force=True)
    settle(w)
    curves = panel.profile.curves
    assert Shading.HYBRID in curves and Shading.FAST_PHONG in curves
    hybrid, phong = curves[Shading.HYBRID].values(), curves[Shading.PHONG].values()
    inside = np.isfinite(phong) & np.isfinite(hybrid)
    assert inside.sum() > 50 and np.nanmax(np.abs(hybrid - phong)[inside]) <= 1.5
    assert panel.models[Shading.FAST_PHONG].text() == "Fast Phong"
