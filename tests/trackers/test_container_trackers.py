"""Trackers and pictures in a container look inside it."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran
from pdegran.core.validation import container_of_run
from pdegran.plotting import shadowgraph
from pdegran.trackers import PatternTracker, PeriodicStateTracker


@pytest.fixture(scope="module")
def squares_in_a_circle():
    """Squares in a circular cell (64^2 box, R = 3) and the model."""
    grid = pde.CartesianGrid([[0, 64]] * 2, 64, periodic=False)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3, container="circle")
    tracker = PatternTracker(pde.FixedInterrupts([60]))
    state = eq.solve(eq.initial_state(grid, seed=3), t_range=61, tracker=[tracker])
    return eq, state, tracker


def test_pattern_tracker_classifies_inside_the_container(squares_in_a_circle):
    """The tracker reads the container from the run's info and finds squares."""
    eq, state, tracker = squares_in_a_circle
    assert tracker.kinds == ["squares"]
    inside = eq.inside(state.grid)
    assert np.array_equal(tracker.inside, inside)
    assert pdegran.analysis.classify(state, inside=inside).kind == "squares"


def test_container_is_read_back_from_a_mask_in_the_info():
    """A mask given as an array comes back from the parameters' rows."""
    grid = pde.CartesianGrid([[0, 8]] * 2, 8, periodic=False)
    mask = np.zeros((8, 8), bool)
    mask[2:6, 1:7] = True
    eq = pdegran.GranularPDE(alpha=1, epsilon=0, radius=1.5, container=mask)
    info = {"solver": {"model": eq.parameters}}
    assert np.array_equal(container_of_run(info, grid), mask)
    assert container_of_run({}, grid) is None


def test_flat_state_in_a_container_is_flat_for_the_period_tracker():
    """A flat layer inside a container is flat, although the outside is empty."""
    grid = pde.CartesianGrid([[0, 32]] * 2, 32, periodic=False)
    eq = pdegran.GranularPDE(alpha=0.5, epsilon=0, radius=3, container="circle")
    tracker = PeriodicStateTracker(pde.FixedInterrupts([4]))
    eq.solve(eq.initial_state(grid, seed=0), t_range=10, tracker=[tracker])
    assert tracker.period is None  # flat, not a "static pattern" of the empty rim


def test_pictures_mask_the_outside(squares_in_a_circle, tmp_path):
    """The shadowgraph draws the outside in its own colour."""
    eq, state, _ = squares_in_a_circle
    inside = eq.inside(state.grid)
    fig = shadowgraph([state], inside=inside)
    image = fig.axes[0].images[0].get_array()
    assert np.array_equal(np.ma.getmaskarray(image), ~inside.T)
    shadowgraph([state], inside=inside, filename=tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 0
