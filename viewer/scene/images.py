"""Image files for textures and height maps: PNG, JPEG (anything Pillow opens) to float32.

A texture is an (h, w, 3) float32 array in [0, 1], row 0 the top row of
the image as it is stored in the file (v = 1 in texture coordinates: see
:mod:`viewer.scene.uv`), never a view of Pillow's buffer. This module is
the one place a texture image is read: ``viewer/render`` stays numpy and
numba only, and the shipped ``earth`` map (``assets/textures/earth.png``)
is read here too. Pillow is imported inside the functions that read, so
``import viewer.scene`` stays light.

How pixels become numbers:

* 8-bit images (RGB, RGBA, greyscale, palette, CMYK, ...) are converted to
  RGB by Pillow and divided by 255; alpha is dropped (a texel replaces the
  material colour; transparency is another chapter).
* 16-bit greyscale (a height map exported from a terrain tool) is divided
  by 65535, so its precision survives; 32-bit integer and float greyscale
  are scaled by their own range.
* The EXIF orientation of a photograph is applied, so a phone picture is
  upright, as every image viewer shows it.

Errors are one-line :class:`SceneError` messages naming the key, the value
and what is allowed: a missing file, a folder, a file that is not an image
(or is truncated), an image larger than MAX_SIDE on a side.

How it plugs in: the texture stage resolves ``material.texture`` (or
``material.bump``) relative to the scene file's folder, like
``mesh.source``, and calls :func:`read_image` (cached by path,
modification time and size, so an edited image is re-read).
"""

from __future__ import annotations

import collections
import os
import threading
from pathlib import Path

import numpy as np

from ..assets import ASSETS
from .schema import SceneError

TEXTURES = ASSETS / "textures"
EARTH = TEXTURES / "earth.png"
MAX_SIDE = 8192  # texels on a side: 8192^2 RGB float32 is 800 MB with its mip levels
ALLOWED = "an image file Pillow reads (PNG, JPEG, ...), at most 8192 pixels on a side"

_CACHE: collections.OrderedDict[tuple[str, int, int], np.ndarray] = collections.OrderedDict()
_CACHE_SIZE = 8
_LOCK = threading.Lock()


def _fail(key: str, label: str, problem: str) -> SceneError:
    return SceneError(f"{key} = {label!r}: {' '.join(problem.split())}; allowed: {ALLOWED}")


def resolve(value: str, base_dir: Path | str = ".") -> Path:
    """The path a texture value names: ``~`` expanded, relative to ``base_dir``."""
    path = Path(os.path.expanduser(value))
    return path if path.is_absolute() else Path(base_dir) / path


def read_image(path: Path | str, key: str = "material.texture", label: str | None = None):
    """Read an image file as an (h, w, 3) float32 array in [0, 1], read-only; cached.

    Parameters
    ----------
    path : the file.
    key, label : the scene key and the value the user wrote, for messages
        (default label: the path).

    Raises
    ------
    SceneError
        Missing, a folder, not an image, truncated, or too large.
    """
    path = Path(path)
    label = str(path) if label is None else label
    try:
        resolved = path.resolve()
        stat = resolved.stat()
    except (OSError, RuntimeError):
        raise _fail(key, label, f"no such file ({path})") from None
    if resolved.is_dir():
        raise _fail(key, label, f"{path} is a folder")
    cache_key = (str(resolved), stat.st_mtime_ns, stat.st_size)
    with _LOCK:
        image = _CACHE.get(cache_key)
    if image is None:
        image = _decode(resolved, key, label)  # errors are not cached: a fixed file reads
    with _LOCK:
        _CACHE[cache_key] = image
        _CACHE.move_to_end(cache_key)
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return image


def _decode(path: Path, key: str, label: str) -> np.ndarray:
    from PIL import Image, ImageOps, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            w, h = im.size
            if max(w, h) > MAX_SIDE or min(w, h) < 1:
                raise _fail(key, label, f"{path.name} is {w} x {h} pixels")
            im.load()
            pixels = _to_float(ImageOps.exif_transpose(im))
    except SceneError:
        raise
    except UnidentifiedImageError:
        raise _fail(key, label, f"{path.name} is not an image Pillow can read") from None
    except (OSError, ValueError, SyntaxError) as e:  # truncated or damaged data
        raise _fail(key, label, f"{path.name} cannot be read ({e})") from None
    pixels.flags.writeable = False
    return pixels


def _to_float(im) -> np.ndarray:
    """(h, w, 3) float32 in [0, 1] from a Pillow image (module docstring)."""
    if im.mode.startswith("I;16"):
        grey = np.asarray(im, dtype=np.float64) / 65535.0
    elif im.mode in ("I", "F"):
        a = np.asarray(im, dtype=np.float64)
        lo, hi = float(a.min()), float(a.max())
        grey = (a - lo) / (hi - lo) if hi > lo else np.zeros_like(a)
    else:
        rgb = np.asarray(im.convert("RGB"), dtype=np.float32) / np.float32(255.0)
        return np.ascontiguousarray(rgb)
    return np.ascontiguousarray(np.repeat(grey[:, :, None], 3, axis=2), dtype=np.float32)


def earth() -> np.ndarray:
    """The shipped Natural Earth map (``assets/textures/README.md``), 720 x 360, plate carree."""
    return read_image(EARTH, "material.texture", "earth")


def clear_cache() -> None:
    """Forget every image read (tests)."""
    with _LOCK:
        _CACHE.clear()
