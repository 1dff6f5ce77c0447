"""The lecture presets: each loads, renders, and shows what its description claims.

Every claim a preset's description makes is checked by a measurable
property of the rendering or of the pipeline's intermediate data
(``Renderer.frame``), at 160 x 120 to keep the suite fast. Colours are 8-bit
levels (0..255). Tolerances are stated where they are used, with the reason;
"interior" means the pixels away from silhouettes
(:func:`viewer.analysis.metrics.compare`), where shading, not coverage, is
compared. The ideal surface is :func:`viewer.render_analytic`.
"""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

import viewer
from viewer.analysis.metrics import compare
from viewer.analysis.profile import profile_from_config
from viewer.assets import SCENES
from viewer.render.analytic import ray_cast
from viewer.render.illumination import shade, view_lights
from viewer.render.transform import camera_basis, model_matrix, normalize
from viewer.scene.navigation import set_projection
from viewer.scene.schema import OVERLAYS, Shading
from viewer.scene.sources import TORUS_R, TORUS_r

SIZE = (160, 120)
LECTURE = sorted(SCENES.glob("[0-9][0-9]_*.toml"))
ALL_PRESETS = sorted(SCENES.glob("*.toml"))  # ours and any the app adds


def load(name: str, size=SIZE):
    scene = viewer.load_scene(SCENES / name)
    scene.update({"render": {"size": list(size)}})
    return scene


def one(pattern: str) -> str:
    (path,) = SCENES.glob(pattern)
    return path.name


def interior_rmse(img, renderer, analytic):
    """RMSE against the ideal surface over the interior of both coverages."""
    ideal, ideal_mask = analytic
    c = compare(img, ideal, mask_a=renderer.frame.raster.gbuffer.mask, mask_b=ideal_mask)
    return c.inside.rmse


def sentences(markdown: str) -> list[str]:
    text = " ".join(markdown.split())
    return [s for s in re.split(r"(?<=[.!?])\s+(?=[A-Z(*])", text) if s]


# ------------------------------------------------------------------ all
def test_the_presets_in_lecture_order():
    """01-17 the shading lecture, 18 hybrid shading (issue 20), 19-24 textures and bumps."""
    numbers = [int(p.name[:2]) for p in LECTURE]
    assert numbers == list(range(1, 25))


@pytest.mark.parametrize("path", LECTURE, ids=lambda p: p.stem)
def test_preset_has_title_and_short_description(path):
    cfg = viewer.load_scene(path).config
    assert cfg.title and len(cfg.title) <= 70
    assert 2 <= len(sentences(cfg.description)) <= 5, sentences(cfg.description)
    assert set(cfg.view.overlays) <= set(OVERLAYS)


@pytest.mark.parametrize("path", ALL_PRESETS, ids=lambda p: p.stem)
def test_every_preset_loads_and_renders(path):
    scene = viewer.load_scene(path)
    scene.update({"render": {"size": [96, 72]}})
    r = viewer.Renderer(scene)
    img = r.render()
    assert img.shape == (72, 96, 3)
    assert r.stats["covered_pixels"] > 200
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 2  # shaded, not a flat silhouette


@pytest.mark.parametrize(
    "name", ["01_three_models.toml", "09_perspective_interpolation.toml", "12_phong_vs_blinn.toml"]
)
def test_reference_renders(name):
    scene = load(name)
    choice = scene.config.view.reference_model.value
    ref = viewer.render_reference(scene, None if choice == "auto" else choice)
    assert ref.shape == (SIZE[1], SIZE[0], 3)
    assert np.count_nonzero(ref.any(axis=-1)) > 2000


# --------------------------------------------------------- the lessons
def test_01_three_models_error_against_the_ideal():
    """Flat is constant per triangle; error against the ideal: flat > Gouraud > Phong.

    Measured interior RMSE: flat 34, Gouraud 14, Phong 3.6 levels. The VTK
    reference (Phong) matches ours within 1 level (its float32 shader).
    """
    scene = load("01_three_models.toml")
    r = viewer.Renderer(scene)
    ideal = viewer.render_analytic(scene.config)
    err = {}
    for model in ("flat", "gouraud", "phong"):
        img = r.render(model)
        err[model] = interior_rmse(img, r, ideal)
        if model == "flat":
            tri = r.frame.raster.gbuffer.tri
            for t in np.unique(tri[tri >= 0]):
                assert len(np.unique(img[tri == t], axis=0)) == 1
    assert err["flat"] > 1.5 * err["gouraud"] > 3.0 * err["phong"]
    # Gouraud loses most of the (white) highlight: blue peaks at 41 against Phong's 164
    assert r.render("gouraud")[..., 2].max() < 0.5 * r.render("phong")[..., 2].max()
    # the reference beside it is VTK's Phong: ours within 1 level (float32 GPU vs ours)
    ref = viewer.render_reference(scene)
    assert compare(r.render("phong"), ref).inside.max <= 1


