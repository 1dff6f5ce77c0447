"""Against the ideal surface: errors fall with the edge length h as the lecture says.

Phong shading interpolates the normal, whose error is O(h^2) on a smooth
surface, so its image error falls about with h^2; flat shading uses one
normal per facet, an O(h) error. Measured here (RMSE in 8-bit levels over
interior pixels, 200x200, sphere resolution 8 to 32):

    phong  7.7  3.0  1.8  0.9  0.6     slope 1.86
    flat  28.9 14.2 12.1  7.9  6.1     slope 1.08
"""

import itertools

import numpy as np
import pytest

from tests.conftest import make_scene
from viewer.render.analytic import render_analytic
from viewer.render.pipeline import Renderer

RESOLUTIONS = np.array([8, 12, 16, 24, 32])


def interior(mask):
    out = mask.copy()
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            out &= np.roll(np.roll(mask, dr, 0), dc, 1)
    return out


def rmse_against_ideal(shading, resolution):
    s = make_scene(
        mesh={"resolution": int(resolution)},
        camera={"position": [0.0, 1.0, 4.5]},
        material={"specular": 0.3, "shininess": 10.0},
        render={"size": [200, 200], "shading": shading},
    )
    img = Renderer(s).render().astype(float)
    ideal, mask = render_analytic(s)
    inner = interior(mask) & interior(img.sum(axis=2) > 0)
    return float(np.sqrt(((img[inner] - ideal[inner]) ** 2).mean()))


@pytest.mark.parametrize(("shading", "lo", "hi"), [("phong", 1.5, 2.5), ("flat", 0.7, 1.4)])
def test_error_falls_with_the_expected_power_of_the_edge_length(shading, lo, hi):
    errors = [rmse_against_ideal(shading, r) for r in RESOLUTIONS]
    assert all(a > b for a, b in itertools.pairwise(errors)), errors
    slope = np.polyfit(np.log(1.0 / RESOLUTIONS), np.log(errors), 1)[0]
    assert lo <= slope <= hi, (slope, errors)


def test_phong_is_closer_than_gouraud_which_is_closer_than_flat():
    for r in (8, 16, 32):
        assert rmse_against_ideal("phong", r) < rmse_against_ideal("gouraud", r)
        assert rmse_against_ideal("gouraud", r) < rmse_against_ideal("flat", r)
