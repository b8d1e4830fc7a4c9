"""The periodic_state tracker: patterns stop once periodic, flat states run on."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from pde.trackers.base import FinishedSimulation

import pdegran
from pdegran.trackers import PeriodicStateTracker


def _feed(tracker, states) -> None:
    """Hand consecutive states to a tracker as py-pde would, from t = 0."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    fields = [pde.ScalarField(grid, s) for s in states]
    t = tracker.initialize(fields[0])
    for n, field in enumerate(fields):
        if n == t:
            tracker.handle(field, n)
            t = tracker.interrupt.next(n)


@pytest.mark.parametrize("amplitude", [1.0, 1e-3])
def test_only_patterns_stop_when_periodic(amplitude):
    """A period-2 pattern stops; decaying period-2 noise looks periodic but runs on,
    unless flat states are checked too."""
    x = np.arange(16)
    mode = np.cos(2 * np.pi * x / 8)[:, None] * np.cos(2 * np.pi * x / 8)[None, :]
    states = [10 + amplitude * (-1) ** n * 0.9999**n * mode for n in range(40)]
    tracker = PeriodicStateTracker(10, rtol=1e-3)
    if amplitude == 1.0:
        with pytest.raises(FinishedSimulation):
            _feed(tracker, states)
        assert tracker.period == 2
    else:
        _feed(tracker, states)
        assert tracker.period is None
        with pytest.raises(FinishedSimulation):
            _feed(PeriodicStateTracker(10, rtol=1e-3, skip_flat=False), states)


def test_periodic_state_does_not_stop_the_noisy_start_near_onset():
    """Just above onset (eps = 0: alpha_c = 4.45) the flat start runs on."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)
    state = pdegran.initial_state(grid, seed=0)
    eq = pdegran.GranularPDE(alpha=4.7, epsilon=0, radius=4)
    tracker = PeriodicStateTracker(interrupts=20)
    _, info = eq.solve(state, t_range=60, tracker=tracker, ret_info=True)
    assert info["controller"]["t_final"] == 60
    assert list(tracker.data["period"]) == [-1, -1, -1]