def test_02_gouraud_misses_the_highlight_and_recovers_with_resolution():
    """Gouraud's peak is well below Phong's; its error against the ideal falls with resolution.

    The material's red is 0.25, so red above ka*C + kd*C = 0.175 (45 levels) is
    the white highlight. Measured: Gouraud's red peaks at 43, Phong's at 244;
    interior RMSE 20.1, 14.6, 7.9, 3.8 levels at 8, 16, 32, 64 segments.
    """
    scene = load("02_gouraud_misses_highlight.toml")
    r = viewer.Renderer(scene)
    gouraud, phong = r.render("gouraud"), r.render("phong")
    assert gouraud[..., 0].max() < 0.3 * phong[..., 0].max()
    # at the same pixels: Phong's highlight (red > 128, 43 px here) is at least 80
    # levels above Gouraud everywhere (measured 91), 190 at its peak (measured 203)
    highlight = phong[..., 0] > 128
    assert highlight.sum() >= 20
    gap = phong[..., 0].astype(int) - gouraud[..., 0].astype(int)
    assert gap[highlight].min() >= 80
    assert gap.flat[np.argmax(phong[..., 0])] >= 190
    errors = []
    for res in (8, 16, 32, 64):
        scene.update({"mesh": {"resolution": res}})
        errors.append(interior_rmse(r.render("gouraud"), r, viewer.render_analytic(scene.config)))
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < errors[0] / 4
    # from about 24 segments a vertex sits near the mirror direction: the highlight returns
    scene.update({"mesh": {"resolution": 24}})
    assert r.render("gouraud")[..., 0].max() > 0.7 * phong[..., 0].max()


def test_03_gouraud_smears_a_highlight_on_a_vertex():
    """With the highlight on a vertex, Gouraud's peak is right but it covers the vertex's fan.

    Measured: highlight area (red > 128) 1198 px under Gouraud, 54 under
    Phong and 52 on the ideal sphere; peaks 245, 244 and 244.
    """
    scene = load("03_gouraud_smears_highlight.toml")
    r = viewer.Renderer(scene)
    gouraud, phong = r.render("gouraud"), r.render("phong")
    ideal, _ = viewer.render_analytic(scene.config)
    # the vertex sees the true peak: within 2 levels (float32 vs float64, rounding)
    assert abs(int(gouraud[..., 0].max()) - int(ideal[..., 0].max())) <= 2
    area = {k: int((img[..., 0] > 128).sum()) for k, img in [("g", gouraud), ("p", phong)]}
    ideal_area = int((ideal[..., 0] > 128).sum())
    assert abs(area["p"] - ideal_area) <= 0.25 * ideal_area
    assert area["g"] > 10 * area["p"]


def profile_runs(r, img, scene):
    """Along the preset's horizontal profile: runs of pixels on one triangle, and the values."""
    w, h = scene.config.render.size
    x0, y0, x1, y1 = scene.config.view.profile
    assert y0 == y1, "the Mach-band profile is horizontal"
    row = int(y0 * h)
    tri = r.frame.raster.gbuffer.tri[row]
    cols = np.arange(int(x0 * w), int(x1 * w))
    cols = cols[tri[cols] >= 0]
    values = img[row, :, 1].astype(float)
    breaks = np.flatnonzero(np.diff(tri[cols]) != 0) + 1
    runs = [c for c in np.split(cols, breaks) if len(c) >= 4]
    return runs, values


def test_04_mach_bands_slope_breaks_at_the_edges():
    """Gouraud's profile is continuous and piecewise linear, bending only at the edges.

    Per triangle run the residual from a straight line is rounding (<= 1
    level); where the slope breaks is the next test. Flat steps instead
    (>= 10 levels); Phong curves *within* the triangles (residual > 2
    levels), so its bending is spread out rather than concentrated at the
    edges.
    """
    scene = load("04_mach_bands.toml", (320, 240))
    assert scene.config.view.profile, "the profile tool opens already placed"
    r = viewer.Renderer(scene)
    gouraud = r.render("gouraud")
    runs, values = profile_runs(r, gouraud, scene)
    assert len(runs) >= 6
    slopes = []
    for run in runs:
        a, b = np.polyfit(run, values[run], 1)
        assert np.abs(values[run] - (a * run + b)).max() <= 1.0
        slopes.append(a)
    jumps = np.abs(np.diff(values[np.concatenate(runs)]))
    assert jumps.max() <= max(abs(s) for s in slopes) + 8  # no steps: continuous up to a run gap

    flat = r.render("flat")
    runs_f, values_f = profile_runs(r, flat, scene)
    steps = [abs(values_f[b[0]] - values_f[a[-1]]) for a, b in itertools.pairwise(runs_f)]
    assert max(steps) >= 10
    phong = r.render("phong")
    runs_p, values_p = profile_runs(r, phong, scene)
    residual = max(
        np.abs(values_p[c] - np.polyval(np.polyfit(c, values_p[c], 1), c)).max() for c in runs_p
    )
    assert residual > 2.0


def band(profile, curve, index: int, reach: int = 6) -> tuple[float, float]:
    """The perceived curve's largest departure above and below the luminance near a crossing.

    (max of P - L, min of P - L) over the ``reach`` samples on either side
    of the crossing at sample ``index``.
    """
    d = curve.perceived - curve.luminance
    lo, hi = max(index - reach, 0), min(index + reach, profile.n)
    return float(d[lo:hi].max()), float(d[lo:hi].min())


