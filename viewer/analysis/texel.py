r"""The texture lookup and the bumped normal at one pixel, computed from the scene.

The inspector asks, for a covered pixel: which (u, v) does it see, which
texel, at which mip level, and with a bump map which normal does it light
with. Nothing here is read back from the shading kernels: each value is
computed again from the frame's geometry and the scene, as the lecture
states it, so a student can check the kernel against it.

(u, v) at the pixel
    The pixel's clipped triangle has three vertices; each is a corner of
    the original triangle or a vertex the near-plane clipper made as
    weights over the original triangle's corners (``Clipped.new_weights``).
    Writing every clipped vertex as such weights :math:`W_i` (a unit
    vector for a corner) gives the pixel's weights over the original
    corners, :math:`\mu = \sum_i \lambda_i W_i`, with :math:`\lambda` the
    inspector's interpolation weights (perspective-correct or screen-space,
    :mod:`viewer.analysis.inspector`), and

    .. math:: (u, v) = \sum_k \mu_k\,(u_k, v_k)

    with :math:`(u_k, v_k)` the corners' coordinates from
    :func:`viewer.scene.uv.corner_uv`.

The screen-space derivatives
    The screen barycentrics are affine in the pixel position (x, y), with
    constant derivatives from the triangle's snapped screen corners
    :math:`v_0, v_1, v_2` (:math:`d_1 = v_1 - v_0`, :math:`d_2 = v_2 - v_0`,
    :math:`\Delta = d_1 \times d_2`):
    :math:`\partial b_1/\partial x = d_{2y}/\Delta`,
    :math:`\partial b_1/\partial y = -d_{2x}/\Delta`,
    :math:`\partial b_2/\partial x = -d_{1y}/\Delta`,
    :math:`\partial b_2/\partial y = d_{1x}/\Delta`. Screen-space
    interpolation :math:`u = \sum b_i u_i` then has
    :math:`u_x = \sum (\partial b_i/\partial x)\,u_i`; perspective-correct
    :math:`u = A / B` with :math:`A = \sum b_i u_i / w_i`,
    :math:`B = \sum b_i / w_i` has, by the quotient rule,
    :math:`u_x = (A_x - u\,B_x) / B` (likewise for y and for v).

The level of detail and the texel
    :math:`\lambda = \log_2 \rho` of the texture's filter rules
    (:func:`viewer.render.texture.filtering.lod`, on the derivatives times
    ``texture_scale``). The texel is the one containing (u, v) at the level
    the filter reads: level 0 for nearest and bilinear; for mipmap the finer
    of the two levels :math:`\lfloor \lambda \rfloor, \lfloor \lambda \rfloor
    + 1` (clamped to the pyramid) that it mixes by the fraction of
    :math:`\lambda`. The filtered colour is
    :func:`~viewer.render.texture.filtering.sample` at (u, v).

The bumped normal
    Blinn's :math:`n' = (n + D) / |n + D|`
    (:func:`viewer.render.bumpfield.perturb`) with n the pixel's
    interpolated normal, the height field's slopes at (u, v)
    (:func:`viewer.render.bumpfield.height`) and the triangle's tangents
    :math:`P_u, P_v` (:func:`viewer.scene.uv.tangents`, object space) taken
    into view space by the object's model matrix and the camera's rotation,
    as every direction along the surface is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..render import bumpfield
from ..render.texture import load_texture
from ..render.texture.filtering import lod, sample
from ..render.transform import camera_basis, model_matrix
from ..scene.schema import ObjectConfig, TextureFilter
from ..scene.sources import load_mesh
from ..scene.uv import corner_uv, tangents
from .frames import screen_xy


@dataclass(frozen=True)
class TexelEval:
    """The texture lookup at one pixel."""

    texture: str  # material.texture
    filter: TextureFilter
    u: float  # interpolated, before texture_scale
    v: float
    scale: tuple[float, float]  # texture_scale
    derivatives: np.ndarray  # (4,) du/dx, dv/dx, du/dy, dv/dy (pixels; before the scale)
    lod: float  # log2 of the footprint in level-0 texels (the mipmap's lambda)
    level: int  # the level the texel below is read from
    level_mix: float  # mipmap: the weight of level + 1 (0 for nearest, bilinear)
    levels: int  # how many levels the texture has
    size: tuple[int, int]  # (h, w) of that level
    row: int  # the texel containing (u, v) on that level (row 0 at the top, v = 1)
    col: int
    texel: np.ndarray  # (3,) its colour
    color: np.ndarray  # (3,) the filtered colour, what replaces C in the ambient and diffuse


@dataclass(frozen=True)
class BumpEval:
    """Blinn's perturbed normal at one pixel."""

    bump: str  # material.bump
    height: float  # h = b f(s u, s v), object units
    slopes: np.ndarray  # (2,) h_u, h_v
    Pu: np.ndarray  # (3,) the triangle's dP/du, view space
    Pv: np.ndarray  # (3,)
    N: np.ndarray  # (3,) the interpolated normal (unit)
    N_bumped: np.ndarray  # (3,) n' (unit)
    tilt_deg: float  # the angle between them


