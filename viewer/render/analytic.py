r"""The ideal surface, ray-cast exactly: the ground truth that the meshes approximate.

One ray per pixel centre, built with the rasterizer's camera conventions
(``transform.py``): pixel (c, r) is centred at screen (c + 0.5, r + 0.5),
screen y down, so

.. math::

    x_{ndc} = \frac{2 (c + 0.5)}{W} - 1, \qquad y_{ndc} = 1 - \frac{2 (r + 0.5)}{H}.

In view space (eye at 0, looking down -z) the ray is :math:`o + t\,d` with

* perspective: :math:`o = 0`, :math:`d = (x_{ndc} \tan\frac{\theta}{2} a,\;
  y_{ndc} \tan\frac{\theta}{2},\; -1)`, :math:`\theta` = ``view_angle``,
  :math:`a = W/H`: the ray from the eye through that point of the near plane;
* parallel: :math:`o = (x_{ndc}\, s\, a,\; y_{ndc}\, s,\; 0)` on the image
  plane, :math:`d = (0, 0, -1)`, :math:`s` = ``parallel_scale``.

Since :math:`d_z = -1` in both, the ray parameter *is* the view depth
:math:`-z`, and the clipping range is simply :math:`t \in [near, far]`: the
first intersection in that interval is the visible one (so a camera inside a
sphere sees its inside).

Each ray goes to object space with the inverse model-view,
:math:`p_{obj} = (R M)^{-1} (p_{view} - T_{view})` (R the camera rotation, M
the model's 3x3, :math:`T_{view}` the model origin in view space), is
intersected there with the implicit surface, and the hit is mapped back by the
model-view. The normal is the surface gradient mapped by the inverse transpose
:math:`(R M)^{-T} = R M^{-T}` (the true normal, whatever
``render.normal_matrix`` says), normalised, and flipped to face the viewer
(two-sided lighting). The colour is the float64 reference of the contract's
illumination equation, :func:`viewer.render.illumination.shade`.

Surfaces (object space):

* ``sphere``: :math:`|p|^2 = 1`;
* ``torus``: axis y, ring radius R, tube radius r,
  :math:`(|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + z^2) = 0`;
* ``plane``: the square :math:`|x|, |y| \le 1` at :math:`z = 0`;
* ``cylinder`` (and ``prism``, the faceted cylinder): :math:`x^2 + z^2 = 1`,
  :math:`|y| \le 1`, closed by two caps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..scene.schema import Projection, SceneError
from ..scene.sources import TORUS_R, TORUS_r  # one definition: mesh and ideal cannot drift
from .illumination import shade, to_8bit, view_lights
from .jit import parallel
from .transform import camera_basis, model_matrix, normalize, to_view

SPHERE, TORUS, PLANE, CYLINDER = 0, 1, 2, 3
# the prism's ideal surface is the cylinder it approximates
SOURCES = {
    "sphere": SPHERE,
    "torus": TORUS,
    "plane": PLANE,
    "cylinder": CYLINDER,
    "prism": CYLINDER,
}

# cylinder faces, so the normal knows which part was hit
_SIDE, _TOP, _BOTTOM = 0, 1, 2
_MISS = -1


@dataclass(frozen=True)
class RayHits:
    """Per-pixel result of the ray cast; zeros where a ray missed.

    All arrays are (H, W, ...) with row 0 at the top of the image.
    """

    hit: np.ndarray  # (H, W) bool: coverage
    depth: np.ndarray  # (H, W) float64: view depth -z of the hit
    p_object: np.ndarray  # (H, W, 3) float64: hit point in object space
    n_object: np.ndarray  # (H, W, 3) float64: unit outward normal in object space
    p_view: np.ndarray  # (H, W, 3) float64: hit point in view space
    n_view: np.ndarray  # (H, W, 3) float64: unit normal in view space, facing the viewer


# ------------------------------------------------------------------ rays
def view_rays(camera, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Origins and directions of the pixel-centre rays in view space.

    Returns
    -------
    origin, direction : (H, W, 3) float64
        ``direction[..., 2] == -1``, so the ray parameter t is the view depth.
    """
    ndc_x = 2.0 * (np.arange(width) + 0.5) / width - 1.0  # (W,)
    ndc_y = 1.0 - 2.0 * (np.arange(height) + 0.5) / height  # (H,): screen y is down
    gx, gy = np.meshgrid(ndc_x, ndc_y)  # (H, W) each
    aspect = width / height
    shape = (height, width, 3)
    if camera.projection is Projection.PARALLEL:
        half_h = camera.parallel_scale
        origin = np.stack([gx * (half_h * aspect), gy * half_h, np.zeros_like(gx)], axis=-1)
        direction = np.broadcast_to(np.array([0.0, 0.0, -1.0]), shape).copy()
    else:
        tan_half = math.tan(math.radians(camera.view_angle) / 2.0)
        origin = np.zeros(shape)
        direction = np.stack([gx * (tan_half * aspect), gy * tan_half, -np.ones_like(gx)], axis=-1)
    return origin, direction


