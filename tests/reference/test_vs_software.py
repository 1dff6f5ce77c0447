"""Our software renderer against the VTK reference, pixel for pixel.

Tolerances (issue 3): Phong shading with Phong illumination, interior
pixels max difference <= 1 level and mean <= 0.05, object masks differing
on <= 0.05 % of the pixels; true-gouraud against our gouraud and VTK flat
against our flat (directional light, ks = 0): interior max <= 1.

"Interior" excludes pixels within one pixel of a silhouette in either
image (:func:`viewer.analysis.metrics.interior_mask`). On a failure the
three images and the difference heatmap are written next to the test's
temporary folder and named in the message.
"""

import numpy as np
import pytest

import viewer
from viewer.analysis import compare, heatmap
from viewer.render.pipeline import render as render_software

SIZE = [160, 120]
BG = [0.05, 0.05, 0.1]  # not black: an ambient-lit object is never taken for background

PHONG_CASES = {
    "uv-sphere-20-directional": {"mesh": {"source": "sphere", "resolution": 20}},
    "torus-point-light": {
        "mesh": {"source": "torus", "resolution": 32},
        "camera": {"position": [0.0, 3.0, 5.0]},
        "lights": [{"kind": "point", "position": [2.0, 2.0, 3.0]}],
    },
    "teapot": {
        "mesh": {"source": "teapot", "resolution": 8},
        "camera": {"position": [1.0, 2.0, 4.2], "focal_point": [0.0, 0.1, 0.0]},
    },
    "cylinder-split-normals": {
        "mesh": {"source": "cylinder", "resolution": 16, "crease_angle": 60.0},
        "camera": {"position": [2.0, 3.0, 5.0]},
    },
    "tilted-plane-point-light": {
        "mesh": {"source": "plane", "resolution": 8},
        "transform": {"rotate": [-50.0, 0.0, 20.0]},
        "lights": [{"kind": "point", "position": [0.5, 1.0, 1.5]}],
        "material": {"shininess": 12.0},
    },
    "coloured-specular": {
        "mesh": {"source": "sphere", "resolution": 20},
        "material": {"specular_color": [0.2, 0.6, 1.0], "specular": 0.8, "shininess": 12.0},
        "lights": [{"color": [1.0, 0.85, 0.6], "intensity": 0.9}],
    },
    "off-axis-camera": {
        "mesh": {"source": "torus", "resolution": 24},
        "camera": {
            "position": [3.0, 2.5, 3.5],
            "focal_point": [0.2, -0.1, 0.0],
            "view_up": [0.1, 1.0, 0.0],
        },
    },
    "two-lights": {
        "mesh": {"source": "sphere", "resolution": 20},
        "lights": [
            {"position": [1.0, 1.0, 1.0]},
            {"kind": "point", "position": [-2.0, 0.5, 2.0], "color": [0.3, 0.5, 1.0]},
        ],
    },
    "follow-camera-point-light": {
        "mesh": {"source": "torus", "resolution": 24},
        "camera": {"position": [-2.0, 3.0, 4.0]},
        "lights": [{"kind": "point", "position": [1.0, 1.0, 0.0], "follow_camera": True}],
    },
    "parallel-projection-diffuse": {
        "mesh": {"source": "sphere", "resolution": 20},
        "camera": {"projection": "parallel", "parallel_scale": 1.2},
        "material": {"specular": 0.0},
    },
    # VTK lights parallel projections with V = normalize(-P_view), a viewer at the
    # camera position; the renderer does the same (it used (0, 0, 1) before: max 51)
    "parallel-projection-specular": {
        "mesh": {"source": "sphere", "resolution": 20},
        "camera": {"projection": "parallel", "parallel_scale": 1.2},
    },
}

GOURAUD_CASES = {
    "uv-sphere-20-directional": {"mesh": {"source": "sphere", "resolution": 20}},
    "torus-point-light": PHONG_CASES["torus-point-light"],
    "cylinder-split-normals": PHONG_CASES["cylinder-split-normals"],
}