def split_colors(P, N, lights, material, illumination) -> tuple[np.ndarray, np.ndarray]:
    """(A, S) at one point, each clamped to [0, 1]: the equation with C = 1 and no specular
    term, and the specular term alone (the parts a texel multiplies and does not)."""
    from dataclasses import replace

    from ..render.illumination import terms

    white = replace(material, color=(1.0, 1.0, 1.0), specular=0.0)
    a = terms(P, N, lights, white, illumination).total
    shiny = replace(material, ambient=0.0, diffuse=0.0)
    s = terms(P, N, lights, shiny, illumination).total
    return np.clip(a, 0.0, 1.0), np.clip(s, 0.0, 1.0)


def _frozen(*arrays) -> None:
    for a in arrays:
        a.flags.writeable = False


def vertex_weights(frame, tri: int) -> tuple[int, np.ndarray]:
    """(original triangle, W (3, 3)): row i the weights of clipped vertex i of ``tri`` over
    the original triangle's corners (a unit row for a corner itself)."""
    clipped = frame.raster.clipped
    src = int(clipped.source[tri])
    corners = frame.view.triangles[src]
    k = frame.view.P.shape[0]  # vertex ids from k on are the clipper's
    W = np.zeros((3, 3))
    for i, vid in enumerate(clipped.triangles[tri]):
        if vid < k:
            W[i, int(np.flatnonzero(corners == vid)[0])] = 1.0
        else:
            W[i] = clipped.new_weights[vid - k]
    return src, W


def _local(frame, src: int) -> tuple[int, int]:
    """(scene index of the object, the triangle's index in that object's mesh)."""
    objs = frame.objects
    obj = int(objs.triangle_object[src])
    pos = objs.drawn.index(obj)
    return obj, src - int(objs.triangle_start[pos])


def object_corner_uv(obj: ObjectConfig, base_dir):
    """(m, 3, 2) the object's corner (u, v), and its mesh; (None, mesh) without coordinates."""
    mesh = load_mesh(obj.mesh, base_dir)  # cached: the renderer loaded it
    return corner_uv(mesh, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value), mesh


def screen_derivatives(frame, tri: int, xy_corners: np.ndarray, bary, values, persp: bool):
    """(2, d): d/dx and d/dy of the attribute ``values`` (3, d) of the clipped vertices,
    interpolated at screen barycentrics ``bary`` (module docstring)."""
    v = np.asarray(xy_corners, dtype=np.float64)
    d1, d2 = v[1] - v[0], v[2] - v[0]
    den = d1[0] * d2[1] - d1[1] * d2[0]
    db1 = np.array([d2[1], -d2[0]]) / den  # (d/dx, d/dy)
    db2 = np.array([-d1[1], d1[0]]) / den
    db = np.stack([-db1 - db2, db1, db2])  # (3 vertices, 2 directions)
    values = np.asarray(values, dtype=np.float64)
    if not persp:
        return db.T @ values
    inv_w = frame.raster.inv_w[frame.raster.clipped.triangles[tri]]
    q = np.asarray(bary, dtype=np.float64) * inv_w
    A, B = q @ values, q.sum()
    Ad = (db * inv_w[:, None]).T @ values  # (2, d)
    Bd = (db * inv_w[:, None]).sum(axis=0)  # (2,)
    return (Ad - np.outer(Bd, A / B)) / B


def _pixel_object(renderer, px, index: int):
    """What both lookups start from at pixel ``index`` of ``px``: the frame, the pixel's
    clipped triangle, its vertices' weights over the original corners, the original
    triangle's number in its object's mesh, and the object."""
    f = renderer.frame
    tri = int(px.tri[index])
    src, W = vertex_weights(f, tri)
    obj_index, local = _local(f, src)
    return f, tri, W, local, renderer.scene.config.effective_objects[obj_index]