# --------------------------------------------------- surfaces (numba, scalar)
@njit(cache=True)
def _sphere(ox, oy, oz, ux, uy, uz, lo, hi):
    """First root in [lo, hi] of |o + s u|^2 = 1, for o closest to 0 on the ray (o.u = 0).

    With o perpendicular to the unit u, |o + s u|^2 = |o|^2 + s^2, so the roots
    are s = -+sqrt(1 - |o|^2): no cancellation however far the eye is.
    """
    h2 = 1.0 - (ox * ox + oy * oy + oz * oz)
    if h2 < 0.0:
        return 0.0, _MISS
    h = math.sqrt(h2)
    if lo <= -h <= hi:
        return -h, 0
    if lo <= h <= hi:
        return h, 0
    return 0.0, _MISS


@njit(cache=True)
def _plane(ox, oy, oz, ux, uy, uz, lo, hi):
    """s with z = 0 inside the square |x|, |y| <= 1; an edge-on ray sees nothing."""
    if uz == 0.0:
        return 0.0, _MISS
    s = -oz / uz
    if not (lo <= s <= hi):
        return 0.0, _MISS
    if abs(ox + s * ux) <= 1.0 and abs(oy + s * uy) <= 1.0:
        return s, 0
    return 0.0, _MISS


@njit(cache=True)
def _cylinder(ox, oy, oz, ux, uy, uz, lo, hi):
    """Nearest of the side x^2 + z^2 = 1 (|y| <= 1) and the caps y = +-1 in [lo, hi]."""
    best, face = np.inf, _MISS
    a = ux * ux + uz * uz
    if a > 0.0:  # a ray along the axis never meets the side
        b = ox * ux + oz * uz
        c = ox * ox + oz * oz - 1.0
        disc = b * b - a * c
        if disc >= 0.0:
            # q-form of the quadratic: both roots without cancellation
            q = -(b + math.copysign(math.sqrt(disc), b))
            r1 = q / a
            r2 = c / q if q != 0.0 else r1
            for s in (r1, r2):
                if lo <= s <= hi and s < best and abs(oy + s * uy) <= 1.0:
                    best, face = s, _SIDE
    if uy != 0.0:
        for yc, cap in ((1.0, _TOP), (-1.0, _BOTTOM)):
            s = (yc - oy) / uy
            x = ox + s * ux
            z = oz + s * uz
            if lo <= s <= hi and s < best and x * x + z * z <= 1.0:
                best, face = s, cap
    if face == _MISS:
        return 0.0, _MISS
    return best, face


@njit(cache=True)
def _quartic(which, s, a2, a1, a0):
    """g = s^4 + a2 s^2 + a1 s + a0 and g' (which=0), or g' and g'' (which=1)."""
    if which == 0:
        return ((s * s + a2) * s + a1) * s + a0, (4.0 * s * s + 2.0 * a2) * s + a1
    return (4.0 * s * s + 2.0 * a2) * s + a1, 12.0 * s * s + 2.0 * a2