def test_04_the_facets_edges_are_vertical_and_each_shows_a_mach_band():
    """The lesson's picture: flat's staircase with strong bands, Gouraud's weaker ones.

    Along the preset's profile line (480 x 360, as the app opens it) every
    facet edge of the prism is vertical, so the line crosses each one, and
    the quads' diagonals leave no trace. At each facet edge the
    lateral-inhibition model (the profile's perceived curve, the app's
    defaults) shows a Mach band on both sides: under flat shading a bright
    band on the bright side and a dark one on the dark side, each at least
    a fifth of the step (measured 0.33 of steps of 61, 76 and 39 levels);
    under Gouraud the profile is continuous, the slope breaks at the edge
    (measured 0.58 .. 1.55 level/px) and the band, bright where the slope
    falls and dark where it rises, is at least 1 level (measured 1.3 ..
    2.9): the strongest is a ninth of flat's strongest (25 levels), but more
    than twice anything at a diagonal away from the outline (<= 0.4; the
    outline is a band of its own): "Gouraud reduces Mach bands,
    but not entirely". (The last facet is a little darker than the one
    before it: its step, 8 levels, gives a flat band of 2.6.)
    """
    scene = load("04_mach_bands.toml", (480, 360))
    cfg = scene.config
    assert cfg.mesh.source == "prism" and cfg.render.shading.value == "flat"
    assert cfg.view.profile[1] == cfg.view.profile[3], "a horizontal line across the facets"
    r = viewer.Renderer(scene)
    pr = profile_from_config(r, shading="flat", overlays=("gouraud",))
    flat, gouraud = pr.curves[Shading.FLAT], pr.curves[Shading.GOURAUD]
    inner = pr.edges.kind == "edge"
    facet = inner & (np.abs(np.nan_to_num(flat.edge_value_jump)) > 2.0)  # flat steps there
    diagonal = inner & ~facet
    assert facet.sum() >= 4 and diagonal.sum() >= 3
    # a facet edge is vertical: the mesh edge it crosses joins a top and a bottom vertex
    for k in np.flatnonzero(facet):
        a, b = pr.edges.before_source[k], pr.edges.after_source[k]
        tris = r.frame.normal_mesh.triangles
        shared = set(tris[a].tolist()) & set(tris[b].tolist())
        p = r.frame.normal_mesh.positions[sorted(shared)]
        assert len(shared) == 2 and np.allclose(p[0, [0, 2]], p[1, [0, 2]])
    assert np.abs(np.nan_to_num(gouraud.edge_slope_break[diagonal])).max() < 0.05
    strongest_flat = strongest_gouraud = 0.0
    for k in np.flatnonzero(facet):
        i, jump = int(pr.edges.index[k]), float(flat.edge_value_jump[k])
        up, down = band(pr, flat, i)
        assert min(up, -down) >= 0.2 * abs(jump), (i, jump, up, down)
        assert abs(gouraud.edge_value_jump[k]) <= 1.5  # continuous
        brk = float(gouraud.edge_slope_break[k])
        assert abs(brk) >= 0.25, (i, brk)
        up_g, down_g = band(pr, gouraud, i)
        seen = up_g if brk < 0 else -down_g  # slope falls: bright band; rises: dark band
        assert seen >= 1.0, (i, brk, up_g, down_g)
        strongest_flat = max(strongest_flat, min(up, -down))
        strongest_gouraud = max(strongest_gouraud, seen)
    outline = pr.edges.index[pr.edges.kind == "silhouette"]
    away = [k for k in np.flatnonzero(diagonal) if np.abs(outline - pr.edges.index[k]).min() > 12]
    assert len(away) >= 3
    at_diagonals = max(
        max(abs(v) for v in band(pr, gouraud, int(pr.edges.index[k]), 3)) for k in away
    )
    assert strongest_gouraud > 2 * at_diagonals
    assert strongest_flat > 5 * strongest_gouraud  # flat's bands are much the stronger


def test_05_flat_is_exact_for_a_faceted_object_under_a_directional_light():
    """Directional light, ks = 0, faceted: flat == Phong; a close point light breaks it.

    Tolerance 1 level: flat lights once in float64, Phong per pixel in float32.
    Measured: identical (0); with the point light Phong varies by 72 levels
    inside one face and differs from flat by up to 39.
    """
    scene = load("05_when_flat_is_right.toml")
    cfg = scene.config
    assert cfg.camera.projection.value == "parallel"
    assert cfg.lights[0].kind.value == "directional" and cfg.material.specular == 0
    r = viewer.Renderer(scene)
    flat, phong = r.render("flat").astype(int), r.render("phong").astype(int)
    assert np.abs(flat - phong).max() <= 1
    covered = r.frame.raster.gbuffer.mask.sum()
    # perspective (the lesson's switch, framing kept): still equal, since ks = 0;
    # the icosahedron keeps its size on screen (measured: 8% more pixels, its front
    # half is nearer than the focal plane)
    scene.update(set_projection(cfg.camera, "perspective"))
    flat, phong = r.render("flat").astype(int), r.render("phong").astype(int)
    assert np.abs(flat - phong).max() <= 1
    assert 1.0 < r.frame.raster.gbuffer.mask.sum() / covered < 1.15
    scene.update(set_projection(scene.config.camera, "parallel"))
    scene.update({"lights": [{"kind": "point", "position": [0.3, 0.5, 1.3]}]})
    flat, phong = r.render("flat").astype(int), r.render("phong").astype(int)
    tri = r.frame.raster.gbuffer.tri
    spread = max(np.ptp(phong[..., 1][tri == t]) for t in np.unique(tri[tri >= 0]))
    assert spread > 30
    assert np.abs(flat - phong).max() > 20


def rim_tilt(normal_mesh, n_segments):
    """Degrees between each rim vertex normal and the horizontal (rims: vertices 0 .. 2n-1)."""
    rim = normal_mesh.source_vertex < 2 * n_segments
    return np.degrees(np.arcsin(np.abs(normal_mesh.normals[rim, 1])))


