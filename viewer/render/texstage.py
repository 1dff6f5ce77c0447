"""The shade stage with textures and bump maps: what it reads, keeps, and which kernel draws.

The renderer's shade stage (:meth:`viewer.render.pipeline.Renderer._shade`)
asks :func:`needed` first: a scene whose drawn objects have neither a
texture nor a bump field (under Phong or Gouraud) is shaded exactly as it
always was, by the kernels of :mod:`viewer.render.phong` and
:mod:`viewer.render.shading`. Otherwise :func:`shade` draws it with
:mod:`viewer.render.texshade`, from a :class:`TexturePass`:

* the texture coordinates of every drawn triangle's corners, clipped ones
  included, and their planes over the screen (:mod:`viewer.render.texturing`);
* the texel at every covered pixel, and the bump field's
  slopes there (Phong);
* the triangles' view-space tangents (Phong's bump) and, for Gouraud's,
  the perturbed normal at each vertex.

The pass depends on the G-buffer, the objects' texture settings and
``render.perspective_correct``, never on the lights: it is kept with the
raster stage's output (``Raster.textures``), so a light drag only lights
again, and a texture, filter or scale change makes a new pass without
running raster or transform.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..scene.schema import MaterialConfig, ObjectConfig, Shading
from ..scene.uv import corner_uv
from . import bumpfield, bumpkernels
from .memo import readonly, readonly_view
from .phong import INTERPOLATE, KEEP, KEPT_ROWS, RAY_KX, REUSE
from .shading import FLAT, GOURAUD, color_planes
from .texshade import shade_colors_textured, shade_phong_textured, split_material
from .texture import load_texture
from .texture.filtering import FILTERS
from .texturing import bump_slopes, clipped_corner_uv, texel_image, uv_planes, view_tangents
from .transform import normalize

_GEOMETRY_NAMES = {INTERPOLATE: "interpolated", KEEP: "interpolated, kept", REUSE: "reused"}
_NO_SLOPES = np.zeros((1, 1, 2), np.float32)
_NO_TANGENTS = np.zeros((1, 6), np.float64)
_NO_TRI_SRC = np.zeros(1, np.int32)


def _uses(m: MaterialConfig, shading: Shading) -> bool:
    """Whether this material needs the textured path under ``shading``."""
    return m.textured or (m.bumped and shading is not Shading.FLAT)


def needed(objects: tuple[ObjectConfig, ...], drawn, shading: Shading) -> bool:
    """True when a drawn object has a texture, or a bump field the model applies."""
    return any(_uses(objects[i].material, shading) for i in drawn)


def pass_key(objects: tuple[ObjectConfig, ...], drawn, persp: bool, bump: bool) -> tuple:
    """What a :class:`TexturePass` depends on besides the G-buffer."""
    per = []
    for i in drawn:
        o = objects[i]
        m = o.material
        per.append((o.mesh.uv, m.texture, m.texture_scale, m.texture_filter,
                    (m.bump, m.bump_height) if bump and m.bumped else None))  # fmt: skip
    return (persp, tuple(per))


@dataclass
class TexturePass:
    """What texturing adds to one G-buffer, for one set of texture settings (read-only arrays)."""

    corner_uv: np.ndarray  # (t, 3, 2) per drawn triangle's corners
    planes: np.ndarray  # (t, 11) u, v (over w) and 1/w as planes
    texel: np.ndarray  # (H, W, 3) float32 T per pixel; 1 where untextured
    slopes: np.ndarray | None  # (H, W, 2) float32 (h_u, h_v) per pixel, or None: no bump
    tangents: np.ndarray  # (m, 6) float64 view-space P_u, P_v per original triangle
    object_uv: np.ndarray  # (m, 3, 2) per original triangle (zeros: an object without)
    derived: dict = field(default_factory=dict)  # made from the above on first use


def _object_uv(obj: ObjectConfig, mesh) -> np.ndarray:
    uv = corner_uv(mesh, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value)
    if uv is None:
        return np.zeros((mesh.triangles.shape[0], 3, 2))
    return np.asarray(uv, dtype=np.float64)


def _field_args(value: str, base_dir: Path):
    """(kind, tables, texels, dims) of ``bumpkernels.field_at`` for ``material.bump``."""
    tables = bumpkernels.noise_tables()
    if value in bumpkernels.KINDS:
        texels, dims = _NO_IMAGE
        return bumpkernels.KINDS[value], tables, texels, dims
    from ..scene import images

    image = images.read_image(images.resolve(value, base_dir), "material.bump", value)
    texels, dims = bumpkernels.height_texels(image)
    return bumpkernels.IMAGE, tables, texels, dims


_NO_IMAGE = (np.zeros((1, 3), np.float32), np.array([[0, 1, 1]], np.int64))


def texture_pass(ras, view, objects, meshes, persp: bool, bump: bool, base_dir) -> TexturePass:
    """The :class:`TexturePass` of ``ras`` for these settings; made once, kept on ``ras``."""
    so = ras.objects
    key = pass_key(objects, so.drawn, persp, bump)
    kept = ras.textures.get(key)
    if kept is not None:
        return kept
    # per original triangle of the drawn geometry, object after object in draw order
    uv_o = np.concatenate([_object_uv(objects[i], meshes[i]) for i in so.drawn])
    cl = ras.clipped
    cuv = clipped_corner_uv(uv_o, view.triangles, cl, view.P.shape[0])
    planes = uv_planes(cuv, ras.gbuffer.planes, cl.triangles, ras.inv_w, ras.inv_w_top, persp)
    gb = ras.gbuffer
    h, w = gb.tri.shape
    texel = np.ones((h, w, 3), np.float32)
    slopes = np.zeros((h, w, 2), np.float32) if bump else None
    tri_obj = ras.triangle_objects()
    args = (gb.tri, gb.extent, readonly_view(planes))
    for i in so.drawn:
        m = objects[i].material
        sel = np.ascontiguousarray(tri_obj, np.int32)
        if m.textured:
            tex = load_texture(m.texture, base_dir)
            texels, dims = tex.packed
            mode = FILTERS[m.texture_filter.value]
            su, sv = m.texture_scale
            texel_image(*args, sel, i, texels, dims, mode, su, sv, texel)
        if bump and m.bumped:
            kind, tables, texels, dims = _field_args(m.bump, Path(base_dir))
            su, sv = m.texture_scale
            bump_slopes(*args, sel, i, kind, tables, texels, dims, su, sv,
                        m.bump_height * _object_scale(objects[i]), slopes)  # fmt: skip
    tangents = view_tangents(view.P, view.triangles, uv_o) if bump else _NO_TANGENTS
    readonly(cuv, planes, texel, tangents, uv_o)
    if slopes is not None:
        readonly(slopes)
    out = TexturePass(cuv, planes, texel, slopes, tangents, uv_o)
    ras.textures[key] = out
    return out


def _object_scale(obj: ObjectConfig) -> float:
    """The model transform's size factor: the bump height is in object units, the tangents
    in view units (the cube root of |det|: exact for a uniform scale)."""
    sx, sy, sz = obj.transform.scale
    return float(abs(sx * sy * sz) ** (1.0 / 3.0))


def _split(mats_one, objects, drawn):
    """The A and S material tables of :func:`texshade.split_material`, per scene object."""
    mats, one = mats_one
    a_list, s_list = [], []
    for i, (mat, n_int) in enumerate(mats):
        a, s = split_material(mat, objects[i].material.textured)
        a_list.append((a, n_int))
        s_list.append((s, n_int))
    return (a_list, one), (s_list, one)


def shade(renderer, shading: Shading, ras, view, lights, mats_one, blinn, bg, persp,
          record: bool) -> tuple[np.ndarray, dict[str, Any], Any, TexturePass]:  # fmt: skip
    """The textured shade: (image, counts, Gouraud's vertex colours or flat's triangle
    colours, the texture pass).

    ``renderer`` gives the scene and each object's mesh; the other arguments
    are those of the untextured models in :meth:`Renderer._shade`.
    """
    c = renderer.scene.config
    objects = c.effective_objects
    so = ras.objects
    meshes = renderer.object_meshes()
    bump = shading is not Shading.FLAT and any(objects[i].material.bumped for i in so.drawn)
    tp = texture_pass(ras, view, objects, meshes, persp, bump, renderer.scene.base_dir)
    mats_a, mats_s = _split(mats_one, objects, so.drawn)
    light_args = (lights.kind, lights.vec, lights.color)
    if shading is Shading.PHONG:
        key = pass_key(objects, so.drawn, persp, bump)
        img, counts = _phong(renderer, ras, view, lights, mats_a, mats_s, blinn, bg, persp,
                             record, tp, bump, key)  # fmt: skip
        return img, counts, None, tp
    if shading is Shading.FLAT:
        img, counts, colors = _flat(renderer, ras, view, light_args, mats_a, mats_s, blinn, bg,
                                    tp)  # fmt: skip
    else:
        img, counts, colors = _gouraud(renderer, ras, view, light_args, mats_a, mats_s, blinn,
                                       bg, persp, tp, bump)  # fmt: skip
    return img, counts, colors, tp


def _phong(renderer, ras, view, lights, mats_a, mats_s, blinn, bg, persp, record, tp, bump, key):
    r = renderer.scene.config.render
    gb = ras.gbuffer
    ray = ras.rays(persp, view.proj, r.size)
    planes = ras.planes(persp, positions=bool(ray[RAY_KX] == 0.0))
    # the kept normals are bumped: the bump settings are part of what they depend on
    gkey = (persp, r.renormalize, key if bump else None)
    if record:
        geometry, *kept = ras.phong_geometry(gkey)
    else:  # interpolate, and remember nothing
        geometry, kept = INTERPOLATE, [np.zeros(1, np.int64), np.zeros((KEPT_ROWS, 0), np.float32),
                                       np.zeros(0, np.int32)]  # fmt: skip
    so = ras.objects
    (a_list, one), (s_list, _) = mats_a, mats_s
    mat_a, n_int = a_list[so.drawn[0]]
    mat_s = s_list[so.drawn[0]][0]
    # Phong's read-only table (each triangle's object, the objects' A materials, their
    # exponents), with the S materials beside it: one compiled type for one object and several
    tri_mat, table_a, n_ints = renderer._material_table(ras, mats_a)
    table_s = table_a if one else readonly_view(np.stack([m for m, _ in s_list]))
    slopes = readonly_view(tp.slopes if tp.slopes is not None else _NO_SLOPES)
    tri_src = ras.clipped.source if bump else _NO_TRI_SRC
    img, n = shade_phong_textured(
        gb.tri, gb.extent, planes, r.renormalize, ray, lights.kind, lights.vec, ras.unit,
        lights.color, mat_a, mat_s, n_int, blinn, bg, geometry, *kept, tri_mat, table_a,
        table_s, n_ints, tp.texel, bump, readonly_view(np.ascontiguousarray(tri_src, np.int32)),
        tp.tangents, slopes,
    )  # fmt: skip
    if geometry == KEEP:
        ras.keep_phong_geometry(gkey, *kept)
    counts = {
        "specular_evaluations": int(n),
        "points_lit": gb.covered,
        "phong_geometry": _GEOMETRY_NAMES[geometry],
    }
    return img, counts


def _point_counts(n_spec: int, n_lit: int) -> dict:
    """The shade stats of flat and Gouraud (as the untextured models report them)."""
    return {"specular_evaluations": int(n_spec), "points_lit": int(n_lit), "phong_geometry": None}


def _flat(renderer, ras, v, light_args, mats_a, mats_s, blinn, bg, tp):
    src = ras.clipped.source
    so = ras.objects
    orig, centroids, normals, flip = ras.flat_points(v)
    t = v.front.shape[0]
    a = np.zeros((t, 3), np.float32)
    s = np.zeros((t, 3), np.float32)
    n = 0
    if orig.size:
        owners = None if so.single else so.triangle_object[orig]
        a[orig], _ = renderer._light_points(ras, owners, centroids, normals, flip, light_args,
                                            mats_a, blinn)  # fmt: skip
        s[orig], n = renderer._light_points(ras, owners, centroids, normals, flip, light_args,
                                            mats_s, blinn)  # fmt: skip
    tri_a = a[src] if src.size else np.zeros((0, 3), np.float32)
    tri_s = s[src] if src.size else np.zeros((0, 3), np.float32)
    no = np.zeros((0, 14))
    img = shade_colors_textured(ras.gbuffer.tri, ras.gbuffer.extent, FLAT, tri_a, tri_s, no, no,
                                tp.texel, bg)  # fmt: skip
    # flat's one colour per face: A (T = 1) + S, what the face would be untextured white
    return img, _point_counts(n, orig.size), np.minimum(tri_a + tri_s, 1.0)


def vertex_bump(ras, view, objects, tp: TexturePass, base_dir, ids, N, renorm: bool):
    """Gouraud's bump: the normals (n, 3) of the extended vertices ``ids``, perturbed.

    Each original vertex is perturbed once (:func:`_perturbed_vertices`); a
    vertex the clipper made blends its original triangle's perturbed normals
    by its weights (renormalised), as it blends any other normal.
    """
    perturbed = _perturbed_vertices(view, objects, tp, base_dir, ras.objects)
    cl = ras.clipped
    n_orig = view.P.shape[0]
    out = np.array(N, dtype=np.float64)
    orig = ids < n_orig
    out[orig] = perturbed[ids[orig]]
    if not orig.all():
        j = ids[~orig] - n_orig
        corners = view.triangles[cl.new_source[j]]
        blend = np.einsum("vc,vcd->vd", cl.new_weights[j], perturbed[corners])
        out[~orig] = normalize(blend) if renorm else blend
    return out


def _perturbed_vertices(view, objects, tp: TexturePass, base_dir, so) -> np.ndarray:
    """(k, 3) every original vertex's normal perturbed at the (u, v) of its first corner.

    A vertex takes the (u, v) and the tangents of the first mesh triangle that
    uses it (the textbook's rule, :func:`viewer.render.textbook.bump_vertices`);
    made once per texture pass (a light drag reuses it).
    """
    if "vertex_normals" in tp.derived:
        return tp.derived["vertex_normals"]
    tris = view.triangles.ravel()
    k = view.P.shape[0]
    first = np.full(k, tris.size, np.int64)
    np.minimum.at(first, tris, np.arange(tris.size))
    used = np.flatnonzero(first < tris.size)
    corner = first[used]
    uv = tp.object_uv.reshape(-1, 2)[corner]
    t = corner // 3
    owner = so.triangle_object[t]
    out = np.array(view.N, dtype=np.float64)
    for i in np.unique(owner):
        m = objects[i].material
        f = bumpfield.field(m.bump, base_dir) if m.bumped else None
        if f is None:
            continue
        sel = owner == i
        _h, hu, hv = bumpfield.height(f, uv[sel, 0], uv[sel, 1],
                                      m.bump_height * _object_scale(objects[i]),
                                      m.texture_scale)  # fmt: skip
        pu = tp.tangents[t[sel], :3].astype(np.float64)
        pv = tp.tangents[t[sel], 3:].astype(np.float64)
        out[used[sel]] = bumpfield.perturb(out[used[sel]], pu, pv, hu, hv)
    readonly(out)
    tp.derived["vertex_normals"] = out
    return out


def _gouraud(renderer, ras, view, light_args, mats_a, mats_s, blinn, bg, persp, tp, bump):
    gb = ras.gbuffer
    so = ras.objects
    objects = renderer.scene.config.effective_objects
    k = ras.P.shape[0]
    va = {True: np.zeros((k, 3), np.float32), False: np.zeros((k, 3), np.float32)}
    vs = {True: np.zeros((k, 3), np.float32), False: np.zeros((k, 3), np.float32)}
    n_spec = n_lit = 0
    for facing in (True, False):
        ids, P, N, flip = ras.gouraud_points(facing)
        if not ids.size:
            continue
        if bump:
            N = vertex_bump(ras, view, objects, tp, renderer.scene.base_dir, ids, N,
                            renderer.scene.config.render.renormalize)  # fmt: skip
        owners = None if so.single else so.of_vertices(ids, ras.clipped.new_source)
        va[facing][ids], _ = renderer._light_points(ras, owners, P, N, flip, light_args,
                                                    mats_a, blinn)  # fmt: skip
        vs[facing][ids], n = renderer._light_points(ras, owners, P, N, flip, light_args,
                                                    mats_s, blinn)  # fmt: skip
        n_spec += n
        n_lit += ids.size
    tris = readonly_view(ras.clipped.triangles)
    common = (tris, gb.planes, ras.inv_w, ras.inv_w_top, persp, ras.front)
    planes_a = color_planes(*common, va[True], va[False])
    planes_s = color_planes(*common, vs[True], vs[False])
    no = np.zeros((0, 3), np.float32)
    img = shade_colors_textured(gb.tri, gb.extent, GOURAUD, no, no, planes_a, planes_s,
                                tp.texel, bg)  # fmt: skip
    colors = (np.minimum(va[True] + vs[True], 1.0), np.minimum(va[False] + vs[False], 1.0))
    return img, _point_counts(n_spec, n_lit), colors
