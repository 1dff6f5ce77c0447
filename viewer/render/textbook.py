r"""The textbook renderer: the lecture's pipeline in plain numpy and Python.

This module is the specification of the picture. Read from top to bottom it
is the lecture, one short function per stage:

1. **model-view and projection** (:func:`model_view`, :func:`projection`,
   :func:`vertex_stage`): object space to view space (the eye at the origin,
   looking down -z) to clip space (x, y, z, w);
2. **clipping** (:func:`clip_triangle`): against the near and far planes in
   homogeneous coordinates, before the divide; a new corner is a blend of the
   triangle's corners, and its attributes are recalculated from the blend
   (:func:`recalculate`);
3. **viewport and rasterizer** (:func:`viewport`, :func:`fragments`,
   :func:`rasterize`): the divide, pixels, a bounding box, three edge
   functions, the top-left rule, a z-buffer;
4. **the illumination model** (:func:`illuminate`), written once;
5. **shading** (:func:`flat`, :func:`gouraud`, :func:`phong`): where the
   model is evaluated, and how values travel along the edges and spans of
   the scanline algorithm (:func:`scanline`), in screen space or
   perspective-correct (:func:`varyings`);
6. **textures and bump mapping** (:func:`texel`, :func:`textured`,
   :func:`bump`): (u, v) interpolated like every other attribute, the
   texel looked up with the level of detail from its screen-space
   derivatives, and put in place of C in the ambient and diffuse terms;
   Blinn's perturbed normal from a height field's slopes.

A scene of several objects (:func:`draw`) runs stages 1 and 2 for each
object, with its own model matrix, into one list of triangles that share
one z-buffer; each triangle remembers its object, whose material lights it.

Screen coordinates are pixels, x right and y down, pixel (c, r) centred at
(c + 0.5, r + 0.5); row 0 of the image is the top. Everything is float64.

It is slow (Python loops over triangles, scanlines and pixels) and meant to
be read: ``viewer.render_textbook(scene)`` draws the picture of
``viewer.render(scene)``, and ``tests/render/test_textbook.py`` holds the
fast renderer's numba kernels to it, pixel by pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from itertools import chain
from pathlib import Path

import numpy as np

from ..scene.schema import (
    Illumination,
    LightKind,
    MaterialConfig,
    NormalMatrix,
    Projection,
    Shading,
)
from ..scene.uv import corner_uv
from ..scene.uv import tangents as uv_tangents
from . import bumpfield
from .geometry import displacement_key, normals, object_mesh
from .geometry import geometry as geometry  # the stage 1 the tests and the Code dock call
from .texture import filtering, load_texture
from .transform import model_matrix

SUBPIXEL = 256  # corners are snapped to 1/256 pixel, a GPU's 8 sub-pixel bits
HALF = SUBPIXEL // 2  # a pixel centre, in sub-pixels from the pixel's corner
# edge functions multiply two sub-pixel coordinates: exact in int64 within 2^20 pixels
LIMIT = 2**20 * SUBPIXEL


def cross(a, b) -> np.ndarray:
    """a x b of two 3-vectors (np.cross does the same, with axis handling that is slow here)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def unit(v: np.ndarray) -> np.ndarray:
    """v / |v| along the last axis; the zero vector stays zero (no normal, never NaN)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v, dtype=float), where=n > 0)


# ------------------------------------------------------- 1. model-view and projection
def look_at(camera) -> tuple[np.ndarray, np.ndarray]:
    """The view axes (rows: right, up, back) in world space, and the eye.

    The camera looks down its -z axis; ``view_up`` is made perpendicular to it.
    """
    eye = np.asarray(camera.position, dtype=float)
    forward = unit(np.asarray(camera.focal_point, dtype=float) - eye)
    right = unit(cross(forward, camera.view_up))
    up = cross(right, forward)
    return np.stack([right, up, -forward]), eye


def model_view(transform, camera, normal_matrix) -> tuple[np.ndarray, np.ndarray]:
    """The model-view matrix MV = V M (3, 4) and the normal matrix (3, 3).

    The eye is subtracted from the model's translation *before* the rotation,
    so a scene far from the origin keeps its digits near the camera. Normals
    go by the inverse transpose of MV's linear part A: if n.t = 0 for a tangent
    t, then (A^-T n).(A t) = n.t = 0. ``"model"`` takes A itself (lesson 10).
    """
    M = model_matrix(transform)  # scale, rotate about x, y, z, translate (the schema)
    R, eye = look_at(camera)
    A = R @ M[:3, :3]
    mv = np.column_stack([A, R @ (M[:3, 3] - eye)])
    if NormalMatrix(normal_matrix) is NormalMatrix.MODEL:
        return mv, A
    return mv, np.linalg.inv(A).T


def projection(camera, aspect: float) -> np.ndarray:
    """The projection matrix (4, 4), view to clip space, OpenGL's (depth -1 near, 1 far).

    Perspective: x and y scaled by cot(fov / 2) (x also by 1 / aspect), and
    w = -z, the distance by which the divide shrinks what is far. Parallel:
    the box of half height ``parallel_scale`` scaled to [-1, 1], and w = 1.
    """
    near, far = camera.clipping_range
    p = np.zeros((4, 4))
    if camera.projection is Projection.PARALLEL:
        s = camera.parallel_scale
        p[0, 0], p[1, 1], p[3, 3] = 1.0 / (s * aspect), 1.0 / s, 1.0
        p[2, 2], p[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
    else:
        cot = 1.0 / math.tan(math.radians(camera.view_angle) / 2.0)
        p[0, 0], p[1, 1], p[3, 2] = cot / aspect, cot, -1.0
        p[2, 2], p[2, 3] = -(far + near) / (far - near), -2.0 * far * near / (far - near)
    return p


def vertex_stage(mesh, mv, normal_matrix, proj, renormalize: bool):
    """The vertex shader: view positions P, view normals N (k, 3), clip coordinates (k, 4)."""
    P = mesh.positions @ mv[:, :3].T + mv[:, 3]
    N = mesh.normals @ normal_matrix.T
    if renormalize:  # a scaling model-view changes the normals' lengths; light needs unit N
        N = unit(N)
    clip = np.column_stack([P, np.ones(len(P))]) @ proj.T
    return P, N, clip


# ------------------------------------------------------------------------ 2. clipping
# Planes as homogeneous 4-vectors: c is inside where plane . c >= 0. Clipped before the
# divide, because after it a point behind the eye (w < 0) would land in front, mirrored.
NEAR = np.array([0.0, 0.0, 1.0, 1.0])  # z + w >= 0
FAR = np.array([0.0, 0.0, -1.0, 1.0])  # w - z >= 0


def clip_polygon(polygon: list, plane: np.ndarray) -> list:
    """Sutherland-Hodgman: the part of a convex polygon inside one plane.

    A corner is a pair (clip coordinates (4,), weights (3,)), the weights
    blending the original triangle's three corners into this one.
    """
    out = []
    for a, b in zip(polygon, polygon[1:] + polygon[:1], strict=True):
        da, db = plane @ a[0], plane @ b[0]
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            # the crossing, always measured from the inside end: the neighbour sharing
            # this edge walks it the other way and must find the very same point
            (p, dp), (q, dq) = ((a, da), (b, db)) if da >= 0 else ((b, db), (a, da))
            s = dp / (dp - dq)  # from inside corner p towards outside corner q
            out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    return out


def clip_triangle(clip: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """A triangle (its corners' clip coordinates (3, 4)) clipped, as a fan of triangles.

    Each piece is (clip coordinates (3, 4), weights (3, 3)): row i blends the
    original corners into the piece's corner i (an identity row: an old corner).
    """
    if all(plane @ c >= 0 for plane in (NEAR, FAR) for c in clip):
        return [(clip, np.eye(3))]  # wholly inside: nothing to cut
    polygon = [(clip[i], np.eye(3)[i]) for i in range(3)]
    for plane in (NEAR, FAR):
        polygon = clip_polygon(polygon, plane)
    fan = [(polygon[0], polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]
    return [(np.array([c for c, _ in t]), np.array([w for _, w in t])) for t in fan]


def recalculate(weights, P, N, renormalize: bool) -> tuple[np.ndarray, np.ndarray]:
    """Recalculate after clipping: the corners' positions and normals (3, 3) from their weights.

    Clip space is a linear image of view space, so the blend that made a new
    corner in clip space makes it in view space too. Its normal is the same
    blend of the corners' normals, renormalised: never copied from a neighbour.
    """
    N = weights @ N
    return weights @ P, unit(N) if renormalize else N


def faces_viewer(P: np.ndarray, parallel: bool) -> bool:
    """The back-face test: is the eye on the front side of the triangle's plane (P: (3, 3))?

    The front side is where the counter-clockwise normal (P1 - P0) x (P2 - P0)
    points. The eye is the view-space origin, in front when N.(0 - P0) >= 0;
    in parallel projection it is infinitely far up +z, in front when N_z >= 0.
    """
    n = cross(P[1] - P[0], P[2] - P[0])
    return bool(n[2] >= 0) if parallel else bool(-n @ P[0] >= 0)


# ---------------------------------------------------------- 3. viewport and rasterizer
@dataclass
class Triangle:
    """A triangle after clipping, as the rasterizer and the shaders take it."""

    source: int  # the mesh triangle it was cut from
    front: bool  # faces the viewer; two-sided lighting flips N on the others
    screen: np.ndarray  # (3, 2) int64 corners, in 1/256 pixel
    depth: np.ndarray  # (3,) what the z-buffer keeps, per corner: larger is nearer
    inv_w: np.ndarray  # (3,) 1 / w per corner, for perspective-correct interpolation
    P: np.ndarray  # (3, 3) view positions of the corners
    N: np.ndarray  # (3, 3) view normals of the corners
    obj: int = 0  # the scene object it belongs to (its material lights it)
    corners: np.ndarray | None = None  # (3, 3) view positions of the whole mesh triangle
    uv: np.ndarray | None = None  # (3, 2) texture coordinates of the corners, if any
    tangents: np.ndarray | None = None  # (2, 3) P_u, P_v of the mesh triangle, view space


def viewport(clip: np.ndarray, width: int, height: int) -> np.ndarray:
    """The perspective divide and the viewport: clip (n, 4) to screen (n, 2) int64 sub-pixels."""
    ndc = clip[:, :3] / clip[:, 3:]
    x = (ndc[:, 0] + 1.0) * width / 2.0
    y = (1.0 - ndc[:, 1]) * height / 2.0  # y down: row 0 is the top of the image
    # snapped to the sub-pixel grid (halves up), so that the edge functions are exact
    screen = np.floor(np.column_stack([x, y]) * SUBPIXEL + 0.5)
    if not np.all(np.abs(screen) < LIMIT):
        raise ValueError("a corner more than 2^20 pixels off screen: beyond the textbook")
    return screen.astype(np.int64)


def edge(a, b, p):
    """The edge function of a -> b at p: twice the signed area of the triangle (a, b, p).

    Zero on the line through a and b, positive on one side, negative on the
    other: a point is inside a triangle where all three are positive.
    """
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def owns_ties(a, b) -> bool:
    """The top-left rule: does the edge a -> b own the pixel centres exactly on it?

    Exactly one of two triangles sharing the edge must draw such a pixel.
    OpenGL gives it to the one whose top or left edge it is, rows counted from
    the bottom: on this y-down screen, a bottom or left edge. With the corners
    in the order of positive area, a left edge runs up, a bottom edge left.
    """
    dx, dy = b[0] - a[0], b[1] - a[1]
    return bool(dy < 0 or (dy == 0 and dx < 0))


def fragments(tri: Triangle, shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pixels (rows, cols) a triangle covers, and its depth at each.

    Every pixel of its bounding box is tested: the three edge functions at
    its centre, in exact integers. Divided by the area they are the
    barycentric weights, which interpolate the depth.
    """
    v = tri.screen
    area = edge(v[0], v[1], v[2])
    if area == 0:  # zero area after snapping: no pixel centre is inside
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
    corners = [0, 1, 2] if area > 0 else [0, 2, 1]  # seen from behind it winds the other way
    (x0, y0), (x1, y1) = v.min(axis=0) // SUBPIXEL, v.max(axis=0) // SUBPIXEL  # the box
    rows = np.arange(max(y0, 0), min(y1, shape[0] - 1) + 1)[:, None]
    cols = np.arange(max(x0, 0), min(x1, shape[1] - 1) + 1)[None, :]
    centre = (cols * SUBPIXEL + HALF, rows * SUBPIXEL + HALF)
    inside, z = np.ones((rows.size, cols.size), bool), np.zeros((rows.size, cols.size))
    for i in range(3):  # the edge opposite corner i, from corner i + 1 to corner i + 2
        a, b = v[corners[(i + 1) % 3]], v[corners[(i + 2) % 3]]
        e = edge(a, b, centre)
        inside = inside & ((e > 0) | ((e == 0) & owns_ties(a, b)))
        z = z + e / abs(area) * tri.depth[corners[i]]  # e / area: corner i's weight
    r, c = np.nonzero(inside)
    return rows[r, 0], cols[0, c], z[r, c]


def rasterize(triangles: list[Triangle], shape) -> tuple[np.ndarray, np.ndarray]:
    """The z-buffer algorithm: per pixel, the index of the nearest triangle (-1: none), its depth.

    A fragment replaces what the buffer holds when it is at least as near
    (>=, OpenGL's GL_LEQUAL): of two triangles at the same depth, the later wins.
    """
    ids = np.full(shape, -1, dtype=np.int64)
    zbuffer = np.full(shape, -np.inf)
    for k, tri in enumerate(triangles):
        rows, cols, z = fragments(tri, shape)
        nearer = z >= zbuffer[rows, cols]
        zbuffer[rows[nearer], cols[nearer]] = z[nearer]
        ids[rows[nearer], cols[nearer]] = k
    return ids, zbuffer


# --------------------------------------------------------- 4. the illumination model
def lights_in_view(lights, R: np.ndarray, eye: np.ndarray) -> list:
    """Each light in view space: (kind, L for a directional light or its position, Il)."""
    out = []
    for light in lights:
        Il = np.asarray(light.color) * light.intensity  # the light's colour times intensity
        p, f = np.asarray(light.position, dtype=float), np.asarray(light.focal_point, dtype=float)
        if light.kind is LightKind.DIRECTIONAL:
            # it travels from its position to its focal point; L points back, to the light
            d = p - f
            out.append((LightKind.DIRECTIONAL, unit(d if light.follow_camera else R @ d), Il))
        else:  # a follow_camera light is given in view coordinates already
            out.append((LightKind.POINT, p if light.follow_camera else R @ (p - eye), Il))
    return out


def illuminate(P, N, lights, material, illumination) -> np.ndarray:
    """The illumination model at view-space point P with normal N: I (3,) in [0, 1].

    N must already face the viewer (two-sided lighting flips it on back faces)::

        I = ka C + sum over lights [ kd max(N.L, 0) C Il + ks S Cs Il ]

    then clamped to [0, 1]. S is :func:`specular`; L points from P to the light.
    """
    C, Cs = np.asarray(material.color), np.asarray(material.specular_color)
    V = unit(-P)  # towards the eye at the origin: a local viewer, per point
    I = material.ambient * C  # ambient: light from everywhere, from no light in particular
    for kind, vec, Il in lights:
        L = vec if kind is LightKind.DIRECTIONAL else unit(vec - P)
        NL = N @ L
        if NL <= 0.0:
            continue  # the light is behind the surface: no diffuse, and S = 0 (the contract)
        I = I + material.diffuse * NL * C * Il  # diffuse: Lambert's cosine law
        S = specular(N, L, V, NL, material.exponent(illumination), illumination)
        I = I + material.specular * S * Cs * Il  # specular: the highlight, in the light's colour
    return np.clip(I, 0.0, 1.0)


def specular(N, L, V, NL: float, n: float, illumination) -> float:
    """S, how much of the light the surface mirrors towards the eye.

    Phong: S = max(R.V, 0)^n with R = 2 (N.L) N - L, L mirrored about N.
    Blinn-Phong: S = max(N.H, 0)^n with H = (L + V) / |L + V|, halfway between.
    """
    if Illumination(illumination) is Illumination.BLINN_PHONG:
        s = N @ unit(L + V)
    else:
        s = (2.0 * NL * N - L) @ V
    # at most 1 for unit vectors; rounding can pass it, and 1.0000001^n overflows for huge n
    return min(max(float(s), 0.0), 1.0) ** n


def to_8bit(I: np.ndarray) -> np.ndarray:
    """round(255 I), halves up, of I clamped to [0, 1]: no gamma."""
    return np.floor(np.clip(I, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


# ------------------------------------------------------------------------ 5. shading
def flat(image, ids, k, tri: Triangle, light, corners) -> None:
    """Flat shading: the model once per polygon, at its centroid, with its face normal.

    ``corners``: the view positions (3, 3) of the mesh triangle the piece was
    cut from, so that all the pieces of a clipped triangle share its colour.
    """
    normal = unit(cross(corners[1] - corners[0], corners[2] - corners[0]))
    colour = light(corners.mean(axis=0), normal if tri.front else -normal)
    image[ids == k] = to_8bit(colour)


def gouraud(image, ids, k, tri: Triangle, light, perspective: bool) -> None:
    """Gouraud shading: the model at the corners, the shades interpolated.

    Each corner is lit with its vertex normal and clamped (a corner made by
    clipping too: it was recalculated, not interpolated). The shades are
    interpolated to P and Q along the edges, then to X along the span.
    """
    sign = 1.0 if tri.front else -1.0
    shades = np.array([light(tri.P[i], sign * tri.N[i]) for i in range(3)])
    for r, c, A in scanline(tri, varyings(shades, tri, perspective), ids, k):
        image[r, c] = to_8bit(A[:-1] / A[-1])


def phong(image, ids, k, tri: Triangle, light, perspective: bool, renormalize: bool) -> None:
    """Phong shading: normals interpolated as Gouraud's shades are, the model at every pixel.

    The view position is interpolated beside it (V and a point light's L need
    it). N, shorter between two unit vectors, is renormalised unless
    ``render.renormalize`` is false (lesson 17 shows the darkening).
    """
    sign = 1.0 if tri.front else -1.0
    A = varyings(np.hstack([sign * tri.N, tri.P]), tri, perspective)  # (N, P) per corner
    for r, c, A_X in scanline(tri, A, ids, k):
        N, P = np.split(A_X[:-1] / A_X[-1], 2)
        image[r, c] = to_8bit(light(P, unit(N) if renormalize else N))


def varyings(q: np.ndarray, tri: Triangle, perspective: bool) -> np.ndarray:
    """What the scanline interpolates, per corner (3, d + 1), from the corner values q (3, d).

    Screen-space (the lecture's scanline algorithm): q and 1. Perspective-
    correct: q / w and 1 / w, which (unlike q) are linear on the screen. At
    a pixel the value is the ratio of the two interpolants, A[:-1] / A[-1].
    """
    w = tri.inv_w if perspective else np.ones(3)
    return np.column_stack([q * w[:, None], w])


def scanline(tri: Triangle, A: np.ndarray, ids, k):
    """Scan conversion: (r, c, A_X) at every pixel triangle k owns in the G-buffer.

    The scanline y = r + 0.5 crosses two edges, at P and Q: the long edge from
    the top corner to the bottom one, and one of the two short edges, above
    or below the middle corner. A_P and A_Q are interpolated along them, A_X
    along the span between, each by one addition per step.
    """
    x, y = tri.screen[:, 0] / SUBPIXEL, tri.screen[:, 1] / SUBPIXEL
    top, mid, bot = np.argsort(y, kind="stable")
    mine = ids == k
    owned = np.flatnonzero(mine.any(axis=1))
    rows = range(owned[0], owned[-1] + 1)
    # the first scanline at or below the middle corner (none, if it is level with the bottom)
    split = rows.stop if y[mid] == y[bot] else max(math.ceil(y[mid] - 0.5), rows.start)
    upper, lower = range(rows.start, min(split, rows.stop)), range(split, rows.stop)
    corner = [(x[i], y[i], A[i]) for i in range(3)]
    long = edge_walk(corner[top], corner[bot], rows)
    short = chain(
        edge_walk(corner[top], corner[mid], upper), edge_walk(corner[mid], corner[bot], lower)
    )
    for r, (xa, Aa), (xb, Ab) in zip(rows, long, short, strict=True):
        (xP, AP), (xQ, AQ) = sorted([(xa, Aa), (xb, Ab)], key=lambda e: e[0])
        yield from span(r, xP, AP, xQ, AQ, mine[r])


def edge_walk(a, b, rows: range):
    """(x, A) where the scanlines of ``rows`` cross the edge from corner a to corner b.

    The first is interpolated from a; each next adds the steps per scanline,
    dx/dy and dA/dy: incremental, as the lecture computes it.
    """
    if not rows:
        return
    (xa, ya, Aa), (xb, yb, Ab) = a, b
    dx, dA = (xb - xa) / (yb - ya), (Ab - Aa) / (yb - ya)
    t = rows.start + 0.5 - ya  # from corner a down to the first scanline
    x, A = xa + t * dx, Aa + t * dA
    for _ in rows:
        yield x, A
        x, A = x + dx, A + dA


def span(r: int, xP: float, AP, xQ: float, AQ, mine: np.ndarray):
    """Along the span from P to Q: (r, c, A_X) at the pixels ``mine`` marks, A_X += dA/dx."""
    cols = np.flatnonzero(mine)
    if not cols.size:
        return  # the triangle is hidden all along this scanline
    dA = (AQ - AP) / (xQ - xP) if xQ > xP else 0.0 * AP  # a span of one point: P = Q
    A = AP + (cols[0] + 0.5 - xP) * dA  # from P to the first pixel centre
    for c in range(cols[0], cols[-1] + 1):
        if mine[c]:
            yield r, c, A
        A = A + dA


# --------------------------------------------------- 6. textures and bump mapping
@dataclass
class Surface:
    """What a textured or bump-mapped object's pixels are shaded with."""

    material: MaterialConfig  # texture, texture_scale, texture_filter, bump, bump_height
    lights: list
    illumination: Illumination
    base_dir: Path | str
    size: tuple[int, int]
    perspective: bool
    scale: tuple[float, float, float]  # the object's transform.scale (bump heights)


def screen_gradient(tri: Triangle, q: np.ndarray) -> np.ndarray:
    """(dq/dx, dq/dy) of a quantity q (3,) given at the corners and linear on the screen.

    A linear function on the screen is a plane through the three corners
    (x_i, y_i, q_i): its slopes solve [x1 - x0, y1 - y0; x2 - x0, y2 - y0] g = [q1 - q0; q2 - q0].
    """
    xy = tri.screen / SUBPIXEL
    edges = np.array([xy[1] - xy[0], xy[2] - xy[0]])
    return np.linalg.solve(edges, np.array([q[1] - q[0], q[2] - q[0]]))


def texel(tri: Triangle, uv: np.ndarray, q: float, surface: Surface) -> np.ndarray:
    """The texel T (3,) at a pixel whose interpolated (u, v) is ``uv`` and 1/w is q.

    u/w and 1/w are linear on the screen (u itself, without perspective
    correction), so by the quotient rule du/dx = (d(u/w)/dx - u d(1/w)/dx) / (1/w).
    The level of detail is log2 of the pixel's larger step in texels
    (``filtering.lod``), then ``texture_filter`` looks (u, v) up, both times
    ``texture_scale`` (the number of repeats).
    """
    m = surface.material
    tex = load_texture(m.texture, surface.base_dir)
    assert tex is not None and tri.uv is not None  # a textured object's triangle
    w = tri.inv_w if surface.perspective else np.ones(3)
    dq = screen_gradient(tri, w)
    du = (screen_gradient(tri, tri.uv[:, 0] * w) - uv[0] * dq) / q
    dv = (screen_gradient(tri, tri.uv[:, 1] * w) - uv[1] * dq) / q
    su, sv = m.texture_scale
    h, wt = tex.image.shape[:2]
    lam = filtering.lod(su * du[0], sv * dv[0], su * du[1], sv * dv[1], h, wt)
    u, v = np.array([su * uv[0]]), np.array([sv * uv[1]])
    return filtering.sample(tex.levels, u, v, m.texture_filter.value, np.array([lam]))[0]


def lit_parts(P, N, surface: Surface, clamp: bool) -> tuple[np.ndarray, np.ndarray]:
    """The model split where a texel enters it: A (3,) and S (3,) at P with normal N.

    ::

        A = ka + sum over lights kd max(N.L, 0) Il      (what multiplies C, or the texel)
        S = sum over lights ks S Cs Il                   (the specular term keeps Cs)

    so that I = T A + S. Gouraud clamps each part at the corners (its colours
    are clamped), Phong only their sum at the pixel (``clamp`` False).
    """
    m = surface.material
    V = unit(-P)
    A, S = np.full(3, m.ambient), np.zeros(3)
    for kind, vec, Il in surface.lights:
        L = vec if kind is LightKind.DIRECTIONAL else unit(vec - P)
        NL = N @ L
        if NL <= 0.0:
            continue  # behind the surface: no diffuse, and S = 0
        A = A + m.diffuse * NL * Il
        n = m.exponent(surface.illumination)
        S = (
            S
            + m.specular
            * specular(N, L, V, NL, n, surface.illumination)
            * np.asarray(m.specular_color)
            * Il
        )
    return (np.clip(A, 0.0, 1.0), np.clip(S, 0.0, 1.0)) if clamp else (A, S)


def bump(N, tri: Triangle, uv: np.ndarray, surface: Surface) -> np.ndarray:
    """Blinn's perturbed normal at (u, v): N tilted by the height field's slopes.

    h = b f(s_u u, s_v v) (b = ``bump_height`` in object units, times the
    object's size factor in view space); the normal of the surface moved by h
    along N is N + (h_u N x P_v - h_v N x P_u) / |P_u x P_v|
    (:func:`viewer.render.bumpfield.perturb`).
    """
    m = surface.material
    field = bumpfield.field(m.bump, surface.base_dir)
    assert field is not None and tri.tangents is not None  # a bump-mapped object's triangle
    size = abs(float(np.prod(surface.scale))) ** (1.0 / 3.0)
    _, hu, hv = bumpfield.height(field, np.array([uv[0]]), np.array([uv[1]]),
                                 m.bump_height * size, m.texture_scale)  # fmt: skip
    pu, pv = tri.tangents
    return bumpfield.perturb(N[None], pu[None], pv[None], hu, hv)[0]


def bump_vertices(mesh, P, N, uv, surface: Surface) -> np.ndarray:
    """Gouraud's bump: every vertex normal N (k, 3) perturbed once, before assembly.

    A vertex has one normal, so it takes the (u, v) and the tangents of the
    first triangle that uses it (a seam's other copy of u differs by a whole
    repeat, where a whole-numbered ``texture_scale`` gives the same slopes).
    """
    out = np.array(N, dtype=float)
    done = np.zeros(len(N), bool)
    for t, corners in enumerate(mesh.triangles):
        for k, i in enumerate(corners):
            if done[i]:
                continue
            done[i] = True
            tri = Triangle(t, True, np.zeros((3, 2), np.int64), np.ones(3), np.ones(3),
                           P[corners], N[corners])  # fmt: skip
            tri.tangents = np.array(uv_tangents(P[corners], [[0, 1, 2]], uv[t][None]))[:, 0]
            out[i] = bump(N[i], tri, uv[t, k], surface)
    return out


def textured(image, ids, k, tri: Triangle, surface: Surface, shading, renormalize, uv_out):
    """A textured (or bump-mapped) triangle: I = T A + S at every pixel it owns.

    The texel varies across the triangle, so every model applies it per pixel:
    Phong lights A and S at the pixel (its normal bumped first); Gouraud lights
    them at the corners (their normals bumped per vertex, :func:`bump_vertices`)
    and interpolates both; flat lights them once, at the centroid. Without a
    texture (a bump map alone) T is the material colour C. (u, v) travels with
    the other varyings along edges and spans.
    """
    m = surface.material
    uv3, corners = tri.uv, tri.corners
    assert uv3 is not None and corners is not None  # assembled with texture coordinates
    sign = 1.0 if tri.front else -1.0
    if shading is Shading.PHONG:
        q = np.hstack([sign * tri.N, tri.P, uv3])
    elif shading is Shading.GOURAUD:  # the corners' normals were bumped per vertex
        parts = [lit_parts(tri.P[i], sign * tri.N[i], surface, True) for i in range(3)]
        q = np.hstack([np.array([np.hstack(p) for p in parts]), uv3])
    else:
        n = unit(cross(corners[1] - corners[0], corners[2] - corners[0]))
        flat_a, flat_s = lit_parts(corners.mean(axis=0), sign * n, surface, True)
        q = uv3
    for r, c, A_X in scanline(tri, varyings(q, tri, surface.perspective), ids, k):
        X = A_X[:-1] / A_X[-1]
        uv = X[-2:]
        if shading is Shading.PHONG:
            N = unit(X[:3]) if renormalize else X[:3]
            if m.bumped:
                N = bump(N, tri, uv, surface)
            a, s = lit_parts(X[3:6], N, surface, False)
        elif shading is Shading.GOURAUD:
            a, s = X[:3], X[3:6]
        else:
            a, s = flat_a, flat_s
        # the texel takes the place of C; a bump map without a texture keeps C
        t = texel(tri, uv, A_X[-1], surface) if m.textured else np.asarray(m.color)
        image[r, c] = to_8bit(t * a + s)
        if uv_out is not None:
            uv_out[r, c] = uv


# ---------------------------------------------------------------------- the pipeline
@dataclass
class Picture:
    """What the textbook drew: the image and its G-buffer."""

    image: np.ndarray  # (H, W, 3) uint8, row 0 at the top
    source: np.ndarray  # (H, W) int64 mesh triangle at each pixel, -1 for the background
    ids: np.ndarray  # (H, W) int64 index into ``triangles``, -1 for the background
    depth: np.ndarray  # (H, W) float64 the z-buffer (larger is nearer), -inf for the background
    triangles: list[Triangle]  # the clipped triangles, in the order they were drawn
    object: np.ndarray | None = None  # (H, W) int64 scene object at each pixel, -1: background
    uv: np.ndarray | None = None  # (H, W, 2) (u, v) of each textured pixel, NaN elsewhere


def assemble(mesh, P, N, clip, config, obj: int = 0, first: int = 0,
             uv=None) -> list[Triangle]:  # fmt: skip
    """Primitive assembly: each mesh triangle culled, clipped and put on the screen.

    ``obj`` is the scene object the mesh belongs to; ``first`` the number of
    the mesh's first triangle among all the scene's (the objects before it
    hold the numbers below). ``uv`` (m, 3, 2), the texture coordinates per
    corner, are blended by the clipper's weights like P and N.
    """
    r = config.render
    parallel = config.camera.projection is Projection.PARALLEL
    out = []
    for t, corners in enumerate(mesh.triangles):
        front = faces_viewer(P[corners], parallel)
        if r.cull_backfaces and not front:
            continue  # culled: the viewer is behind it
        for clip3, weights in clip_triangle(clip[corners]):
            P3, N3 = recalculate(weights, P[corners], N[corners], r.renormalize)
            screen = viewport(clip3, *r.size)
            inv_w = 1.0 / clip3[:, 3]
            # the z-buffer's key: 1/w in perspective (the divide makes it linear on the
            # screen, view z is not); in parallel projection (w = 1) view z itself
            depth = P3[:, 2] if parallel else inv_w
            tri = Triangle(first + t, front, screen, depth, inv_w, P3, N3, obj, P[corners])
            if uv is not None:
                tri.uv = weights @ uv[t]  # a new corner's (u, v): the same blend
                tri.tangents = np.array(uv_tangents(P[corners], [[0, 1, 2]], uv[t][None]))[:, 0]
            out.append(tri)
    return out


def shade(triangles, ids, config, base_dir=".", uv_out=None) -> np.ndarray:
    """The shading pass: each triangle that won a pixel, shaded with the scene's model
    and lit with its own object's material (textured: :func:`textured`; ``uv_out``
    (H, W, 2), if given, receives each textured pixel's (u, v))."""
    c, r = config, config.render
    objects = c.effective_objects
    width, height = r.size
    image = np.empty((height, width, 3), np.uint8)
    image[:] = to_8bit(np.asarray(r.background))
    lights = lights_in_view(c.lights, *look_at(c.camera))
    materials = [obj.material for obj in c.effective_objects]
    perspective = r.perspective_correct
    for k in np.unique(ids[ids >= 0]):  # after the z-buffer: a hidden triangle is never lit
        tri = triangles[k]
        material = materials[tri.obj]
        if material.textured or (material.bumped and r.shading is not Shading.FLAT):
            surface = Surface(material, lights, r.illumination, base_dir, r.size, perspective,
                              objects[tri.obj].transform.scale)  # fmt: skip
            textured(image, ids, k, tri, surface, r.shading, r.renormalize, uv_out)
            continue
        light = partial(illuminate, lights=lights, material=material, illumination=r.illumination)
        if r.shading is Shading.FLAT:
            flat(image, ids, k, tri, light, tri.corners)
        elif r.shading is Shading.GOURAUD:
            gouraud(image, ids, k, tri, light, perspective)
        else:
            phong(image, ids, k, tri, light, perspective, r.renormalize)
    return image


def draw(scene) -> Picture:
    """The whole pipeline, stage by stage, for a :class:`~viewer.scene.Scene`.

    For each visible object (a scene without ``[[objects]]`` is one), for each
    of its triangles: into one list, rasterized into one z-buffer.
    """
    c = scene.config
    width, height = c.render.size
    proj = projection(c.camera, width / height)
    triangles: list[Triangle] = []
    first = 0  # the scene's triangle numbers: each object's after the ones before it
    for i, obj in enumerate(c.effective_objects):
        if not obj.visible:
            continue
        # object space (moved by its height field if displaced), creased
        surface = object_mesh(obj, scene.base_dir)
        mesh = normals(surface, obj.mesh, displacement_key(obj) is not None)
        mv, normal_matrix = model_view(obj.transform, c.camera, c.render.normal_matrix)
        P, N, clip = vertex_stage(mesh, mv, normal_matrix, proj, c.render.renormalize)
        m = obj.material
        uv = None
        if m.textured or m.bumped:
            uv = corner_uv(surface, obj.mesh.source, obj.mesh.resolution, obj.mesh.uv.value)
        if m.bumped and c.render.shading is Shading.GOURAUD:  # per vertex, before clipping
            look = Surface(m, [], c.render.illumination, scene.base_dir, c.render.size,
                           c.render.perspective_correct, obj.transform.scale)  # fmt: skip
            N = bump_vertices(mesh, P, N, uv, look)
        triangles += assemble(mesh, P, N, clip, c, i, first, uv)
        first += len(mesh.triangles)
    ids, depth = rasterize(triangles, (height, width))
    uv_image = np.full((height, width, 2), np.nan)
    image = shade(triangles, ids, c, scene.base_dir, uv_image)
    # index -1 (the background) picks the -1 appended at the end
    source = np.array([t.source for t in triangles] + [-1], dtype=np.int64)[ids]
    owner = np.array([t.obj for t in triangles] + [-1], dtype=np.int64)[ids]
    return Picture(image, source, ids, depth, triangles, owner, uv_image)


def render_textbook(scene) -> np.ndarray:
    """The picture of ``scene``: (H, W, 3) uint8, row 0 at the top, as ``viewer.render``."""
    return draw(scene).image