def test_06_weighting_decides_the_averaged_normal_on_an_irregular_fan():
    """Rim vertices (2 thin cap wedges, 3 broad side triangles): the weightings disagree.

    Measured tilt of the rim normal towards the cap: uniform 34.2, area 18.5,
    angle 42.0 degrees; the images differ by 13 .. 29 levels RMSE. On the
    icosahedron, whose fans are regular, the three agree to rounding.
    """
    scene = load("06_normal_weighting.toml")
    n = scene.config.mesh.resolution
    r = viewer.Renderer(scene)
    tilt, images = {}, {}
    for w in ("uniform", "area", "angle"):
        scene.update({"mesh": {"normal_weighting": w}})
        images[w] = r.render()
        t = rim_tilt(r.frame.normal_mesh, n)
        assert np.ptp(t) < 1e-9  # every rim vertex alike: the fans are congruent
        tilt[w] = t[0]
    assert tilt["area"] + 10 < tilt["uniform"] < tilt["angle"] - 5
    for a, b in [("uniform", "area"), ("uniform", "angle"), ("area", "angle")]:
        assert compare(images[a], images[b]).inside.rmse > 5
    ico = viewer.load_scene({"mesh": {"source": "icosphere", "resolution": 4}})
    r = viewer.Renderer(ico)
    normals = []
    for w in ("uniform", "area", "angle"):
        ico.update({"mesh": {"normal_weighting": w}})
        r.render()
        normals.append(r.frame.normal_mesh.normals)
    assert np.abs(normals[0] - normals[1]).max() < 1e-9
    assert np.abs(normals[0] - normals[2]).max() < 1e-9


def test_07_crease_splits_the_rim_at_60_and_shares_it_at_180():
    """Inspect the normals stage: two rim copies (cap +-y, side horizontal) at 60, one at 180.

    At 60 the side's own edges (22.5 degrees apart) stay joined: the side
    normal is horizontal to rounding (the antiprism's tilt is 0.2 degrees).
    """
    scene = load("07_crease_edges.toml")
    n = scene.config.mesh.resolution
    assert scene.config.mesh.crease_angle == 60.0
    r = viewer.Renderer(scene)
    r.render()
    nm = r.frame.normal_mesh
    mesh = r.frame.mesh
    copies = np.bincount(nm.source_vertex, minlength=mesh.n_vertices)
    assert (copies[: 2 * n] == 2).all() and (copies[2 * n :] == 1).all()
    for v in range(2 * n):
        a, b = nm.normals[nm.source_vertex == v]
        cap, side = (a, b) if abs(a[1]) > abs(b[1]) else (b, a)
        assert abs(abs(cap[1]) - 1.0) < 1e-12  # the cap's normal, +-y
        assert abs(side[1]) < np.sin(np.radians(0.5))  # the side's, horizontal
    # at 180 every rim vertex is one vertex, its normal the average of cap and side
    scene.update({"mesh": {"crease_angle": 180.0}})
    r.render()
    nm = r.frame.normal_mesh
    assert len(nm.positions) == mesh.n_vertices
    tilt = rim_tilt(nm, n)
    assert (tilt > 20).all() and (tilt < 70).all()
    # and the split survives just below 90 degrees, the angle between cap and side
    scene.update({"mesh": {"crease_angle": 89.0}})
    r.render()
    assert len(r.frame.normal_mesh.positions) == mesh.n_vertices + 2 * n


def test_08_corrugated_normals_are_all_parallel():
    """Averaged normals all +y (boundary columns aside): Gouraud and Phong show a flat plate.

    Measured: interior normals 0 degrees from +y; over the interior facets
    Gouraud and Phong are one colour, flat two colours 119 levels apart.
    """
    scene = load("08_corrugated.toml")
    r = viewer.Renderer(scene)
    images = {m: r.render(m).astype(int) for m in ("flat", "gouraud", "phong")}
    nm = r.frame.normal_mesh
    inner = np.abs(nm.positions[:, 0]) < 1.0 - 1e-9
    assert np.degrees(np.arccos(np.clip(nm.normals[inner, 1], -1, 1))).max() < 1e-6
    # pixels of facets that touch no boundary column
    corners = nm.positions[nm.triangles]  # (m, 3, 3)
    inner_tri = np.all(np.abs(corners[..., 0]) < 1.0 - 1e-9, axis=1)
    tri = r.frame.raster.gbuffer.tri
    sel = tri >= 0
    sel[sel] = inner_tri[r.frame.raster.clipped.source[tri[sel]]]
    assert sel.sum() > 2000
    # smooth models: one colour (1 level: float32 rounding); ks = 0 so V plays no part
    assert np.ptp(images["gouraud"][sel], axis=0).max() <= 1
    assert np.ptp(images["phong"][sel], axis=0).max() <= 1
    levels = np.unique(images["flat"][sel][:, 1])
    assert len(levels) == 2 and levels[1] - levels[0] > 60


def test_09_screen_space_interpolation_ignores_perspective():
    """Receding plane: screen-space and perspective-correct differ; parallel to the screen: not.

    Measured: up to 46 levels (mean 23) apart on the floor; identical (0) on a
    plane facing the camera, whose vertices share one w. The VTK reference
    (true Gouraud, perspective-correct) matches our perspective-correct image
    within 2 levels (it interpolates 8-bit vertex colours: 1 level, plus its
    own rounding) and differs from the screen-space one by >= 30.
    """
    scene = load("09_perspective_interpolation.toml")
    assert not scene.config.render.perspective_correct
    assert {"halfway"} <= set(scene.config.view.overlays)
    r = viewer.Renderer(scene)
    screen = r.render().astype(int)
    mask = r.frame.raster.gbuffer.mask
    scene.update({"render": {"perspective_correct": True}})
    correct = r.render().astype(int)
    diff = np.abs(screen - correct)
    assert diff.max() > 30 and diff[mask].mean() > 10
    ref = viewer.render_reference(scene, "true-gouraud")
    assert compare(correct, ref).inside.max <= 2
    assert compare(screen, ref).inside.max >= 30
    # the same floor turned to face the camera: every vertex at one depth
    scene.update(
        {
            "transform": {
                "scale": [1.5, 1.5, 1.0],
                "rotate": [0.0, 0.0, 0.0],
                "translate": [0, 0, 0],
            },
            "camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 0.0]},
            "lights": [{"position": [0.5, 0.8, 0.6]}],
        }
    )
    correct = r.render().astype(int)
    mask = r.frame.raster.gbuffer.mask
    assert np.ptp(correct[mask], axis=0).max() > 20  # the vertex colours do differ
    scene.update({"render": {"perspective_correct": False}})
    assert np.abs(r.render().astype(int) - correct).max() <= 1


