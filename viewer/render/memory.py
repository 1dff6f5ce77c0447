"""Keep freed frame buffers in the heap instead of handing them back to the OS.

Every frame allocates its G-buffer and image afresh (a few MB). glibc
serves blocks that large with ``mmap`` and returns them with ``munmap``,
so each new frame's buffers are fresh pages, and first-touching them
(page faults and zero-filling) cost more than rasterizing into them.
Raising glibc's mmap and trim thresholds keeps those pages mapped and
reused across frames.
The price is that the process keeps its peak heap; elsewhere than glibc
this does nothing.

It is a setting of the whole process, so the library never makes it on
import: the programs that draw frame after frame call
:func:`keep_freed_buffers` where they start (``python -m viewer``, which
opens the app, and the benchmark ``python -m viewer.bench``). A script
that imports :mod:`viewer` keeps its allocator as it was.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
_done = False


def keep_freed_buffers(mmap_threshold: int = 256 << 20, trim_threshold: int = 512 << 20) -> bool:
    """Apply the thresholds once per process; True when glibc accepted them."""
    global _done
    if _done or not sys.platform.startswith("linux"):
        return _done
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        ok = bool(libc.mallopt(M_MMAP_THRESHOLD, mmap_threshold))
        ok = bool(libc.mallopt(M_TRIM_THRESHOLD, trim_threshold)) and ok
    except (OSError, AttributeError):
        return False
    _done = ok
    return ok
