"""pdegran's trackers in real runs of the map."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from pde.trackers.base import TrackerCollection

import pdegran
from pdegran.trackers import (
    BurstInterrupts,
    MassTracker,
    MobilityTracker,
    PatternTracker,
    PeriodicStateTracker,
    PhaseSnapshotTracker,
    read_tracker_data,
)

HEXAGONS = [
    pdegran.Condition(alpha=5, epsilon=-3),
    pdegran.Condition(alpha=5, epsilon=3),
]


@pytest.fixture(scope="module")
def small_state():
    """A noisy flat layer on a 64^2 grid with R = 4 (about ten wavelengths)."""
    grid = pde.CartesianGrid([[0, 64], [0, 64]], 64, periodic=True)
    return pdegran.initial_state(grid, seed=2)


def test_trackers_are_registered_by_name():
    """tracker=["pattern", "mass", ...] works once pdegran is imported."""
    from pde.trackers.base import TrackerBase

    for name, cls in {
        "phases": PhaseSnapshotTracker,
        "mass": MassTracker,
        "pattern": PatternTracker,
        "periodic_state": PeriodicStateTracker,
        "mobility": MobilityTracker,
    }.items():
        assert isinstance(TrackerBase.from_data(name), cls)


@pytest.mark.parametrize(
    ("interrupts", "expected"),
    [
        (5, [0, 1, 5, 6, 10, 11]),
        (1, [0, 1, 2, 3, 4, 5]),
        ([0, 3, 4], [0, 1, 3, 4, np.inf]),
    ],
)
def test_burst_interrupts_follow_each_interrupt(interrupts, expected):
    """Each base interrupt is followed by the next step; bursts never overlap."""
    burst = BurstInterrupts(interrupts, 2)
    times = [burst.initialize(0)]
    while len(times) < len(expected):
        times.append(burst.next(times[-1]))
    assert times == expected


def test_phase_snapshots_separate_the_phases(small_state):
    """Each storage holds one phase: consecutive frames of a storage barely differ."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    tracker = PhaseSnapshotTracker(interrupts=7)
    eq.solve(small_state, t_range=120, tracker=tracker)
    even, odd = tracker.storages
    assert all(round(t) % 2 == 0 for t in even.times)
    assert all(round(t) % 2 == 1 for t in odd.times)
    assert len(even) == len(odd) == 18  # bursts at 0, 7, ..., 119
    same_phase = np.abs(even[-1].data - even[-2].data).max()
    other_phase = np.abs(even[-1].data - odd[-1].data).max()
    assert same_phase < 0.1 * other_phase


def test_phase_snapshots_into_file_storages(small_state, tmp_path):
    """Any py-pde storage can receive a phase, e.g. HDF5 files."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    paths = [tmp_path / "even.h5", tmp_path / "odd.h5"]
    storages = [pde.FileStorage(path) for path in paths]
    eq.solve(
        small_state, t_range=20, tracker=PhaseSnapshotTracker(10, storages=storages)
    )
    even, odd = (pde.FileStorage(path, write_mode="read_only") for path in paths)
    np.testing.assert_array_equal(even.times, [0, 10, 20])  # 21 is past the end
    np.testing.assert_array_equal(odd.times, [1, 11])


def test_phase_tracker_refuses_wrong_storage_count():
    """One storage per phase."""
    with pytest.raises(ValueError, match="one storage per phase"):
        PhaseSnapshotTracker(storages=[pde.MemoryStorage()])


def test_mass_tracker_records_drift(small_state, tmp_path):
    """The map conserves mass: the recorded drift stays at round-off."""
    path = tmp_path / "mass.npz"
    tracker = MassTracker(interrupts=10, filename=path)
    pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4).solve(
        small_state, t_range=100, tracker=tracker
    )
    assert len(tracker.times) == 11
    assert np.abs(tracker.data["drift"]).max() < 1e-13
    assert tracker.data["mass"][0] == pytest.approx(small_state.integral)
    np.testing.assert_array_equal(
        read_tracker_data(path)["drift"], tracker.data["drift"]
    )


def test_mass_tracker_stops_a_leaking_run(small_state):
    """A process that loses mass is stopped with the drift in the message."""

    class Leak(pde.PDEBase):
        """dc/dt = -0.01 c, without py-pde's parsing of an expression (20 s)."""

        def evolution_rate(self, state, t=0):
            return -0.01 * state

    eq = Leak()  # decays: mass is lost
    tracker = MassTracker(interrupts=0.5, rtol=1e-3)
    _, info = eq.solve(
        small_state,
        t_range=10,
        dt=0.01,
        tracker=tracker,
        backend="numpy",
        ret_info=True,
    )
    assert "Mass is not conserved" in info["controller"]["stop_reason"]
    assert info["controller"]["t_final"] < 1


