"""Every panel control changes the model as it says, and the image when it must."""

import numpy as np
import pytest
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QApplication, QColorDialog

from tests.qt.helpers import settle, software
from viewer.qt.panels import GeometryPanel, LightsPanel, ShadingPanel
from viewer.scene.schema import (
    Illumination,
    LightKind,
    NormalMatrix,
    NormalsMode,
    NormalWeighting,
    Projection,
    Shading,
)

BLUE = QColor(0, 128, 255)


@pytest.fixture(autouse=True)
def colour_dialog(monkeypatch):
    """The colour dialog answers at once with BLUE."""
    monkeypatch.setattr(QColorDialog, "getColor", staticmethod(lambda *a, **k: QColor(BLUE)))


def shading(w):
    return w.panel(ShadingPanel)


def geometry(w):
    return w.panel(GeometryPanel)


def lights(w):
    return w.panel(LightsPanel)


def choose(combo, value):
    """Pick an entry of a combo box as a user does (activated is emitted)."""
    i = combo.findData(value)
    assert i >= 0, value
    combo.setCurrentIndex(i)
    combo.activated.emit(i)


def slide(labeled, value):
    labeled.spin.setValue(value)  # the exact box; the slider follows


blue = pytest.approx((0.0, 128 / 255, 1.0), abs=1e-3)

# (id, action on the window, check on the new config, the rendered image changes)
CONTROLS = [
    ("flat", lambda w: shading(w).shading_buttons[Shading.FLAT].click(),
     lambda c: c.render.shading is Shading.FLAT, True),
    ("gouraud", lambda w: shading(w).shading_buttons[Shading.GOURAUD].click(),
     lambda c: c.render.shading is Shading.GOURAUD, True),
    ("blinn-phong", lambda w: choose(shading(w).illumination, "blinn-phong"),
     lambda c: c.render.illumination is Illumination.BLINN_PHONG, True),
    ("ambient-off", lambda w: shading(w).terms["ambient"].click(),
     lambda c: c.material.ambient == 0.0, True),
    ("specular-off", lambda w: shading(w).terms["specular"].click(),
     lambda c: c.material.specular == 0.0, True),
    ("kd", lambda w: slide(shading(w).sliders["diffuse"], 0.3),
     lambda c: c.material.diffuse == pytest.approx(0.3), True),
    ("ks", lambda w: slide(shading(w).sliders["specular"], 0.9),
     lambda c: c.material.specular == pytest.approx(0.9), True),
    ("shininess", lambda w: slide(shading(w).sliders["shininess"], 5.0),
     lambda c: c.material.shininess == pytest.approx(5.0), True),
    ("blinn-factor", lambda w: (choose(shading(w).illumination, "blinn-phong"),
                                slide(shading(w).sliders["blinn_factor"], 4.0)),
     lambda c: c.material.blinn_factor == pytest.approx(4.0), True),
    ("colour", lambda w: shading(w).color.click(), lambda c: c.material.color == blue, True),
    ("specular-colour", lambda w: shading(w).specular_color.click(),
     lambda c: c.material.specular_color == blue, True),
    ("background", lambda w: shading(w).background.click(),
     lambda c: c.render.background == blue, True),
    ("screen-space", lambda w: shading(w).perspective.click(),
     lambda c: not c.render.perspective_correct, True),
    ("culling", lambda w: shading(w).cull.click(), lambda c: c.render.cull_backfaces, False),
    ("parallel", lambda w: choose(shading(w).projection, "parallel"),
     lambda c: c.camera.projection is Projection.PARALLEL, True),
    ("parallel-key", lambda w: w.actions_["parallel"].trigger(),
     lambda c: c.camera.projection is Projection.PARALLEL, True),
    ("source", lambda w: choose(geometry(w).source, "torus"),
     lambda c: c.mesh.source == "torus", True),
    ("resolution", lambda w: slide(geometry(w).resolution, 9),
     lambda c: c.mesh.resolution == 9, True),
    ("crease", lambda w: slide(geometry(w).crease, 0.0),
     lambda c: c.mesh.crease_angle == 0.0, True),
    ("weighting", lambda w: choose(geometry(w).weighting, "area"),
     lambda c: c.mesh.normal_weighting is NormalWeighting.AREA, True),
    ("normals", lambda w: choose(geometry(w).mode, "analytic"),
     lambda c: c.mesh.normals is NormalsMode.ANALYTIC, True),
    # under a uniform scale M and its inverse transpose give the same directions
    ("normal-matrix", lambda w: choose(geometry(w).normal_matrix, "model"),
     lambda c: c.render.normal_matrix is NormalMatrix.MODEL, False),
    ("renormalise-off", lambda w: geometry(w).renormalize.click(),
     lambda c: not c.render.renormalize, True),
    ("scale", lambda w: geometry(w).scale.spins[0].setValue(1.6),
     lambda c: c.transform.scale == (1.6, 1.0, 1.0), True),
    ("rotate", lambda w: geometry(w).rotate.spins[1].setValue(30.0),
     lambda c: c.transform.rotate == (0.0, 30.0, 0.0), True),
    ("translate", lambda w: geometry(w).translate.spins[0].setValue(0.3),
     lambda c: c.transform.translate == (0.3, 0.0, 0.0), True),
    ("add-light", lambda w: lights(w).add_button.click(), lambda c: len(c.lights) == 2, True),
    ("light-kind", lambda w: choose(lights(w).kind, "point"),
     lambda c: c.lights[0].kind is LightKind.POINT, True),
    ("light-colour", lambda w: lights(w).color.click(), lambda c: c.lights[0].color == blue, True),
    ("intensity", lambda w: slide(lights(w).intensity, 0.4),
     lambda c: c.lights[0].intensity == pytest.approx(0.4), True),
    # a headlight keeps the light where it was: the frame changes, the picture does not
    ("follow-camera", lambda w: lights(w).follow.click(),
     lambda c: c.lights[0].follow_camera, False),
]  # fmt: skip


