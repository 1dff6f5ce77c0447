"""The first start: say what is being prepared, within a second, then report its progress.

``python -m viewer --screenshot`` calls :func:`prepare_renderer` before it
renders. On a warm start it only loads the cached kernels and prints
nothing; on a cold one it prints, before anything is compiled, one line
that says what is being prepared and that it happens once, then one line
per finished part and where the compiled code is kept (all on stderr:
stdout stays for results). The app shows the same in a splash
(:mod:`viewer.qt.app`).

Importing numba takes half a second, and finding out from numba whether
its cache is empty takes another, so the first start is recognised
before either (:func:`surely_cold`): numba's cache folder for the
renderer is found by numba's own rules, and it holds none of numba's
index files. Whatever that finds, the kernels are then loaded or compiled
by what numba itself finds (:mod:`viewer.render.warmup`).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from .render.kernelcache import kernel_cache_folder

#: what the first start says, before anything is compiled
ANNOUNCEMENT = (
    "first start on this computer: compiling the renderer's kernels for it (numba). "
    "This happens once; later starts take about a second."
)

_first_call = 0.0


def seconds_since_process_start() -> float:
    """Seconds since this process was started (Linux: from /proc), so that the
    interpreter's own start and the imports count; since the first call elsewhere."""
    try:
        ticks = os.sysconf("SC_CLK_TCK")
        start = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19]) / ticks
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(0.0, uptime - start)
    except (OSError, ValueError, IndexError):
        global _first_call
        _first_call = _first_call or time.perf_counter()
        return time.perf_counter() - _first_call


def surely_cold() -> bool:
    """True when numba's cache folder for the renderer holds none of its index files:
    a first start, known in a millisecond and before numba is imported."""
    folder = kernel_cache_folder()
    return folder is not None and not any(Path(folder).glob("*.nbi"))


@contextmanager
def renderer_prepared(models: Iterable[str], prog: str = "python -m viewer") -> Iterator[None]:
    """Inside, the software renderer draws ``models`` without compiling (see
    :func:`prepare_renderer`); afterwards this process's kernels are as they were (a
    caller in the same process, a test, keeps the parallel kernels)."""
    models = list(models)
    if not models:
        yield
        return
    announced = surely_cold()
    if announced:  # before numba is imported
        print(f"{prog}: {ANNOUNCEMENT}", file=sys.stderr, flush=True)
    from .render import jit

    before = jit.serial_twins_in_use()
    try:
        prepare_renderer(models, prog, announced=announced)
        yield
    finally:
        jit.use_serial_twins(before)


def prepare_renderer(
    models: Iterable[str], prog: str = "python -m viewer", out=None, announced: bool = False
) -> bool:
    """Make the software renderer's first frame ready to draw; True if it was compiled now.

    Loads the first frame's kernels from numba's cache (the parallel
    kernels, else their serial twins); if they are not cached, announces the
    compile on ``out`` (stderr; unless ``announced`` already), compiles the
    twins on both cores (:class:`viewer.render.warmup.Warmup`) and reports
    each part as it is done.
    """
    from .render import warmup

    out = out or sys.stderr
    if not warmup.choose_kernels(models):
        if announced:  # numba's own look found them after all
            print(f"{prog}: found them compiled after all", file=out, flush=True)
        return False
    if not announced:
        print(f"{prog}: {ANNOUNCEMENT}", file=out, flush=True)
    job = warmup.Warmup(models)
    count = 0

    def report(label: str, seconds: float) -> None:
        nonlocal count
        count += 1
        print(f"{prog}:   [{count}/{job.total}] {label} ({seconds:.1f} s)", file=out, flush=True)

    job.wait(report)
    if job.failed or not job.load():
        print(
            f"{prog}: compiling ahead failed ({job.failed or 'the code is not in the cache'}); "
            "compiling as the frame is drawn instead",
            file=out,
            flush=True,
        )
        return True
    took = time.perf_counter() - job.started
    where = warmup.cache_folder()
    print(f"{prog}: compiled in {took:.1f} s, kept in {where}", file=out, flush=True)
    return True
