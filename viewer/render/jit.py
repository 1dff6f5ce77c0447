"""How the parallel kernels are compiled: numba, cached on disk, each with a serial twin.

numba compiles a kernel the first time it is called with new argument types
and keeps the machine code in its on-disk cache (``cache=True``): in
``__pycache__`` beside the source, or, where that folder cannot be written
(an installed package), in the user's cache folder (``~/.cache/numba``), or
in ``NUMBA_CACHE_DIR`` when that is set. Only the first start on a computer
pays for compiling; later starts load the cached code.

That first compile is slow, and ``parallel=True`` makes it about twice as
slow: numba turns each ``prange`` loop into a function of its own (a
gufunc, run by a thread pool) and compiles that on top of the kernel. So
every parallel kernel here has a **serial twin**: the same Python function
compiled without ``parallel`` (``prange`` is then a plain ``range``), with
its own cache entry. A twin does the same arithmetic in the same order, so
it draws the same image, bit for bit (``tests/render/test_twins.py``); it
only runs on one thread. On a cold cache the app and the command line draw
their first frames with the twins (see :mod:`viewer.render.warmup`); the
app then compiles the parallel kernels in the background for its next
start (a screenshot, one frame, keeps to the twins).

``@parallel(**options)`` stands for ``@numba.njit(cache=True, parallel=True,
**options)``. Calling the kernel runs the parallel version, or the twin
after :func:`use_serial_twins` (process-wide). Library use, the benchmark
and the tests run the parallel kernels unless they ask.
"""

from __future__ import annotations

import functools
import types

import numba as nb

_twins_in_use = False

#: items of work (triangles, vertices) under which ``ParallelKernel.sized`` runs the twin
SMALL_WORK = 8192


def use_serial_twins(on: bool) -> None:
    """From now on, in this process, every call of a parallel kernel runs its serial twin
    (``on``) or the parallel kernel itself."""
    global _twins_in_use
    _twins_in_use = bool(on)


def serial_twins_in_use() -> bool:
    return _twins_in_use


class ParallelKernel:
    """A kernel compiled with ``parallel=True`` and its serial twin.

    Both numba dispatchers are made on first use, from a copy of the Python
    function whose globals name the dispatchers of the same kind: inside the
    twin of ``_draw``, a call of the parallel kernel ``_raster`` is a call of
    ``_raster``'s twin, so no parallel code is compiled for a twin.
    """

    def __init__(self, py_func, options: dict):
        self.py_func = py_func
        self.options = options
        self._parallel = None
        self._serial = None
        functools.update_wrapper(self, py_func)

    def __call__(self, *args):
        d = self._serial if _twins_in_use else self._parallel
        if d is None:
            d = self.dispatcher(serial=_twins_in_use)
        return d(*args)

    def sized(self, n: int):
        """The kernel to call for ``n`` items of work: the serial twin when ``n`` is under
        :data:`SMALL_WORK` (or the twins are in use), else the parallel kernel.

        A parallel loop wakes the pool's threads and waits for the last; on a loaded
        machine a thread may wait a millisecond for a core, more than a few thousand
        items cost on the calling thread. The twin draws the same, bit for bit.
        """
        return self.dispatcher(serial=_twins_in_use or n < SMALL_WORK)

    def dispatcher(self, serial: bool = False):
        """The numba dispatcher of the parallel kernel, or of its serial twin."""
        if serial:
            if self._serial is None:
                self._serial = _compiled(self.py_func, self.options, serial=True)
            return self._serial
        if self._parallel is None:
            self._parallel = _compiled(self.py_func, {**self.options, "parallel": True}, False)
        return self._parallel

    def __repr__(self) -> str:
        return f"<parallel kernel {self.py_func.__module__}.{self.py_func.__qualname__}>"


def parallel(**options):
    """Decorator: ``numba.njit(cache=True, parallel=True, **options)``, with a serial twin."""

    def wrap(fn) -> ParallelKernel:
        return ParallelKernel(fn, {"cache": True, **options})

    return wrap


def _compiled(fn, options: dict, serial: bool):
    """A numba dispatcher of a copy of ``fn``; its globals as ``fn``'s, with every
    ParallelKernel replaced by its dispatcher of the same kind (twin or not).

    The twin's copy has its own qualified name, so numba keeps its cached code
    apart from the parallel kernel's (numba's cache is keyed by the function's
    module, name and first line, not by the compile options).
    """
    names = dict(fn.__globals__)
    for k in _global_names(fn.__code__):
        v = names.get(k)
        if isinstance(v, ParallelKernel):
            names[k] = v.dispatcher(serial)
    copy = types.FunctionType(fn.__code__, names, fn.__name__, fn.__defaults__, fn.__closure__)
    copy.__kwdefaults__ = fn.__kwdefaults__
    copy.__doc__ = fn.__doc__
    copy.__qualname__ = f"{fn.__qualname__}_serial_twin" if serial else fn.__qualname__
    return nb.njit(**options)(copy)


def _global_names(code: types.CodeType) -> set[str]:
    """The names a code object (and any code nested in it) may look up as globals."""
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= _global_names(c)
    return out
