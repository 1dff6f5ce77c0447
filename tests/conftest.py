"""Shared test helpers: scenes from dicts, meshes written to OBJ files, strict numpy.

Without a display (no ``DISPLAY`` or ``WAYLAND_DISPLAY``, on Linux) the Qt
tests draw off screen, so the README's ``python -m pytest -q`` runs on a
headless machine as it is (Qt would abort at the first window otherwise);
``.ci/run`` sets the same.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

if sys.platform.startswith("linux") and not (
    os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
):
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from viewer.scene import Scene


def write_obj(path, positions, triangles, normals=None):
    """A Wavefront OBJ with 1-based faces (and per-vertex normals when given)."""
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in np.asarray(positions, float)]
    if normals is not None:
        lines += [f"vn {x:.17g} {y:.17g} {z:.17g}" for x, y, z in np.asarray(normals, float)]
        lines += [f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}" for a, b, c in triangles]
    else:
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def make_scene(**sections) -> Scene:
    """A Scene from keyword sections: make_scene(mesh={...}, render={...})."""
    return Scene(sections)


@pytest.fixture
def strict_numpy():
    """A silent NaN or overflow in numpy code under test fails the test."""
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
