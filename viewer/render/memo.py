"""``by_value``: memoise a function of frozen configuration values.

The shade and transform stages ask for the same small derived arrays
(camera basis, model and normal matrices, the packed material) on every
frame. The schema's configs are frozen dataclasses of tuples, so they are
hashable and can key a cache; one built by hand with lists in it is not,
and is then simply computed afresh. Only that case is let through: a
``TypeError`` the function itself raises reaches the caller. Cached arrays are shared, so the
wrapped function must return read-only ones (``readonly``); a kernel's
inputs are handed to it read-only too (``readonly_view``), so that numba
compiles it for one type of each.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

import numpy as np

T = TypeVar("T")


def by_value(maxsize: int = 16) -> Callable[[Callable[..., T]], Callable[..., T]]:
    """Decorator: an LRU cache keyed on the arguments, skipped when they are unhashable."""

    def wrap(fn: Callable[..., T]) -> Callable[..., T]:
        cached = functools.lru_cache(maxsize=maxsize)(fn)

        @functools.wraps(fn)
        def call(*args, **kwargs):
            try:
                return cached(*args, **kwargs)
            except TypeError:
                if _hashable(args, kwargs):
                    raise  # from the function itself, not from the cache's key
            return fn(*args, **kwargs)  # an argument built by hand with lists in it

        return call

    return wrap


def _hashable(args: tuple, kwargs: dict) -> bool:
    """Whether the arguments can key the cache (asked only after a TypeError)."""
    try:
        hash((args, tuple(kwargs.items())))
    except TypeError:
        return False
    return True


def readonly(*arrays) -> None:
    """Mark arrays read-only: cached or shared results that no caller may change."""
    for a in arrays:
        a.flags.writeable = False


def readonly_view(a: np.ndarray) -> np.ndarray:
    """``a`` as a read-only array: itself if it is one, else a read-only view (no copy).

    For a kernel's input arrays. numba compiles a kernel once per argument
    *type*, and a type says whether an array is read-only: the raster kernel
    called with the mesh's (read-only, cached) triangles in one scene and a
    freshly culled (writable) list in the next is compiled twice, seconds
    each on a cold cache. Handed every input read-only, a kernel has one
    type per argument, which the first start compiles once.
    """
    if not a.flags.writeable:
        return a
    v = a.view()
    v.flags.writeable = False
    return v
