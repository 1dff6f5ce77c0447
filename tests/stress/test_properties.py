"""Property tests: broken meshes, odd cameras, extreme lights and materials, never garbage.

Every case goes through the whole pipeline (an OBJ file read by pyvista,
normals, vertex transform, clipping, rasterization, all three shading
models) and is checked with ``render_checked``: nothing NaN or infinite in
any stage's arrays, a uint8 image of the right shape, and the same image
from a second fresh renderer.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from tests.stress._support import (
    assert_same_image,
    check_frame,
    look_at,
    materials,
    render_checked,
    render_options,
    stress,
    unit_vectors,
    view_up_for,
)
from viewer.render.illumination import shade, view_lights
from viewer.render.pipeline import Renderer
from viewer.render.raster import rasterize
from viewer.render.transform import camera_basis
from viewer.scene import Scene, SceneError
from viewer.scene.schema import CameraConfig, MaterialConfig
from viewer.scene.sources import sphere

# ================================================================ broken meshes
DEFECTS = (
    "zero_area",  # three distinct vertices at one point
    "repeated",  # a triangle that names one vertex twice
    "collinear",  # three distinct points on a line
    "sliver",  # a millionth of a pixel wide
    "needle",  # long and a millionth of a pixel wide, across the image
    "non_manifold",  # an edge shared by four triangles
    "flipped",  # inconsistent winding
    "duplicate",  # the same triangle twice, once reversed (coplanar z-tie)
    "isolated",  # vertices no triangle uses
)


@st.composite
def broken_cases(draw, mesh_files) -> dict:
    """A scene whose mesh mixes random triangles with every kind of defect."""
    distance = draw(st.floats(1.5, 6.0))
    view_angle = draw(st.floats(10.0, 90.0))
    options = draw(render_options())
    height = options["size"][1]
    pixel = 2.0 * distance * math.tan(math.radians(view_angle) / 2.0) / height  # world units
    coord = st.one_of(st.sampled_from([0.0, 0.5, -1.0, 1.0]), st.floats(-1.0, 1.0))
    point = st.tuples(coord, coord, coord).map(np.array)

    n = draw(st.integers(3, 12))
    pos = [draw(point) for _ in range(n)]
    index = st.integers(0, n - 1)
    tris = [list(t) for t in draw(st.lists(st.tuples(index, index, index), max_size=16))]

    def add(*points) -> list[int]:
        pos.extend(np.asarray(p, dtype=np.float64) for p in points)
        return list(range(len(pos) - len(points), len(pos)))

    defects = draw(st.lists(st.sampled_from(DEFECTS), min_size=1, max_size=6))
    for defect in defects:
        a, b = draw(point), draw(point)
        if np.array_equal(a, b):
            b = a + np.array([0.25, 0.0, 0.0])
        perp = np.cross(b - a, draw(unit_vectors()))
        perp = perp / (np.linalg.norm(perp) or 1.0)
        if defect == "zero_area":
            tris.append(add(a, a.copy(), a.copy()))
        elif defect == "repeated":
            i = add(a, b)
            tris.append([i[0], i[1], i[draw(st.integers(0, 1))]])
        elif defect == "collinear":
            tris.append(add(a, b, a + draw(st.floats(-1.0, 2.0)) * (b - a)))
        elif defect == "sliver":
            tris.append(add(a, b, 0.5 * (a + b) + 1e-6 * pixel * perp))
        elif defect == "needle":
            far_a, far_b = 3.0 * a - 2.0 * b, 3.0 * b - 2.0 * a
            tris.append(add(far_a, far_b, 0.5 * (a + b) + 1e-6 * pixel * perp))
        elif defect == "non_manifold":
            i = add(a, b)
            for _ in range(4):
                (j,) = add(0.5 * (a + b) + draw(unit_vectors()))
                tris.append([i[0], i[1], j] if draw(st.booleans()) else [i[1], i[0], j])
        elif defect == "flipped" and tris:
            k = draw(st.integers(0, len(tris) - 1))
            tris[k] = tris[k][::-1]
        elif defect == "duplicate" and tris:
            k = draw(st.integers(0, len(tris) - 1))
            tris += [list(tris[k]), tris[k][::-1]]
        elif defect == "isolated":
            add(*[draw(point) for _ in range(draw(st.integers(1, 3)))])
    if not tris:
        tris.append(add(*[draw(point) for _ in range(3)]))

    with_normals = draw(st.booleans())
    normals = None
    if with_normals:  # file normals, some of them zero
        normals = [draw(st.one_of(st.just(np.zeros(3)), unit_vectors())) for _ in pos]
    eye = draw(unit_vectors()) * distance
    return {
        "mesh": {
            "source": mesh_files.obj(pos, tris, normals),
            "crease_angle": draw(st.one_of(st.sampled_from([0.0, 180.0]), st.floats(0, 180))),
            "normal_weighting": draw(st.sampled_from(["uniform", "area", "angle"])),
            "normals": "file" if with_normals and draw(st.booleans()) else "computed",
        },
        "camera": look_at(
            eye,
            draw(st.tuples(*[st.floats(-0.5, 0.5)] * 3)),
            view_angle=view_angle,
            clipping_range=[0.01, 20.0],
            projection=draw(st.sampled_from(["perspective", "parallel"])),
            parallel_scale=draw(st.floats(0.5, 3.0)),
        ),
        "lights": [
            {"kind": "point", "position": (draw(unit_vectors()) * 3.0).tolist()},
            {"position": draw(unit_vectors()).tolist()},
        ],
        "material": draw(materials()),
        "render": options,
    }


@stress(400)
@given(data=st.data())
def test_broken_meshes_render_cleanly(data, mesh_files):
    """Zero-area, collinear, repeated-vertex, sliver and needle triangles, isolated
    vertices, non-manifold edges, flipped and duplicated triangles: no NaN, no crash."""
    case = data.draw(broken_cases(mesh_files))
    render_checked(Scene(case))


# ================================================================ watertight meshes
WATERTIGHT = {  # source: radius of a sphere around the origin that holds it
    "sphere": 1.0,
    "icosphere": 1.0,
    "torus": 1.4,
    "cube": math.sqrt(3.0),
    "cylinder": math.sqrt(2.0),
    "cone": math.sqrt(2.0),
    "teapot": 1.25,
}
CONVEX = ("sphere", "icosphere", "cube", "cylinder", "cone")

# sample points around a pixel centre: the centre and 8 points at radius 1 (scaled by eps)
_SAMPLES = np.array(
    [[0.0, 0.0]] + [[math.cos(a), math.sin(a)] for a in np.arange(8) * math.pi / 4.0]
)


@nb.njit(cache=True)
def _interior_holes(sx, sy, tris, covered, samples, eps):
    """Uncovered pixels whose centre lies well inside the union of the projected triangles.

    A pixel counts as inside when its centre and 8 points at distance
    ``eps`` around it each lie in (or on) some triangle: the centre is
    then at least about ``eps`` from the union's boundary, so it is no
    silhouette pixel, whatever triangle edges pass through it. A
    watertight mesh must cover every such pixel: a miss is background
    seen through a crack between triangles.
    """
    h, w = covered.shape
    ns = samples.shape[0]
    hit = np.zeros((h, w, ns), np.bool_)
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        ax, ay, bx, by, cx, cy = sx[a], sy[a], sx[b], sy[b], sx[c], sy[c]
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        if area == 0.0:
            continue
        c0 = max(math.floor(min(ax, min(bx, cx)) - 0.5 - eps), 0)
        c1 = min(math.ceil(max(ax, max(bx, cx)) - 0.5 + eps), w - 1)
        r0 = max(math.floor(min(ay, min(by, cy)) - 0.5 - eps), 0)
        r1 = min(math.ceil(max(ay, max(by, cy)) - 0.5 + eps), h - 1)
        for r in range(r0, r1 + 1):
            for col in range(c0, c1 + 1):
                if covered[r, col]:
                    continue
                for k in range(ns):
                    px = col + 0.5 + eps * samples[k, 0]
                    py = r + 0.5 + eps * samples[k, 1]
                    e0 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
                    e1 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
                    e2 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
                    if area > 0.0:
                        inside = e0 >= 0.0 and e1 >= 0.0 and e2 >= 0.0
                    else:
                        inside = e0 <= 0.0 and e1 <= 0.0 and e2 <= 0.0
                    if inside:
                        hit[r, col, k] = True
    out = np.zeros((h, w), np.bool_)
    for r in range(h):
        for col in range(w):
            if not covered[r, col]:
                out[r, col] = True
                for k in range(ns):
                    if not hit[r, col, k]:
                        out[r, col] = False
                        break
    return out


def interior_holes(renderer: Renderer, eps: float = 0.02) -> np.ndarray:
    """(H, W) bool: background pixels inside the projected mesh (see ``_interior_holes``)."""
    ras = renderer.frame.raster
    w, h = renderer.scene.config.render.size
    clip = np.concatenate([renderer.frame.view.clip, ras.clipped.new_clip])
    sx = (clip[:, 0] / clip[:, 3] + 1.0) * (0.5 * w)
    sy = (1.0 - clip[:, 1] / clip[:, 3]) * (0.5 * h)
    covered = ras.gbuffer.tri >= 0
    return _interior_holes(sx, sy, ras.clipped.triangles, covered, _SAMPLES, eps)


def background_inside_silhouette(covered: np.ndarray) -> np.ndarray:
    """Background pixels not connected to the image border: holes in the filled silhouette."""
    outside = np.zeros_like(covered)
    free = ~covered
    outside[0, :], outside[-1, :] = free[0, :], free[-1, :]
    outside[:, 0], outside[:, -1] = free[:, 0], free[:, -1]
    while True:
        grown = outside.copy()
        grown[1:] |= outside[:-1]
        grown[:-1] |= outside[1:]
        grown[:, 1:] |= outside[:, :-1]
        grown[:, :-1] |= outside[:, 1:]
        grown &= free
        if np.array_equal(grown, outside):
            return free & ~outside
        outside = grown


@st.composite
def watertight_cases(draw) -> dict:
    source = draw(st.sampled_from(sorted(WATERTIGHT)))
    radius = WATERTIGHT[source]
    scale = draw(st.tuples(*[st.floats(0.5, 2.0)] * 3))
    radius *= max(scale)
    distance = draw(st.floats(1.3, 8.0)) * radius
    size = [draw(st.integers(16, 64)), draw(st.integers(16, 64))]
    return {
        "mesh": {"source": source, "resolution": draw(st.integers(3, 24))},
        "transform": {
            "scale": list(scale),
            "rotate": list(draw(st.tuples(*[st.floats(-180.0, 180.0)] * 3))),
        },
        "camera": look_at(
            draw(unit_vectors()) * distance,
            view_angle=draw(st.floats(10.0, 60.0)),
            clipping_range=[0.05 * (distance - radius), distance + 2.0 * radius],
            projection=draw(st.sampled_from(["perspective", "parallel"])),
            parallel_scale=1.1 * radius,
        ),
        "render": {"shading": "flat", "size": size},
    }


@stress(500)
@given(case=watertight_cases())
def test_watertight_meshes_show_no_background_through_shared_edges(case):
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    holes = interior_holes(r)
    assert not holes.any(), f"background at {np.argwhere(holes)[:5].tolist()} inside the mesh"
    if case["mesh"]["source"] in CONVEX:
        covered = r.frame.raster.gbuffer.tri >= 0
        inside = background_inside_silhouette(covered)
        assert not inside.any(), f"holes in the silhouette at {np.argwhere(inside)[:5].tolist()}"


def test_the_hole_detector_sees_one_missing_pixel():
    """The check above is not vacuous: uncover one interior pixel and it is found."""
    r = Renderer(Scene({"mesh": {"resolution": 8}, "render": {"size": [48, 48]}}))
    r.render()
    tri = r.frame.raster.gbuffer.tri
    assert not interior_holes(r).any()
    tri.flags.writeable = True
    tri[24, 24] = -1
    holes = interior_holes(r)
    assert np.argwhere(holes).tolist() == [[24, 24]]
    assert np.argwhere(background_inside_silhouette(tri >= 0)).tolist() == [[24, 24]]


# ================================================================ odd cameras
@stress(200)
@given(
    source=st.sampled_from(["sphere", "icosphere", "cube"]),
    resolution=st.integers(6, 32),
    eye=unit_vectors(),
    depth=st.floats(0.0, 0.5),
    look=unit_vectors(),
    options=render_options(),
)
def test_a_camera_inside_a_closed_mesh_sees_it_all_around(
    source, resolution, eye, depth, look, options
):
    """Inside a closed convex mesh every pixel is covered (its inside, lit two-sided)."""
    options["cull_backfaces"] = False
    eye = eye * depth
    case = {
        "mesh": {"source": source, "resolution": resolution},
        "camera": look_at(eye, eye + look, view_angle=90.0, clipping_range=[1e-3, 10.0]),
        "render": options,
    }
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    assert r.stats["covered_pixels"] == options["size"][0] * options["size"][1]
    render_checked(Scene(case))


@stress(80)
@given(
    source=st.sampled_from(["sphere", "torus", "teapot", "cube", "plane"]),
    eye=unit_vectors(),
    distance=st.floats(4.0, 50.0),
    away=st.floats(0.0, 0.5),
    options=render_options(),
)
def test_a_camera_looking_away_sees_nothing(source, eye, distance, away, options):
    """Everything behind the eye is culled or clipped away: no pixel, no NaN.

    The view direction is within 27 degrees of straight away from the mesh,
    which is within 26 degrees of the origin as seen from >= 4 radii, so
    all of it lies behind the eye plane whatever the aspect ratio.
    """
    sideways = np.cross(eye, view_up_for(eye))
    look = eye + away * sideways / np.linalg.norm(sideways)
    eye = eye * distance
    case = {
        "mesh": {"source": source},
        "camera": look_at(eye, eye + look, view_angle=60.0, clipping_range=[1e-3, 100.0]),
        "render": options,
    }
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    assert r.stats["covered_pixels"] == 0
    render_checked(Scene(case))


@stress(100)
@given(
    face=st.integers(0, 5),
    along=st.tuples(st.floats(0.0, 3.0), st.floats(-3.0, 3.0)),
    target=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
    options=render_options(),
)
def test_a_camera_in_the_plane_of_a_face(face, along, target, options):
    """The eye in the plane of one cube face, looking along it: that face is edge-on.

    Its triangles project to a segment; snapping to 1/256 pixel may leave
    them a sliver of area, so they may cover a one-pixel line, no more.
    """
    axis, sign = face // 2, (-1.0, 1.0)[face % 2]
    others = [k for k in range(3) if k != axis]
    eye, focal = np.zeros(3), np.zeros(3)
    eye[axis] = focal[axis] = sign
    eye[others[0]], eye[others[1]] = 3.0 + along[0], along[1]
    focal[others[0]], focal[others[1]] = target
    case = {
        "mesh": {"source": "cube"},
        "camera": look_at(eye, focal, view_angle=50.0, clipping_range=[1e-3, 20.0]),
        "render": options,
    }
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    nm = r.frame.normal_mesh
    in_plane = np.flatnonzero(np.all(nm.positions[nm.triangles][:, :, axis] == sign, axis=1))
    assert in_plane.size == 2
    ras = r.frame.raster
    tri = ras.gbuffer.tri
    edge_on = np.isin(ras.clipped.source[tri[tri >= 0]], in_plane)
    w, h = options["size"]
    assert np.count_nonzero(edge_on) <= 2 * max(w, h)
    render_checked(Scene(case))


@stress(80)
@given(
    vertex=st.integers(0, 200),
    look=unit_vectors(),
    near=st.sampled_from([1e-9, 1e-6, 1e-3, 0.1]),
    options=render_options(),
)
def test_a_camera_on_the_surface(vertex, look, near, options):
    """The eye exactly on a vertex of the mesh: triangles through the eye, near clipping."""
    mesh = sphere(16)
    eye = mesh.positions[vertex % mesh.n_vertices]
    case = {
        "mesh": {"source": "sphere", "resolution": 16},
        "camera": look_at(eye, eye + look, view_angle=70.0, clipping_range=[near, 10.0]),
        "render": options,
    }
    render_checked(Scene(case))


# ================================================================ depth precision
SEPARATION = 1e-3  # of the viewing distance


def _grid(n: int, half: float, centre, u, v) -> tuple[np.ndarray, np.ndarray]:
    """An n x n quad grid of side 2 * half spanned by unit vectors u, v around centre."""
    s = np.linspace(-half, half, n + 1)
    a, b = np.meshgrid(s, s, indexing="ij")
    pos = np.asarray(centre) + a.reshape(-1, 1) * u + b.reshape(-1, 1) * v
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    k = (i * (n + 1) + j).ravel()
    tris = np.concatenate(
        [np.stack([k, k + n + 1, k + n + 2], 1), np.stack([k, k + n + 2, k + 1], 1)]
    )
    return pos, tris


def _depth_range(draw, distance):
    """near and far for a far/near ratio of 10 to 1e9 that still sees both surfaces."""
    ratio = 10.0 ** draw(st.floats(1.0, 9.0))
    near = distance * 10.0 ** -draw(st.floats(2.0, 8.0))
    far = max(near * ratio, 50.0 * distance)
    return [near, far]


@st.composite
def parallel_planes(draw, mesh_files) -> tuple[dict, int]:
    """Two parallel grids SEPARATION * distance apart; returns the case and how many
    triangles the nearer one has (triangle ids below that are the nearer plane)."""
    distance = 10.0 ** draw(st.floats(-3.0, 3.0))
    normal = draw(unit_vectors())
    u = np.cross(normal, view_up_for(normal))
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    centre = np.asarray(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3))) * distance
    eye = centre + distance * normal
    half = 4.0 * distance
    near_pos, near_tri = _grid(draw(st.integers(1, 6)), 1.2 * half, centre, u, v)
    far_pos, far_tri = _grid(
        draw(st.integers(1, 6)), half, centre - SEPARATION * distance * normal, u, v
    )
    tilt = math.radians(draw(st.floats(0.0, 50.0)))
    look = -normal * math.cos(tilt) + u * math.sin(tilt)
    first_near = draw(st.booleans())  # ties go to the later triangle: try both orders
    parts = [(near_pos, near_tri), (far_pos, far_tri)]
    if not first_near:
        parts.reverse()
    pos = np.concatenate([parts[0][0], parts[1][0]])
    tris = np.concatenate([parts[0][1], parts[1][1] + len(parts[0][0])])
    size = draw(st.integers(16, 48))
    projection = draw(st.sampled_from(["perspective", "parallel"]))
    case = {
        "mesh": {"source": mesh_files.obj(pos, tris)},
        "camera": look_at(
            eye,
            eye + look * distance,
            view_angle=draw(st.floats(10.0, 60.0)),
            clipping_range=_depth_range(draw, distance),
            projection=projection,
            parallel_scale=distance,
        ),
        "lights": [{"position": normal.tolist()}],
        "render": {"shading": "flat", "size": [size, int(size * draw(st.floats(0.5, 2.0)))]},
    }
    near_ids = (0, len(near_tri)) if first_near else (len(far_tri), len(tris))
    return case, near_ids


@stress(500)
@given(data=st.data())
def test_parallel_planes_a_thousandth_apart_never_z_fight(data, mesh_files):
    """near/far up to 1e9, surfaces 1e-3 of the viewing distance apart: the nearer wins.

    Wherever, that is, the nearer plane is drawn at all: a tilted plane crosses the
    near plane, and between where the nearer and the farther one are cut off there
    is a sliver where only the farther one lies inside the view volume.
    """
    case, (lo, hi) = data.draw(parallel_planes(mesh_files))
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    ras = r.frame.raster
    winner = ras.gbuffer.tri
    assert (winner >= 0).any()
    tris = ras.clipped.triangles
    nearer = (ras.clipped.source >= lo) & (ras.clipped.source < hi)
    w, h = r.scene.config.render.size
    drawn = rasterize(ras.screen, np.ones(len(ras.screen)), tris[nearer], w, h).tri >= 0
    src = ras.clipped.source[winner[drawn]]
    wrong = (src < lo) | (src >= hi)
    assert not wrong.any(), f"{int(wrong.sum())} of {src.size} pixels show the farther plane"


@stress(300)
@given(
    resolution=st.integers(8, 32),
    eye=unit_vectors(),
    radius_exp=st.floats(-3.0, 3.0),
    gap=st.floats(0.3, 5.0),
    data=st.data(),
)
def test_nested_spheres_a_thousandth_apart_never_z_fight(
    resolution, eye, radius_exp, gap, data, mesh_files
):
    """An inner sphere SEPARATION * distance inside the outer one never shows through.

    The eye is ``gap`` radii from the outer surface; the inner mesh is the
    outer one scaled about the centre (so strictly inside it) by
    1 - SEPARATION * gap, and the whole mesh is scaled by 1e-3 .. 1e3.
    """
    radius = 10.0**radius_exp
    outer = sphere(resolution)
    inner = outer.positions * (1.0 - SEPARATION * gap)
    first_outer = data.draw(st.booleans())
    parts = [outer.positions, inner] if first_outer else [inner, outer.positions]
    m = outer.n_triangles
    tris = np.concatenate([outer.triangles, outer.triangles + outer.n_vertices])
    distance = gap * radius  # eye to the outer surface
    case = {
        "mesh": {"source": mesh_files.obj(np.concatenate(parts), tris)},
        "transform": {"scale": [radius] * 3},
        "camera": look_at(
            eye * (radius + distance),
            view_angle=data.draw(st.floats(10.0, 90.0)),
            clipping_range=_depth_range(data.draw, distance),
        ),
        "render": {"shading": "flat", "size": [40, 40]},
    }
    r = Renderer(Scene(case))
    r.render()
    check_frame(r)
    ras = r.frame.raster
    src = ras.clipped.source[ras.gbuffer.tri[ras.gbuffer.tri >= 0]]
    shows_outer = (src < m) if first_outer else (src >= m)
    assert src.size > 0 and shows_outer.all(), f"{int((~shows_outer).sum())} inner pixels"


# ================================================================ lights and materials
def _lit_scene(source="sphere", **sections) -> dict:
    base = {
        "mesh": {"source": source, "resolution": 16},
        "camera": look_at([0.0, 0.0, 5.0]),
        "render": {"size": [40, 40]},
    }
    base.update(sections)
    return base


@stress(100)
@given(
    vertex=st.integers(0, 10_000),
    lift=st.sampled_from([0.0, 1e-12, 1e-6]),
    material=materials(),
    options=render_options(),
)
def test_a_point_light_on_the_surface(vertex, lift, material, options):
    """A point light exactly on a vertex (or a hair above it): L is zero or wild there."""
    mesh = sphere(16)
    p = mesh.positions[vertex % mesh.n_vertices] * (1.0 + lift)
    lights = [{"kind": "point", "position": p.tolist()}]
    render_checked(Scene(_lit_scene(lights=lights, material=material, render=options)))


@stress(60)
@given(eye=unit_vectors(), distance=st.floats(1.5, 20.0), material=materials())
def test_a_point_light_at_the_eye_is_the_headlight(eye, distance, material):
    """A world point light at the eye and a follow-camera one at the view origin agree."""
    camera = look_at(eye * distance, clipping_range=[0.01, 50.0])
    world = [{"kind": "point", "position": camera["position"]}]
    headlight = [{"kind": "point", "position": [0.0, 0.0, 0.0], "follow_camera": True}]
    a = render_checked(Scene(_lit_scene(camera=camera, lights=world, material=material)))
    b = render_checked(Scene(_lit_scene(camera=camera, lights=headlight, material=material)))
    for shading in a:
        assert_same_image(a[shading], b[shading], shading)


@stress(80)
@given(
    direction=unit_vectors(),
    distance_exp=st.sampled_from([6.0, 10.0, 20.0, 50.0, 100.0, 200.0, 300.0]),
    material=materials(),
)
def test_a_very_far_point_light_is_a_directional_light(direction, distance_exp, material):
    """A point light 1e6 .. 1e300 away lights like a directional light from there.

    (Directions with a vertex on the terminator are skipped: with shininess
    0 the specular term steps from 0 to ks there, and a light 1e6 away
    rightly puts that vertex 1e-6 on the dark side.)
    """
    assume(np.abs(sphere(16).positions @ direction).min() > 1e-3)
    far = [{"kind": "point", "position": (direction * 10.0**distance_exp).tolist()}]
    sun = [{"kind": "directional", "position": direction.tolist()}]
    a = render_checked(Scene(_lit_scene(lights=far, material=material)))
    b = render_checked(Scene(_lit_scene(lights=sun, material=material)))
    for shading in a:
        assert_same_image(a[shading], b[shading], f"{shading}, 1e{distance_exp:g} away")


EXTREME_MATERIALS = st.fixed_dictionaries(
    {
        "shininess": st.sampled_from([0.0, 1e-3, 0.5, 1.0, 1e4, 1e6, 2.0**31 - 1.0, 1e20]),
        "specular": st.sampled_from([0.0, 1.0]),
        "diffuse": st.sampled_from([0.0, 1.0]),
        "ambient": st.sampled_from([0.0, 1.0]),
        "specular_color": st.sampled_from([[1.0, 1.0, 1.0], [0.0, 1.0, 0.5]]),
    }
)


@stress(300)
@given(
    material=EXTREME_MATERIALS,
    intensity=st.sampled_from([0.0, 1e-6, 1.0, 100.0]),
    colour=st.sampled_from([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 1.0]]),
    source=st.sampled_from(["sphere", "cube", "torus"]),
    options=render_options(),
)
def test_extreme_materials_and_intensities(material, intensity, colour, source, options):
    """Shininess 0 .. 1e20, intensity 0 .. 100, zero colours: no NaN, pixels in range."""
    lights = [
        {"kind": "point", "position": [1.0, 2.0, 3.0], "intensity": intensity, "color": colour},
        {"position": [-1.0, 0.5, 1.0], "intensity": intensity},
    ]
    scene = Scene(_lit_scene(source, lights=lights, material=material, render=options))
    render_checked(scene)
    # and the numba kernels agree with the float64 reference at these extremes
    r = Renderer(scene)
    r.render("flat")
    v, ras = r.frame.view, r.frame.raster
    cfg = scene.config
    ref_lights = view_lights(cfg.lights, cfg.camera, extent=ras.extent)
    seen = np.unique(ras.clipped.source[ras.visible])
    flip = ~v.front[seen, None]
    n = np.where(flip, -v.face_normals[seen], v.face_normals[seen])
    want = shade(v.centroids[seen], n, ref_lights, cfg.material, cfg.render.illumination)
    sources, first = np.unique(ras.clipped.source, return_index=True)
    got = r.frame.tri_colors[first[np.searchsorted(sources, seen)]]
    assert np.abs(got - want).max(initial=0.0) <= 1e-5  # float32 storage of float64 values
    r.render("gouraud")
    front = np.unique(ras.clipped.triangles[ras.visible & ras.front])
    want = shade(ras.P[front], ras.N[front], ref_lights, cfg.material, cfg.render.illumination)
    got = r.frame.vertex_colors[0][front]
    assert np.abs(got - want).max(initial=0.0) <= 1e-5


# The mirror highlight with a huge exponent: R.V (N.H) rounds to 1 + 2**-52 (float32:
# 1 + 2**-23) exactly at the mirror direction, and s**n overflowed for n > ~3e18 (float32:
# n > ~7.4e8); times a zero channel of Cs that was NaN: NaN Gouraud vertex colours, and in
# the Phong kernel a black dot (_byte(NaN) = 0) where the diffuse part should show. Found
# by these tests (strict xfails at first), fixed in shading.py and phong.py by clamping s
# to [0, 1] before the power (178ba27).


def _mirror_case(mesh_files, normal, shading, size, shininess, **material) -> dict:
    """A flat hexagonal fan facing ``normal``, the eye exactly in the mirror direction of
    a directional light at its centre vertex (the origin), which the camera looks at."""
    u = np.cross(normal, view_up_for(normal))
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    ring = [2.0 * (math.cos(a) * u + math.sin(a) * v) for a in np.arange(6) * math.pi / 3]
    tris = [[0, 1 + k, 1 + (k + 1) % 6] for k in range(6)]
    eye = normal - 0.5 * u
    return {
        "mesh": {"source": mesh_files.obj([np.zeros(3), *ring], tris)},
        "camera": look_at(3.0 * eye / np.linalg.norm(eye), view_angle=60.0),
        "lights": [{"position": (normal + 0.5 * u).tolist()}],
        "material": {
            "shininess": shininess,
            "specular": 1.0,
            "specular_color": [0.0, 1.0, 1.0],
            "ambient": 0.0,
            "diffuse": 1.0,
            "color": [1.0, 0.0, 0.0],
            **material,
        },
        "render": {"size": [size, size], "shading": shading},
    }


MIRROR_NORMALS = np.random.default_rng(20261214).normal(size=(200, 3))


def test_gouraud_at_a_mirror_highlight_with_a_huge_exponent(mesh_files):
    """The mirror vertex lit with shininess 1e20 and a zero red specular channel: its
    vertex colour must stay finite. Forty fixed orientations."""
    nan = 0
    for normal in MIRROR_NORMALS[:40]:
        r = Renderer(Scene(_mirror_case(mesh_files, normal / np.linalg.norm(normal),
                                        "gouraud", 16, 1e20)))  # fmt: skip
        r.render()
        nan += int(np.isnan(r.frame.vertex_colors[0]).any())
    assert nan == 0, f"{nan} of 40 mirror vertices have NaN colours"


def test_phong_at_a_mirror_highlight_with_a_huge_exponent(mesh_files):
    """1x1 frames centred exactly on the mirror point, shininess 1e9, Cs red = 0: red must
    stay the diffuse red (~230), never drop to 0. Two hundred fixed orientations."""
    black = 0
    for normal in MIRROR_NORMALS:
        case = _mirror_case(mesh_files, normal / np.linalg.norm(normal), "phong", 1, 1e9)
        black += int(Renderer(Scene(case)).render()[0, 0, 0] == 0)
    assert black == 0, f"{black} of 200 mirror pixels lost their diffuse red"


@stress(100)
@given(normal=unit_vectors(), roll=st.floats(0.0, 2 * math.pi), tilt=st.floats(0.05, 1.2))
def test_the_float64_reference_at_a_mirror_highlight_with_a_huge_exponent(normal, roll, tilt):
    """``illumination.shade`` (the reference) where R.V rounds above 1, shininess 1e20."""
    from viewer.render.illumination import DIRECTIONAL, ViewLights, shade

    t = np.asarray(_up_at_angle(normal, roll, 1.0))  # a unit tangent, rolled about the normal
    light = normal + tilt * t
    light /= np.linalg.norm(light)
    mirror = 2.0 * (normal @ light) * normal - light
    lights = ViewLights(np.array([DIRECTIONAL], np.int32), light[None], np.ones((1, 3)))
    material = MaterialConfig(shininess=1e20, specular=1.0, specular_color=(0.0, 1.0, 1.0))
    with np.errstate(all="raise", under="ignore"):  # strict_numpy, per example
        rgb = shade(-3.0 * mirror, normal, lights, material, "phong")
    assert np.isfinite(rgb).all() and rgb.min() >= 0.0 and rgb.max() <= 1.0


# ================================================================ view_up near the view direction
def _up_at_angle(direction: np.ndarray, roll: float, sin_angle: float) -> list[float]:
    """A unit view_up whose angle with ``direction`` has the given sine, rolled about it."""
    d = direction / np.linalg.norm(direction)
    a = np.cross(d, view_up_for(d))
    a /= np.linalg.norm(a)
    b = np.cross(d, a)
    side = math.cos(roll) * a + math.sin(roll) * b
    up = math.sqrt(1.0 - sin_angle**2) * d + sin_angle * side
    return up.tolist()


@stress(100)
@given(direction=unit_vectors(), roll=st.floats(0.0, 2 * math.pi), factor=st.floats(0.0, 0.5))
def test_view_up_within_1e_6_rad_of_the_view_direction_is_rejected(direction, roll, factor):
    """sin(angle) < 1e-6 (here up to 0.5e-6, clear of rounding at the threshold)."""
    up = _up_at_angle(direction, roll, factor * 1e-6)
    camera = {"position": (-5.0 * direction).tolist(), "focal_point": [0.0, 0.0, 0.0]}
    with pytest.raises(SceneError) as e:
        Scene({"camera": {**camera, "view_up": up}})
    message = str(e.value)
    assert message.startswith("camera.view_up = ") and "parallel" in message
    assert "\n" not in message


@stress(80)
@given(
    direction=unit_vectors(),
    roll=st.floats(0.0, 2 * math.pi),
    factor=st.floats(2.0, 1e5),
    options=render_options(min_size=32, max_size=64),
)
def test_view_up_just_outside_1e_6_rad_renders_as_its_orthogonalised_self(
    direction, roll, factor, options
):
    """Accepted from sin(angle) = 2e-6 on, and consistent: the image is the one with
    view_up replaced by the camera's own re-orthogonalised up vector."""
    up = _up_at_angle(direction, roll, factor * 1e-6)
    camera = {
        "position": (-5.0 * direction).tolist(),
        "focal_point": [0.0, 0.0, 0.0],
        "view_up": up,
    }
    exact_up = camera_basis(CameraConfig(**{**camera, "view_up": tuple(up)}))[0][1]
    assert abs(exact_up @ direction) < 1e-9
    # not the default light (1, 1, 1): it puts sphere vertices exactly on the terminator,
    # where the contract's specular term jumps (S = 0 once N.L <= 0), so the 1e-11 rad
    # between the two cameras could flip a vertex colour there
    lights = [{"position": [1.0, 0.8, 0.6]}]
    near = render_checked(Scene({"camera": camera, "lights": lights, "render": options}))
    square = render_checked(
        Scene(
            {
                "camera": {**camera, "view_up": exact_up.tolist()},
                "lights": lights,
                "render": options,
            }
        )
    )
    for shading in near:
        assert_same_image(near[shading], square[shading], shading)
