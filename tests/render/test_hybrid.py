"""Hybrid shading (issue 20): the departure bound is conservative, the picture is Phong's.

``test_the_bound_is_never_below_the_departure`` generates triangles (normals
in a cone, positions in front of the eye, directional and point lights,
exponents 1..200, both illumination models) and measures the departure of
the exact colour from the interpolated corner colours on a dense grid of
barycentric weights: it must never exceed the bound.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from tests.conftest import make_scene
from viewer.render import textbook as tb
from viewer.render.boundkernel import departure_bounds_kernel
from viewer.render.bounds import REASONS, departure_bounds, frame_bounds
from viewer.render.hybrid import THRESHOLD, departure_bound, draw_hybrid
from viewer.render.pipeline import Renderer
from viewer.render.shading import material_vector
from viewer.scene.schema import Illumination, LightKind, MaterialConfig


def grid(k: int) -> np.ndarray:
    """Barycentric weights (m, 3) on a grid of step 1/k over the triangle, corners included."""
    return np.array(
        [(i / k, j / k, 1 - (i + j) / k) for i in range(k + 1) for j in range(k + 1 - i)]
    )


def departure(P, N, lights, material, illumination, k=40) -> float:
    """The largest departure (levels) of the exact colour from the interpolated corners."""
    lam = grid(k)
    light = [tb.illuminate(P[i], N[i], lights, material, illumination) for i in range(3)]
    exact = np.array(
        [tb.illuminate(w @ P, tb.unit(w @ N), lights, material, illumination) for w in lam]
    )
    return float(255.0 * np.max(np.abs(exact - lam @ np.array(light))))


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@st.composite
def triangles(draw):
    """A triangle, its lights and its material, generated."""
    f = st.floats(-1.0, 1.0)
    axis = unit([draw(f), draw(f), draw(st.floats(0.2, 1.0))])  # faces the eye, roughly
    cone = draw(st.floats(0.0, 0.4))  # half-angle, radians
    N = np.array([unit(axis + cone * np.array([draw(f), draw(f), draw(f)])) for _ in range(3)])
    centre = np.array([draw(f), draw(f), -draw(st.floats(2.0, 10.0))])
    size = draw(st.floats(0.01, 1.0))
    P = centre + size * np.array([[draw(f), draw(f), draw(f)] for _ in range(3)])
    lights = []
    for _ in range(draw(st.integers(1, 2))):
        Il = np.array([draw(st.floats(0.0, 2.0)) for _ in range(3)])  # over 1: clamping
        if draw(st.booleans()):
            lights.append((LightKind.DIRECTIONAL, unit([draw(f), draw(f), draw(f) + 1.5]), Il))
        else:
            lights.append((LightKind.POINT, 5.0 * np.array([draw(f), draw(f), draw(f)]), Il))
    material = MaterialConfig(
        color=(draw(st.floats(0, 1)), draw(st.floats(0, 1)), draw(st.floats(0, 1))),
        ambient=draw(st.floats(0.0, 0.2)),
        diffuse=draw(st.floats(0.0, 0.6)),
        specular=draw(st.floats(0.0, 0.4)),
        shininess=float(draw(st.integers(1, 200))),
    )
    illumination = draw(st.sampled_from([Illumination.PHONG, Illumination.BLINN_PHONG]))
    return P, N, lights, material, illumination


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(triangles())
def test_the_bound_is_never_below_the_departure(case):
    P, N, lights, material, illumination = case
    bound = departure_bound(P, N, lights, material, illumination)
    event(bound.reason)
    if math.isfinite(bound.levels):
        event("under half a level" if bound.levels < THRESHOLD else "over half a level")
        assert departure(P, N, lights, material, illumination) <= bound.levels + 1e-9


def test_the_bound_is_finite_and_small_on_a_gentle_triangle():
    """A small triangle with nearly equal normals, lit from the front: interpolation is fine."""
    P = np.array([[0.0, 0.0, -5.0], [0.05, 0.0, -5.0], [0.0, 0.05, -5.0]])
    N = np.array([unit([0, 0, 1]), unit([0.01, 0, 1]), unit([0, 0.01, 1])])
    lights = [(LightKind.DIRECTIONAL, unit([1.0, 1.0, 1.0]), np.ones(3))]
    bound = departure_bound(P, N, lights, MaterialConfig(), Illumination.PHONG)
    assert bound.reason == "bounded"
    assert departure(P, N, lights, MaterialConfig(), Illumination.PHONG) <= bound.levels
    assert bound.levels < THRESHOLD


def test_a_highlight_inside_makes_the_bound_large():
    """Gouraud's miss (lesson 2): a highlight between the corners is a large departure."""
    P = np.array([[-0.5, -0.5, -3.0], [0.5, -0.5, -3.0], [0.0, 0.5, -3.0]])
    N = np.array([unit([-0.5, -0.5, 1]), unit([0.5, -0.5, 1]), unit([0, 0.5, 1])])
    lights = [(LightKind.DIRECTIONAL, unit([0.0, 0.0, 1.0]), np.ones(3))]
    material = MaterialConfig(shininess=50.0)
    real = departure(P, N, lights, material, Illumination.PHONG)
    bound = departure_bound(P, N, lights, material, Illumination.PHONG)
    assert real > 10.0  # the highlight is missed by interpolation
    assert bound.levels >= real


