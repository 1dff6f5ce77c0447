"""Which VTK rendering stands for which of our shading models, and why.

VTK (OpenGL2 backend) lights every fragment: its ``interpolation='gouraud'``
compiles to the same shader as ``'phong'`` (VTK issue 18159), and its
``'flat'`` rebuilds the face normal per fragment from screen-space
derivatives and still evaluates the light per fragment. So the reference
offers four models, one table row each (:data:`MAPPING`):

=============  ===================  =====================================================
model          VTK setup            equal to ours when
=============  ===================  =====================================================
phong          interpolation phong  always (our phong shading, phong illumination)
flat           interpolation flat   directional lights and ks = 0 (else VTK varies L, V
                                    and so the colour across each face; we evaluate once)
vtk-gouraud    interpolation        never for Gouraud: it *is* per-pixel Phong, shown to
               gouraud              make the point (pixel-identical to ``phong``)
true-gouraud   our vertex colours   always for our gouraud: the colours are ours, VTK
               as RGB point         only rasterizes and interpolates them (perspective-
               scalars, lighting    correct, 8-bit vertex colours)
               off
=============  ===================  =====================================================

``model=None`` follows ``scene.render.shading``: flat -> flat, gouraud ->
true-gouraud, phong -> phong. VTK has no Blinn-Phong: a lit model always
shows VTK's Phong (R.V) illumination, and :func:`describe` says so.

This module itself imports neither VTK nor Qt (the GUI uses
:func:`describe` for its panel labels), though importing it through the
package runs ``viewer/reference/__init__.py``, which loads pyvista. The
measurements behind the table: ``docs/VTK_REFERENCE.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..render.illumination import shade, to_8bit, view_lights
from ..render.transform import camera_basis, to_view
from ..scene.schema import (
    Choice,
    Illumination,
    LightKind,
    MaterialConfig,
    NormalMatrix,
    Projection,
    SceneConfig,
    Shading,
)

#: VTK clamps ``vtkProperty::SpecularPower`` to [0, 128] (vtkSetClampMacro).
VTK_MAX_SPECULAR_POWER = 128.0


class RefModel(Choice):
    """A reference rendering: the values are what ``render_reference(model=...)`` takes."""

    PHONG = "phong"
    FLAT = "flat"
    VTK_GOURAUD = "vtk-gouraud"
    TRUE_GOURAUD = "true-gouraud"


@dataclass(frozen=True)
class VtkSetup:
    """How one :class:`RefModel` is drawn by VTK."""

    interpolation: str  # vtkProperty interpolation: "flat" | "gouraud" | "phong"
    lit: bool  # VTK evaluates the lights (False: colours come from point scalars)
    vertex_colors: bool  # draws our per-vertex Gouraud colours as RGB point scalars
    label: str  # short name for a panel title
    note: str  # one line: what VTK computes and when it equals ours


MAPPING: dict[RefModel, VtkSetup] = {
    RefModel.PHONG: VtkSetup(
        "phong",
        True,
        False,
        "VTK Phong",
        "normals interpolated, lit per pixel: the same as our Phong shading",
    ),
    RefModel.FLAT: VtkSetup(
        "flat",
        True,
        False,
        "VTK flat",
        "face normal, but lit per pixel: equals ours only for directional lights without specular",
    ),
    RefModel.VTK_GOURAUD: VtkSetup(
        "gouraud",
        True,
        False,
        "VTK 'Gouraud'",
        "what VTK calls Gouraud is per-pixel Phong (VTK issue 18159), not per-vertex lighting",
    ),
    RefModel.TRUE_GOURAUD: VtkSetup(
        "gouraud",
        False,
        True,
        "true Gouraud",
        "our per-vertex colours, unlit, interpolated across each triangle by VTK",
    ),
}

#: The reference shown for each shading model when ``model`` is None.
DEFAULT_FOR_SHADING: dict[Shading, RefModel] = {
    Shading.FLAT: RefModel.FLAT,
    Shading.GOURAUD: RefModel.TRUE_GOURAUD,
    Shading.PHONG: RefModel.PHONG,
    # VTK has neither of issue 20's models: the reference is the Phong they approximate
    Shading.HYBRID: RefModel.PHONG,
    Shading.FAST_PHONG: RefModel.PHONG,
}

#: What the caption says of a shading model VTK does not have (its reference is Phong).
NOT_IN_VTK: dict[Shading, str] = {
    Shading.HYBRID: "VTK has no hybrid shading: this is exact per-pixel Phong",
    Shading.FAST_PHONG: "VTK has no fast Phong: this is exact per-pixel Phong",
}


def _config(scene_or_config) -> SceneConfig:
    return scene_or_config if isinstance(scene_or_config, SceneConfig) else scene_or_config.config


def resolve_model(scene_or_config, model: str | RefModel | None = None) -> RefModel:
    """The :class:`RefModel` to draw: ``model``, or the default for the scene's shading.

    Raises :class:`~viewer.scene.SceneError` listing the allowed names for a bad one.
    """
    if model is None:
        return DEFAULT_FOR_SHADING[_config(scene_or_config).render.shading]
    return RefModel.parse("model", model)


def describe(model: str | RefModel, scene_or_config=None) -> str:
    """One line for a panel label: what the reference model computes.

    With a scene (or its config) the line also names the caveats that apply
    to it: Blinn-Phong illumination (VTK has none, so a lit reference shows
    Phong's R.V), a shininess above VTK's limit of 128, VTK flat with a
    point light or specular (lit per fragment), and the lecture switches the
    reference does not follow (the model matrix as normal matrix, no
    renormalisation, screen-space interpolation), a texture (drawn as two
    passes summed, ``docs/VTK_TEXTURES.md``) and a bump map (the reference
    draws the displaced surface instead).
    """
    m = RefModel.parse("model", model)
    setup = MAPPING[m]
    parts = [f"{setup.label}: {setup.note}"]
    if scene_or_config is not None:
        cfg = _config(scene_or_config)
        if m is RefModel.PHONG and cfg.render.shading in NOT_IN_VTK:
            parts.append(NOT_IN_VTK[cfg.render.shading])
        # every object's material counts (a scene without objects has one)
        shiny = [o.material for o in cfg.effective_objects if o.material.specular > 0.0]
        specular = bool(shiny)
        if setup.lit and cfg.render.illumination is Illumination.BLINN_PHONG and specular:
            parts.append("VTK has no Blinn-Phong: this shows Phong (R.V) highlights")
        top = max((mat.shininess for mat in shiny), default=0.0)
        if setup.lit and specular and top > VTK_MAX_SPECULAR_POWER:
            parts.append(f"VTK clamps shininess {top:g} to 128")
        point = any(light.kind is LightKind.POINT for light in cfg.lights)
        if m is RefModel.FLAT and (specular or point):
            parts.append("not comparable here: VTK's L and V vary across each face")
        if cfg.render.normal_matrix is not NormalMatrix.INVERSE_TRANSPOSE:
            parts.append("normals mapped by the inverse transpose here: the right ones")
        if not cfg.render.renormalize:
            parts.append("unit normals here, renormalised after interpolation")
        perspective = cfg.camera.projection is Projection.PERSPECTIVE
        if perspective and not cfg.render.perspective_correct:
            parts.append("VTK always interpolates perspective-correct")
        drawn = [o.material for o in cfg.effective_objects if o.visible]
        if any(mat.textured for mat in drawn):
            parts.append("textured: two VTK passes summed (the texel scales ambient and diffuse)")
        if any(mat.bumped for mat in drawn):
            mesh = "finely tessellated" if m is RefModel.PHONG else "on the scene's mesh"
            parts.append(
                "bump-mapped: VTK has no bump mapping; this is the displaced surface "
                f"(the same height field as true geometry, {mesh})"
            )
    return "; ".join(parts)


def gouraud_vertex_colors(
    positions: np.ndarray,
    normals: np.ndarray,
    config: SceneConfig,
    material: MaterialConfig | None = None,
) -> np.ndarray:
    """Our Gouraud vertex colours, (k, 3) uint8, for the ``true-gouraud`` reference.

    Each vertex is lit once, in float64, by the contract's equation
    (:func:`viewer.render.illumination.shade`) in view space: positions go
    through :func:`~viewer.render.transform.to_view`, normals are rotated
    by the camera basis, lights by :func:`~viewer.render.illumination.view_lights`,
    and V follows our contract for the projection. The result is clamped
    and rounded to 8 bits: VTK stores point colours as bytes anyway.

    Two-sided lighting is *not* applied here: every vertex is lit with its
    normal as given, whichever way its triangles face, because a vertex
    colour is shared by all the triangles around it. A back face seen from
    behind (an open surface turned away) is therefore lit as its front.

    Parameters
    ----------
    positions
        (k, 3) float64 world-space vertex positions.
    normals
        (k, 3) float64 world-space unit vertex normals.
    config
        The scene configuration (camera, lights, material, illumination).
    material
        The object's material (default: the scene's ``[material]``).
    """
    cam = config.camera
    rot, _eye = camera_basis(cam)
    P = to_view(positions, cam)  # (k, 3) view space
    N = np.asarray(normals, dtype=np.float64) @ rot.T  # rotation only: no eye offset
    lights = view_lights(config.lights, cam)
    mat = config.material if material is None else material
    return to_8bit(shade(P, N, lights, mat, config.render.illumination))