@njit(cache=True)
def _bracketed_root(which, a2, a1, a0, a, b):
    """The root of g (which=0) or g' (which=1) in [a, b], given a sign change there.

    Newton steps while they stay inside the bracket and at least halve the
    step, bisection otherwise (Numerical Recipes' ``rtsafe``): always
    converges, and quadratically near a simple root. Stops at |step| < 1e-14,
    far below the 1e-12 the error figures need, for s of order 1.
    """
    fa, _ = _quartic(which, a, a2, a1, a0)
    if fa == 0.0:
        return a
    fb, _ = _quartic(which, b, a2, a1, a0)
    if fb == 0.0:
        return b
    # keep f(neg) < 0 < f(pos) so the bracket update is one comparison
    neg, pos = (a, b) if fa < 0.0 else (b, a)
    x = 0.5 * (a + b)
    dx_old = abs(b - a)
    dx = dx_old
    for _ in range(200):
        f, df = _quartic(which, x, a2, a1, a0)
        if f == 0.0:
            return x
        if f < 0.0:
            neg = x
        else:
            pos = x
        # Newton only if it lands strictly inside the bracket and shrinks the
        # step at least twice as fast as bisection would
        x_new = x - f / df if df != 0.0 else x
        if df != 0.0 and abs(2.0 * f) <= abs(dx_old * df) and min(neg, pos) < x_new < max(neg, pos):
            dx_old, dx = dx, f / df
            x = x_new
        else:
            dx_old, dx = dx, 0.5 * (pos - neg)
            x = neg + dx
        if abs(dx) < 1e-14:
            return x
    return x


@njit(cache=True)
def _changes_sign(f0, f1):
    # by signs, not f0 * f1 <= 0: the product of two tiny values underflows to 0
    return (f0 <= 0.0) != (f1 <= 0.0) or f0 == 0.0 or f1 == 0.0


@njit(cache=True)
def _torus(ox, oy, oz, ux, uy, uz, lo, hi, R, r):
    """First root in [lo, hi] of the torus quartic along o + s u (|u| = 1, o.u = 0).

    With e = |o|^2 + R^2 - r^2 the implicit function along the ray is the
    depressed quartic

        g(s) = s^4 + a2 s^2 + a1 s + a0,
        a2 = 2e - 4R^2 (ux^2 + uz^2),  a1 = -8R^2 (ox ux + oz uz),
        a0 = e^2 - 4R^2 (ox^2 + oz^2),

    (no s^3 term because o.u = 0). Roots are isolated exactly, without
    sampling: g'' = 12 s^2 + 2 a2 has the closed-form roots +-sqrt(-a2/6),
    which cut [lo, hi] into pieces where g' is monotone; each sign change of
    g' there is a critical point of g, found by bracketed Newton; between
    consecutive critical points g is monotone, so it has a root iff it changes
    sign. The first such piece holds the first hit, however thin the root
    pair of a grazing ray.
    """
    c0 = ox * ox + oy * oy + oz * oz
    bound = (R + r) * (R + r)
    if c0 > bound:  # misses the bounding sphere |p| <= R + r
        return 0.0, _MISS
    # slightly widened so a ray tangent to the outer equator is not cut short
    h = math.sqrt(bound - c0) + 1e-9
    lo = max(lo, -h)
    hi = min(hi, h)
    if not lo < hi:
        return 0.0, _MISS
    e = c0 + R * R - r * r
    a2 = 2.0 * e - 4.0 * R * R * (ux * ux + uz * uz)
    a1 = -8.0 * R * R * (ox * ux + oz * uz)
    a0 = e * e - 4.0 * R * R * (ox * ox + oz * oz)

    left = lo
    g_left, _ = _quartic(0, left, a2, a1, a0)
    if g_left == 0.0:
        return left, 0
    # breakpoints of g': the roots of g'' clipped to [lo, hi], then hi
    q = math.sqrt(-a2 / 6.0) if a2 < 0.0 else 0.0
    b1 = min(max(-q, lo), hi) if a2 < 0.0 else lo
    b2 = min(max(q, lo), hi) if a2 < 0.0 else lo
    x0 = lo
    for x1 in (b1, b2, hi):
        if x1 > x0:
            d0, _ = _quartic(1, x0, a2, a1, a0)
            d1, _ = _quartic(1, x1, a2, a1, a0)
            if (d0 < 0.0 < d1) or (d1 < 0.0 < d0):
                crit = _bracketed_root(1, a2, a1, a0, x0, x1)
                g_crit, _ = _quartic(0, crit, a2, a1, a0)
                if _changes_sign(g_left, g_crit):
                    return _bracketed_root(0, a2, a1, a0, left, crit), 0
                left, g_left = crit, g_crit
            x0 = x1
    g_hi, _ = _quartic(0, hi, a2, a1, a0)
    if _changes_sign(g_left, g_hi):
        return _bracketed_root(0, a2, a1, a0, left, hi), 0
    return 0.0, _MISS