def test_a_triangle_white_throughout_interpolates_exactly():
    """Clamped at 1 everywhere (a bright light on a pale surface): the departure is 0."""
    P = np.array([[0.0, 0.0, -5.0], [0.2, 0.0, -5.0], [0.0, 0.2, -5.0]])
    N = np.array([unit([0, 0, 1]), unit([0.1, 0, 1]), unit([0, 0.1, 1])])
    lights = [(LightKind.DIRECTIONAL, unit([0.0, 0.0, 1.0]), np.full(3, 5.0))]
    material = MaterialConfig(color=(1.0, 1.0, 1.0), diffuse=0.9)
    bound = departure_bound(P, N, lights, material, Illumination.PHONG)
    assert (bound.levels, bound.reason) == (0.0, "bounded")
    assert departure(P, N, lights, material, Illumination.PHONG) <= 1e-9  # weights round


def test_no_bound_where_the_colour_may_clamp_inside():
    P = np.array([[0.0, 0.0, -5.0], [0.2, 0.0, -5.0], [0.0, 0.2, -5.0]])
    N = np.array([unit([0, 0, 1]), unit([0.1, 0, 1]), unit([0, 0.1, 1])])
    lights = [(LightKind.DIRECTIONAL, unit([0.0, 0.0, 1.0]), np.full(3, 1.0))]
    material = MaterialConfig(color=(1.0, 1.0, 1.0), ambient=0.0, diffuse=0.6, specular=0.5)
    bound = departure_bound(P, N, lights, material, Illumination.PHONG)
    assert bound.levels == math.inf and "clamp" in bound.reason


def test_no_bound_where_the_light_crosses_the_terminator():
    P = np.array([[0.0, 0.0, -5.0], [0.1, 0.0, -5.0], [0.0, 0.1, -5.0]])
    N = np.array([unit([1, 0, 0.1]), unit([-1, 0, 0.1]), unit([0, 0, 1])])
    lights = [(LightKind.DIRECTIONAL, unit([1.0, 0.0, 0.0]), np.ones(3))]
    bound = departure_bound(P, N, lights, MaterialConfig(), Illumination.PHONG)
    assert bound.levels == math.inf and "sign" in bound.reason


def rmse(a: np.ndarray, b: np.ndarray, covered: np.ndarray) -> float:
    d = a.astype(float) - b.astype(float)
    return float(np.sqrt(np.mean(d[covered] ** 2)))


@pytest.mark.parametrize(
    ("kind", "resolution"), [("sphere", 24), ("sphere", 48), ("torus", 24), ("torus", 48)]
)
def test_the_hybrid_picture_is_phong_within_half_a_level(kind, resolution):
    """Sphere and torus: hybrid within 0.5 levels RMSE of exact (textbook) Phong."""
    scene = make_scene(
        mesh={"source": kind, "resolution": resolution},
        render={"size": [64, 64], "shading": "phong"},
    )
    phong = tb.draw(scene)
    hybrid = draw_hybrid(scene)
    covered = phong.ids >= 0
    assert np.array_equal(hybrid.picture.ids, phong.ids)
    assert rmse(hybrid.picture.image, phong.image, covered) <= 0.5
    drawn = np.unique(phong.ids[covered])
    # both methods are used on these meshes: the choice is not all-or-nothing
    assert 0 < hybrid.interpolated[drawn].sum() < drawn.size


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(triangles(), st.integers(0, 3))
def test_the_vectorised_bound_is_the_textbook_bound(case, shift):
    """bounds.departure_bounds on a batch: per triangle, hybrid.departure_bound's value and reason.

    The batch is the generated triangle beside copies of it moved and turned
    (``shift``), so that one array holds triangles of different outcomes.
    """
    P, N, lights, material, illumination = case
    Ps = [P, P + shift * 0.3, P * (1.0 + shift)]
    Ns = [N, N[::-1], np.array([N[0], N[0], N[1]])]
    levels, reasons = departure_bounds(np.array(Ps), np.array(Ns), lights, material, illumination)
    for i in range(3):
        one = departure_bound(Ps[i], Ns[i], lights, material, illumination)
        event(one.reason)
        assert REASONS[reasons[i]] == one.reason
        if math.isfinite(one.levels):
            assert levels[i] == pytest.approx(one.levels, rel=1e-9, abs=1e-12)
        else:
            assert levels[i] == math.inf


