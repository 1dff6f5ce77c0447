"""The stress suite's hypothesis profile and its opt-in ``slow`` tests.

Every property here runs under the ``stress`` profile: derandomized (the
same examples on every run, so CI cannot flake), no example database, no
deadline (the first example pays for numba's kernel load). One caveat:
hypothesis also mixes in literal constants it finds in the project's
modules that are imported at the time, so a run of all of tests/ can draw
a few different values than a run of tests/stress alone; each selection is
still reproducible. Each test sets its own ``max_examples`` with
:func:`tests.stress._support.stress`; the counts are sized so the whole
suite stays well under 90 s on two cores (about 45 s measured).

The numba kernels run on one thread here: the frames are tiny, and on a
busy two-core machine every parallel kernel call can wait a whole
scheduler slice (~10 ms) for its second thread, which made the suite 15
times slower. ``test_threads_do_not_change_the_image`` checks that the
thread count never changes a pixel.

Tests marked ``@pytest.mark.slow`` (a 16384 x 16384 export: 20 s, 5 GB)
are skipped unless the run selects them: ``pytest -m slow tests/stress``.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, Phase, settings

settings.register_profile(
    "stress",
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=25,
    print_blob=True,
    # no "explain" phase: on a failure it re-runs hundreds of variations (20 s)
    phases=(Phase.explicit, Phase.generate, Phase.shrink),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: minutes-long stress runs; select with -m slow")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow stress run: select it with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def mesh_files(tmp_path_factory):
    """One folder of content-named OBJ files for the whole run (hypothesis-safe: session scope)."""
    from tests.stress._support import MeshFiles

    return MeshFiles(tmp_path_factory.mktemp("stress_meshes"))


@pytest.fixture(scope="module", autouse=True)
def one_numba_thread():
    """Tiny frames on one thread (see the module docstring); restored after each module."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)
