"""Where numba keeps the renderer's compiled kernels, and forgetting them when stale.

Found without importing numba (it takes half a second): :mod:`viewer.startup`
asks :func:`kernel_cache_folder` whether this is a first start, and the
package's ``__init__`` calls :func:`forget_stale_kernels` before any kernel
loads. Nothing here imports numba, numpy, Qt or VTK.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path

RENDER_DIR = os.path.abspath(os.path.dirname(__file__))


def kernel_cache_folder(source_dir: str = RENDER_DIR) -> str | None:
    """The folder numba keeps the renderer's compiled kernels in, found without numba.

    numba's rules, in its order: ``NUMBA_CACHE_DIR``; else ``__pycache__``
    beside the sources, if a file can be made there; else the user's cache
    folder (Linux and macOS here; None, not known, elsewhere). Below
    ``NUMBA_CACHE_DIR`` and the user's folder, numba names the sources'
    folder and the SHA-1 of its path. ``source_dir``: the renderer's
    package, or one of its subpackages (``render/texture``).
    """
    sub = f"{os.path.basename(source_dir)}_{hashlib.sha1(source_dir.encode()).hexdigest()}"
    if os.environ.get("NUMBA_CACHE_DIR"):
        return os.path.join(os.environ["NUMBA_CACHE_DIR"], sub)
    in_tree = os.path.join(source_dir, "__pycache__")
    try:
        os.makedirs(in_tree, exist_ok=True)
        tempfile.TemporaryFile(dir=in_tree).close()
        return in_tree
    except OSError:
        pass
    if sys.platform.startswith("linux"):
        user = os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")
    elif sys.platform == "darwin":
        user = os.path.expanduser("~/Library/Caches")
    else:
        return None
    return os.path.join(user, "numba", sub)


#: the file beside the kernels that names the sources they were compiled from
SOURCES_STAMP = "sources.stamp"


def source_stamp() -> str:
    """A digest of the renderer's sources: every ``.py`` under ``viewer/render`` by path,
    size and modification time (a stat each: well under a millisecond)."""
    h = hashlib.sha1()
    for root, dirs, files in os.walk(RENDER_DIR):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(f for f in files if f.endswith(".py")):
            path = os.path.join(root, name)
            st = os.stat(path)
            h.update(f"{os.path.relpath(path, RENDER_DIR)}:{st.st_size}:{st.st_mtime_ns};".encode())
    return h.hexdigest()


def forget_stale_kernels() -> bool:
    """Delete the compiled kernels if any source of the renderer changed since they were
    made; True when it deleted some. Called when ``viewer.render`` is imported.

    numba checks only a kernel's own file: a kernel that inlines a helper of
    another file (the texture samplers, ``shading.row_span``, ...) would load
    its old machine code after that helper was edited, and a student who
    changes the sampler would see no change. So the folder keeps a stamp of
    all the sources (:func:`source_stamp`); when it differs, or is missing
    beside kernels of unknown sources, every kernel is compiled again.
    """
    folders = [kernel_cache_folder(RENDER_DIR)]
    for entry in sorted(os.scandir(RENDER_DIR), key=lambda e: e.name):
        if entry.is_dir() and os.path.exists(os.path.join(entry.path, "__init__.py")):
            folders.append(kernel_cache_folder(entry.path))
    top = folders[0]
    if top is None:
        return False
    stamp = Path(top) / SOURCES_STAMP
    now = source_stamp()
    try:
        if stamp.read_text(encoding="ascii") == now:
            return False
    except (OSError, UnicodeDecodeError):
        pass
    deleted = False
    for folder in folders:
        if folder is None or not os.path.isdir(folder):
            continue
        for f in Path(folder).iterdir():
            if f.suffix in (".nbi", ".nbc"):
                try:
                    f.unlink()
                    deleted = True
                except OSError:
                    pass  # another process removed it, or the folder is read-only
    try:
        os.makedirs(top, exist_ok=True)
        stamp.write_text(now, encoding="ascii")
    except OSError:
        pass  # no cache can be written there either: numba compiles every time
    return deleted