@pytest.mark.parametrize(
    ("kind", "resolution"),
    [("sphere", 8), ("sphere", 24), ("sphere", 64), ("sphere", 160), ("torus", 12),
     ("torus", 48), ("torus", 128)],
)  # fmt: skip
def test_hybrid_on_the_fast_renderer_is_phong_within_half_a_level(kind, resolution):
    """The fast renderer's hybrid: within 0.5 levels RMSE of its Phong, never 2 levels off."""
    scene = make_scene(mesh={"source": kind, "resolution": resolution}, render={"size": [256, 256]})
    r = Renderer(scene)
    phong = r.render("phong")
    hybrid = r.render("hybrid")
    covered = r.frame.raster.gbuffer.tri >= 0
    assert rmse(hybrid, phong, covered) <= 0.5
    d = np.abs(hybrid.astype(int) - phong.astype(int))
    assert d[covered].max() <= 1
    assert np.array_equal(hybrid[~covered], phong[~covered])  # the background


@pytest.mark.parametrize(("kind", "resolution"), [("sphere", 64), ("torus", 128)])
def test_hybrid_draws_each_pixel_with_its_triangles_method(kind, resolution):
    """Each pixel is Gouraud's or Phong's, bit for bit, as its triangle's bound decides;
    the bound is the numpy one, and it is computed for the visible triangles only."""
    scene = make_scene(mesh={"source": kind, "resolution": resolution}, render={"size": [200, 160]})
    r = Renderer(scene)
    gouraud = r.render("gouraud")
    phong = r.shade_as("phong").image
    hybrid = r.shade_as("hybrid")
    levels, reasons = hybrid.bounds
    ras = r.frame.raster
    want, why = frame_bounds(r.frame, scene.config)
    vis = ras.visible
    np.testing.assert_allclose(levels[vis], want[vis], rtol=1e-9, atol=1e-12)
    assert np.array_equal(reasons[vis], why[vis])
    assert np.all(np.isnan(levels[~vis])) and np.all(reasons[~vis] == -1)
    tri = ras.gbuffer.tri
    covered = tri >= 0
    interpolated = np.zeros(covered.shape, bool)
    interpolated[covered] = levels[tri[covered]] < THRESHOLD
    assert 0.2 < interpolated[covered].mean() < 1.0  # both methods are used
    assert np.array_equal(hybrid.image, np.where(interpolated[..., None], gouraud, phong))
    counts = hybrid.shade_counts
    assert counts["pixels_interpolated"] == interpolated.sum()
    # every covered pixel lit once: per pixel by Phong, or through its corners
    assert counts["points_lit"] < ras.gbuffer.covered


def test_a_light_drag_redoes_only_the_lights_part_of_the_bound():
    """The geometry part of the bound is kept per G-buffer; the result follows the light."""
    scene = make_scene(mesh={"source": "sphere", "resolution": 48}, render={"size": [128, 128]})
    r = Renderer(scene)
    r.render("hybrid")
    kept = r.frame.raster.bound_corners()
    first = r.frame.bounds[0].copy()
    scene.update({"lights": [{"kind": "directional", "position": [1.0, 0.0, 1.0]}]})
    r.render("hybrid")
    assert r.stats["stages_run"] == ["shade"]
    assert r.frame.raster.bound_corners() is kept
    fresh = Renderer(scene)
    fresh.render("hybrid")
    np.testing.assert_array_equal(r.frame.bounds[0], fresh.frame.bounds[0])
    assert not np.array_equal(np.nan_to_num(first), np.nan_to_num(r.frame.bounds[0]))


