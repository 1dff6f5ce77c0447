"""Shared pieces of the stress suite: settings, mesh files, scene builders, invariants.

The invariants every stress case checks (``check_frame``):

* nothing NaN or infinite anywhere in the pipeline's arrays: the view
  geometry, the clipped and extended vertex attributes, the G-buffer where
  it is covered, the lights, the Gouraud vertex colours and flat triangle
  colours (which must also lie in [0, 1]);
* the image is (H, W, 3) uint8, so every pixel is in [0, 255] by type;
* the same input gives the same output (``render_checked`` renders twice,
  with two fresh renderers, and compares bit for bit).
"""

from __future__ import annotations

import copy
import hashlib
import math
from pathlib import Path

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from tests.conftest import write_obj
from viewer.render.pipeline import Renderer
from viewer.scene import Scene

SHADINGS = ("flat", "gouraud", "phong")


def stress(max_examples: int) -> settings:
    """The ``stress`` profile (tests/stress/conftest.py) with this test's example budget."""
    return settings(settings.get_profile("stress"), max_examples=max_examples)


# ------------------------------------------------------------ mesh files
class MeshFiles:
    """OBJ files in one folder, named by their content.

    ``load_mesh`` caches files by (path, mtime, size); a fresh name per
    content means a rewritten file can never be mistaken for an old one.
    """

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def obj(self, positions, triangles, normals=None) -> str:
        p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        digest = hashlib.sha1(p.tobytes() + t.tobytes()).hexdigest()[:16]
        if normals is not None:
            n = np.asarray(normals, dtype=np.float64)
            digest = hashlib.sha1(digest.encode() + n.tobytes()).hexdigest()[:16]
        path = self.folder / f"m{digest}.obj"
        if not path.exists():
            write_obj(path, p, t.tolist(), normals)
        return str(path)


# ------------------------------------------------------------ cameras
def view_up_for(direction) -> list[float]:
    """A world axis far from parallel to ``direction`` (never rejected by the schema)."""
    d = np.asarray(direction, dtype=np.float64)
    axis = int(np.argmin(np.abs(d) / np.linalg.norm(d)))
    up = np.zeros(3)
    up[axis] = 1.0
    return up.tolist()


def look_at(eye, target=(0.0, 0.0, 0.0), **extra) -> dict:
    """A camera section at ``eye`` looking at ``target`` with a safe view_up."""
    eye = np.asarray(eye, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    return {
        "position": eye.tolist(),
        "focal_point": target.tolist(),
        "view_up": view_up_for(target - eye),
        **extra,
    }


# ------------------------------------------------------------ strategies
def unit_vectors() -> st.SearchStrategy[np.ndarray]:
    """Directions spread over the sphere (from two angles, never the zero vector)."""

    def build(angles):
        z, phi = angles
        r = math.sqrt(max(0.0, 1.0 - z * z))
        return np.array([r * math.cos(phi), r * math.sin(phi), z])

    return st.tuples(st.floats(-1.0, 1.0), st.floats(0.0, 2.0 * math.pi)).map(build)


def unit() -> st.SearchStrategy[float]:
    """A coefficient in [0, 1], often exactly 0 or 1."""
    return st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.0, 1.0))


@st.composite
def materials(draw) -> dict:
    colour = st.lists(unit(), min_size=3, max_size=3)
    return {
        "color": draw(colour),
        "specular_color": draw(colour),
        "ambient": draw(unit()),
        "diffuse": draw(unit()),
        "specular": draw(unit()),
        "shininess": draw(st.one_of(st.sampled_from([0.0, 1.0, 1e4]), st.floats(0.0, 256.0))),
    }


