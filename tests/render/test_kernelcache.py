"""Compiled kernels of changed sources are forgotten: numba itself checks only a kernel's file.

A kernel that inlines a helper of another file (``texturing.texel_image`` and
the samplers of ``render/texture/sampling.py``) would otherwise load its old
machine code after the helper is edited. Run on a copy of the package, in a
fresh interpreter each time, with fake cache files (nothing is compiled).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import viewer
from viewer.render import kernelcache

PACKAGE = Path(viewer.__file__).resolve().parent


def _fake_kernels(copy: Path) -> list[Path]:
    out = []
    for folder in (copy / "render" / "__pycache__", copy / "render" / "texture" / "__pycache__"):
        folder.mkdir(parents=True, exist_ok=True)
        for name in ("k-1.py311.nbi", "k-1.py311.1.nbc"):
            (folder / name).write_bytes(b"machine code")
            out.append(folder / name)
    return out


def _import_render(site: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(site))
    env.pop("NUMBA_CACHE_DIR", None)
    code = "import sys, viewer.render; assert 'numba' not in sys.modules"
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=site, capture_output=True,
                         text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]


def test_kernels_of_a_changed_helper_are_compiled_again(tmp_path):
    site = tmp_path / "site"
    copy = site / "viewer"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    stamp = copy / "render" / "__pycache__" / kernelcache.SOURCES_STAMP
    # kernels of unknown sources (no stamp yet): gone, and the stamp written
    kernels = _fake_kernels(copy)
    _import_render(site)
    assert not any(k.exists() for k in kernels) and stamp.is_file()
    # the same sources: kept
    kernels = _fake_kernels(copy)
    _import_render(site)
    assert all(k.exists() for k in kernels)
    # a helper another file inlines is edited: every kernel goes, the subpackage's too
    sampler = copy / "render" / "texture" / "sampling.py"
    sampler.write_text(sampler.read_text() + "\n# a student's change\n")
    before = stamp.read_text()
    _import_render(site)
    assert not any(k.exists() for k in kernels) and stamp.read_text() != before