@pytest.mark.parametrize("perspective_correct", [True, False])
def test_a_light_drag_keeps_and_reuses_the_pixel_geometry_as_phong_does(perspective_correct):
    """Over a light drag hybrid interpolates P and N, then keeps them, then reuses them
    (the arrays Phong keeps: either model's drag reuses the other's); every frame is the
    image a fresh renderer draws, bit for bit, though each frame interpolates other
    triangles."""
    render = {"size": [160, 128], "perspective_correct": perspective_correct}
    scene = make_scene(mesh={"source": "sphere", "resolution": 40}, render=render)
    r = Renderer(scene)
    seen, shares = [], set()
    for k, (model, y) in enumerate(
        [("hybrid", 1.0), ("hybrid", 0.6), ("hybrid", 0.2), ("phong", -0.2), ("hybrid", -0.6)]
    ):
        scene.update({"lights": [{"kind": "directional", "position": [1.0, y, 1.0]}]})
        image = r.render(model)
        if k:
            assert r.stats["stages_run"] == ["shade"]
        seen.append(r.stats["phong_geometry"])
        if model == "hybrid":
            shares.add(r.stats["pixels_interpolated"])
        fresh = Renderer(scene)
        assert np.array_equal(image, fresh.render(model))
    assert seen == ["interpolated", "interpolated, kept", "reused", "reused", "reused"]
    assert len(shares) > 1 and 0 not in shares  # the interpolated pixels follow the light


def test_shade_as_hybrid_reads_the_kept_geometry_and_keeps_nothing():
    """``shade_as("hybrid")`` reuses a kept geometry if there is one, and otherwise
    leaves the renderer's keep-or-reuse sequence exactly as it was."""
    scene = make_scene(mesh={"source": "torus", "resolution": 48}, render={"size": [128, 96]})
    r = Renderer(scene)
    r.render("phong")
    assert r.shade_as("hybrid").shade_counts["phong_geometry"] == "interpolated"
    scene.update({"lights": [{"kind": "directional", "position": [1.0, 0.5, 1.0]}]})
    r.render("phong")  # the second shade of the G-buffer: shade_as took no turn
    assert r.stats["phong_geometry"] == "interpolated, kept"
    again = r.shade_as("hybrid")
    assert again.shade_counts["phong_geometry"] == "reused"
    assert np.array_equal(again.image, Renderer(scene).render("hybrid"))


def test_hybrid_without_renormalisation_is_phong():
    """No bound without renormalised normals: every triangle per pixel."""
    scene = make_scene(render={"size": [64, 64], "renormalize": False})
    r = Renderer(scene)
    assert np.array_equal(r.render("hybrid"), r.render("phong"))


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(triangles(), st.integers(0, 3))
def test_the_bound_kernel_is_the_numpy_bound(case, shift):
    """boundkernel.departure_bounds_kernel: bounds.departure_bounds' values and reasons."""
    P, N, lights, material, illumination = case
    Ps = np.array([P, P + shift * 0.3, P * (1.0 + shift)])
    Ns = np.array([N, N[::-1], np.array([N[0], N[0], N[1]])])
    want, why = departure_bounds(Ps, Ns, lights, material, illumination)
    lk = np.array([0 if k is LightKind.DIRECTIONAL else 1 for k, _, _ in lights], np.int32)
    lv = np.array([v for _, v, _ in lights], float)
    lc = np.array([c for _, _, c in lights], float)
    mat, _ = material_vector(material, illumination)
    blinn = illumination is Illumination.BLINN_PHONG
    got, reasons = departure_bounds_kernel(Ps, Ns, lk, lv, lc, mat, blinn, True)
    assert list(reasons) == list(why)
    finite = np.isfinite(want)
    assert np.array_equal(np.isfinite(got), finite)
    np.testing.assert_allclose(got[finite], want[finite], rtol=1e-9, atol=1e-12)


def test_hybrid_with_no_triangle_to_interpolate_is_the_phong_kernel(monkeypatch):
    """Where the bound keeps every triangle per pixel (8 triangles, each over a highlight
    or a terminator), hybrid calls Phong's kernel itself: the same bytes, no split pass."""
    from viewer.render import pipeline

    def split_pass(*args):
        raise AssertionError("shade_hybrid called with nothing to interpolate")

    scene = make_scene(mesh={"source": "sphere", "resolution": 4}, render={"size": [96, 96]})
    r = Renderer(scene)
    phong = r.render("phong")
    monkeypatch.setattr(pipeline, "shade_hybrid", split_pass)
    hybrid = r.render("hybrid")
    assert r.stats["pixels_interpolated"] == 0 and r.stats["triangles_interpolated"] == 0
    assert np.array_equal(hybrid, phong)