@st.composite
def lights(draw, centre=(0.0, 0.0, 0.0), reach: float = 10.0) -> list[dict]:
    """One to three lights around ``centre``, any kind, sometimes following the camera."""
    out = []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["directional", "point"]))
        follow = draw(st.booleans())
        pos = np.asarray(centre) + draw(unit_vectors()) * draw(st.floats(0.1, reach))
        out.append(
            {
                "kind": kind,
                "position": pos.tolist(),
                "focal_point": list(centre),
                "color": draw(st.lists(unit(), min_size=3, max_size=3)),
                "intensity": draw(st.one_of(st.sampled_from([0.0, 1.0, 100.0]), st.floats(0, 3))),
                "follow_camera": follow,
            }
        )
    return out


@st.composite
def render_options(draw, min_size: int = 1, max_size: int = 48) -> dict:
    """Shading, illumination, interpolation, culling and a frame size (1x1 included)."""
    return {
        "shading": draw(st.sampled_from(SHADINGS)),
        "illumination": draw(st.sampled_from(["phong", "blinn-phong"])),
        "perspective_correct": draw(st.booleans()),
        "cull_backfaces": draw(st.booleans()),
        "size": [draw(st.integers(min_size, max_size)), draw(st.integers(min_size, max_size))],
    }


# ------------------------------------------------------------ checks
def frame_arrays(renderer: Renderer) -> dict[str, np.ndarray]:
    """Every floating-point array of the last frame that must be finite."""
    f = renderer.frame
    out: dict[str, np.ndarray] = {}
    for name in ("P", "N", "clip", "face_normals", "centroids"):
        out[f"view.{name}"] = getattr(f.view, name)
    for name in ("P", "N", "inv_w"):
        out[f"raster.{name}"] = getattr(f.raster, name)
    gb = f.raster.gbuffer
    out["gbuffer.b1"] = gb.b1
    out["gbuffer.b2"] = gb.b2
    out["gbuffer.depth[covered]"] = gb.depth[gb.tri >= 0]
    out["clipped.new_weights"] = f.raster.clipped.new_weights
    out["clipped.new_clip"] = f.raster.clipped.new_clip
    if f.lights is not None:
        out["lights.vec"] = f.lights.vec
        out["lights.color"] = f.lights.color
    if f.vertex_colors is not None:
        out["vertex_colors.front"], out["vertex_colors.back"] = f.vertex_colors
    if f.tri_colors is not None:
        out["tri_colors"] = f.tri_colors
    return out


def check_frame(renderer: Renderer) -> np.ndarray:
    """Assert the invariants on the renderer's last frame; return its image."""
    for name, a in frame_arrays(renderer).items():
        bad = ~np.isfinite(a)
        assert not bad.any(), f"{name}: {int(bad.sum())} of {a.size} values are NaN or infinite"
    f = renderer.frame
    for name in ("vertex_colors", "tri_colors"):
        value = getattr(f, name)
        for a in value if isinstance(value, tuple) else [value] if value is not None else []:
            assert a.size == 0 or (a.min() >= 0.0 and a.max() <= 1.0), f"{name} outside [0, 1]"
    w, h = renderer.scene.config.render.size
    img = f.image
    assert img.dtype == np.uint8 and img.shape == (h, w, 3), (img.dtype, img.shape)
    tri = f.raster.gbuffer.tri
    assert tri.shape == (h, w)
    assert tri.min() >= -1 and tri.max() < max(f.raster.clipped.triangles.shape[0], 1)
    return img


def render_checked(scene: Scene, shadings=SHADINGS) -> dict[str, np.ndarray]:
    """Render every shading model, check the invariants, and check determinism.

    A second, fresh Renderer on a copy of the scene must give bit-identical
    images: same input, same output.
    """
    images = {}
    r = Renderer(scene)
    for shading in shadings:
        r.render(shading)
        images[shading] = check_frame(r).copy()
    again = Renderer(scene.copy())
    for shading in reversed(shadings):
        img = again.render(shading)
        check_frame(again)
        assert np.array_equal(img, images[shading]), f"{shading}: same input, different output"
    return images


