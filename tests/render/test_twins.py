"""The serial twins (a cold start's first frames) draw what the parallel kernels draw."""

import numpy as np
import pytest

from viewer.assets import SCENES
from viewer.render import jit, raster
from viewer.render.analytic import render_analytic
from viewer.render.pipeline import Renderer
from viewer.scene import Scene, load_scene

LESSONS = sorted(p.stem for p in SCENES.glob("*.toml"))


@pytest.fixture
def kernels():
    """Switch between the parallel kernels and the twins; the parallel ones afterwards."""
    yield jit.use_serial_twins
    jit.use_serial_twins(False)


def _frames(scene: Scene) -> list[np.ndarray]:
    """Each shading model's frame and two light moves after it (Phong keeps, then reuses,
    each pixel's P and N), the G-buffer's depth and weights, and the ideal surface."""
    r = Renderer(scene)
    out = []
    for model in ("flat", "gouraud", "phong"):
        out.append(r.render(model).copy())
        for k in range(2):
            scene.update({"lights": [{"position": [1.0, 1.2 + 0.1 * k, 1.0]}]})
            out.append(r.render(model).copy())
    gb = r.frame.raster.gbuffer
    out += [gb.tri.copy(), gb.depth.copy(), gb.b1.copy(), gb.b2.copy()]
    # the ideal surface of one built-in (a scene of objects has none: render_analytic refuses)
    if not scene.config.objects and scene.config.mesh.source in ("sphere", "torus", "plane",
                                                                 "cylinder"):  # fmt: skip
        out += list(render_analytic(scene.config))
    return out


@pytest.mark.parametrize("name", LESSONS)
def test_the_twins_draw_every_lesson_as_the_parallel_kernels_do(name, kernels):
    drawn = {}
    for serial in (False, True):
        kernels(serial)
        drawn[serial] = _frames(load_scene(SCENES / f"{name}.toml"))
    assert len(drawn[True]) == len(drawn[False]) >= 13
    for parallel, twin in zip(drawn[False], drawn[True], strict=True):
        assert parallel.dtype == twin.dtype
        np.testing.assert_array_equal(twin, parallel)
    # not a pair of blank pictures: the Phong frame covers pixels
    phong = drawn[True][6]
    assert (phong != phong[0, 0]).any(axis=-1).sum() > 500


def test_a_mesh_cut_by_the_near_plane_and_seen_from_inside(kernels):
    # clipping makes new vertices; from inside the sphere, every face is a back face
    for position in ([0.0, 0.0, 1.05], [0.0, 0.3, 0.2]):
        drawn = {}
        for serial in (False, True):
            kernels(serial)
            scene = Scene({"camera": {"position": position}, "render": {"size": [96, 72]}})
            drawn[serial] = _frames(scene)
        for parallel, twin in zip(drawn[False], drawn[True], strict=True):
            np.testing.assert_array_equal(twin, parallel)


def test_the_textured_kernels_twins_draw_the_same_bytes(kernels):
    # the texture pass, a bump map per pixel and per vertex, a textured object beside one
    # without (the material table), mipmapped and in screen-space interpolation
    tables = [
        {"material": {"texture": "uv-grid", "bump": "bumps"}, "render": {"size": [96, 72]}},
        {"objects": [{"material": {"texture": "checker", "texture_filter": "bilinear"}},
                     {"mesh": {"source": "floor"}, "transform": {"translate": [0, -1, 0]}}],
         "camera": {"position": [0.0, 1.5, 5.0]},
         "render": {"size": [96, 72], "perspective_correct": False}},
    ]  # fmt: skip
    for table in tables:
        drawn = {}
        for serial in (False, True):
            kernels(serial)
            drawn[serial] = _frames(Scene(table))
        for parallel, twin in zip(drawn[False], drawn[True], strict=True):
            np.testing.assert_array_equal(twin, parallel)


def test_a_twin_calls_twins_and_is_compiled_without_parallel():
    fast, twin = raster._draw.dispatcher(serial=False), raster._draw.dispatcher(serial=True)
    assert fast.targetoptions["parallel"] and "parallel" not in twin.targetoptions
    # the raster kernel's twin calls the twins of the kernels it calls
    assert fast.py_func.__globals__["_raster"] is raster._raster.dispatcher(serial=False)
    assert twin.py_func.__globals__["_raster"] is raster._raster.dispatcher(serial=True)
    inner = raster._raster.dispatcher(serial=True).py_func.__globals__
    assert inner["_setup"] is raster._setup.dispatcher(serial=True)
    # each is cached apart: numba's cache is keyed by the function's name, not its options
    assert twin.py_func.__qualname__ == "_draw_serial_twin"
    assert fast.py_func.__qualname__ == "_draw"
