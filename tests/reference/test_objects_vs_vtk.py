"""Scenes of several objects in the VTK reference: one actor per object, held to ours.

The tolerances are those of ``test_vs_software.py`` (Phong against VTK Phong:
interior max <= 1 level and mean <= 0.05, masks differing on <= 0.05 % of the
pixels; our Gouraud against true-gouraud: interior max <= 1).
"""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from tests.reference.test_vs_software import BG, SIZE, _compare
from viewer.assets import SCENES
from viewer.reference.plotter import ReferenceRenderer

TWO = {
    "camera": {"position": [0.0, 0.8, 6.0]},
    "lights": [{"position": [1.0, 2.0, 3.0]}, {"kind": "point", "position": [-2.0, 1.0, 4.0]}],
    "objects": [
        {"name": "ball", "mesh": {"resolution": 24},
         "transform": {"translate": [-0.5, 0.0, 0.8], "scale": [0.8, 0.8, 0.8]},
         "material": {"color": [0.9, 0.15, 0.1], "shininess": 12.0}},
        {"name": "ring", "mesh": {"source": "torus", "resolution": 32},
         "transform": {"translate": [0.7, 0.0, 0.0], "rotate": [70.0, 0.0, 0.0]},
         "material": {"color": [0.1, 0.3, 0.9], "specular": 0.8, "specular_color": [1, 0.8, 0.6]}},
        {"name": "floor", "mesh": {"source": "floor", "resolution": 8},
         "transform": {"translate": [0.0, -1.0, 0.0], "scale": [0.5, 1.0, 0.5]},
         "material": {"color": [0.7, 0.7, 0.6], "specular": 0.1}},
    ],
}  # fmt: skip


def scene(**render):
    return viewer.load_scene({**TWO, "render": {"size": SIZE, "background": BG, **render}})


def test_two_objects_in_phong_match_vtk_phong(tmp_path):
    s = scene(shading="phong")
    c, where = _compare(s, "phong", tmp_path, "objects-phong")
    assert c.inside.pixels > 5000
    assert c.inside.max <= 1 and c.inside.mean <= 0.05, where()
    assert c.coverage_fraction <= 0.0005, where()


def test_two_objects_in_gouraud_match_true_gouraud(tmp_path):
    s = scene(shading="gouraud")
    c, where = _compare(s, "true-gouraud", tmp_path, "objects-gouraud")
    assert c.inside.pixels > 5000
    assert c.inside.max <= 1, where()
    assert c.coverage_fraction <= 0.0005, where()


def test_the_cornell_box_matches_vtk_phong(tmp_path):
    s = viewer.load_scene(SCENES / "cornell-box.toml")
    s.update({"render": {"size": [120, 120], "background": BG}})
    c, where = _compare(s, "phong", tmp_path, "cornell-box")
    assert c.inside.pixels > 8000
    assert c.inside.max <= 1 and c.inside.mean <= 0.05, where()
    assert c.coverage_fraction <= 0.0005, where()


def test_one_actor_per_object_each_rebuilt_on_its_own():
    s = scene()
    r = ReferenceRenderer(s)
    try:
        r.render("phong")
        assert len(r._objects) == 3 and r.stats["rebuilds"] == 3
        s.update({"objects": [{}, {"transform": {"translate": [0.8, 0.0, 0.0]}}]})
        r.render("phong")
        assert r.stats["rebuilds"] == 4  # only the ring was rebuilt
        s.update({"objects": [{}, {"material": {"color": [0.0, 1.0, 0.0]}}]})
        r.render("phong")
        assert r.stats["rebuilds"] == 4 and r.stats["renders"] == 3
        s.remove_object(2)
        r.render("phong")
        assert len(r._objects) == 2 and len(r.plotter.renderer.actors) == 4
    finally:
        r.close()


@pytest.mark.parametrize("model", ["phong", "true-gouraud"])
def test_a_hidden_object_is_not_drawn_by_vtk(model):
    s = scene()
    s.update({"objects": [{}, {}, {"visible": False}]})
    only = viewer.load_scene({**s.to_dict(), "objects": s.to_dict()["objects"][:2]})
    a, b = ReferenceRenderer(s), ReferenceRenderer(only)
    try:
        assert np.array_equal(a.render(model), b.render(model))
    finally:
        a.close()
        b.close()