def test_pattern_tracker_stops_when_stable(small_state, tmp_path):
    """The kind settles; with stop_after the run ends early."""
    path = tmp_path / "pattern.json"
    tracker = PatternTracker(interrupts=30, stop_after=3, filename=path)
    _, info = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4).solve(
        small_state, t_range=1000, tracker=tracker, ret_info=True
    )
    assert tracker.kinds[0] == "flat"
    assert tracker.kinds[-1] == "squares"
    assert info["controller"]["t_final"] < 1000
    data = read_tracker_data(path)
    assert list(data["kind"]) == tracker.kinds
    assert data["wavelength"][-1] == pytest.approx(tracker.results[-1].wavelength)


def test_periodic_state_tracker_finds_period_two(small_state):
    """Squares are f/2: the tracker stops with period 2."""
    tracker = PeriodicStateTracker(interrupts=20)
    _, info = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4).solve(
        small_state, t_range=2000, tracker=tracker, ret_info=True
    )
    assert tracker.period == 2
    assert "period 2" in info["controller"]["stop_reason"]
    assert tracker.data["period"][-1] == 2


def test_periodic_state_tracker_finds_period_one_for_a_decaying_state(small_state):
    """Below onset the flat state is reached: period 1, where flat states count."""
    tracker = PeriodicStateTracker(interrupts=50, rtol=0.1, skip_flat=False)
    eq = pdegran.GranularPDE(alpha=0.5, epsilon=0, radius=4)
    eq.solve(small_state, t_range=1000, tracker=tracker)
    assert tracker.period == 1
    tracker = PeriodicStateTracker(interrupts=50, rtol=0.1)  # by default it runs on
    _, info = eq.solve(small_state, t_range=200, tracker=tracker, ret_info=True)
    assert tracker.period is None
    assert info["controller"]["t_final"] == 200


def test_mobility_tracker_by_name_uses_solver_info(small_state):
    """Created by name, it reads the model from the solver; it matches the solver."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    trackers = TrackerCollection.from_data(["mobility"])
    _, info = eq.solve(small_state, t_range=60, tracker=trackers, ret_info=True)
    tracker = trackers.trackers[0]
    assert len(tracker.times) == 61
    assert tracker.data["case2_fraction"][-2] == pytest.approx(
        info["solver"]["case2_fraction"]
    )
    assert tracker.data["case2_fraction"][-1] > 0.85  # squares


@pytest.mark.parametrize("stop_at", [None, 17])
def test_mobility_from_the_solver_equals_mobility_measured(small_state, stop_at):
    """At every collision the tracker takes the solver's count of the step it takes
    next: the same series as measured by the tracker itself, also for a run another
    tracker stops, where the last step measured is never taken."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    from_solver, measured = MobilityTracker(), MobilityTracker(eq=eq)
    trackers = [from_solver, measured]
    if stop_at is not None:

        def stop(state, t):
            if t >= stop_at:
                raise StopIteration

        trackers.append(pde.CallbackTracker(stop, interrupts=1))
    eq.solve(small_state, t_range=30, tracker=trackers)
    expected = 31 if stop_at is None else stop_at + 1
    np.testing.assert_array_equal(from_solver.times, np.arange(expected))
    np.testing.assert_array_equal(from_solver.times, measured.times)
    np.testing.assert_array_equal(
        from_solver.data["case2_fraction"], measured.data["case2_fraction"]
    )


def test_mobility_tracker_follows_alternating_conditions(small_state):
    """In a hexagon run the Case-2 fraction alternates with the condition."""
    eq = pdegran.GranularPDE(conditions=HEXAGONS, radius=4)
    tracker = MobilityTracker(eq=eq)
    eq.solve(small_state, t_range=100, tracker=tracker)
    fraction = tracker.data["case2_fraction"]
    # high mobility (eps = -3) at even steps, low (eps = +3) at odd ones
    assert fraction[-1] > 0.85 > 0.8 > fraction[-2]


def test_mobility_tracker_without_model_explains(small_state):
    """Under another PDE it asks for the model."""
    with pytest.raises(ValueError, match="needs the model"):
        pde.DiffusionPDE().solve(small_state, t_range=1, dt=0.1, tracker="mobility")


def test_trackers_work_with_py_pde_solvers_on_swift_hohenberg(
    swift_hohenberg_stripes,
):
    """Under py-pde's own solver the pattern and phase trackers work (the run of
    conftest.py: Swift-Hohenberg stripes, trackers every 50 up to t = 100)."""
    pattern, phases = swift_hohenberg_stripes.pattern, swift_hohenberg_stripes.phases
    assert pattern.kinds[0] != "stripes"
    assert pattern.kinds[-1] == "stripes"
    # continuous time: each interrupt files the state's phases at that time, and a
    # pattern that does not oscillate with the drive shows the same in both
    even, odd = phases.storages
    np.testing.assert_allclose(even.times, [0, 50, 100])
    np.testing.assert_allclose(odd.times, [0, 50, 100])
    np.testing.assert_array_equal(even[-1].data, odd[-1].data)