@st.composite
def diffuse_edge_triangles(draw):
    """Triangles where the diffuse bound is nearly tight: one light (mostly a point light)
    along the normals' axis, the normals a right or an equilateral triangle about it
    (where the plane of the normals or sqrt(1 - D^2/3) decides |u|'s floor), no or a faint
    highlight, so that the departure is mostly the a (1 - |u|) part the bound makes exact."""
    f = st.floats(-1.0, 1.0)
    axis = unit([draw(f), draw(f), draw(st.floats(0.5, 1.0))])
    side = unit(np.cross(axis, [0.3, 1.0, 0.1]))
    up = np.cross(axis, side)
    t = draw(st.floats(0.01, 0.5))  # the normals' spread
    if draw(st.booleans()):  # a right triangle, as a split quad's normals
        offsets = [(-t / 3, -t / 3), (2 * t / 3, -t / 3), (-t / 3, 2 * t / 3)]
    else:
        offsets = [(t * math.cos(a), t * math.sin(a)) for a in (0.0, 2.1, 4.2)]
    jitter = draw(st.floats(0.0, 0.2)) * t
    N = np.array(
        [unit(axis + (x + jitter * draw(f)) * side + (y + jitter * draw(f)) * up)
         for x, y in offsets]
    )  # fmt: skip
    centre = np.array([draw(f), draw(f), -draw(st.floats(2.0, 10.0))])
    size = draw(st.floats(0.01, 1.0))
    P = centre + size * np.array([[draw(f), draw(f), 0.2 * draw(f)] for _ in range(3)])
    Il = np.full(3, draw(st.floats(0.1, 1.0)))
    towards = unit(axis + draw(st.floats(0.0, 0.3)) * np.array([draw(f), draw(f), draw(f)]))
    if draw(st.integers(0, 3)):
        distance = draw(st.floats(1.0, 1000.0))
        lights = [(LightKind.POINT, P.mean(axis=0) + distance * towards, Il)]
    else:
        lights = [(LightKind.DIRECTIONAL, towards, Il)]
    material = MaterialConfig(
        color=(1.0, draw(st.floats(0, 1)), draw(st.floats(0, 1))),
        ambient=draw(st.floats(0.0, 0.1)),
        diffuse=draw(st.floats(0.3, 0.9)),
        specular=draw(st.sampled_from([0.0, 0.0, 0.05])),
        shininess=float(draw(st.integers(2, 64))),
    )
    illumination = draw(st.sampled_from([Illumination.PHONG, Illumination.BLINN_PHONG]))
    return P, N, lights, material, illumination


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(diffuse_edge_triangles())
def test_the_diffuse_bound_is_never_below_the_departure_near_its_edge(case):
    """The diffuse terms' bound (a (1 - |u|) split, |u|'s floor from the normals' plane) on
    triangles where it is close to the departure: still never below it."""
    P, N, lights, material, illumination = case
    bound = departure_bound(P, N, lights, material, illumination)
    event(bound.reason)
    if math.isfinite(bound.levels):
        real = departure(P, N, lights, material, illumination, k=48)
        event("within 10% of the departure" if bound.levels <= 1.1 * real else "looser")
        assert real <= bound.levels + 1e-9


@pytest.mark.parametrize("kind", [LightKind.POINT, LightKind.DIRECTIONAL])
def test_the_diffuse_bound_is_tight_for_a_far_light_on_the_normals_axis(kind):
    """A right triangle of normals lit along its axis, without a highlight: the departure
    is a (1 - |u|) at the hypotenuse's midpoint, and the bound is within 1% of it (the
    normals' plane gives |u|'s floor exactly there; sqrt(1 - D^2/3) alone was 4/3 of it)."""
    t = 0.12
    offsets = ([-t / 3, -t / 3, 0.0], [2 * t / 3, -t / 3, 0.0], [-t / 3, 2 * t / 3, 0.0])
    N = np.array([unit(np.array([0.0, 0.0, 1.0]) + o) for o in offsets])
    P = np.array([[0.0, 0.0, -5.0], [0.3, 0.0, -5.0], [0.0, 0.3, -5.0]])
    far = P.mean(axis=0) + np.array([0.0, 0.0, 1000.0])
    vec = far if kind is LightKind.POINT else unit([0, 0, 1])
    lights = [(kind, np.asarray(vec, float), np.ones(3))]
    material = MaterialConfig(color=(1.0, 1.0, 1.0), ambient=0.0, diffuse=1.0, specular=0.0)
    bound = departure_bound(P, N, lights, material, Illumination.PHONG)
    real = departure(P, N, lights, material, Illumination.PHONG, k=60)
    assert real <= bound.levels <= 1.01 * real