def test_10_model_matrix_gives_wrong_normals_under_non_uniform_scale():
    """N.L with normals transformed by M against the ellipsoid's true normal, M^-T p.

    Per vertex (analytic sphere normals p, so only the normal matrix is
    tested): with M the angle error reaches 57 degrees (mean 37) and N.L is
    off by up to 0.74; with the inverse transpose both are rounding (1e-9).
    Rendered against the ray-cast ellipsoid: interior RMSE 36 levels with M,
    0.8 with the inverse transpose (the mesh's facets).
    """
    scene = load("10_normal_matrix.toml")
    assert scene.config.render.normal_matrix.value == "model"
    scale = np.array(scene.config.transform.scale)
    assert np.ptp(scale) > 0.5  # non-uniform
    r = viewer.Renderer(scene)
    ideal = viewer.render_analytic(scene.config)
    wrong_img = interior_rmse(r.render(), r, ideal)
    L = view_lights(scene.config.lights, scene.config.camera).vec[0]

    def normal_errors():
        nm = r.frame.normal_mesh
        m3 = model_matrix(scene.config.transform)[:3, :3]
        rot, _ = camera_basis(scene.config.camera)
        true = normalize(nm.positions @ np.linalg.inv(m3) @ rot.T)  # rows: R M^-T p
        N = r.frame.view.N
        angle = np.degrees(np.arccos(np.clip(np.sum(true * N, axis=1), -1, 1)))
        return angle, np.abs(true @ L - N @ L), np.linalg.norm(true - N, axis=1)

    scene.update({"mesh": {"normals": "analytic"}})
    r.render()
    angle, dnl, _ = normal_errors()
    assert angle.max() > 30 and dnl.max() > 0.3
    scene.update({"render": {"normal_matrix": "inverse-transpose"}})
    r.render()
    _, dnl, gap = normal_errors()
    assert gap.max() < 1e-9 and dnl.max() < 1e-9  # |difference|, not arccos: exact near 0
    scene.update({"mesh": {"normals": "computed"}})
    right_img = interior_rmse(r.render(), r, ideal)
    assert wrong_img > 20 and right_img < 2 and wrong_img > 10 * right_img


def test_10_the_reference_shows_the_right_normals_beside_the_wrong_ones():
    """The two panels of the lesson: software with M, VTK with (M^-1)^T; then both agree.

    Measured at 160x120: with M the interior differs by up to 139 levels,
    by more than 1 level on 90% of its pixels; after the switch by at most 1
    level (rounding) on 0.75% of them.
    """
    scene = load("10_normal_matrix.toml")
    bg = scene.config.render.background
    wrong = compare(viewer.render(scene), viewer.render_reference(scene), background=bg)
    assert wrong.interior.any()
    assert np.abs(wrong.signed[wrong.interior]).max() > 60
    assert (np.abs(wrong.signed[wrong.interior]) > 1).mean() > 0.3
    scene.update({"render": {"normal_matrix": "inverse-transpose"}})
    right = compare(viewer.render(scene), viewer.render_reference(scene), background=bg)
    assert np.abs(right.signed[right.interior]).max() <= 1


def test_11_the_silhouette_stays_a_polygon():
    """Coverage against the ideal disc: the inscribed polygon misses a rim that shrinks ~ 1/n^2.

    Measured: 7.7%, 2.3%, 0.55% of the ideal disc missing at 10, 20, 40
    segments (never an extra pixel: the polygon is inscribed), while the
    interior shading error is 4.0, 1.2, 0.4 levels.
    """
    scene = load("11_silhouette.toml")
    assert "silhouette" in scene.config.view.overlays
    r = viewer.Renderer(scene)
    missing = []
    for res in (10, 20, 40):
        scene.update({"mesh": {"resolution": res}})
        img = r.render()
        ideal, ideal_mask = viewer.render_analytic(scene.config)
        mask = r.frame.raster.gbuffer.mask
        assert not (mask & ~ideal_mask).any()
        missing.append((ideal_mask & ~mask).sum() / ideal_mask.sum())
        if res == 10:
            assert interior_rmse(img, r, (ideal, ideal_mask)) < 6
    assert missing[0] > 0.05
    # 1 - cos(pi / n) ~ 1/n^2: halving the facets divides the gap by about 4 (3 for pixels)
    assert missing[0] / missing[1] > 2.5 and missing[1] / missing[2] > 2.5


def best_blinn_factor(scene, r, phong, base, factors):
    """The ``material.blinn_factor`` whose Blinn-Phong image is closest to ``phong``.

    The RMSE is taken over either highlight: a pixel is in the highlight
    when the specular term adds more than 2 levels to ``base`` (the same
    scene rendered with ks = 0), in the Phong image or in the candidate's:
    the union, so a too-wide highlight is charged for all of its extent.
    """
    phong_region = (phong - base).max(axis=-1) > 2.0
    errors = {}
    for k in factors:
        scene.update({"material": {"blinn_factor": float(k)}})
        b = r.render().astype(float)
        region = phong_region | ((b - base).max(axis=-1) > 2.0)
        errors[float(k)] = float(np.sqrt(np.mean((b - phong)[region] ** 2)))
    best = min(errors, key=errors.get)
    return best, errors


