"""How long the renderer's worker threads keep a core after a parallel loop.

numba runs the parallel kernels on OpenMP here (its "omp" threading layer,
GNU libgomp). When a parallel loop ends, libgomp's worker threads busy-wait
for the next one before they sleep: 300,000 rounds by default, during which
each of them holds a core. Within a frame that keeps the next kernel's start
quick; after the frame it takes a core from whatever runs next, and on a
2-core machine the VTK reference frame drawn right after one of ours is
measurably slower (the benchmark's paired runs draw the two back to back).
20,000 rounds still span the gaps between the kernels of one frame (our
frame time does not change) and give the core back soon after the frame.
"""

from __future__ import annotations

import os

#: libgomp's busy-wait after a parallel loop, in rounds (its default: 300,000)
SPIN_ROUNDS = 20_000


def release_cores_after_frames() -> None:
    """Shorten libgomp's busy-wait (``GOMP_SPINCOUNT``) to :data:`SPIN_ROUNDS`.

    Call it before numba starts its threads (libgomp reads the variable once,
    when it is loaded). A ``GOMP_SPINCOUNT`` or ``OMP_WAIT_POLICY`` set by
    the user wins.
    """
    if "GOMP_SPINCOUNT" not in os.environ and "OMP_WAIT_POLICY" not in os.environ:
        os.environ["GOMP_SPINCOUNT"] = str(SPIN_ROUNDS)