@parallel()
def _cast(kind, origin, direction, near, far, R, r):
    """Intersect n object-space rays o + t d, t in [near, far], with one surface.

    Parameters
    ----------
    kind : int
        SPHERE, TORUS, PLANE or CYLINDER.
    origin, direction : (n, 3) float64
        Object-space rays; d is not unit (the model may scale), so t stays
        the view depth.

    Returns
    -------
    hit : (n,) bool
    t : (n,) float64
    p : (n, 3) float64, the hit point
    nrm : (n, 3) float64, the unit outward normal (zeros where missed)
    """
    n = origin.shape[0]
    hit = np.zeros(n, dtype=np.bool_)
    t_out = np.zeros(n)
    p_out = np.zeros((n, 3))
    n_out = np.zeros((n, 3))
    for i in prange(n):
        dx, dy, dz = direction[i, 0], direction[i, 1], direction[i, 2]
        dn = math.sqrt(dx * dx + dy * dy + dz * dz)
        ux, uy, uz = dx / dn, dy / dn, dz / dn
        # restart the ray at its point closest to the object's origin: then
        # |o| <= the distance to the surface's centre and s is O(1), which keeps
        # every polynomial below well conditioned wherever the camera is
        tc = -(origin[i, 0] * ux + origin[i, 1] * uy + origin[i, 2] * uz)
        ox = origin[i, 0] + tc * ux
        oy = origin[i, 1] + tc * uy
        oz = origin[i, 2] + tc * uz
        lo = near * dn - tc  # s = t |d| - tc
        hi = far * dn - tc
        if kind == SPHERE:
            s, face = _sphere(ox, oy, oz, ux, uy, uz, lo, hi)
        elif kind == TORUS:
            s, face = _torus(ox, oy, oz, ux, uy, uz, lo, hi, R, r)
        elif kind == PLANE:
            s, face = _plane(ox, oy, oz, ux, uy, uz, lo, hi)
        else:
            s, face = _cylinder(ox, oy, oz, ux, uy, uz, lo, hi)
        if face == _MISS:
            continue
        px, py, pz = ox + s * ux, oy + s * uy, oz + s * uz
        if kind == SPHERE:
            nx, ny, nz = px, py, pz
        elif kind == TORUS:
            # away from the nearest point of the tube's centre circle; rho >= R - r > 0
            rho = math.sqrt(px * px + pz * pz)
            nx, ny, nz = px - R * px / rho, py, pz - R * pz / rho
        elif kind == PLANE:
            nx, ny, nz = 0.0, 0.0, 1.0
        elif face == _SIDE:
            nx, ny, nz = px, 0.0, pz
        elif face == _TOP:
            nx, ny, nz = 0.0, 1.0, 0.0
        else:
            nx, ny, nz = 0.0, -1.0, 0.0
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        if nn == 0.0:  # cannot happen on these surfaces; never divide by it
            continue
        hit[i] = True
        t_out[i] = (s + tc) / dn
        p_out[i, 0], p_out[i, 1], p_out[i, 2] = px, py, pz
        n_out[i, 0], n_out[i, 1], n_out[i, 2] = nx / nn, ny / nn, nz / nn
    return hit, t_out, p_out, n_out


# ------------------------------------------------------------- the scene
def _kind(source: str) -> int:
    if source not in SOURCES:
        known = ", ".join(SOURCES)
        raise SceneError(f"mesh.source = {source!r}: render_analytic knows only {known}")
    return SOURCES[source]