def test_12_blinn_exponent_about_four_times_phong_matches_the_highlight():
    """Raise *Blinn ×* (Blinn-Phong's exponent / Phong's) until the highlights match.

    The software panel (Blinn-Phong, n = 32 x factor) against the reference
    panel (VTK Phong, n = 32): the factor only moves the Blinn-Phong
    exponent, so Phong's highlight stays where it is. RMSE over the union
    of the two highlights (:func:`best_blinn_factor`), coarse search in
    steps of 0.5, then steps of 0.05 around the best. Measured: best factor
    3.8 with RMSE 1.9 levels against 36 at factor 1; against the VTK
    reference itself 1.9 too. The shapes cannot match exactly: off the
    plane of L and V the angle between N and H is not half the angle
    between R and V.
    """
    scene = load("12_phong_vs_blinn.toml")
    cfg = scene.config
    assert cfg.render.illumination.value == "blinn-phong" and cfg.material.shininess == 32.0
    assert cfg.material.blinn_factor == 1.0  # the lesson starts at the same exponent
    assert cfg.view.reference_model.value == "phong" and cfg.view.mode.value == "side-by-side"
    r = viewer.Renderer(scene)
    scene.update({"render": {"illumination": "phong"}})
    phong = r.render().astype(float)
    scene.update({"material": {"specular": 0.0}})
    base = r.render().astype(float)
    scene.update({"material": {"specular": cfg.material.specular, "blinn_factor": 4.0}})
    assert np.array_equal(r.render(), phong)  # the factor leaves Phong alone
    assert ((phong - base).max(axis=-1) > 2.0).sum() > 200  # a highlight of some size
    scene.update({"render": {"illumination": "blinn-phong"}})
    coarse, errors = best_blinn_factor(scene, r, phong, base, np.arange(1.0, 8.01, 0.5))
    best, fine = best_blinn_factor(scene, r, phong, base, np.arange(-0.5, 0.51, 0.05) + coarse)
    errors.update(fine)
    assert 3.0 <= best <= 4.5, best
    assert errors[best] < 2.0 and errors[1.0] > 10 * errors[best], (best, errors[best])
    # and in the app's two panels: the software image against the VTK Phong reference
    scene.update({"material": {"blinn_factor": best}})
    ref = viewer.render_reference(scene, "phong").astype(float)
    region = ((ref - base).max(axis=-1) > 2.0) | ((r.render() - base).max(axis=-1) > 2.0)
    assert np.sqrt(np.mean((r.render().astype(float) - ref)[region] ** 2)) < 2.0


def test_13_white_highlight_adds_blue_a_coloured_one_does_not():
    """The blue the highlight adds: ks * Cs_blue * 255 = 178.5 for white, 17.9 for orange.

    Measured 178 and 18 (peak of render - render with ks = 0); tolerance
    2 levels (rounding of the two images).
    """
    scene = load("13_white_highlights.toml")
    m = scene.config.material
    assert m.specular_color == (1.0, 1.0, 1.0)
    r = viewer.Renderer(scene)
    white = r.render().astype(int)
    scene.update({"material": {"specular_color": list(m.color)}})
    coloured = r.render().astype(int)
    scene.update({"material": {"specular": 0.0}})
    base = r.render().astype(int)
    assert abs((white - base)[..., 2].max() - m.specular * 255) <= 2
    assert abs((coloured - base)[..., 2].max() - m.specular * m.color[2] * 255) <= 2
    peak = np.unravel_index(np.argmax(white.sum(-1)), white.shape[:2])
    assert white[peak].min() > 180  # the white highlight is (nearly) white


def test_14_near_clipping_recomputes_the_new_vertices():
    """Triangles crossing the near plane are clipped; new vertices lit from their own normals.

    New vertices lie on the near plane (view z = -near, 1e-12), have unit
    normals, and their Gouraud colours equal the illumination at their own
    position and normal (1e-6: float32 storage); interpolating the old
    vertices' colours instead would be off by up to 8.8 levels. The coverage
    matches the ray-cast sphere cut at the same near plane (1.7% of pixels
    differ, along the polygonal outlines).
    """
    scene = load("14_near_clipping.toml")
    assert {"clip-vertices"} <= set(scene.config.view.overlays)
    r = viewer.Renderer(scene)
    r.render()
    assert r.stats["triangles_clipped"] > 10
    ras, view = r.frame.raster, r.frame.view
    k0 = view.P.shape[0]
    near = scene.config.camera.clipping_range[0]
    new = np.arange(k0, ras.P.shape[0])
    assert new.size > 10
    assert np.abs(ras.P[new, 2] + near).max() < 1e-12
    assert np.abs(np.linalg.norm(ras.N[new], axis=1) - 1).max() < 1e-12
    lights = view_lights(scene.config.lights, scene.config.camera)
    cfg = scene.config
    front, back = r.frame.vertex_colors
    tri0 = r.frame.normal_mesh.triangles
    checked = 0
    for facing, colors, sign in ((True, front, 1.0), (False, back, -1.0)):
        used = np.unique(ras.clipped.triangles[ras.visible & (ras.front == facing)])
        used = used[used >= k0]
        if not used.size:
            continue
        lit = shade(ras.P[used], sign * ras.N[used], lights, cfg.material, cfg.render.illumination)
        assert np.abs(colors[used] - lit).max() < 1e-6
        old = shade(view.P, sign * view.N, lights, cfg.material, cfg.render.illumination)
        j = used - k0
        interpolated = np.einsum(
            "vk,vkc->vc", ras.clipped.new_weights[j], old[tri0[ras.clipped.new_source[j]]]
        )
        assert 255 * np.abs(interpolated - lit).max() > 2  # recomputing matters here
        checked += used.size
    assert checked > 10
    mask = ras.gbuffer.mask
    _, ideal_mask = viewer.render_analytic(scene.config)
    assert (mask ^ ideal_mask).sum() < 0.03 * ideal_mask.sum()