def light_ties(renderer: Renderer, tol: float = 1e-5) -> bool:
    """Whether some vertex or face of the last frame has N.L within ``tol`` of 0.

    The equation switches the specular term off where N.L <= 0, and at
    N.L = 0 exactly the term it switches is (-L.V)^n, not 0 (with n = 0 it
    is 1): a knife edge, where the rounding of another unit or another
    place decides between two colours. A cube face lit exactly edge-on, or
    a cylinder's side under a light along its axis, puts a whole face on
    it; invariance tests keep their scenes off it.
    """
    f = renderer.frame
    P, N, tris = f.view.P, f.view.N, f.view.triangles
    if tris.shape[0] == 0:
        return False
    face = np.cross(P[tris[:, 1]] - P[tris[:, 0]], P[tris[:, 2]] - P[tris[:, 0]])
    length = np.linalg.norm(face, axis=1, keepdims=True)
    face = np.divide(face, length, out=np.zeros_like(face), where=length > 0)
    centroids = P[tris].mean(axis=1)
    unit_n = N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)
    for kind, vec in zip(f.lights.kind, f.lights.vec, strict=True):
        for normals, points in ((unit_n, P), (face, centroids)):
            if kind == 0:
                L = np.broadcast_to(vec, points.shape)
            else:
                d = vec - points
                L = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
            if (np.abs(np.sum(normals * L, axis=1)) < tol).any():
                return True
    return False


def coverage(scene: Scene) -> np.ndarray:
    """(H, W) bool: the pixels the mesh covers (the G-buffer's mask)."""
    r = Renderer(scene)
    r.render()
    return r.frame.raster.gbuffer.mask.copy()


def assert_same_image(a: np.ndarray, b: np.ndarray, what: str = "") -> None:
    """Within one 8-bit level on >= 99.9% of the pixels (the issue's tolerance)."""
    fraction = close_fraction(a, b)
    assert fraction >= 0.999, f"{what}: only {100 * fraction:.2f}% of pixels within 1 level"


def close_fraction(a: np.ndarray, b: np.ndarray, levels: int = 1) -> float:
    """The fraction of pixels whose channels all differ by at most ``levels``."""
    assert a.shape == b.shape
    d = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    return float(np.mean(d <= levels))


# ------------------------------------------------------------ scene maps
def scaled_scene(data: dict, s: float) -> dict:
    """``data`` with every length multiplied by ``s``: mesh, camera, clipping range, lights.

    ``data`` must spell out its transform, camera and lights. Directions
    (view_up, a directional light's position - focal_point) keep their
    direction; follow_camera lights are in view coordinates, scaled too.
    """
    d = copy.deepcopy(data)
    t = d["transform"]
    t["scale"] = [s * x for x in t.get("scale", [1.0, 1.0, 1.0])]
    t["translate"] = [s * x for x in t.get("translate", [0.0, 0.0, 0.0])]
    c = d["camera"]
    for key in ("position", "focal_point"):
        c[key] = [s * x for x in c[key]]
    c["clipping_range"] = [s * x for x in c["clipping_range"]]
    c["parallel_scale"] = s * c.get("parallel_scale", 1.0)
    for light in d["lights"]:
        for key in ("position", "focal_point"):
            light[key] = [s * x for x in light[key]]
    return d


def translated_scene(data: dict, offset) -> dict:
    """``data`` with the mesh, the camera and the world-space lights moved by ``offset``."""
    d = copy.deepcopy(data)
    o = [float(x) for x in offset]
    t = d["transform"]
    t["translate"] = [a + b for a, b in zip(t.get("translate", [0.0] * 3), o, strict=True)]
    c = d["camera"]
    for key in ("position", "focal_point"):
        c[key] = [a + b for a, b in zip(c[key], o, strict=True)]
    for light in d["lights"]:
        if not light.get("follow_camera", False):
            for key in ("position", "focal_point"):
                light[key] = [a + b for a, b in zip(light[key], o, strict=True)]
    return d