def texel_at(renderer, px, index: int = 0, xy_corners=None) -> TexelEval | None:
    """The texture lookup at pixel ``index`` of the inspector's PixelSet ``px``; None if the
    pixel's object has no texture."""
    f, tri, W, local, obj = _pixel_object(renderer, px, index)
    m = obj.material
    if not m.textured:
        return None
    uv_corners, _mesh = object_corner_uv(obj, renderer.scene.base_dir)
    uv_vertices = W @ uv_corners[local]  # (3 clipped vertices, 2)
    u, v = np.asarray(px.weights[index], dtype=np.float64) @ uv_vertices
    xy = screen_xy(renderer)[f.raster.clipped.triangles[tri]] if xy_corners is None else xy_corners
    d = screen_derivatives(f, tri, xy, px.bary[index], uv_vertices, px.perspective)
    dudx, dvdx, dudy, dvdy = d[0, 0], d[0, 1], d[1, 0], d[1, 1]
    tex = load_texture(m.texture, renderer.scene.base_dir)
    levels = tex.levels
    su, sv = m.texture_scale
    h0, w0 = levels[0].shape[:2]
    lam = float(lod(dudx * su, dvdx * sv, dudy * su, dvdy * sv, h0, w0))
    if m.texture_filter is TextureFilter.MIPMAP:
        top = len(levels) - 1
        clamped = min(max(lam, 0.0), float(top))
        level = min(int(np.floor(clamped)), top)
        mix = clamped - level if level < top else 0.0
    else:
        level, mix = 0, 0.0
    us, vs = u * su, v * sv
    lv = levels[level]
    h, w = lv.shape[:2]
    row = int(h - 1 - np.floor((vs - np.floor(vs)) * h)) % h
    col = int(np.floor((us - np.floor(us)) * w)) % w
    color = sample(levels, us, vs, m.texture_filter.value, lam).reshape(3)
    out = TexelEval(
        texture=m.texture,
        filter=m.texture_filter,
        u=float(u),
        v=float(v),
        scale=(float(su), float(sv)),
        derivatives=np.array([dudx, dvdx, dudy, dvdy]),
        lod=lam,
        level=level,
        level_mix=float(mix),
        levels=len(levels),
        size=(h, w),
        row=row,
        col=col,
        texel=lv[row, col].astype(np.float64),
        color=np.asarray(color, dtype=np.float64),
    )
    _frozen(out.derivatives, out.texel, out.color)
    return out


def bump_at(renderer, px, index: int = 0) -> BumpEval | None:
    """Blinn's normal at pixel ``index`` of ``px``; None if its object has no bump map
    (or is displaced: then the geometry itself carries the bumps)."""
    _f, _tri, W, local, obj = _pixel_object(renderer, px, index)
    cfg = renderer.scene.config
    m = obj.material
    if not m.bumped:
        return None
    uv_corners, mesh = object_corner_uv(obj, renderer.scene.base_dir)
    u, v = np.asarray(px.weights[index], dtype=np.float64) @ W @ uv_corners[local]
    field = bumpfield.field(m.bump, renderer.scene.base_dir)
    if field is None:  # (m.bumped: bump is not "", so there is a field)
        return None
    h, hu, hv = bumpfield.height(field, u, v, m.bump_height, m.texture_scale)
    tri_vertices = mesh.triangles[local : local + 1]
    pu, pv = tangents(mesh.positions, tri_vertices, uv_corners[local : local + 1])
    rot, _eye = camera_basis(cfg.camera)
    to_view = rot @ model_matrix(obj.transform)[:3, :3]
    pu, pv = to_view @ pu[0], to_view @ pv[0]
    n = np.asarray(px.N[index], dtype=np.float64)
    n = n / np.linalg.norm(n)
    nb = bumpfield.perturb(n, pu, pv, float(hu), float(hv))
    tilt = float(np.degrees(np.arccos(np.clip(n @ nb, -1.0, 1.0))))
    out = BumpEval(
        bump=m.bump,
        height=float(h),
        slopes=np.array([float(hu), float(hv)]),
        Pu=pu,
        Pv=pv,
        N=n,
        N_bumped=np.asarray(nb, dtype=np.float64),
        tilt_deg=tilt,
    )
    _frozen(out.slopes, out.Pu, out.Pv, out.N, out.N_bumped)
    return out
