"""The trackers on the coupled map and the order-parameter model."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from pde.trackers.base import TrackerCollection

from pdegran import CoupledMapPDE, OrderParameterPDE
from pdegran.models.coupled_map import flat_state
from pdegran.trackers import (
    MassTracker,
    PatternTracker,
    PeriodicStateTracker,
    PhaseSnapshotTracker,
)

CONTINUOUS = {"solver": {"class": "EulerSolver"}}
"""The info py-pde's own solvers hand to trackers (no unit of collisions)."""


@pytest.fixture(scope="module")
def amplitude_state():
    """A rough order-parameter state on a small grid."""
    grid = pde.CartesianGrid([[0, 4 * np.pi]] * 2, 24, periodic=True)
    return OrderParameterPDE.make_state(grid, rho0=0.5, noise=0.3, seed=4)


def solve_briefly(state, tracker, t_range=2.0):
    """A short numpy-backend run of the order-parameter model."""
    eq = OrderParameterPDE(gamma=2.9, omega=3.0, alpha=0.5)
    dt = 0.01  # stable_dt is 0.015 on this grid
    return eq.solve(
        state, t_range, dt=dt, solver="euler", backend="numpy", tracker=tracker
    )


def test_phases_of_the_amplitude_are_plus_and_minus_re_psi(amplitude_state):
    """Each interrupt files +Re psi and -Re psi at the same time, no burst."""
    tracker = PhaseSnapshotTracker(interrupts=0.5)
    final = solve_briefly(amplitude_state, tracker)
    plus, minus = tracker.storages
    np.testing.assert_allclose(plus.times, [0, 0.5, 1, 1.5, 2], atol=1e-9)
    np.testing.assert_allclose(minus.times, plus.times)
    np.testing.assert_array_equal(plus[-1].data, final[0].data)
    np.testing.assert_array_equal(minus[-1].data, -final[0].data)
    assert (plus[-1].label, minus[-1].label) == ("+Re psi", "-Re psi")


def burst_period(states, info, *, skip_flat: bool = True) -> int | None:
    """The period the tracker finds in one burst of given states."""
    tracker = PeriodicStateTracker(interrupts=100, skip_flat=skip_flat, stop=False)
    tracker.initialize(states[0], info)
    for t, state in enumerate(states):
        tracker.handle(state, float(t))
    return tracker.period


def test_stationary_amplitude_repeats_every_two_drive_periods(amplitude_state):
    """A steady psi means the surface +-Re psi: period 2; a flat layer: period 1
    (where flat states are checked at all)."""
    assert burst_period([amplitude_state] * 8, CONTINUOUS) == 2
    flat = amplitude_state.copy()
    flat[0].data[...] = 0
    flat[1].data[...] = 0
    assert burst_period([flat] * 8, CONTINUOUS, skip_flat=False) == 1
    assert burst_period([flat] * 8, CONTINUOUS) is None
    scalar = amplitude_state[0]  # a pattern that does not oscillate, e.g. SH
    assert burst_period([scalar] * 8, CONTINUOUS) == 1
    drifting = [scalar * (1 + 1e-2 * n) for n in range(8)]  # 1 % per unit of time
    assert burst_period(drifting, CONTINUOUS) is None


def test_pattern_tracker_classifies_re_psi(amplitude_state):
    """The pattern of a collection is its first field."""
    tracker = PatternTracker(interrupts=1)
    solve_briefly(amplitude_state, tracker)
    assert len(tracker.kinds) == 3
    assert tracker.data["amplitude"][0] == pytest.approx(
        np.ptp(amplitude_state[0].data) / 2
    )


def test_mass_tracker_follows_rho(amplitude_state):
    """By name, the mass of a collection is the field labelled rho."""
    trackers = TrackerCollection.from_data(["mass"])
    solve_briefly(amplitude_state, trackers)
    (mass,) = trackers.trackers
    assert mass.data["mass"][0] == pytest.approx(amplitude_state[2].integral)
    assert np.abs(mass.data["drift"]).max() < 1e-14
    with pytest.raises(ValueError, match="component"):
        MassTracker(component="mass").initialize(amplitude_state)


def test_mass_tracker_records_the_coupled_map_without_stopping(rng):
    """The coupled map conserves nothing: recorded with stop=False, else stopped."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 32, periodic=True)
    state = pde.ScalarField(grid, flat_state(1.6) + rng.uniform(-0.1, 0.1, grid.shape))
    eq = CoupledMapPDE(r=1.6)
    follow = MassTracker(interrupts=5, stop=False)
    _, info = eq.solve(state, 40, tracker=follow, ret_info=True)
    assert info["controller"]["t_final"] == 40
    assert np.abs(follow.data["drift"]).max() > 1e-6
    _, info = eq.solve(state, 40, tracker=MassTracker(interrupts=5), ret_info=True)
    assert "Mass is not conserved" in info["controller"]["stop_reason"]


def test_mobility_has_no_meaning_for_the_other_models(amplitude_state):
    """The Case-2 fraction exists only for the Ko-Jeong-Moon map."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    with pytest.raises(ValueError, match="no meaning for CoupledMapPDE"):
        CoupledMapPDE(r=1.6).solve(pde.ScalarField(grid, 2.0), 2, tracker="mobility")
    with pytest.raises(ValueError, match="no meaning for OrderParameterPDE"):
        solve_briefly(amplitude_state, "mobility")
