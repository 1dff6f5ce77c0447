r"""The pixel inspector: every quantity of the shading equation at one pixel.

A pixel (column x, row y) of the software image is resolved through the
renderer's G-buffer, exactly as the shading kernels resolve it:

1. the G-buffer gives the clipped triangle ``t`` (its original triangle is
   ``clipped.source[t]``) and the *screen-space* barycentrics
   :math:`b = (1 - b_1 - b_2,\ b_1,\ b_2)` of the pixel centre
   :math:`(x + \tfrac12, y + \tfrac12)`;
2. the interpolation weights are :math:`\lambda_i = b_i` (screen space, the
   lecture's scanline algorithm, and always in parallel projection) or,
   perspective-correct, :math:`\lambda_i = (b_i / w_i) / \sum_j b_j / w_j`
   with :math:`w_i` the clip w of vertex i;
3. the view-space position is :math:`P = \sum \lambda_i P_i`, the normal
   :math:`N = \mathrm{normalize}(\sum \lambda_i N_i)` (renormalised unless
   ``render.renormalize`` is off), negated on a back face (two-sided
   lighting); the world position inverts the camera basis:
   :math:`P_w = R^T P + e` (R's rows are the view axes, e the eye);
4. the contract's equation, term by term (:func:`viewer.render.illumination.terms`),
   evaluated where each shading model evaluates it:

   * **Phong** at the pixel, with (P, N): the :attr:`Inspection.pixel` point;
   * **flat** once per triangle, at its centroid with the face normal;
   * **Gouraud** at the three vertices with their vertex normals; the
     clamped vertex colours :math:`c_i` are mixed,
     :math:`c = \sum \lambda_i c_i`;
   * **hybrid** as Gouraud or as Phong, as its bound decides for the
     triangle (:attr:`Inspection.hybrid`: the bound, the reason, the method);
   * **fast Phong** from its second-order expansion of d and s
     (:attr:`Inspection.fast`, :mod:`viewer.analysis.fastmodels`).

   Each is clamped to [0, 1] and written as round(255 I).

This module computes in float64 (the readable reference); the kernels
agree with it within one 8-bit level, which the tests check pixel by pixel
(flat and Gouraud light in float64 and keep float32 colours, per-pixel
Phong computes in float32). The vectorised half (:func:`pixels`,
:func:`model_colors`, :func:`exact_image`) serves the profile and the
slope-break map too: it gives the colour *before* rounding to 8 bits.

On a textured or bump-mapped object the pixel also gets its texture lookup
(:attr:`Inspection.texture`: u, v, the texel, the mip level) and Blinn's
perturbed normal beside the interpolated one (:attr:`Inspection.bump`),
computed from the scene and the frame's geometry by :mod:`.texel`; the
Phong evaluation at the pixel then lights with the texel in place of the
material colour (ambient and diffuse) and with the perturbed normal, as
the contract says per-pixel shading does; flat and Gouraud light
:math:`A` (the equation with C = 1, no specular) and :math:`S` (the
specular term) where they light, each clamped, and the pixel's colour is
:math:`T A + S` (Gouraud interpolating A and S), as the renderer's
``texshade`` does. Their listed terms are then those of C = 1 (what is
lit before the texel is known) and :attr:`Inspection.texture_parts` gives
A and S at the centroid, at each vertex and interpolated to the pixel.

In a scene of several objects each pixel belongs to the object of its
triangle (``Frame.pixel_objects``), and is evaluated with that object's
material; :attr:`Inspection.object` and :attr:`Inspection.object_name` say
which.

Preconditions: the renderer has rendered the scene as it is now (the G-buffer
is read from ``renderer.frame``); :func:`inspect` and :func:`render_models`
make sure of it themselves. Other models are shaded with
``Renderer.shade_as``: no function here changes the frame on show.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np

from ..render.illumination import DIRECTIONAL, Terms, terms, to_8bit, view_lights, view_vectors
from ..render.transform import camera_basis, normalize
from ..scene.schema import Illumination, MaterialConfig, Shading
from .fastmodels import (
    FastEval,
    HybridEval,
    fast_eval,
    fast_phong_terms,
    hybrid_choice,
    hybrid_eval,
)
from .frames import current_frame as _frame
from .frames import screen_xy
from .texel import BumpEval, TexelEval, bump_at, split_colors, texel_at

MODELS = (Shading.FLAT, Shading.GOURAUD, Shading.PHONG)


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.flags.writeable = False


def _model(shading, renderer) -> Shading:
    if shading is None:
        return renderer.scene.config.render.shading
    return Shading.parse("shading", shading)


# --------------------------------------------------------------- rendering
def render_models(renderer, models: Iterable, current=None) -> dict[Shading, np.ndarray]:
    """The 8-bit images of several shading models, all from the same G-buffer.

    Each is ``renderer.shade_as(model)``: one shade stage on the current
    G-buffer, which leaves ``renderer.frame`` and ``renderer.stats`` as
    they are (the frame on show is returned as it is). ``current`` (None:
    the scene's ``render.shading``) is always among them. The images are
    read-only.
    """
    cur = _model(current, renderer)
    wanted = list(dict.fromkeys(_model(m, renderer) for m in [*models, cur]))
    return {m: _image(renderer.shade_as(m)) for m in wanted}


def _image(frame) -> np.ndarray:
    assert frame.image is not None  # shade_as rendered the scene first if it had to
    return frame.image


# ------------------------------------------------------- vectorised pixels
@dataclass(frozen=True)
class PixelSet:
    """Points on triangles resolved like the kernels resolve pixels (arrays over p points)."""

    rows: np.ndarray  # (p,) int: the pixel (containing the point)
    cols: np.ndarray  # (p,) int
    tri: np.ndarray  # (p,) int32 clipped triangle
    source: np.ndarray  # (p,) int32 original triangle
    front: np.ndarray  # (p,) bool: the triangle faces the viewer
    ids: np.ndarray  # (p, 3) extended vertex ids (original + clip-generated)
    bary: np.ndarray  # (p, 3) float64 screen-space barycentrics
    weights: np.ndarray  # (p, 3) float64 interpolation weights (perspective-correct or not)
    P: np.ndarray  # (p, 3) view-space position
    N: np.ndarray  # (p, 3) interpolated normal: renormalised (per config), flipped on back faces
    perspective: bool  # the weights are perspective-correct


def _resolve(renderer, tri, bary, rows, cols) -> PixelSet:
    """Weights, P and N of clipped triangles ``tri`` (p,) at screen barycentrics (p, 3)."""
    f = renderer.frame
    cfg = renderer.scene.config
    ras = f.raster
    ids = ras.clipped.triangles[tri].astype(np.int64)  # (p, 3)
    persp = bool(cfg.render.perspective_correct and not f.view.parallel)
    if persp:
        q = bary * ras.inv_w[ids]
        weights = q / q.sum(axis=-1, keepdims=True)
    else:
        weights = bary.copy()
    P = np.einsum("pi,pid->pd", weights, ras.P[ids])
    N = np.einsum("pi,pid->pd", weights, ras.N[ids])
    if cfg.render.renormalize:
        N = normalize(N)
    front = ras.front[tri]
    N = np.where(front[:, None], N, -N)
    out = PixelSet(rows, cols, tri, ras.clipped.source[tri], front, ids, bary, weights, P, N, persp)
    _frozen(out.rows, out.cols, out.tri, out.source, out.front, out.ids)
    _frozen(out.bary, out.weights, out.P, out.N)
    return out


def pixels(renderer, rows, cols) -> PixelSet:
    """Resolve covered pixels (row, col) through the G-buffer; see the module docstring.

    Raises ValueError if a pixel is outside the image or not covered.
    """
    gb = _frame(renderer).raster.gbuffer
    rows = np.array(rows, dtype=np.int64).ravel()  # copies: frozen in the result
    cols = np.array(cols, dtype=np.int64).ravel()
    h, w = gb.tri.shape
    if rows.size and (rows.min() < 0 or rows.max() >= h or cols.min() < 0 or cols.max() >= w):
        raise ValueError(f"pixels: a (row, col) lies outside the {w}x{h} image")
    tri = gb.tri[rows, cols]
    if np.any(tri < 0):
        raise ValueError("pixels: a pixel is background (not covered by a triangle)")
    b1 = gb.b1[rows, cols].astype(np.float64)
    b2 = gb.b2[rows, cols].astype(np.float64)
    return _resolve(renderer, tri, np.stack([1.0 - b1 - b2, b1, b2], axis=-1), rows, cols)


def points(renderer, tri, xy, vertices_xy: np.ndarray | None = None) -> PixelSet:
    """Resolve screen points ``xy`` (p, 2) on the planes of clipped triangles ``tri`` (p,).

    The screen barycentrics solve :math:`q = v_0 + b_1 (v_1 - v_0) + b_2 (v_2 - v_0)`
    for the triangle's snapped screen corners; a point outside the triangle
    gets the affine extension of its interpolation (barycentrics outside
    [0, 1]), which is how the profile and the slope-break map read a
    triangle's own one-sided gradient right at its edge. ``rows``/``cols``
    of the result are the pixels containing the points. ``vertices_xy`` is
    :func:`screen_xy` (pass it to save recomputing it).
    """
    _frame(renderer)
    tri = np.array(tri, dtype=np.int64).ravel()
    q = np.array(xy, dtype=np.float64).reshape(-1, 2)
    xy_v = screen_xy(renderer) if vertices_xy is None else vertices_xy
    v = xy_v[renderer.frame.raster.clipped.triangles[tri]]  # (p, 3, 2)
    d1, d2, dq = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0], q - v[:, 0]
    den = _cross(d1, d2)
    with np.errstate(divide="ignore", invalid="ignore"):  # a visible triangle has area > 0
        b1 = np.where(den != 0, _cross(dq, d2) / den, 0.0)
        b2 = np.where(den != 0, _cross(d1, dq) / den, 0.0)
    bary = np.stack([1.0 - b1 - b2, b1, b2], axis=-1)
    rows = np.floor(q[:, 1]).astype(np.int64)
    cols = np.floor(q[:, 0]).astype(np.int64)
    return _resolve(renderer, tri, bary, rows, cols)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _shade_setup(renderer):
    """The lights in view space, each scene object's material, the illumination model."""
    cfg = renderer.scene.config
    # as the shade stage does: a point light beyond FAR_LIGHT scene extents is directional
    lights = view_lights(cfg.lights, cfg.camera, extent=renderer.frame.raster.extent)
    materials = tuple(o.material for o in cfg.effective_objects)
    return lights, materials, cfg.render.illumination


def _clamped(P, N, lights, material, illumination) -> np.ndarray:
    return np.clip(terms(P, N, lights, material, illumination).total, 0.0, 1.0)


def _clamped_by_object(P, N, owners, lights, materials, illumination) -> np.ndarray:
    """``_clamped`` at points whose objects are ``owners`` (scene indices): each with
    its own object's material."""
    if len(set(materials)) == 1:  # one material (one object): in one call
        return _clamped(P, N, lights, materials[0], illumination)
    out = np.zeros((P.shape[0], 3))
    for i in np.unique(owners):
        sel = owners == i
        out[sel] = _clamped(P[sel], N[sel], lights, materials[i], illumination)
    return out


def model_colors(renderer, px: PixelSet, shading) -> np.ndarray:
    """(p, 3) float64 intensity in [0, 1] of ``shading`` at the pixels, before rounding."""
    f = renderer.frame
    lights, mats, illum = _shade_setup(renderer)
    shading = _model(shading, renderer)
    if px.tri.size == 0:
        return np.zeros((0, 3))
    if shading is Shading.PHONG:
        owners = f.raster.triangle_objects()[px.tri]
        return _clamped_by_object(px.P, px.N, owners, lights, mats, illum)
    if shading is Shading.FLAT:
        return flat_colors(renderer, px.tri)
    if shading is Shading.FAST_PHONG:
        return fast_phong_terms(renderer, px.rows, px.cols, px.tri)[3]
    if shading is Shading.HYBRID:  # Gouraud's colour or Phong's, as each triangle's bound says
        interpolated = hybrid_choice(renderer, px.tri)[2]
        owners = f.raster.triangle_objects()[px.tri]
        return np.where(
            interpolated[:, None],
            _gouraud_colors(renderer, px, lights, mats, illum),
            _clamped_by_object(px.P, px.N, owners, lights, mats, illum),
        )
    return _gouraud_colors(renderer, px, lights, mats, illum)


def _gouraud_colors(renderer, px: PixelSet, lights, mats, illum) -> np.ndarray:
    f = renderer.frame
    ras = f.raster
    # light each (vertex, facing) pair once, as the shade stage does, then gather
    key = px.ids * 2 + (~px.front)[:, None]  # (p, 3): 2 v + 1 on a back face
    need = np.zeros(2 * ras.P.shape[0], dtype=bool)
    need[key] = True
    todo = np.flatnonzero(need)
    vid, back = todo // 2, (todo % 2).astype(bool)
    table = np.zeros((need.size, 3))
    normals = np.where(back[:, None], -ras.N[vid], ras.N[vid])
    owners = f.objects.of_vertices(vid, ras.clipped.new_source)
    table[todo] = _clamped_by_object(ras.P[vid], normals, owners, lights, mats, illum)
    return np.einsum("pi,pic->pc", px.weights, table[key])


def flat_colors(renderer, tri) -> np.ndarray:
    """(p, 3) flat colour of clipped triangles ``tri``: one evaluation per original triangle."""
    f = _frame(renderer)
    lights, mats, illum = _shade_setup(renderer)
    tri = np.asarray(tri, dtype=np.int64).ravel()
    src = f.raster.clipped.source[tri]
    uniq, inv = np.unique(src, return_inverse=True)
    sign = np.where(f.view.front[uniq], 1.0, -1.0)
    owners = f.objects.triangle_object[uniq]
    c = _clamped_by_object(
        f.view.centroids[uniq], f.view.face_normals[uniq] * sign[:, None], owners, lights,
        mats, illum,
    )  # fmt: skip
    return c[inv.reshape(-1)]


def exact_image(renderer, shading=None, mask: np.ndarray | None = None) -> np.ndarray:
    """(H, W, 3) float64 intensity in [0, 1] of ``shading``, not rounded to 8 bits.

    Covered pixels (within ``mask`` when given) get the model's clamped I;
    every other pixel gets the background colour.
    """
    f = _frame(renderer)
    tri = f.raster.gbuffer.tri
    bg = np.clip(np.asarray(renderer.scene.config.render.background, dtype=np.float64), 0, 1)
    out = np.broadcast_to(bg, (*tri.shape, 3)).copy()
    sel = tri >= 0 if mask is None else (tri >= 0) & np.asarray(mask, dtype=bool)
    rows, cols = np.nonzero(sel)
    out[rows, cols] = model_colors(renderer, pixels(renderer, rows, cols), shading)
    return out


# ---------------------------------------------------------- one pixel, all terms
@dataclass(frozen=True)
class LightTerms:
    """One light's part of the equation at one point."""

    index: int
    kind: str  # "directional" | "point"
    Il: np.ndarray  # (3,) light colour * intensity
    L: np.ndarray  # (3,) unit, surface to light
    R_or_H: np.ndarray  # (3,) R = 2(N.L)N - L ("phong") or H = normalize(L + V) ("blinn-phong")
    NdotL: float
    spec_dot: float  # R.V or N.H
    S: float  # max(spec_dot, 0)^n, and 0 wherever N.L <= 0
    diffuse: np.ndarray  # (3,) kd max(N.L, 0) C Il
    specular: np.ndarray  # (3,) ks S Cs Il


@dataclass(frozen=True)
class PointEval:
    """The contract's equation at one point P with normal N (view space)."""

    P: np.ndarray  # (3,)
    N: np.ndarray  # (3,) the normal used (flipped to the viewer on back faces)
    V: np.ndarray  # (3,) normalize(-P)
    ambient: np.ndarray  # (3,) ka C
    lights: tuple[LightTerms, ...]
    total: np.ndarray  # (3,) unclamped I
    color: np.ndarray  # (3,) I clamped to [0, 1]
    color_8bit: np.ndarray  # (3,) uint8 round(255 I)


@dataclass(frozen=True)
class GouraudEval:
    """Gouraud at the pixel: the three lit vertices and the weights that mix them."""

    vertices: tuple[PointEval, ...]  # the three corners'
    weights: np.ndarray  # (3,) the pixel's interpolation weights
    color: np.ndarray  # (3,) sum_i weights_i * vertices[i].color
    color_8bit: np.ndarray  # (3,) uint8


def _point(P, N, lights, material: MaterialConfig, illumination) -> PointEval:
    t: Terms = terms(P, N, lights, material, illumination)
    n = material.exponent(illumination)
    items = []
    for j in range(lights.kind.shape[0]):
        nl, sd = float(t.NdotL[j]), float(t.spec_dot[j])
        # clipped at 1 as terms() does: rounding can give R.V = 1 + 2**-52
        S = float(min(max(sd, 0.0), 1.0) ** n) if nl > 0.0 else 0.0
        items.append(
            LightTerms(
                index=j,
                kind="directional" if lights.kind[j] == DIRECTIONAL else "point",
                Il=np.array(lights.color[j], dtype=np.float64),
                L=t.L[j].copy(),
                R_or_H=t.R_or_H[j].copy(),
                NdotL=nl,
                spec_dot=sd,
                S=S,
                diffuse=t.diffuse[j].copy(),
                specular=t.specular[j].copy(),
            )
        )
        _frozen(items[-1].Il, items[-1].L, items[-1].R_or_H, items[-1].diffuse)
        _frozen(items[-1].specular)
    total = t.total.copy()
    color = np.clip(total, 0.0, 1.0)
    out = PointEval(
        np.array(P, dtype=np.float64),
        np.array(N, dtype=np.float64),
        view_vectors(np.asarray(P, dtype=np.float64)),
        t.ambient.copy(),
        tuple(items),
        total,
        color,
        to_8bit(color),
    )
    _frozen(out.P, out.N, out.V, out.ambient, out.total, out.color, out.color_8bit)
    return out


@dataclass
class Inspection:
    """Everything about one pixel of the software image (see the module docstring).

    Fields that need a triangle are None on a background pixel
    (``covered`` False). ``reference_pixel`` is a slot for the caller: the
    VTK image's value at the same pixel.
    """

    x: int  # column
    y: int  # row, 0 at the top
    covered: bool
    shading: Shading  # the model the inspected image was rendered with
    illumination: Illumination
    perspective_correct: bool  # the weights are perspective-correct (never in parallel)
    rendered: np.ndarray  # (3,) uint8: the software image's pixel
    color: np.ndarray  # (3,) float64 in [0, 1]: this module's value for ``shading``
    color_8bit: np.ndarray  # (3,) uint8
    material: MaterialConfig | None = None  # the pixel's object's (the scene's on background)
    object: int | None = None  # the scene object the pixel shows (index in effective_objects)
    object_name: str | None = None
    triangle: int | None = None  # clipped triangle id (into Raster.clipped.triangles)
    source: int | None = None  # original triangle (numbered over the drawn objects in order)
    front: bool | None = None
    vertex_ids: np.ndarray | None = None  # (3,) extended vertex ids
    clip_vertex: np.ndarray | None = None  # (3,) bool: made by the near-plane clipper
    screen: np.ndarray | None = None  # (2,) the pixel centre (x + .5, y + .5)
    bary: np.ndarray | None = None  # (3,) screen-space barycentrics
    weights: np.ndarray | None = None  # (3,) interpolation weights
    depth_key: float | None = None  # the G-buffer's key: 1/w (view z in parallel projection)
    # in units of the largest key drawn in the frame, so only ratios between pixels mean much
    depth: float | None = None  # -P_z: distance in front of the eye along the view axis
    P_view: np.ndarray | None = None  # (3,)
    P_world: np.ndarray | None = None  # (3,)
    N: np.ndarray | None = None  # (3,) interpolated, renormalised, flipped on a back face
    face_normal: np.ndarray | None = None  # (3,) the original triangle's, as stored (unflipped)
    vertex_normals: np.ndarray | None = None  # (3, 3) as stored (unflipped), rows = vertices
    vertex_positions: np.ndarray | None = None  # (3, 3) view space
    pixel: PointEval | None = None  # the equation at (P, N): Phong's evaluation
    flat: PointEval | None = None  # at the centroid with the face normal
    gouraud: GouraudEval | None = None
    hybrid: HybridEval | None = None  # what hybrid decided for the triangle, and why
    fast: FastEval | None = None  # fast Phong's expansion (when it is the model inspected)
    texture: TexelEval | None = None  # the lookup, on a textured object
    # on a textured object, (A, S) per place flat and Gouraud light: "flat" (the centroid),
    # "vertex 0".."vertex 2", and "gouraud" (the two interpolated to the pixel)
    texture_parts: dict[str, tuple[np.ndarray, np.ndarray]] | None = None
    bump: BumpEval | None = None  # Blinn's normal, on a bump-mapped (not displaced) object
    reference_pixel: np.ndarray | None = field(default=None)  # (3,) uint8, filled by the caller

    @property
    def R_or_H_label(self) -> str:
        return "R" if self.illumination is Illumination.PHONG else "H"

    def evaluation(self, shading=None) -> PointEval | GouraudEval | FastEval | None:
        """The evaluation behind ``shading`` (default: the inspected model)."""
        m = self.shading if shading is None else Shading.parse("shading", shading)
        if m is Shading.HYBRID and self.hybrid is not None:
            m = Shading.GOURAUD if self.hybrid.interpolated else Shading.PHONG
        by_model = {Shading.FLAT: self.flat, Shading.GOURAUD: self.gouraud}
        if m is Shading.FAST_PHONG and self.fast is not None:
            return self.fast
        return by_model.get(m, self.pixel)

    def as_rows(self, digits: int = 4) -> list[tuple[str, str, str]]:
        """(group, quantity, value) rows for a table widget or a CSV file.

        Vectors are written ``(x, y, z)`` with ``digits`` decimals; colours
        in [0, 1] with their 8-bit values after a slash.
        """
        return _rows(self, digits)


def _vec(v, digits) -> str:
    return "(" + ", ".join(f"{float(c):.{digits}f}" for c in np.ravel(v)) + ")"


def _col(c, c8, digits) -> str:
    return f"{_vec(c, digits)} / ({', '.join(str(int(v)) for v in c8)})"


def _point_rows(group, p: PointEval, label, digits) -> list[tuple[str, str, str]]:
    out = [
        (group, "P (view)", _vec(p.P, digits)),
        (group, "N", _vec(p.N, digits)),
        (group, "V", _vec(p.V, digits)),
        (group, "ambient ka C", _vec(p.ambient, digits)),
    ]
    dot = "R.V" if label == "R" else "N.H"
    for lt in p.lights:
        g = f"{group} · light {lt.index + 1} ({lt.kind})"
        out += [
            (g, "L", _vec(lt.L, digits)),
            (g, label, _vec(lt.R_or_H, digits)),
            (g, "N.L", f"{lt.NdotL:.{digits}f}"),
            (g, dot, f"{lt.spec_dot:.{digits}f}"),
            (g, "S", f"{lt.S:.{digits}f}"),
            (g, "diffuse", _vec(lt.diffuse, digits)),
            (g, "specular", _vec(lt.specular, digits)),
        ]
    out += [
        (group, "I (unclamped)", _vec(p.total, digits)),
        (group, "colour", _col(p.color, p.color_8bit, digits)),
    ]
    return out


def _texture_rows(s: Inspection, d: int) -> list[tuple[str, str, str]]:
    rows = []
    t = s.texture
    if t is not None:
        rows += [
            ("texture", "texture", t.texture),
            ("texture", "u, v", f"{t.u:.{d}f}, {t.v:.{d}f}"),
            ("texture", "repeats (scale)", f"{t.scale[0]:g}, {t.scale[1]:g}"),
            ("texture", "du/dx, dv/dx", f"{t.derivatives[0]:.3g}, {t.derivatives[1]:.3g}"),
            ("texture", "du/dy, dv/dy", f"{t.derivatives[2]:.3g}, {t.derivatives[3]:.3g}"),
            ("texture", "filter", t.filter.value),
            ("texture", "mip lambda (log2 footprint)", f"{t.lod:.3f}"),
            ("texture", "mip level", _level(t)),
            ("texture", "texel (row, column)", f"{t.row}, {t.col} of {t.size[0]}x{t.size[1]}"),
            ("texture", "texel colour", _col(t.texel, to_8bit(t.texel), d)),
            ("texture", "filtered colour (C)", _col(t.color, to_8bit(t.color), d)),
        ]
    b = s.bump
    if b is not None:
        rows += [
            ("bump", "height field", b.bump),
            ("bump", "h (object units)", f"{b.height:.{d}f}"),
            ("bump", "h_u, h_v", _vec(b.slopes, d)),
            ("bump", "P_u (view)", _vec(b.Pu, d)),
            ("bump", "P_v (view)", _vec(b.Pv, d)),
            ("bump", "N (interpolated)", _vec(b.N, d)),
            ("bump", "N' (perturbed)", _vec(b.N_bumped, d)),
            ("bump", "tilt (degrees)", f"{b.tilt_deg:.2f}"),
        ]
    return rows


def _level(t: TexelEval) -> str:
    if t.filter.value != "mipmap":
        return f"0 of {t.levels} ({t.filter.value}: level 0 only)"
    if t.level_mix == 0.0:
        return f"{t.level} of {t.levels}"
    mix = f"{1 - t.level_mix:.2f} : {t.level_mix:.2f}"
    return f"{t.level} and {t.level + 1} of {t.levels}, mixed {mix}"


def _rows(s: Inspection, d: int) -> list[tuple[str, str, str]]:
    rows = [
        ("pixel", "x, y", f"{s.x}, {s.y}"),
        ("pixel", "covered", "yes" if s.covered else "no (background)"),
        ("pixel", "shading", s.shading.value),
        ("pixel", "illumination", s.illumination.value),
        ("pixel", "colour", _col(s.color, s.color_8bit, d)),
        ("pixel", "software pixel", _vec(s.rendered, 0)),
    ]
    if s.reference_pixel is not None:
        rows.append(("pixel", "reference pixel", _vec(s.reference_pixel, 0)))
    if not s.covered:
        return rows
    # a covered pixel has every field set
    assert s.vertex_ids is not None and s.clip_vertex is not None
    assert s.vertex_normals is not None and s.pixel is not None and s.flat is not None
    g = s.gouraud
    assert g is not None
    rows.insert(2, ("pixel", "object", f"{s.object_name} (object {s.object})"))
    rows += [
        ("triangle", "clipped id", str(s.triangle)),
        ("triangle", "original id", str(s.source)),
        ("triangle", "facing", "front" if s.front else "back (N flipped)"),
        ("triangle", "vertex ids", ", ".join(str(int(i)) for i in s.vertex_ids)),
        ("triangle", "face normal", _vec(s.face_normal, d)),
    ]
    for i in range(3):
        tag = " (clip vertex)" if s.clip_vertex[i] else ""
        rows.append(("triangle", f"vertex {i} normal{tag}", _vec(s.vertex_normals[i], d)))
    rows += [
        ("interpolation", "barycentrics (screen)", _vec(s.bary, d)),
        (
            "interpolation",
            "weights (perspective-correct)" if s.perspective_correct else "weights (screen)",
            _vec(s.weights, d),
        ),
        ("interpolation", "depth (-z view)", f"{s.depth:.{d}f}"),
        ("interpolation", "depth key", f"{s.depth_key:.6g}"),
        ("interpolation", "P (view)", _vec(s.P_view, d)),
        ("interpolation", "P (world)", _vec(s.P_world, d)),
        ("interpolation", "N (interpolated)", _vec(s.N, d)),
    ]
    rows += _texture_rows(s, d)
    label = s.R_or_H_label
    rows += _point_rows("phong (pixel)", s.pixel, label, d)
    parts = s.texture_parts
    flat_rows = _point_rows("flat (centroid)", s.flat, label, d)
    if parts is not None:  # the colour row last: T A + S
        flat_rows[-1:-1] = _part_rows("flat (centroid)", parts["flat"], d)
    rows += flat_rows
    for i, v in enumerate(g.vertices):
        if parts is not None:
            rows += _part_rows(f"gouraud · vertex {i}", parts[f"vertex {i}"], d)
        else:
            rows.append((f"gouraud · vertex {i}", "colour", _col(v.color, v.color_8bit, d)))
    rows.append(("gouraud", "weights", _vec(g.weights, d)))
    if parts is not None:
        rows += _part_rows("gouraud", parts["gouraud"], d)
    rows.append(
        ("gouraud", "colour" if parts is None else "T A + S", _col(g.color, g.color_8bit, d))
    )
    return rows + _model_rows(s, d)


def _part_rows(group, parts, d: int) -> list[tuple[str, str, str]]:
    """A textured model's two parts at one place (the texel multiplies A only)."""
    a, s = parts
    return [
        (group, "A (ambient + diffuse, C = 1)", _vec(a, d)),
        (group, "S (specular)", _vec(s, d)),
    ]


def _model_rows(s: Inspection, d: int) -> list[tuple[str, str, str]]:
    """Issue 20's rows: hybrid's choice for the triangle, fast Phong's expansion."""
    rows = []
    if s.hybrid is not None and s.shading is Shading.HYBRID:
        h = s.hybrid
        rows += [
            ("hybrid", "method", h.method),
            (
                "hybrid",
                "departure bound",
                "none" if h.levels == np.inf else f"{h.levels:.4g} levels",
            ),
            ("hybrid", "why", h.why),
        ]
    if s.fast is not None:
        dot = "R.V" if s.R_or_H_label == "R" else "N.H"
        assert s.pixel is not None
        for j, lt in enumerate(s.pixel.lights):
            g = f"fast phong · light {j + 1} ({lt.kind})"
            rows += [
                (g, "N.L (2nd order)", f"{s.fast.d[j]:.{d}f}"),
                (g, f"{dot} (2nd order)", f"{s.fast.s[j]:.{d}f}"),
                (g, "S (table)", f"{s.fast.S[j]:.{d}f}"),
            ]
        rows.append(("fast phong", "colour", _col(s.fast.color, s.fast.color_8bit, d)))
    return rows


def inspect(renderer, x, y, shading=None) -> Inspection:
    """Inspect pixel (column ``x``, row ``y``) of the image rendered with ``shading``.

    ``shading`` None is the scene's ``render.shading``; it is shaded on the
    current G-buffer with ``renderer.shade_as``, which leaves the renderer's
    frame and stats as they are. Fractional
    coordinates are floored to the pixel that contains them.
    """
    cfg = renderer.scene.config
    cur = _model(shading, renderer)
    image = render_models(renderer, [cur], cur)[cur]
    f = renderer.frame
    h, w = image.shape[:2]
    c, r = int(np.floor(x)), int(np.floor(y))
    if not (0 <= c < w and 0 <= r < h):
        raise ValueError(f"inspect: pixel ({x}, {y}) is outside the {w}x{h} image")
    rendered = image[r, c].copy()
    tri = int(f.raster.gbuffer.tri[r, c])
    illum = cfg.render.illumination
    if tri < 0:
        bg = np.clip(np.asarray(cfg.render.background, dtype=np.float64), 0, 1)
        persp = bool(cfg.render.perspective_correct and not f.view.parallel)
        return Inspection(c, r, False, cur, illum, persp, rendered, bg, to_8bit(bg), cfg.material)
    px = pixels(renderer, [r], [c])
    lights, mats, _ = _shade_setup(renderer)
    obj = int(f.raster.triangle_objects()[tri])
    mat = mats[obj]
    ras, view = f.raster, f.view
    src = int(px.source[0])
    sign = 1.0 if px.front[0] else -1.0
    ids = px.ids[0]
    texture, bump = texel_at(renderer, px), bump_at(renderer, px)
    # Phong at the pixel: the texel for C (ambient, diffuse), Blinn's normal for N
    lit = mat if texture is None else replace(mat, color=tuple(float(c) for c in texture.color))
    n_lit = px.N[0] if bump is None else bump.N_bumped
    pixel = _point(px.P[0], n_lit, lights, lit, illum)
    # flat and Gouraud light before the texel is known: with C = 1 on a textured object
    unlit = mat if texture is None else replace(mat, color=(1.0, 1.0, 1.0))
    flat = _point(view.centroids[src], sign * view.face_normals[src], lights, unlit, illum)
    verts = tuple(_point(ras.P[i], sign * ras.N[i], lights, unlit, illum) for i in ids)
    g_col = np.einsum("i,ic->c", px.weights[0], np.array([v.color for v in verts]))
    texture_parts = None
    if texture is not None:
        # flat and Gouraud light A (C = 1, no specular) and S (the specular) where they light,
        # each clamped, and the texel multiplies A at the pixel: I = T A + S
        T = texture.color
        a_f, s_f = split_colors(flat.P, flat.N, lights, mat, illum)
        f_col = np.clip(T * a_f + s_f, 0.0, 1.0)
        flat = replace(flat, color=f_col, color_8bit=to_8bit(f_col))
        parts = [split_colors(v.P, v.N, lights, mat, illum) for v in verts]
        a_g = np.einsum("i,ic->c", px.weights[0], np.array([a for a, _ in parts]))
        s_g = np.einsum("i,ic->c", px.weights[0], np.array([b for _, b in parts]))
        g_col = np.clip(T * a_g + s_g, 0.0, 1.0)
        texture_parts = {"flat": (a_f, s_f), "gouraud": (a_g, s_g)}
        texture_parts.update({f"vertex {i}": p for i, p in enumerate(parts)})
    gouraud = GouraudEval(verts, px.weights[0].copy(), g_col, to_8bit(g_col))
    hybrid = hybrid_eval(renderer, tri)
    fast = fast_eval(renderer, r, c, tri) if cur is Shading.FAST_PHONG else None
    by_model: dict[Shading, PointEval | GouraudEval | FastEval] = {
        Shading.FLAT: flat, Shading.GOURAUD: gouraud, Shading.PHONG: pixel,
        Shading.HYBRID: gouraud if hybrid.interpolated else pixel,
    }  # fmt: skip
    if fast is not None:
        by_model[Shading.FAST_PHONG] = fast
    chosen = by_model[cur]
    rot, eye = camera_basis(cfg.camera)
    P = px.P[0].copy()
    out = Inspection(
        x=c,
        y=r,
        covered=True,
        shading=cur,
        illumination=illum,
        perspective_correct=px.perspective,
        rendered=rendered,
        color=chosen.color.copy(),
        color_8bit=chosen.color_8bit.copy(),
        material=mat,
        object=obj,
        object_name=cfg.effective_objects[obj].name,
        triangle=tri,
        source=src,
        front=bool(px.front[0]),
        vertex_ids=ids.copy(),
        clip_vertex=ids >= view.P.shape[0],
        screen=np.array([c + 0.5, r + 0.5]),
        bary=px.bary[0].copy(),
        weights=px.weights[0].copy(),
        depth_key=float(ras.gbuffer.depth[r, c]),
        depth=float(-P[2]),
        P_view=P,
        P_world=rot.T @ P + eye,
        N=px.N[0].copy(),
        face_normal=view.face_normals[src].copy(),
        vertex_normals=ras.N[ids].copy(),
        vertex_positions=ras.P[ids].copy(),
        pixel=pixel,
        flat=flat,
        gouraud=gouraud,
        hybrid=hybrid,
        fast=fast,
        texture=texture,
        texture_parts=texture_parts,
        bump=bump,
    )
    return out
