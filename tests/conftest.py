"""Shared fixtures and settings for the pdegran test suite.

``pytest -q`` runs the quick suite; the tests marked ``slow`` (long runs, killed
processes, whole scenes, the examples) run with ``pytest -q -m slow``. Tests that
compare one numba thread with two skip where numba has one thread (e.g. under
``NUMBA_NUM_THREADS=1``); with ``PDEGRAN_REQUIRE_THREADS=2`` in the environment (as
``.ci/run`` sets it) the session refuses to start unless numba may use two threads.
The property tests (Hypothesis) run the profile named by ``HYPOTHESIS_PROFILE``:
``quick`` (the default: 30 examples a test, the same in every run) or ``thorough``
(500, new ones in every run).
"""

from __future__ import annotations

import os
from types import SimpleNamespace

import matplotlib as mpl
import numpy as np
import pde
import pytest
from hypothesis import HealthCheck, settings

mpl.use("Agg")

# Hypothesis: few examples in the quick suite, drawn from a fixed seed so that CI
# reruns the same ones; more, and new ones each run, with HYPOTHESIS_PROFILE=thorough;
# no deadline, since the first example of a kernel compiles it
settings.register_profile(
    "quick",
    max_examples=30,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
settings.register_profile(
    "thorough", settings.get_profile("quick"), max_examples=500, derandomize=False
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "quick"))

REQUIRE_THREADS = "PDEGRAN_REQUIRE_THREADS"
"""str: environment variable naming the numba threads that the session must allow"""


def required_threads() -> int:
    """The numba threads the environment requires, 0 if it requires none."""
    return int(os.environ.get(REQUIRE_THREADS) or 0)


def pytest_configure(config):
    """Refuse to start where threads are required but numba may not use them."""
    import numba as nb

    needed = required_threads()
    if needed > nb.config.NUMBA_NUM_THREADS:
        msg = (
            f"{REQUIRE_THREADS}={needed}, but numba may use "
            f"{nb.config.NUMBA_NUM_THREADS} thread(s) (NUMBA_NUM_THREADS): the thread "
            "determinism tests would not run"
        )
        raise pytest.UsageError(msg)


@pytest.fixture(autouse=True)
def _raise_on_floating_point_errors():
    """Turn silent floating point problems into errors, as py-pde's tests do."""
    with np.errstate(all="raise", under="ignore"):
        yield


@pytest.fixture
def rng() -> np.random.Generator:
    """A random number generator with a fixed seed, so failures reproduce."""
    return np.random.default_rng(0)


def damage_file(path, rng: np.random.Generator, how: str) -> None:
    """Cut `path` at a random byte offset ("cut"), or flip bits of one random byte
    ("flip"), as a crash of the machine may leave a file."""
    content = bytearray(path.read_bytes())
    offset = int(rng.integers(len(content)))
    if how == "cut":
        del content[offset:]
    else:
        content[offset] ^= int(rng.integers(1, 256))
    path.write_bytes(bytes(content))


@pytest.fixture
def damage():
    """:func:`damage_file`, for the tests of damaged files."""
    return damage_file


@pytest.fixture
def two_threads() -> int:
    """Two numba threads: skips where numba has one, fails where they are required."""
    import numba as nb

    if nb.config.NUMBA_NUM_THREADS < 2:
        reason = "needs numba to allow two threads (NUMBA_NUM_THREADS >= 2)"
        if required_threads() >= 2:
            pytest.fail(reason)
        pytest.skip(reason)
    return 2


@pytest.fixture(scope="session")
def swift_hohenberg_stripes() -> SimpleNamespace:
    """Swift-Hohenberg stripes, run once for the analysis and the tracker tests.

    py-pde's SwiftHohenbergPDE (rate 0.3, kc2 = 1, no quadratic term) from noise of
    0.1 on a 48^2 grid whose box holds 8 wavelengths 2 pi along x, to t = 100 with
    adaptive explicit Euler on the numpy backend, with a PatternTracker and a
    PhaseSnapshotTracker every 50. Returns the final state (`final`) and the trackers
    (`pattern`, `phases`).
    """
    from pdegran.trackers import PatternTracker, PhaseSnapshotTracker

    lengths = [16 * np.pi, 28 * np.pi / np.sqrt(3)]
    grid = pde.CartesianGrid([[0, length] for length in lengths], 48, periodic=True)
    state = pde.ScalarField.random_normal(grid, std=0.1, rng=np.random.default_rng(1))
    eq = pde.SwiftHohenbergPDE(rate=0.3, kc2=1, delta=0)
    pattern = PatternTracker(interrupts=50)
    phases = PhaseSnapshotTracker(interrupts=50)
    with np.errstate(all="raise", under="ignore"):
        final = eq.solve(
            state,
            t_range=100,
            dt=0.05,
            solver="euler",
            adaptive=True,
            backend="numpy",
            tracker=[pattern, phases],
        )
    return SimpleNamespace(final=final, pattern=pattern, phases=phases)
