"""One composer of export pictures: the app's Export, the CLI and the lessons agree; the
difference view's colour scale is fixed by default, and the export uses the same."""

import numpy as np
import pytest
from PIL import Image

from tests.qt.helpers import settle
from viewer.__main__ import PANELS as CLI_PANELS
from viewer.__main__ import main
from viewer.analysis.panel import DIFF_SCALE, PANELS, diff_picture
from viewer.qt.export import EXPORT_PANELS, ExportDialog

SCENE = {
    "mesh": {"source": "sphere", "resolution": 16},
    "render": {"shading": "gouraud"},
    "view": {"reference_model": "vtk-gouraud"},
}


def test_every_composed_panel_is_offered_everywhere():
    assert set(CLI_PANELS) == set(PANELS)
    assert set(PANELS) <= {p for p, _text in EXPORT_PANELS}


def test_the_export_dialog_offers_the_triptych_first_in_the_triptych_mode(make_window, user_folder):
    w = make_window(mode="triptych")
    dlg = ExportDialog(w, w.export_folder(), "triptych")
    offered = [dlg.panel.itemData(i) for i in range(dlg.panel.count())]
    assert "triptych" in offered and dlg.panel.currentData() == "triptych"
    assert dlg.choice()[2].parent == user_folder
    assert "triptych" in dlg.choice()[2].name


@pytest.mark.parametrize("panel", ["diff", "side-by-side", "triptych"])
def test_the_cli_picture_equals_the_apps_export(make_window, tmp_path, panel):
    w = make_window(SCENE)
    app = w.export(tmp_path / "app.png", 1, panel)
    assert app is not None
    assert w.save_scene(tmp_path / "scene.toml")  # the size on screen and the reference model
    cli = tmp_path / "cli.png"
    assert main([str(tmp_path / "scene.toml"), "--screenshot", str(cli), "--panel", panel]) == 0
    a, b = (np.asarray(Image.open(p)) for p in (app, cli))
    assert a.shape == b.shape and np.array_equal(a, b)
    width, height = w.controller.scene.config.render.size
    if panel == "triptych":
        assert a.shape[:2] == (height, 3 * width + 2 * 4)  # three views, two separators
    if panel == "diff":
        assert a.shape[1] == width and a.shape[0] > height  # the legend and figures below


def test_the_difference_scale_is_fixed_by_default_and_shared_with_export(
    make_window, tmp_path, settings_path
):
    from viewer.qt.settings import Settings

    w = make_window(SCENE, mode="diff")
    page = w.page
    assert page.vmax == DIFF_SCALE == page.legend.legend.vmax
    assert page.scale_combo.currentData() == DIFF_SCALE
    text = page.figures.text()
    assert "max" in text and "px differ" in text and "fixed at ±16" in text
    heat16 = page.heat.image_array().copy()
    page.scale_combo.setCurrentIndex(page.scale_combo.findData(4.0))  # the user's choice
    settle(w)
    assert page.vmax == 4.0 and w.diff_scale == 4.0
    assert not np.array_equal(page.heat.image_array(), heat16)  # the same image, redrawn
    assert Settings(settings_path).get("diff/scale", 0.0, float) == 4.0  # remembered
    out = w.export(tmp_path / "diff4.png", 1, "diff")
    exported = np.asarray(Image.open(out))
    assert np.array_equal(exported, diff_picture(page.comparison, 4.0))
    # the heat map on screen is the exported one, pixel for pixel
    h = page.heat.image_array().shape[0]
    band = 4 * 2 + 15  # the caption's band over the top rows
    assert np.array_equal(exported[band:h], page.heat.image_array()[band:])
