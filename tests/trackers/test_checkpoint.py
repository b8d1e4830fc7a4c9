"""Checkpoints: a resumed run ends exactly as an unbroken one, trackers included."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran
from pdegran import CheckpointTracker, DurableFileStorage, read_checkpoint
from pdegran.trackers import (
    BurstInterrupts,
    MassTracker,
    MobilityTracker,
    PatternTracker,
    PeriodicStateTracker,
    PhaseSnapshotTracker,
)
from pdegran.trackers.checkpoint import RecordedInterrupts

T_END = 40
HEXAGONS = [
    pdegran.Condition(alpha=5, epsilon=-3),
    pdegran.Condition(alpha=5, epsilon=3),
]


class Killed(Exception):
    """Stands in for the end of a process (the subprocess tests use SIGKILL)."""


@pytest.fixture(scope="module")
def setup():
    """A small hexagon run: the state and the equation."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)
    return pdegran.initial_state(grid, seed=1), pdegran.GranularPDE(
        conditions=HEXAGONS, radius=3
    )


def make_trackers(folder, max_overhead=None):
    """Every kind of tracker and storage a checkpoint saves, at odd intervals."""
    trajectory = DurableFileStorage(folder / "trajectory.h5", max_overhead=max_overhead)
    frames = [DurableFileStorage(folder / f"phase{i}.h5") for i in range(2)]
    return [
        trajectory.tracker(3),
        PhaseSnapshotTracker(pde.FixedInterrupts([T_END - 1])),
        PhaseSnapshotTracker(4),  # memory storages
        PhaseSnapshotTracker(5, storages=frames),
        MassTracker(4),
        PatternTracker(7),
        MobilityTracker(1),
        PeriodicStateTracker(9, stop=False),
        "progress",
    ]


def run(setup, folder, *, kill_at=None, budgets=(None, None)):
    """Run (or resume) with checkpoints every 5 steps; stop at `kill_at`; `budgets`:
    the max_overhead of the trajectory and of the checkpoints."""
    state, eq = setup
    folder.mkdir(exist_ok=True)
    trackers = make_trackers(folder, budgets[0])
    checkpoint = CheckpointTracker(
        folder / "checkpoint", trackers, interrupts=5, max_overhead=budgets[1]
    )
    saved = checkpoint.resume()
    t_start = 0 if saved is None else saved.t
    state = state if saved is None else saved.state
    extra = []
    if kill_at is not None:
        extra = [pde.CallbackTracker(lambda s, t: _kill(t, kill_at), interrupts=1)]
    result, info = eq.solve(
        state,
        t_range=(t_start, T_END),
        tracker=checkpoint.trackers + extra,
        ret_info=True,
    )
    return result, info, checkpoint.saved_trackers, saved


def _kill(t, kill_at):
    if t >= kill_at:
        raise Killed


def recorded(tracker):
    """What a tracker holds: its series, or the times and frames of its storages."""
    if hasattr(tracker, "to_dict"):
        return [tracker.to_dict()]
    storages = getattr(tracker, "storages", [getattr(tracker, "storage", None)])
    return [
        (np.array(s.times[:]), np.array(s.data[:])) for s in storages if s is not None
    ]


@pytest.fixture(scope="module")
def unbroken(setup, tmp_path_factory):
    """The run without interruption."""
    return run(setup, tmp_path_factory.mktemp("unbroken"))


