"""The map solver with py-pde's controller, trackers and storages."""

from __future__ import annotations

import importlib
import json
import math

import numba as nb
import numpy as np
import pde
import pytest

import pdegran

HEXAGONS = [
    pdegran.Condition(alpha=5, epsilon=-3),
    pdegran.Condition(alpha=5, epsilon=3),
]


@pytest.fixture
def state():
    """A noisy flat layer on a small grid (patterns form within ~30 steps)."""
    grid = pde.CartesianGrid([[0, 48], [0, 48]], 48, periodic=True)
    return pdegran.initial_state(grid, mean=10, noise=1e-3, seed=3)


@pytest.fixture
def small_state():
    """A noisy flat layer for tests that only count steps."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    return pdegran.initial_state(grid, seed=3)


def test_solver_is_registered_with_py_pde():
    """Importing pdegran makes solver='granular' known to py-pde."""
    assert pde.solvers.registered_solvers()["granular"] is pdegran.GranularMapSolver


def test_solve_equals_manual_stages(state):
    """eq.solve applies transfer then diffusion, once per unit of time."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4, diffusion=2.0)
    result = eq.solve(state, t_range=3, tracker=None)
    data = state.data
    for _ in range(3):
        data = pdegran.transfer(data, alpha=3, epsilon=-3, radius=4)
        data = pdegran.diffuse(data, diffusion=2.0)
    np.testing.assert_allclose(result.data, data, rtol=1e-13)


def test_condition_cycle_uses_absolute_step(state):
    """Continuing from t0 = 1 starts with conditions[1], as an unbroken run does."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    full = eq.solve(state, t_range=6, tracker=None)
    half = eq.solve(state, t_range=1, tracker=None)
    rest = eq.solve(half, t_range=(1, 6), tracker=None)
    np.testing.assert_array_equal(rest.data, full.data)
    restarted = eq.solve(half, t_range=5, tracker=None)  # t from 0: wrong phase
    assert not np.allclose(restarted.data, full.data)


def test_plain_controller_and_solver_info(state):
    """pde.Controller works with the solver; info records steps and Case 2."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    solver = pdegran.GranularMapSolver(eq)
    controller = pde.Controller(solver, t_range=20, tracker=None)
    result = controller.run(state)
    assert solver.info["steps"] == 20
    assert solver.info["model"] == eq.parameters
    expected = pdegran.case2_fraction(
        eq.solve(state, t_range=19, tracker=None).data, alpha=3, epsilon=-3, radius=4
    )
    assert solver.info["case2_fraction"] == pytest.approx(expected)
    assert result.data.sum() == pytest.approx(state.data.sum(), rel=1e-13)


def test_memory_storage_data_tracker_and_progress(state):
    """Storages and trackers see each requested step."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    storage = pde.MemoryStorage()
    data = pde.DataTracker(lambda s: s.data.max(), interrupts=1)
    eq.solve(state, t_range=20, tracker=["progress", storage.tracker(5), data])
    assert storage.times == pytest.approx([0, 5, 10, 15, 20])
    assert len(data.times) == 21
    assert data.data[-1] > data.data[0] + 1  # a pattern grew


class SlowClock:
    """A stand-in for the time module whose clock runs 1000 s per reading."""

    def __init__(self):
        self.now = 0.0

    def monotonic(self) -> float:
        self.now += 1000.0
        return self.now


def first_steps_at_or_after(times, t_end=20):
    """The step each interrupt time lands on: the first integer step >= t."""
    return [math.ceil(t) for t in times if t <= t_end]


@pytest.mark.parametrize(
    ("interrupts", "times"),
    [
        (3, list(range(0, 20, 3))),  # 0, 3, ..., 18 (no frame at 20)
        ([0, 2, 7, 19], [0, 2, 7, 19]),
        (2.5, first_steps_at_or_after(2.5 * np.arange(9))),  # 0, 3, 5, 8, ..., 20
        # t_i = t_0 + dt_0 (f^i - 1) / (f - 1), py-pde's logarithmic interrupts
        (pde.LogarithmicInterrupts(1, 2), [2**i - 1 for i in range(5)]),
        (
            pde.LogarithmicInterrupts(1.5, 2),
            first_steps_at_or_after([1.5 * (2**i - 1) for i in range(5)]),
        ),  # 0, 2, 5, 11
        # t_i = scale f^i, i >= 0: no frame at t = 0
        (pde.GeometricInterrupts(1, 2), [1, 2, 4, 8, 16]),
        # a step lasts longer than the 1 s asked for: a frame at every step
        ("0:00:01", list(range(21))),
    ],
)
def test_interrupts_of_every_kind(small_state, monkeypatch, interrupts, times):
    """Constant, fixed, logarithmic, geometric and real-time interrupts store their
    frames at the first step at or after each interrupt time."""
    monkeypatch.setattr(
        importlib.import_module("pde.trackers.interrupts"), "time", SlowClock()
    )
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    storage = pde.MemoryStorage()
    eq.solve(small_state, t_range=20, tracker=storage.tracker(interrupts))
    assert storage.times == times


@pytest.mark.parametrize(
    ("interrupts", "times"),
    [
        (3, [0, 3, 6, 9, 12, 15, 18]),
        ([0, 2, 7, 19], [0, 2, 7, 19]),
        (2.5, [0, 3, 5, 8, 10, 13, 15, 18, 20]),
    ],
)
def test_interrupt_times_and_result_do_not_depend_on_trackers(state, interrupts, times):
    """Interrupts land on the requested steps; the final state is the same without."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    storage = pde.MemoryStorage()
    result = eq.solve(state, t_range=20, tracker=storage.tracker(interrupts))
    np.testing.assert_array_equal(storage.times, times)
    np.testing.assert_array_equal(
        result.data, eq.solve(state, t_range=20, tracker=None).data
    )