@pytest.mark.parametrize(("act", "check", "changes"), [c[1:] for c in CONTROLS],
                         ids=[c[0] for c in CONTROLS])  # fmt: skip
def test_each_control_changes_the_model_and_the_image(make_window, errors, act, check, changes):
    w = make_window({"mesh": {"resolution": 20}, "render": {"shading": "phong"}}, mode="software")
    before = software(w)
    act(w)
    settle(w)
    assert not errors
    assert check(w.controller.scene.config)
    after = software(w)
    if changes:
        assert not np.array_equal(before, after)
    else:
        diff = np.abs(before.astype(int) - after.astype(int))
        assert diff.max() <= 1  # the same picture (a rounding level at most)


def test_a_term_switched_back_on_gets_its_value_back(make_window):
    w = make_window({"material": {"ambient": 0.25}})
    box = shading(w).terms["ambient"]
    box.click()
    settle(w)
    assert w.controller.scene.config.material.ambient == 0.0
    assert not shading(w).sliders["ambient"].isEnabled()
    box.click()
    settle(w)
    assert w.controller.scene.config.material.ambient == 0.25


def test_remove_light_and_the_last_light_stays(make_window):
    w = make_window({"lights": [{}, {"position": [-1.0, 0.0, 1.0]}]})
    panel = lights(w)
    panel.list.setCurrentRow(1)
    assert w.controller.selected_light == 1
    panel.remove_button.click()
    settle(w)
    assert len(w.controller.scene.config.lights) == 1
    assert w.controller.selected_light == 0
    assert not panel.remove_button.isEnabled()


def test_overlays_draw_over_the_image_without_changing_it(make_window):
    from tests.qt.test_window import painted

    w = make_window()
    vp = w.page.viewports()[0]
    before, shown = software(w), painted(vp)
    geometry(w).vertex_normals.click()
    geometry(w).face_normals.click()
    shading(w).wireframe.click()
    QApplication.processEvents()
    assert w.controller.display.vertex_normals and w.controller.display.face_normals
    assert w.controller.display.wireframe
    assert np.array_equal(before, software(w))
    with_overlays = painted(vp)
    cyan = np.all(np.abs(with_overlays.astype(int) - [90, 215, 255]) <= 30, axis=-1)
    assert cyan.sum() > 100 and not np.array_equal(shown, with_overlays)
    # and on the reference: the normals share its camera
    assert "normals" in w.page.viewports()[1].overlay_names()


def test_a_rejected_value_shows_an_error_and_changes_nothing(make_window, errors):
    w = make_window()
    cfg = w.controller.scene.config
    choose(geometry(w).mode, "file")  # the built-in sphere has no normals in a file
    settle(w)
    assert errors and "mesh.normals" in errors[0][1]
    assert w.controller.scene.config == cfg
    assert geometry(w).mode.currentData() == "computed"  # the control shows the model again


def test_the_model_echoes_into_the_controls(make_window):
    w = make_window()
    w.controller.apply(
        {
            "render": {"shading": "gouraud", "illumination": "blinn-phong"},
            "material": {"shininess": 100.0, "diffuse": 0.4},
            "mesh": {"source": "cylinder", "crease_angle": 45.0},
            "lights": [{"intensity": 0.7}],
        }
    )
    settle(w)
    s, g, li = shading(w), geometry(w), lights(w)
    assert s.shading_buttons[Shading.GOURAUD].isChecked()
    assert s.illumination.currentData() == "blinn-phong"
    assert s.sliders["shininess"].value() == pytest.approx(100.0)
    assert s.sliders["diffuse"].value() == pytest.approx(0.4)
    assert g.source.currentData() == "cylinder" and g.crease.value() == pytest.approx(45.0)
    assert li.intensity.value() == pytest.approx(0.7)
    assert w.actions_["gouraud"].isChecked() and w.actions_["blinn"].isChecked()
    assert s.sliders["blinn_factor"].isEnabled()
    w.controller.apply(
        {
            "render": {"normal_matrix": "model", "renormalize": False},
            "material": {"blinn_factor": 3.5},
            "camera": {"projection": "parallel"},
        }
    )
    settle(w)
    assert g.normal_matrix.currentData() == "model" and not g.renormalize.isChecked()
    assert s.sliders["blinn_factor"].value() == pytest.approx(3.5)
    assert "3.5 × 100 = 350" in s.exponents.text()
    assert s.projection.currentData() == "parallel" and w.actions_["parallel"].isChecked()
