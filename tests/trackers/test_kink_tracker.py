"""The kink tracker follows a front of known position and speed."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from pde.trackers.base import TrackerCollection

from pdegran.trackers import KinkTracker, read_tracker_data

LENGTH, WAVELENGTH = 128, 12.8


def moving_kink(n: int, speed: float, width: float = 16.0) -> pde.ScalarField:
    """Collision n of squares with two kinks, one at rest at x = 100, one moving
    from x = 20 at `speed`; the pattern's sign alternates from step to step."""
    g = pde.CartesianGrid([[0, LENGTH], [0, LENGTH]], 128, periodic=True)
    x, y = g.cell_coords[..., 0], g.cell_coords[..., 1]
    k = 2 * np.pi / WAVELENGTH
    sign = np.tanh((x - 20 - speed * n) / width) * np.tanh((100 - x) / width)
    shape = np.cos(k * x) + np.cos(k * y)
    return pde.ScalarField(g, 10 + (-1) ** n * 2 * shape * sign)


def test_tracker_records_the_front_position_and_speed():
    """Positions within 0.1 of a cell at every record, the moving front's speed from
    a fit within 2 %, the resting one's below 1e-3 cells per collision."""
    speed = 0.1
    tracker = KinkTracker(interrupts=20)
    trackers = TrackerCollection([tracker])
    trackers.initialize(moving_kink(0, speed), {"solver": {"time_unit": "collision"}})
    for n in range(202):
        trackers.handle(moving_kink(n, speed), n)
    data = tracker.to_dict()
    times = np.array(data["time"])
    np.testing.assert_array_equal(times, np.arange(0, 201, 20))
    assert data["count"] == [2] * len(times)
    positions = np.array(data["positions"])
    np.testing.assert_allclose(positions[:, 0], 20 + speed * times, atol=0.1)
    np.testing.assert_allclose(positions[:, 1], 100, atol=0.1)
    assert np.polyfit(times, positions[:, 0], 1)[0] == pytest.approx(speed, rel=0.02)
    assert abs(np.polyfit(times, positions[:, 1], 1)[0]) < 1e-3
    widths = np.array(data["widths"])
    assert np.all(np.abs(widths / 16.0 - 1) < 0.15)  # 1.25 wavelengths: the window


def test_tracker_refuses_continuous_time_and_bad_axes():
    """Only map models (collisions) have consecutive phases; axis is 0 or 1."""
    tracker = KinkTracker()
    with pytest.raises(ValueError, match="map models"):
        tracker.initialize(moving_kink(0, 0.0), {"solver": {"time_unit": None}})
    with pytest.raises(ValueError, match="axis must be 0 or 1"):
        KinkTracker(axis=3)


def test_checkpoint_keeps_half_a_pair():
    """A checkpoint between the two states of a pair restores the first one."""
    tracker = KinkTracker(interrupts=10)
    tracker.initialize(moving_kink(0, 0.0), {"solver": {"time_unit": "collision"}})
    tracker.handle(moving_kink(10, 0.0), 10)
    saved = tracker.checkpoint_state()
    resumed = KinkTracker(interrupts=10)
    resumed.initialize(moving_kink(0, 0.0), {"solver": {"time_unit": "collision"}})
    resumed.restore_state(saved)
    for each in (tracker, resumed):
        each.handle(moving_kink(11, 0.0), 11)
    assert resumed.to_dict() == tracker.to_dict()
    assert tracker.to_dict()["count"] == [2]


def test_series_of_a_varying_number_of_fronts_read_back(tmp_path):
    """Where the number of fronts changes, positions are arrays of arrays: in memory,
    and read back from the .json file; .npz refuses them with a clear message."""
    tracker = KinkTracker(interrupts=10)
    info = {"solver": {"time_unit": "collision"}}
    tracker.initialize(moving_kink(0, 0.0), info)
    tracker.handle(moving_kink(10, 0.0), 10)
    tracker.handle(moving_kink(11, 0.0), 11)
    g = moving_kink(0, 0.0).grid
    flat = pde.ScalarField(g, 10.0)
    tracker.handle(flat, 20)
    tracker.handle(flat, 21)
    assert [len(p) for p in tracker.data["positions"]] == [2, 0]
    tracker.to_file(tmp_path / "kink.json")
    back = read_tracker_data(tmp_path / "kink.json")
    np.testing.assert_array_equal(back["positions"][0], tracker.data["positions"][0])
    assert back["positions"][1].size == 0
    with pytest.raises(ValueError, match=r"write a \.json file"):
        tracker.to_file(tmp_path / "kink.npz")
