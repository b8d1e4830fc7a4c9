"""Cost of surviving a kill: durable frames and checkpoints against the map's steps.

For grids 64^2..256^2 (R = 6, a saturated squares pattern) prints the median cost of
saving one frame of a 50-frame trajectory with py-pde's ``FileStorage`` (kept open,
gzip, as py-pde writes by default) and with ``pdegran.DurableFileStorage`` (each frame
into a copy that is renamed over the file), their ratio, the durable storage's extra
cost per frame in map steps, and the cost of one checkpoint with the trackers of
``pdegran run`` (state, trajectory length, mass, both phases of the last pair, the
scene's mobility series) in map steps. It then times a run of ``--steps`` at
``--size`` with the trackers of ``pdegran run squares``, durable (trajectory in a
``DurableFileStorage``, a checkpoint at each stored frame) and in turn as py-pde writes
it (``FileStorage``, no checkpoint), and prints the ratio.
Everything is timed in turn within each repeat and ratios are the medians of the
per-repeat ratios: the machine is shared, trust ratios, not absolute times.

Run: ``python benchmarks/bench_durable.py [--sizes 64 128 256] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import pde
from pde.trackers.base import TrackerBase

import pdegran
from pdegran.runs.runner import STORED_FRAMES
from pdegran.trackers import MassTracker, PhaseSnapshotTracker

FRAMES = 50


def squares(size: int) -> tuple[pde.ScalarField, pdegran.GranularPDE]:
    """A saturated squares pattern and its equation."""
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=6)
    return eq.solve(pdegran.initial_state(grid, seed=0), t_range=60, tracker=None), eq


def step_time(state: pde.ScalarField, eq: pdegran.GranularPDE, steps: int) -> float:
    """Wall time of one map step through eq.solve (no trackers)."""
    start = time.perf_counter()
    eq.solve(state, t_range=steps, tracker=None)
    return (time.perf_counter() - start) / steps


def frame_time(storage, state: pde.ScalarField) -> float:
    """Wall time per frame of writing FRAMES frames, finishing the file included.

    py-pde's FileStorage compresses frames when the file is closed, so only the
    whole is comparable.
    """
    storage.start_writing(state, {"solver": {"model": {"alpha": 3}}})
    start = time.perf_counter()
    for i in range(FRAMES):
        storage.append(state, i)
    storage.end_writing()
    return (time.perf_counter() - start) / FRAMES


def checkpoint_time(state: pde.ScalarField, eq, folder: Path, steps: int) -> float:
    """Median wall time of one checkpoint with the trackers of a ``pdegran run``."""
    interval = max(1, steps // STORED_FRAMES)
    trackers = [
        pdegran.DurableFileStorage(folder / "trajectory.h5").tracker(interval),
        PhaseSnapshotTracker(pde.FixedInterrupts([steps - 1])),
        MassTracker(interrupts=interval),
        TrackerBase.from_data("mobility"),
    ]
    checkpoint = pdegran.CheckpointTracker(
        folder / "checkpoint", trackers, interrupts=1
    )
    times = []
    original = checkpoint._write

    def timed(field, t):
        start = time.perf_counter()
        original(field, t)
        times.append(time.perf_counter() - start)

    checkpoint._write = timed
    eq.solve(state, t_range=(0, steps), tracker=checkpoint.trackers)
    return statistics.median(times)


def measure(size: int, repeats: int, folder: Path) -> dict[str, float]:
    """Per-frame and per-checkpoint costs at one grid size, in turn per repeat."""
    state, eq = squares(size)
    steps = max(20, round(0.5 / step_time(state, eq, 5)))  # about half a second
    samples = []
    for i in range(repeats):
        step = step_time(state, eq, steps)
        plain = frame_time(pde.FileStorage(folder / f"plain{i}.h5"), state)
        durable = frame_time(pdegran.DurableFileStorage(folder / f"dur{i}.h5"), state)
        check = checkpoint_time(state, eq, folder / f"ck{i}", 100)
        samples.append((step, plain, durable, check))
    step, plain, durable, check = (
        statistics.median(column) for column in zip(*samples, strict=True)
    )
    return {
        "step": step,
        "plain": plain,
        "durable": durable,
        "ratio": statistics.median(d / p for _, p, d, _ in samples),
        "extra_steps": statistics.median((d - p) / s for s, p, d, _ in samples),
        "checkpoint": check,
        "checkpoint_steps": statistics.median(c / s for s, _, _, c in samples),
    }


def scene_trackers(folder: Path, steps: int, *, durable: bool) -> list:
    """The trackers of ``pdegran run squares``, durable or as py-pde writes."""
    interval = max(1, steps // STORED_FRAMES)
    kind = pdegran.DurableFileStorage if durable else pde.FileStorage
    trackers = [
        kind(folder / "trajectory.h5", write_mode="truncate").tracker(interval),
        PhaseSnapshotTracker(pde.FixedInterrupts([steps - 1])),
        MassTracker(interrupts=interval),
        TrackerBase.from_data("mobility"),
    ]
    if not durable:
        return trackers
    folder = folder / "checkpoint"
    return pdegran.CheckpointTracker(folder, trackers, interrupts=interval).trackers


def run_time(state, eq, steps: int, folder: Path, *, durable: bool) -> float:
    """Wall time of a run with the scene's trackers."""
    trackers = scene_trackers(folder, steps, durable=durable)
    start = time.perf_counter()
    eq.solve(state, t_range=steps, tracker=trackers)
    return time.perf_counter() - start


def main() -> None:
    """Print the table and the whole-run ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--size", type=int, default=128, help="grid of the whole run")
    parser.add_argument("--steps", type=int, default=1000, help="steps of the run")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="bench-durable-"))
    try:
        print(
            f"{'grid':>8} {'step':>9} {'FileStorage':>12} {'durable':>10} "
            f"{'ratio':>6} {'extra/step':>10} {'checkpoint':>11} {'ckpt/step':>9}"
        )
        for size in args.sizes:
            r = measure(size, args.repeats, folder / str(size))
            print(
                f"{size:>5}^2 {r['step'] * 1e3:>7.2f}ms {r['plain'] * 1e3:>10.2f}ms "
                f"{r['durable'] * 1e3:>8.2f}ms {r['ratio']:>6.2f} "
                f"{r['extra_steps']:>10.2f} {r['checkpoint'] * 1e3:>9.2f}ms "
                f"{r['checkpoint_steps']:>9.2f}"
            )
        state, eq = squares(args.size)
        ratios = []
        for i in range(args.repeats):
            plain = run_time(state, eq, args.steps, folder / f"a{i}", durable=False)
            durable = run_time(state, eq, args.steps, folder / f"b{i}", durable=True)
            ratios.append(durable / plain)
        print(
            f"{args.steps} steps at {args.size}^2 with the trackers of 'pdegran run "
            f"squares': durable / py-pde FileStorage = {statistics.median(ratios):.3f} "
            f"(median of {args.repeats}, range {min(ratios):.3f}-{max(ratios):.3f})"
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