def test_steady_state_stops_on_period_two(state):
    """With interrupts=2 the steady-state tracker compares states two steps apart.

    On a developed f/2 pattern those agree (rtol 5 %) and the run stops at the first
    comparison; consecutive states (interrupts=1) differ by the whole oscillation, so
    that run goes on to the end.
    """
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    squares = eq.solve(state, t_range=100, tracker=None)
    assert pdegran.analysis.classify(squares).kind == "squares"
    stops = {}
    for interrupts in (2, 1):
        tracker = pde.SteadyStateTracker(interrupts=interrupts, atol=0, rtol=0.05)
        _, info = eq.solve(squares, t_range=(100, 300), tracker=tracker, ret_info=True)
        stops[interrupts] = info["controller"]
    assert stops[2]["stop_reason"] == "Reached stationary state"
    assert stops[2]["t_final"] == 102
    assert stops[1]["stop_reason"] == "Reached final time"


def test_steady_state_mistakes_the_flat_start_for_a_steady_state(state):
    """From the noisy flat start it stops at once: delay its checks (the README)."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    for interrupts, t_stop, kind in [
        (2, 2, "flat"),  # the near-flat state changes by far less than 5 %
        (pde.ConstantInterrupts(2, t_start=50), 52, "squares"),
    ]:
        tracker = pde.SteadyStateTracker(interrupts=interrupts, atol=0, rtol=0.05)
        result, info = eq.solve(state, t_range=2000, tracker=tracker, ret_info=True)
        assert info["controller"]["t_final"] == t_stop
        assert pdegran.analysis.classify(result).kind == kind


def test_plot_tracker_writes_file(state, tmp_path):
    """PlotTracker can write images of the density."""
    path = tmp_path / "density.png"
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    tracker = pde.PlotTracker(interrupts=5, output_file=path, show=False)
    eq.solve(state, t_range=10, tracker=tracker)
    assert path.stat().st_size > 1000


def test_file_storage_round_trip_with_parameters(state, tmp_path):
    """An HDF5 file keeps every frame and says which model produced it."""
    path = tmp_path / "run.h5"
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    storage = pde.FileStorage(path)
    result = eq.solve(state, t_range=10, tracker=storage.tracker(2))
    reread = pde.FileStorage(path, write_mode="read_only")
    assert reread.times == pytest.approx([0, 2, 4, 6, 8, 10])
    np.testing.assert_array_equal(reread[-1].data, result.data)
    model = reread.info["solver"]["model"]
    assert model == json.loads(json.dumps(eq.parameters))
    assert model["conditions"][1]["epsilon"] == 3.0


def test_continue_from_file_storage(state, tmp_path):
    """A run continued from a file's last frame equals the uninterrupted run."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    full = eq.solve(state, t_range=25, tracker=None)
    path = tmp_path / "part.h5"
    eq.solve(state, t_range=13, tracker=pde.FileStorage(path).tracker(4))
    stored = pde.FileStorage(path, write_mode="read_only")
    t_last = stored.times[-1]  # 12: the cycle phase must come from the time
    rest = eq.solve(stored[-1], t_range=(t_last, 25), tracker=None)
    np.testing.assert_array_equal(rest.data, full.data)


