"""The renderer's output is a snapshot: read-only, numbered, never changed by the tools."""

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.analysis.inspector import inspect, render_models
from viewer.analysis.profile import sample_line
from viewer.analysis.slopebreak import slope_breaks
from viewer.render.pipeline import Frame, Renderer

MODELS = ("flat", "gouraud", "phong")


def _renderer(shading="phong"):
    s = make_scene(mesh={"resolution": 12}, render={"size": [48, 40], "shading": shading})
    r = Renderer(s)
    r.render()
    return r


def _frame_state(f: Frame) -> tuple:
    return (f.serial, f.geometry_serial, f.shading, f.image.copy(), f.raster, f.view)


@pytest.mark.parametrize("current", MODELS)
@pytest.mark.parametrize("other", MODELS)
def test_shading_another_model_changes_nothing_the_renderer_shows(current, other):
    r = _renderer(current)
    r.scene.update({"lights": [{"position": [1.0, 2.0, 1.0]}]})
    r.render()  # a light move: Phong's second shade of this G-buffer keeps P and N
    frame, stats = r.frame, r.stats
    before = _frame_state(frame)

    shot = r.shade_as(other)

    assert r.frame is frame and r.stats is stats and r.stats == stats
    after = _frame_state(r.frame)
    assert after[:3] == before[:3] and after[4:] == before[4:]
    assert np.array_equal(after[3], before[3])
    assert shot.shading.value == other
    # the next render does exactly what it would have done without shade_as
    twin = _renderer(current)
    twin.scene.update({"lights": [{"position": [1.0, 2.0, 1.0]}]})
    twin.render()
    for renderer in (r, twin):
        renderer.scene.update({"lights": [{"position": [1.5, 2.0, 1.0]}]})
    img, img_twin = r.render(), twin.render()
    assert np.array_equal(img, img_twin)
    assert r.stats["stages_run"] == twin.stats["stages_run"] == ["shade"]
    assert r.stats["phong_geometry"] == twin.stats["phong_geometry"]


@pytest.mark.parametrize("other", MODELS)
def test_another_models_snapshot_is_that_models_render(other):
    r = _renderer("phong")
    shot = r.shade_as(other)
    fresh = _renderer(other)
    assert np.array_equal(shot.image, fresh.frame.image)
    assert shot.geometry_serial == r.frame.geometry_serial  # the same G-buffer
    assert shot.raster is r.frame.raster


def test_serials_increase_and_name_the_gbuffer():
    r = _renderer()
    first = r.frame
    assert first.serial > 0 and first.geometry_serial > 0
    r.scene.update({"lights": [{"position": [2.0, 1.0, 1.0]}]})
    r.render()
    light = r.frame
    assert light.serial > first.serial
    assert light.geometry_serial == first.geometry_serial  # shade only: the same G-buffer
    shot = r.shade_as("flat")
    assert shot.serial > light.serial and shot.geometry_serial == light.geometry_serial
    r.scene.update({"camera": {"position": [0.5, 1.0, 5.0]}})
    r.render()
    assert r.frame.serial > shot.serial
    assert r.frame.geometry_serial > light.geometry_serial  # a new G-buffer
    last = r.frame
    r.render()  # nothing changed: no new frame
    assert r.frame is last
    other = Renderer(r.scene)
    other.render()
    assert other.frame.serial > r.frame.serial  # one counter for every renderer


def test_before_the_first_render_the_frame_is_empty():
    r = Renderer(make_scene(render={"size": [16, 16]}))
    f = r.frame
    assert isinstance(f, Frame) and f.serial == f.geometry_serial == 0
    assert f.image is None and f.raster is None and f.shading is None


@pytest.mark.parametrize("shading", MODELS)
def test_snapshot_arrays_are_read_only(shading):
    r = _renderer(shading)
    for f in (r.frame, r.shade_as("gouraud" if shading != "gouraud" else "flat")):
        own = [f.image, *(f.vertex_colors or ()), f.tri_colors]
        for a in (a for a in own if a is not None):
            assert not a.flags.writeable
            with pytest.raises(ValueError, match="read-only"):
                a[...] = 0
    assert r.render() is r.frame.image
    with pytest.raises(AttributeError):
        r.frame.image = None  # frozen


def test_the_analysis_tools_leave_frame_and_stats_alone():
    r = _renderer("gouraud")
    frame, stats = r.frame, dict(r.stats)
    images = render_models(r, MODELS, "phong")
    inspect(r, 20, 20, "flat")
    sample_line(r, (0.1, 0.5), (0.9, 0.5), shading="phong", overlays=MODELS, fractions=True)
    slope_breaks(r, "phong", method="image")
    assert r.frame is frame and r.stats == stats
    assert np.array_equal(images["gouraud"], frame.image)
    assert images["phong"] is not frame.image and not images["phong"].flags.writeable