@pytest.mark.parametrize("kill_at", [0, 1, 12, 33, T_END])
def test_resumed_run_equals_unbroken_run(setup, unbroken, tmp_path, kill_at):
    """State, solver counters, every tracker's series and every storage's frames."""
    with pytest.raises(Killed):
        run(setup, tmp_path, kill_at=kill_at)
    result, info, trackers, saved = run(setup, tmp_path)
    assert saved.t == 5 * (kill_at // 5)  # the last checkpoint before the kill
    assert_equal_runs((result, info, trackers), unbroken)


@pytest.mark.parametrize(
    ("budgets", "saved_at"), [((1e-9, None), 30), ((None, 1e-9), 0)]
)
def test_writes_within_a_time_budget_resume_as_an_unbroken_run(
    setup, unbroken, tmp_path, budgets, saved_at
):
    """Frames that wait in memory are written before a checkpoint records them;
    checkpoints passed over only make the resumed run start earlier."""
    with pytest.raises(Killed):
        run(setup, tmp_path, kill_at=33, budgets=budgets)
    result, info, trackers, saved = run(setup, tmp_path, budgets=budgets)
    assert saved.t == saved_at
    assert_equal_runs((result, info, trackers), unbroken)


def assert_equal_runs(run, unbroken):
    """The final state, the solver's counters and what every tracker recorded."""
    result, info, trackers = run
    np.testing.assert_array_equal(result.data, unbroken[0].data)
    for key in ("steps", "case2_fraction"):
        assert info["solver"][key] == unbroken[1]["solver"][key]
    assert info["controller"]["stop_reason"] == "Reached final time"
    for mine, theirs in zip(trackers, unbroken[2], strict=True):
        for a, b in zip(recorded(mine), recorded(theirs), strict=True):
            if isinstance(a, dict):
                assert a == b
            else:
                assert len(a[0]) > 0
                np.testing.assert_array_equal(a[0], b[0])
                np.testing.assert_array_equal(a[1], b[1])


def test_checkpoint_saves_memory_frames_once(setup, tmp_path):
    """Each frame of a memory storage lands in one file; frames saved by a killed
    run after its last checkpoint are removed when it resumes."""
    with pytest.raises(Killed):
        run(setup, tmp_path, kill_at=33)
    folder = tmp_path / "checkpoint"
    orphan = folder / "frames-2-0-at-31.npz"  # as saved just before a kill
    orphan.write_bytes(b"")
    _, _, trackers, _ = run(setup, tmp_path)  # the last checkpoint is at T_END
    assert not orphan.exists()
    saved = read_checkpoint(folder)
    for j, storage in enumerate(trackers[2].storages):  # memory storages
        segments = saved.storages[f"2-{j}"]["segments"]
        counts = [len(np.load(folder / name)["times"]) for *_, name in segments]
        assert [end - start for start, end, _ in segments] == counts
        assert sum(counts) == sum(t < T_END for t in storage.times)


@pytest.mark.parametrize(
    "interrupts",
    [
        pde.ConstantInterrupts(3),
        pde.ConstantInterrupts(2.5, t_start=4),
        pde.FixedInterrupts([0, 2, 7, 19]),
        pde.LogarithmicInterrupts(1, 1.5),
        pde.GeometricInterrupts(1, 2),
        BurstInterrupts(5, 3),
    ],
    ids=repr,
)
def test_replayed_interrupts_continue_the_sequence(interrupts):
    """Replaying the calls on a fresh copy gives the same later times."""
    recording = RecordedInterrupts(interrupts.copy())
    times = [recording.initialize(0)]
    for _ in range(8):
        times.append(recording.next(np.ceil(times[-1])))
    fresh = RecordedInterrupts(interrupts.copy())
    fresh.replay(recording.calls[:5])
    resumed = [fresh.initialize(123)]  # a resumed run's start does not reset it
    for _ in range(4):
        resumed.append(fresh.next(np.ceil(resumed[-1])))
    assert resumed == times[4:]


def test_trackers_a_checkpoint_cannot_restore_are_refused(tmp_path):
    """py-pde's FileStorage (no frame after a kill) and trackers without state."""
    with pytest.raises(ValueError, match="FileStorage"):
        CheckpointTracker(tmp_path, [pde.FileStorage(tmp_path / "x.h5").tracker(1)])
    with pytest.raises(ValueError, match="DataTracker"):
        CheckpointTracker(tmp_path, [pde.DataTracker(lambda s: 1)])


def test_resume_with_other_trackers_or_start_is_refused(setup, tmp_path):
    """A checkpoint continues only the run it was written by."""
    with pytest.raises(Killed):
        run(setup, tmp_path, kill_at=12)
    folder = tmp_path / "checkpoint"
    with pytest.raises(ValueError, match="saved other trackers"):
        CheckpointTracker(folder, [MassTracker()]).resume()
    checkpoint = CheckpointTracker(folder, make_trackers(tmp_path))
    saved = checkpoint.resume()
    with pytest.raises(ValueError, match="the run starts at t=0"):
        setup[1].solve(saved.state, t_range=T_END, tracker=checkpoint.trackers)
