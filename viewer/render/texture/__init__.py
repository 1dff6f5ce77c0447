"""Textures: the images a surface's colour is looked up in, their mip levels, their filters.

A texture is an (h, w, 3) float32 array in [0, 1], row 0 the top of the
image (v = 1; texture coordinates are :mod:`viewer.scene.uv`'s). The
package, one concept a module:

* :mod:`.procedural`: ``checker``, ``uv-grid`` (cells numbered in the
  bitmap font of :mod:`.font`), ``bricks``;
* :mod:`.mipmap`: the mip levels, box filtered, and their packing for numba;
* :mod:`.filtering`: nearest, bilinear and trilinear (mipmapped) lookup with
  repeat addressing, in numpy: the specification;
* :mod:`.sampling`: the same filters as numba functions of one pixel, for
  the shading kernels (imported on its own: ``import viewer.render.texture``
  loads no numba).

Image files (and the shipped ``earth`` map) are read by
:mod:`viewer.scene.images` (Pillow), so this package needs numpy only.

How it plugs in: ``material.texture`` (``shared-REALISM.md``) is given to
:func:`load_texture`, which returns a cached :class:`Texture`; its
``levels`` (built once, on first use) and ``packed`` (for
:mod:`.sampling`) belong to the texture, so a texture change re-runs
neither raster nor transform, and a light drag rebuilds nothing.
``material.texture_scale`` multiplies (u, v) before the lookup and
``material.texture_filter`` names one of :data:`.filtering.FILTERS`.
"""

from __future__ import annotations

import collections
import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...scene import images
from ...scene.schema import SceneError
from . import procedural
from .mipmap import mip_levels, pack

#: ``material.texture`` values that name a texture rather than a file ("" is none).
NAMES: tuple[str, ...] = ("checker", "uv-grid", "bricks", "earth")
_PROCEDURAL: dict[str, Callable[[], np.ndarray]] = {
    "checker": procedural.checker,
    "uv-grid": procedural.uv_grid,
    "bricks": procedural.bricks,
}


@dataclass(frozen=True, eq=False)
class Texture:
    """A texture and what is derived from it once.

    Attributes
    ----------
    name : str
        What ``material.texture`` said.
    image : (h, w, 3) float32, read-only
        Level 0.
    """

    name: str
    image: np.ndarray
    _derived: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        image = self.image
        if image.dtype != np.float32 or image.flags.writeable or not image.flags.c_contiguous:
            image = np.array(image, dtype=np.float32, order="C")  # a copy the caller cannot edit
            image.flags.writeable = False
        if image.ndim != 3 or image.shape[2] != 3 or 0 in image.shape:
            raise ValueError(f"a texture is (h, w, 3) with h, w >= 1, got {image.shape}")
        object.__setattr__(self, "image", image)

    @property
    def levels(self) -> tuple[np.ndarray, ...]:
        """Every mip level, level 0 first (:mod:`.mipmap`); built on first use, then kept."""
        if "levels" not in self._derived:
            self._derived["levels"] = mip_levels(self.image)
        return self._derived["levels"]

    @property
    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """(texels, dims) of :func:`.mipmap.pack`, for :mod:`.sampling`; built once."""
        if "packed" not in self._derived:
            self._derived["packed"] = pack(self.levels)
        return self._derived["packed"]


@functools.lru_cache(maxsize=8)
def _named(name: str) -> Texture:
    image = images.earth() if name == "earth" else _PROCEDURAL[name]()
    return Texture(name, image)


# file textures by the identity of their image: images.read_image returns the same
# array while the file is unchanged, so an edited file gets a new Texture (and new levels)
_FILES: collections.OrderedDict[int, Texture] = collections.OrderedDict()
_FILES_SIZE = 8


def load_texture(value: str, base_dir: Path | str = ".", key: str = "material.texture"):
    """The :class:`Texture` ``value`` names (None for ""): cached, with its mip levels.

    A name in :data:`NAMES` wins over a file of that name; anything else is
    an image path, relative to ``base_dir`` (the scene file's folder)
    unless absolute.

    Raises
    ------
    SceneError
        Not a name and no such file; a file that is not a readable image.
    """
    if value == "":
        return None
    if value in NAMES:
        return _named(value)
    path = images.resolve(value, base_dir)
    if not path.exists():
        raise SceneError(
            f"{key} = {value!r}: not a texture ({', '.join(NAMES)}) and no such file ({path}); "
            f"allowed: {images.ALLOWED}, or one of the names"
        )
    image = images.read_image(path, key, value)
    entry = _FILES.get(id(image))
    if entry is None or entry.image is not image:
        entry = _FILES[id(image)] = Texture(value, image)
    _FILES.move_to_end(id(image))
    while len(_FILES) > _FILES_SIZE:
        _FILES.popitem(last=False)
    return entry
