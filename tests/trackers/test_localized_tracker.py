"""The census of a period-2 cycle (analysis) and the tracker built on it."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from pde.trackers.base import FinishedSimulation

from pdegran.analysis import census, structure_centre
from pdegran.trackers import LocalizedStructureTracker

GRID = pde.CartesianGrid([[0, 48], [0, 48]], 48, periodic=True)


def blob(x: float, y: float, amplitude: float, width: float = 2.0) -> np.ndarray:
    """A Gaussian of `amplitude` at (x, y) on the periodic GRID."""
    d = GRID.cell_coords - np.array([x, y])
    d -= 48 * np.round(d / 48)
    return amplitude * np.exp(-(d**2).sum(axis=-1) / (2 * width**2))


def ring(x: float, y: float, radius: float, amplitude: float) -> np.ndarray:
    """A Gaussian ring of `amplitude` around (x, y)."""
    coords = GRID.cell_coords
    r = np.hypot(coords[..., 0] - x, coords[..., 1] - y)
    return amplitude * np.exp(-((r - radius) ** 2) / 2)


def field(data: np.ndarray) -> pde.ScalarField:
    return pde.ScalarField(GRID, 10 + data)


def test_an_oscillon_is_counted_once_over_its_cycle():
    """A peak, then a crater in a ring: one oscillon (the ring is not one)."""
    peak = field(blob(24, 24, 10))
    crater = field(blob(24, 24, -5) + ring(24, 24, 6, 3))
    found = census(peak, crater)
    assert found.count == 1
    assert found.arrangement == "single"
    np.testing.assert_allclose(found.positions[0], [24, 24], atol=0.3)
    assert census(crater, peak).phases.tolist() == [-1]


@pytest.mark.parametrize("array", [False, True])
def test_census_of_a_dipole_and_a_tetramer(array):
    """Peaks in alternate phases give the phases of the structure."""

    def pair(first, second):
        if array:
            return 10 + first, 10 + second
        return field(first), field(second)

    a = blob(20, 24, 10) + blob(28, 24, -5)
    b = blob(20, 24, -5) + blob(28, 24, 10)
    found = census(*pair(a, b))
    assert found.count == 2
    assert found.arrangement == "dipole"
    arms = [(24 + 8 * np.cos(t), 24 + 8 * np.sin(t)) for t in (0.3, 2.4, 4.5)]
    a = blob(24, 24, 10) + sum(blob(x, y, -5) for x, y in arms)
    b = blob(24, 24, -5) + sum(blob(x, y, 10) for x, y in arms)
    found = census(*pair(a, b))
    assert sorted(found.phases.tolist()) == [-1, -1, -1, 1]
    assert found.arrangement == "tetramer"


def test_centre_of_a_structure_across_the_periodic_edge():
    """The circular mean puts a structure split by the edge where it is."""
    found = census(field(blob(3, 24, 10)), field(blob(-5, 24, 10)))
    np.testing.assert_allclose(found.positions, [[3, 24], [43, 24]], atol=0.1)
    np.testing.assert_allclose(structure_centre(found), [47, 24], atol=0.1)
    with pytest.raises(ValueError, match="without oscillons"):
        structure_centre(
            census(field(np.zeros(GRID.shape)), field(np.zeros(GRID.shape)))
        )


def tracked(bursts: list[list[np.ndarray]]) -> LocalizedStructureTracker:
    """A tracker fed bursts of four states at t = 100, 200, ..."""
    tracker = LocalizedStructureTracker(100, stop=False)
    tracker.initialize(field(np.zeros(GRID.shape)))
    for i, burst in enumerate(bursts):
        for j, data in enumerate(burst):
            tracker.handle(field(data), 100 * (i + 1) + j)
    return tracker


def cycle(*centres) -> list[np.ndarray]:
    """Four states of oscillons at `centres`, alternating phases."""
    up = sum(blob(x, y, 10 * s) if s > 0 else blob(x, y, -5) for x, y, s in centres)
    down = sum(blob(x, y, 10) if s < 0 else blob(x, y, -5) for x, y, s in centres)
    return [up, down, up, down]


def test_outcome_localized_drifted_unsettled_decayed():
    """The outcome follows the censuses of the second half of the run."""
    steady = tracked([cycle((24, 24, 1))] * 10)
    outcome = steady.outcome()
    assert (outcome.kind, outcome.count, outcome.arrangement) == (
        "localized",
        1,
        "single",
    )
    assert outcome.period == 2
    assert outcome.drift == pytest.approx(0, abs=1e-6)
    assert steady.data["count"].tolist() == [1] * 10

    moving = tracked([cycle((10 + 2 * i, 24, 1)) for i in range(10)])
    assert moving.outcome().kind == "drifted"
    assert moving.outcome().drift > 2

    growing = [cycle((24, 24, 1))] * 6 + [cycle((20, 24, 1), (28, 24, -1))] * 4
    assert tracked(growing).outcome().kind == "unsettled"

    static = tracked([[blob(24, 24, 10)] * 4] * 4)  # period 1: not an oscillon
    assert static.outcome().kind == "unsettled"
    assert static.outcome().period == 1

    gone = tracked([cycle((24, 24, 1)), [np.zeros(GRID.shape)] * 4])
    assert gone.outcome().kind == "decayed"


def test_tracker_is_registered_by_name():
    """py-pde builds it from its name, like the other trackers."""
    from pde.trackers.base import TrackerBase

    tracker = TrackerBase.from_data("localized_structure")
    assert isinstance(tracker, LocalizedStructureTracker)


def test_tracker_stops_once_the_structure_invades_the_domain():
    """With `stop`, two censuses in a row over half the domain end the run, one
    does not (a broad transient)."""
    stripes = 5 * np.cos(2 * np.pi * GRID.cell_coords[..., 0] / 12)
    tracker = LocalizedStructureTracker(100)
    tracker.initialize(field(np.zeros(GRID.shape)))
    cycle_of = [stripes, -stripes, stripes, -stripes]
    for j, data in enumerate(cycle_of):
        tracker.handle(field(data), 100 + j)
    for j, data in enumerate(cycle_of[:-1]):
        tracker.handle(field(data), 200 + j)
    with pytest.raises(FinishedSimulation, match="invaded"):
        tracker.handle(field(cycle_of[-1]), 203)
    assert tracker.outcome().kind == "invaded"