def ray_cast(scene) -> RayHits:
    """Cast one ray per pixel centre at the scene's ideal surface.

    Parameters
    ----------
    scene : viewer.scene.Scene or SceneConfig
        Reads ``mesh.source``, ``transform``, ``camera`` and ``render.size``.

    Returns
    -------
    RayHits
        Coverage, depth, object- and view-space hit points and normals; the
        view normal is flipped where dot(N, V) < 0 (two-sided lighting).

    Notes
    -----
    With MV = R M (camera rotation times model 3x3) and T_view the model origin
    in view space, a view point p maps to MV^-1 (p - T_view) and back; normals
    map by MV^-T = R M^-T. Everything is float64, and the eye is subtracted
    from the translation before anything else (``to_view``), so a scene and
    camera moved together render the same.
    """
    if getattr(scene, "objects", ()):  # a Scene reads through to its config
        raise SceneError(
            "objects: render_analytic draws the ideal surface of one built-in; "
            "a scene of several objects has none yet"
        )
    kind = _kind(scene.mesh.source)
    cam = scene.camera
    width, height = scene.render.size
    near, far = cam.clipping_range

    rot, _ = camera_basis(cam)  # (3, 3): rows are right, up, back in world
    model = model_matrix(scene.transform)  # (4, 4)
    mv = rot @ model[:3, :3]  # (3, 3) object -> view, linear part
    mv_inv = np.linalg.inv(mv)
    t_view = to_view(model[None, :3, 3], cam)[0]  # (3,) object origin in view space

    origin, direction = view_rays(cam, width, height)  # (H, W, 3) each
    o_obj = (origin.reshape(-1, 3) - t_view) @ mv_inv.T  # (n, 3)
    d_obj = direction.reshape(-1, 3) @ mv_inv.T  # (n, 3)
    hit, depth, p_obj, n_obj = _cast(
        kind,
        np.ascontiguousarray(o_obj),
        np.ascontiguousarray(d_obj),
        float(near),
        float(far),
        float(TORUS_R),
        float(TORUS_r),
    )

    p_view = np.zeros_like(p_obj)
    n_view = np.zeros_like(n_obj)
    p_view[hit] = p_obj[hit] @ mv.T + t_view
    # inverse transpose: rows n @ MV^-1 are the columns MV^-T n
    n_view[hit] = normalize(n_obj[hit] @ mv_inv)
    if cam.projection is Projection.PARALLEL:
        v = np.array([0.0, 0.0, 1.0])  # the eye is at infinity along +z
        n_dot_v = n_view[hit] @ v
    else:
        n_dot_v = np.sum(n_view[hit] * normalize(-p_view[hit]), axis=-1)
    # two-sided lighting: the side the viewer sees is the lit side
    n_view[hit] *= np.where(n_dot_v < 0.0, -1.0, 1.0)[:, None]

    def grid(a: np.ndarray) -> np.ndarray:
        return a.reshape(height, width, *a.shape[1:])

    return RayHits(grid(hit), grid(depth), grid(p_obj), grid(n_obj), grid(p_view), grid(n_view))


def render_analytic(scene) -> tuple[np.ndarray, np.ndarray]:
    """Render the ideal surface exactly: the image the mesh renderings converge to.

    Parameters
    ----------
    scene : viewer.scene.Scene or SceneConfig
        Supported ``mesh.source``: "sphere" (radius 1), "torus" (axis y,
        R = TORUS_R, r = TORUS_r), "plane" (side 2 in x-y at z = 0),
        "cylinder" (radius 1, y in [-1, 1], capped) and "prism", whose
        ideal surface is that cylinder.

    Returns
    -------
    image : (H, W, 3) uint8
        Row 0 at the top; round(255 I) with I the contract's illumination
        equation at the exact point and normal of each covered pixel centre,
        ``render.background`` elsewhere.
    mask : (H, W) bool
        Coverage: the pixel-centre ray meets the surface at a view depth in
        ``camera.clipping_range``.

    Raises
    ------
    SceneError
        For any other ``mesh.source``.
    """
    hits = ray_cast(scene)
    lights = view_lights(scene.lights, scene.camera)
    intensity = shade(
        hits.p_view[hits.hit],
        hits.n_view[hits.hit],
        lights,
        scene.material,
        scene.render.illumination,
    )
    width, height = scene.render.size
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = to_8bit(np.asarray(scene.render.background, dtype=np.float64))
    image[hits.hit] = to_8bit(intensity)
    return image, hits.hit