def test_same_seed_same_result_whatever_the_threads(state, two_threads):
    """Runs are deterministic, bit for bit, with one or two numba threads."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    threads = nb.get_num_threads()
    try:
        nb.set_num_threads(1)
        serial = eq.solve(state, t_range=30, tracker=None)
        nb.set_num_threads(two_threads)
        parallel = eq.solve(state, t_range=30, tracker=None)
    finally:
        nb.set_num_threads(threads)
    np.testing.assert_array_equal(serial.data, parallel.data)


@pytest.mark.parametrize("steps", [1000, pytest.param(10_000, marks=pytest.mark.slow)])
def test_mass_conserved_over_many_steps(steps):
    """Relative mass drift stays at round-off (<= 1e-12) over 10^3 and 10^4 steps
    (the pattern forms within 100 steps; the long run shows no slow drift)."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=True)
    state = pdegran.initial_state(grid, seed=5)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3, diffusion=1.0)
    storage = pde.MemoryStorage()
    eq.solve(state, t_range=steps, tracker=storage.tracker(steps // 10))
    mass0 = state.data.sum()
    drift = max(abs(frame.data.sum() - mass0) / mass0 for frame in storage)
    assert drift <= 1e-12
    assert storage[-1].data.std() > 1  # a pattern, so grains really moved
    for frame in storage:  # the FFT leaves at most round-off below zero
        assert frame.data.min() >= -1e-12 * frame.data.max()


@pytest.mark.slow  # compiles a kernel for its own slope function: 20-40 s
def test_non_finite_state_stops_with_step(state):
    """A slope function that fails for some differences stops the run clearly."""

    def fragile_slope(x, c):
        # nan for 12 < x < 13 only, which the up-front probe misses
        return x + c * x * x + 0.0 * np.sqrt((x - 12.0) * (x - 13.0))

    data = np.full(state.grid.shape, 10.0)
    data[::2, ::2] = 22.5
    eq = pdegran.GranularPDE(alpha=1, epsilon=0, radius=3, slope=fragile_slope)
    with pytest.raises(FloatingPointError, match=r"step n=0 -> 1"):
        eq.solve(pde.ScalarField(state.grid, data), t_range=3, tracker=None)


def test_map_solver_is_the_loop_over_the_model_steps_bit_for_bit(state):
    """The generic map solver only loops: GranularPDE runs bit for bit as its stages."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    result = eq.solve(state, t_range=(3, 12), tracker=None)
    data = state.data.copy()
    stages = eq.make_stages(state)
    for n in range(3, 12):
        transfer, diffuse = stages[n % 2]
        transfer(data)
        diffuse(data)
    np.testing.assert_array_equal(result.data, data)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_all_finite_is_numpys_isfinite_all(rng, dtype):
    """The compiled check agrees with numpy on views with inf, -inf and nan."""
    from pdegran.core.solver import all_finite

    full = rng.uniform(-1e3, 1e3, (14, 14)).astype(dtype)
    data = full[1:-1, 1:-1]  # a view like py-pde's data
    assert all_finite(data)
    for bad in (np.inf, -np.inf, np.nan):
        for _ in range(5):
            spoiled = full.copy()
            i, j = rng.integers(0, 14, 2)
            spoiled[i, j] = bad
            view = spoiled[1:-1, 1:-1]
            assert all_finite(view) == bool(np.isfinite(view).all())
    assert all_finite(np.full((4, 4), np.finfo(dtype).max, dtype))  # finite values


def test_a_state_made_non_finite_stops_at_the_step_that_sees_it(small_state):
    """NaN put in by a tracker at t = 4 stops the run in the step n=4 -> 5."""

    def spoil(state, t):
        if t == 4:
            state.data[3, 5] = np.nan

    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    tracker = pde.CallbackTracker(spoil, interrupts=1)
    with pytest.raises(FloatingPointError, match=r"step n=4 -> 5: .*non-finite"):
        eq.solve(small_state, t_range=10, tracker=tracker)