def test_15_ambient_is_one_constant_colour():
    """Unlit surface is exactly ka*C, wherever the light is; ambient alone is a flat silhouette.

    Measured: 58% of the torus's pixels are the one colour round(255 ka C)
    (pixels whose true N.L < -0.05, so the mesh's normals agree they are
    unlit); ambient alone gives exactly two colours under all three models.
    """
    scene = load("15_ambient_constant.toml")
    cfg = scene.config
    ambient = np.floor(cfg.material.ambient * np.array(cfg.material.color) * 255 + 0.5)
    r = viewer.Renderer(scene)
    img = r.render()
    hits = ray_cast(cfg)
    L = view_lights(cfg.lights, cfg.camera).vec[0]
    unlit = hits.hit & r.frame.raster.gbuffer.mask & (hits.n_view @ L < -0.05)
    assert unlit.sum() > 0.4 * r.frame.raster.gbuffer.mask.sum()
    assert (img[unlit] == ambient).all()
    scene.update({"lights": [{"position": [-1.0, -0.6, -0.4]}]})
    img = r.render()
    is_ambient = (img == ambient).all(axis=-1)
    assert is_ambient.sum() > 1000
    scene.update({"material": {"diffuse": 0.0, "specular": 0.0}})
    for model in ("flat", "gouraud", "phong"):
        colours = np.unique(r.render(model).reshape(-1, 3), axis=0)
        assert colours.tolist() == [[0, 0, 0], ambient.astype(int).tolist()]


def in_torus(q):
    return (np.hypot(q[:, 0], q[:, 2]) - TORUS_R) ** 2 + q[:, 1] ** 2 < TORUS_r**2


def test_16_local_illumination_lights_shadowed_concave_surfaces():
    """Through the hole: surface facing the light but shadowed by the ring, lit anyway.

    A shadow ray from each ray-cast hit towards the light (marched in steps
    of 0.004, a hundredth of the tube radius) finds the pixels in shadow.
    Measured: 21% of the torus's pixels face the light yet lie in shadow;
    among them the brightest reaches 255 and the specular term adds up to
    150 levels: an erroneous highlight.
    """
    scene = load("16_concave_highlights.toml")
    cfg = scene.config
    assert cfg.transform.scale == (1.0, 1.0, 1.0) and cfg.transform.rotate == (0.0, 0.0, 0.0)
    r = viewer.Renderer(scene)
    img = r.render().astype(int)
    hits = ray_cast(cfg)
    light = cfg.lights[0]
    to_light = np.subtract(light.position, light.focal_point)
    to_light = to_light / np.linalg.norm(to_light)  # object space = world space here
    p = hits.p_object[hits.hit]
    blocked = np.zeros(len(p), dtype=bool)
    for t in np.arange(0.01, 3.0, 0.004):
        blocked |= in_torus(p + t * to_light)
    L = view_lights(cfg.lights, cfg.camera).vec[0]
    facing = hits.n_view[hits.hit] @ L > 0
    shadowed = np.zeros(hits.hit.shape, dtype=bool)
    shadowed[hits.hit] = blocked & facing
    shadowed &= r.frame.raster.gbuffer.mask
    assert shadowed.sum() > 0.1 * r.frame.raster.gbuffer.mask.sum()
    assert img[shadowed].max() >= 250
    scene.update({"material": {"specular": 0.0}})
    no_specular = r.render().astype(int)
    assert (img - no_specular)[shadowed].max() > 100


def test_17_unrenormalised_normals_dim_the_shading():
    """Scale 2: transformed normals have length 1/2 and halve the diffuse term.

    Exact lengths (1e-12); with ks = 0 the diffuse part (minus ambient) is
    0.46 .. 0.51 of the renormalised one (0.5 times the interpolated normal's
    own shortening, plus rounding). At scale 1 interpolation alone darkens
    (never brightens) the triangles' middles, by up to 7.5%.
    """
    scene = load("17_unit_normals.toml")
    cfg = scene.config
    assert not cfg.render.renormalize and cfg.transform.scale == (2.0, 2.0, 2.0)
    r = viewer.Renderer(scene)
    r.render()
    assert np.abs(np.linalg.norm(r.frame.view.N, axis=1) - 0.5).max() < 1e-12
    scene.update({"render": {"normal_matrix": "model"}})
    r.render()
    assert np.abs(np.linalg.norm(r.frame.view.N, axis=1) - 2.0).max() < 1e-12
    scene.update({"render": {"normal_matrix": "inverse-transpose"}, "material": {"specular": 0.0}})
    ambient = cfg.material.ambient * cfg.material.color[0] * 255

    def diffuse_ratio():
        off = r.render().astype(float)[..., 0]
        scene.update({"render": {"renormalize": True}})
        on = r.render().astype(float)[..., 0]
        scene.update({"render": {"renormalize": False}})
        lit = r.frame.raster.gbuffer.mask & (on - ambient > 40)
        return (off - ambient)[lit] / (on - ambient)[lit], off, on

    ratio, _, _ = diffuse_ratio()
    assert 0.44 <= ratio.min() and ratio.max() <= 0.52
    # the lesson's two panels: the software sphere dull beside VTK's unit normals
    # (measured: a median of 42 levels darker),
    # then the same picture once renormalise is ticked (within 1 level, interior)
    bg = cfg.render.background
    dull = compare(r.render(), viewer.render_reference(scene), background=bg)
    assert np.median(dull.signed[dull.interior]) < -20
    scene.update({"render": {"renormalize": True}})
    same = compare(r.render(), viewer.render_reference(scene), background=bg)
    assert np.abs(same.signed[same.interior]).max() <= 1
    scene.update({"render": {"renormalize": False}})
    scene.update({"transform": {"scale": [1.0, 1.0, 1.0]}, "camera": {"position": [0.0, 0.0, 5.0]}})
    ratio, off, on = diffuse_ratio()
    assert (off <= on + 1).all()
    assert ratio.min() < 0.97