FLAT_CASES = {
    "uv-sphere-20": {"mesh": {"source": "sphere", "resolution": 20}},
    "torus-off-axis": PHONG_CASES["off-axis-camera"],
    "cylinder-split-normals": PHONG_CASES["cylinder-split-normals"],
}


def _scene(case: dict, **render):
    data = {k: v for k, v in case.items()}
    data["render"] = {"size": SIZE, "background": BG, **case.get("render", {}), **render}
    return viewer.load_scene(data)


def _compare(scene, model, tmp_path, name):
    ours = render_software(scene)
    ref = viewer.render_reference(scene, model)
    c = compare(ours, ref, background=scene.config.render.background)
    print(f"{name}: {c.summary()}")  # the figures, with pytest -s or -rA

    def where() -> str:
        from PIL import Image

        out = tmp_path / f"{name}.png"
        diff = heatmap(c.signed, mask=c.mask_a | c.mask_b)
        Image.fromarray(np.hstack([ours, ref, diff])).save(out)
        return f"{c.summary()}; ours | reference | ours - reference in {out}"

    return c, where


@pytest.mark.parametrize("case", PHONG_CASES.values(), ids=PHONG_CASES.keys())
def test_phong_matches_vtk_phong(case, tmp_path, request):
    s = _scene(case, shading="phong", illumination="phong")
    c, where = _compare(s, "phong", tmp_path, request.node.callspec.id)
    assert c.inside.pixels > 1000, "the object should fill a good part of the frame"
    assert c.inside.max <= 1 and c.inside.mean <= 0.05, where()
    assert c.coverage_fraction <= 0.0005, where()


@pytest.mark.parametrize("case", GOURAUD_CASES.values(), ids=GOURAUD_CASES.keys())
def test_gouraud_matches_true_gouraud(case, tmp_path, request):
    s = _scene(case, shading="gouraud")
    c, where = _compare(s, "true-gouraud", tmp_path, request.node.callspec.id)
    assert c.inside.pixels > 1000
    assert c.inside.max <= 1, where()
    assert c.coverage_fraction <= 0.0005, where()


@pytest.mark.parametrize("case", FLAT_CASES.values(), ids=FLAT_CASES.keys())
def test_flat_matches_vtk_flat_for_a_directional_light_without_specular(case, tmp_path, request):
    case = {**case, "lights": [{"kind": "directional", "position": [1.0, 2.0, 1.5]}]}
    case["material"] = {**case.get("material", {}), "specular": 0.0}
    s = _scene(case, shading="flat")
    c, where = _compare(s, "flat", tmp_path, request.node.callspec.id)
    assert c.inside.pixels > 1000
    assert c.inside.max <= 1, where()
    assert c.coverage_fraction <= 0.0005, where()


def test_pixel_centre_ties_are_broken_as_vtk_does():
    # VTK (llvmpipe) owns centres on left and *bottom* edges in image rows (top-left in
    # GL framebuffer rows, counted from the bottom); so does the rasterizer
    # a square whose four edges run through pixel centres, in a pixel-exact parallel camera
    w = h = 16
    s = viewer.load_scene(
        {
            "mesh": {"source": "plane", "resolution": 2},
            "transform": {"scale": [4.0, 4.0, 1.0], "translate": [8.5, 7.5, 0.0]},
            "camera": {
                "position": [w / 2, h / 2, 10.0],
                "focal_point": [w / 2, h / 2, 0.0],
                "projection": "parallel",
                "parallel_scale": h / 2,
                "clipping_range": [1.0, 100.0],
            },
            "render": {"size": [w, h]},
            "material": {"ambient": 1.0},
        }
    )
    ours = render_software(s).any(axis=-1)
    ref = viewer.render_reference(s).any(axis=-1)
    assert ours.sum() == ref.sum() == 64
    np.testing.assert_array_equal(ours, ref)
