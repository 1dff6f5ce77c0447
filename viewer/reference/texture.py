"""Textures for the VTK reference: our float texture as a ``pv.Texture``, corner uv as tcoords.

What VTK does with a texture was measured (``docs/VTK_TEXTURES.md``,
asserted by ``tests/reference/test_vtk_textures.py``); this module holds
what the reference needs to draw our textures the same way:

* :func:`vtk_texture`: an (h, w, 3) float texture in [0, 1] (row 0 the top,
  as ours) to an 8-bit ``pv.Texture`` with the VTK settings of one of our
  filters (:data:`VTK_FILTER`): "nearest" is Interpolate off (and no mip
  levels: VTK ignores Mipmap without Interpolate), "bilinear" is
  Interpolate on, "mipmap" is Interpolate and Mipmap on with the
  anisotropy set to 1 (VTK's default of 4 filters a receding floor
  anisotropically, which our trilinear filter does not). Repeat on.
* :func:`split_corners`: VTK keeps one texture coordinate per *point*, so a
  mesh whose corners carry their own (u, v) (:mod:`viewer.scene.uv`) is
  drawn with its points split by corner: 3 m points for m triangles, each
  with its corner's position, normal and tcoords. Interpolation inside a
  triangle is unchanged (the same three values at the same three places);
  only the sharing of points between triangles, which VTK's rasterizer
  does not need, is given up.

How it plugs in: the reference's textured actor is ``split_corners`` of the
world mesh (``viewer.render.geometry.world_mesh``) with the scene's corner
uv times ``texture_scale``, and ``vtk_texture`` of the scene's texture.
VTK multiplies the whole lit colour by the texel (ambient, diffuse *and*
specular), while our contract multiplies ambient and diffuse only: the
document gives the two ways to draw our model with VTK.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

#: (Interpolate, Mipmap, MaximumAnisotropicFiltering) for each of our filters.
VTK_FILTER: dict[str, tuple[bool, bool, float]] = {
    "nearest": (False, False, 1.0),
    "bilinear": (True, False, 1.0),
    "mipmap": (True, True, 1.0),
}


def to_8bit(texture: np.ndarray) -> np.ndarray:
    """(h, w, 3) uint8 round(255 t), clamped: what VTK's texture holds."""
    t = np.clip(np.asarray(texture, dtype=np.float64), 0.0, 1.0)
    return np.ascontiguousarray(np.round(255.0 * t), dtype=np.uint8)


def vtk_texture(texture: np.ndarray, filter: str = "bilinear", repeat: bool = True) -> pv.Texture:
    """A ``pv.Texture`` of our (h, w, 3) float texture, set up for ``filter``.

    pyvista's array constructor takes row 0 as the top of the image (it
    flips the rows into VTK's bottom-up image), which is our convention:
    texture coordinate (0, 0) is the bottom-left texel in both.
    """
    if filter not in VTK_FILTER:
        raise ValueError(f"filter {filter!r}: allowed: {', '.join(VTK_FILTER)}")
    interpolate, mipmap, anisotropy = VTK_FILTER[filter]
    tex = pv.Texture(to_8bit(texture))
    tex.SetInterpolate(interpolate)
    tex.SetMipmap(mipmap)
    tex.SetMaximumAnisotropicFiltering(anisotropy)
    tex.SetRepeat(repeat)
    return tex


def split_corners(positions, triangles, corner_uv, normals=None) -> pv.PolyData:
    """A PolyData with one point per triangle corner, carrying the corner's tcoords.

    Parameters
    ----------
    positions : (n, 3) float
    triangles : (m, 3) int
    corner_uv : (m, 3, 2) float, texture coordinates per corner
    normals : (n, 3) float per vertex, or (m, 3, 3) per corner, optional
        Set as the active point normals (so VTK never computes its own).

    Returns
    -------
    pv.PolyData
        Points ``positions[triangles]`` row by row (point 3t + k is corner k
        of triangle t), triangles (3t, 3t + 1, 3t + 2), tcoords and normals
        per point.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    uv = np.asarray(corner_uv, dtype=np.float64)
    if uv.shape != (len(t), 3, 2):
        raise ValueError(f"corner_uv: expected shape ({len(t)}, 3, 2), got {uv.shape}")
    m = len(t)
    faces = np.hstack([np.full((m, 1), 3), np.arange(3 * m).reshape(m, 3)]).ravel()
    mesh = pv.PolyData(p[t].reshape(-1, 3), faces)
    mesh.active_texture_coordinates = uv.reshape(-1, 2)
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        per_corner = n[t] if n.shape == p.shape else n
        mesh.point_data["Normals"] = per_corner.reshape(-1, 3)
        mesh.point_data.active_normals_name = "Normals"
    return mesh