def test_18_hybrid_interpolates_most_pixels_and_stays_phong():
    """Resolution 64: 60-80% of the pixels interpolated (measured 71%), every pixel within
    one level of Phong; the highlight per pixel (90% of the pixels its specular term adds 5
    levels to), with no bound (the colour may clamp) at its white centre and a bound over
    half a level around it; no bound along the terminator (N.L changes sign).
    Resolution 12: under 10% interpolated (measured 7%). Fast Phong: within
    one level RMSE of Phong at 64 (measured 0.5), 20 levels or more off at 12 (measured 23),
    around the highlight."""
    from viewer.render.bounds import CLAMP, SIGN

    scene = load(one("18_*.toml"))
    cfg = scene.config
    assert cfg.render.shading is Shading.HYBRID and "hybrid-methods" in cfg.view.overlays
    r = viewer.Renderer(scene)
    hybrid = r.render().astype(int)
    f = r.frame
    assert 3900 <= r.stats["triangles"] <= 4100
    tri = f.raster.gbuffer.tri
    covered = tri >= 0
    share = f.shade_counts["pixels_interpolated"] / covered.sum()
    assert 0.6 < share < 0.8
    phong = r.shade_as("phong").image.astype(int)
    assert np.abs(hybrid - phong)[covered].max() <= 1
    levels, reasons = f.bounds
    # the highlight: its brightest pixel is white-hot and clamps; the ring around it is
    # bounded but over half a level; both per pixel
    lum = np.where(covered, phong.sum(axis=-1), -1)
    peak = np.unravel_index(np.argmax(lum), lum.shape)
    assert reasons[tri[peak]] == CLAMP
    # the highlight's pixels: where the specular term adds 5 levels or more
    dull = scene.copy()
    dull.update({"material": {"specular": 0.0}})
    spec = phong - viewer.Renderer(dull).render("phong").astype(int)
    highlight = covered & (spec.max(axis=-1) >= 5)
    per_pixel = ~(levels[tri[highlight]] < 0.5)
    assert highlight.sum() > 500 and per_pixel.mean() > 0.9
    # orange (a finite bound over half a level) lies around the highlight: nearer its peak
    # than the interpolated (blue) pixels are, on average
    at = levels[np.maximum(tri, 0)]
    orange = covered & np.isfinite(at) & (at >= 0.5)
    blue = covered & (at < 0.5)
    rows, cols = np.indices(tri.shape)
    dist = np.hypot(rows - peak[0], cols - peak[1])
    assert orange.sum() > 500 and dist[orange].mean() < 0.6 * dist[blue].mean()
    # the terminator: the lit triangles whose corners N.L disagree in sign
    assert np.count_nonzero(reasons[f.raster.visible] == SIGN) >= 20
    fast = r.shade_as("fast-phong").image.astype(int)
    d = (fast - phong)[covered]
    assert np.sqrt(np.mean(d**2.0)) <= 1.0
    scene.update({"mesh": {"resolution": 12}})
    coarse = r.render().astype(int)
    covered = r.frame.raster.gbuffer.tri >= 0
    assert r.frame.shade_counts["pixels_interpolated"] / covered.sum() < 0.1
    phong = r.shade_as("phong").image.astype(int)
    assert np.abs(coarse - phong)[covered].max() <= 1
    fast = r.shade_as("fast-phong").image.astype(int)
    err = np.abs(fast - phong).max(axis=-1)
    assert err[covered].max() >= 20
    near = np.unravel_index(np.argmax(np.where(covered, err, -1)), err.shape)
    lum = np.where(covered, phong.sum(axis=-1), -1)
    peak = np.array(np.unravel_index(np.argmax(lum), lum.shape))
    assert np.hypot(*(np.array(near) - peak)) < 0.15 * covered.shape[1]  # at the highlight


def test_one_preset_per_title():
    """The Lesson panel lists presets by title: no lesson may appear twice."""
    titles = [viewer.load_scene(p).config.title for p in ALL_PRESETS]
    assert len(set(titles)) == len(titles), sorted(titles)


#: Lessons whose object runs out of the picture on purpose, and why.
CUT_ON_PURPOSE = {
    "09_perspective_interpolation": "a floor receding to the horizon, wider than the view",
    "19_checkerboard_floor": "a floor receding to the horizon, wider than the view",
    "20_texture_filtering": "a floor receding to the horizon, wider than the view",
    "24_several_objects": "the objects stand on a floor wider than the view",
}


@pytest.mark.parametrize("path", LECTURE, ids=lambda p: p.stem)
def test_the_whole_object_is_in_view_in_the_narrowest_panel(path):
    """The app's viewports are at most square (a triptych's three panels are):
    at 1:1 no covered pixel touches the image border, so nothing is cut off."""
    if path.stem in CUT_ON_PURPOSE:
        pytest.skip(CUT_ON_PURPOSE[path.stem])
    scene = load(path.name, (120, 120))
    r = viewer.Renderer(scene)
    r.render()
    m = r.frame.raster.gbuffer.mask
    assert m.any()
    assert not (m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())
