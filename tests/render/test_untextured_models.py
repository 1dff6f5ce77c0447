"""Hybrid and fast Phong draw untextured scenes only, and say so instead of drawing wrong.

Their bound and their expansion are of the lighting alone. A texture or a
bump under either is refused with one line naming both keys: by the schema
(the scene is left as it was), by the renderer when another model is asked
for on a textured scene, and the profile leaves their curves out.
"""

from __future__ import annotations

import pytest

from tests.conftest import make_scene
from viewer.render.pipeline import Renderer
from viewer.scene import SceneError


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
@pytest.mark.parametrize("material", [{"texture": "checker"}, {"bump": "bumps"}])
def test_the_schema_refuses_a_texture_under_the_fast_models(model, material):
    s = make_scene(render={"size": [32, 24]}, material=material)
    before = s.config
    with pytest.raises(SceneError, match=rf"render\.shading = .{model}.: draws untextured"):
        s.update({"render": {"shading": model}})
    assert s.config is before


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_a_texture_added_under_a_fast_model_is_refused(model):
    s = make_scene(render={"size": [32, 24], "shading": model})
    with pytest.raises(SceneError, match=r"material\.texture = 'checker'"):
        s.update({"material": {"texture": "checker"}})


@pytest.mark.parametrize("model", ["hybrid", "fast-phong"])
def test_the_renderer_refuses_them_on_a_textured_scene(model):
    s = make_scene(render={"size": [32, 24]}, material={"texture": "checker"})
    r = Renderer(s)
    r.render()
    with pytest.raises(SceneError, match="untextured scenes only"):
        r.shade_as(model)
    with pytest.raises(SceneError, match="untextured scenes only"):
        r.render(model)


def test_displacement_is_geometry_and_allowed():
    s = make_scene(render={"size": [32, 24], "shading": "hybrid"},
                   material={"bump": "bumps", "displace": True})  # fmt: skip
    assert Renderer(s).render().shape == (24, 32, 3)
