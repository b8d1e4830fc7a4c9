"""The trackers' share of each scene's run, and what each tracker costs per call.

Runs every registered scene as ``pdegran run`` does (durable trajectory, checkpoints,
the scene's trackers; no progress bar, no movie) in a fresh directory, and prints
py-pde's split of the run's time between the steps and the trackers, from
``summary.json`` (``profiler``), with the trackers' share. With ``--per-tracker`` it
also times each tracker's calls within those runs (the process's CPU time, py-pde's
clock) and prints, per scene and tracker, the calls of one run, the seconds per run
and the milliseconds per call (medians over the repeats). A checkpoint's time
includes the frames it makes the trajectory write first.

Run: ``python benchmarks/bench_trackers.py [--scenes hexagons squares] [--repeats 3]
[--per-tracker]``. The machine is shared: trust the shares and ratios, not absolute
times.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import statistics
import tempfile
import time
from pathlib import Path

from pde.trackers.base import TrackerCollection

from pdegran.runs import run_scene
from pdegran.scenes import get_scene, registered_scenes


def _label(tracker) -> str:
    """The tracker's class, and its storage's for a storage tracker."""
    storage = getattr(tracker, "storage", None)
    name = type(tracker).__name__
    return name if storage is None else f"{name}({type(storage).__name__})"


def _timed(handle, calls: list[float]):
    """`handle`, timing each call into `calls`."""

    def timed(field, t):
        start = time.process_time()
        try:
            return handle(field, t)
        finally:
            calls.append(time.process_time() - start)

    return timed


@contextlib.contextmanager
def timed_trackers(costs: dict[str, list[float]]):
    """Time each tracker's calls into `costs`: py-pde's collection of a run's
    trackers wraps each tracker's ``handle`` when the run starts."""
    original = TrackerCollection.initialize

    def initialize(self, field, info=None):
        for tracker in self.trackers:
            tracker.handle = _timed(tracker.handle, costs[_label(tracker)])
        return original(self, field, info)

    TrackerCollection.initialize = initialize
    try:
        yield
    finally:
        TrackerCollection.initialize = original


def scene_costs(name: str, repeats: int, *, per_tracker: bool):
    """Medians over `repeats` runs of scene `name`: steps and trackers (s), and per
    tracker (calls, s per run, ms per call)."""
    solver, tracker = [], []
    runs: list[dict[str, list[float]]] = []
    for _ in range(repeats):
        costs: dict[str, list[float]] = collections.defaultdict(list)
        timing = timed_trackers(costs) if per_tracker else contextlib.nullcontext()
        with tempfile.TemporaryDirectory() as tmp, timing:
            summary = run_scene(get_scene(name), Path(tmp) / name, progress=False)
        solver.append(summary["profiler"]["solver"])
        tracker.append(summary["profiler"]["tracker"])
        runs.append(costs)
    trackers = {
        label: (
            len(runs[0][label]),
            statistics.median(sum(run[label]) for run in runs),
            statistics.median(1e3 * statistics.mean(run[label]) for run in runs),
        )
        for label in runs[0]
    }
    return statistics.median(solver), statistics.median(tracker), trackers


def main() -> None:
    """Print the share of the trackers per scene (and each tracker's cost)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--per-tracker", action="store_true")
    args = parser.parse_args()
    names = args.scenes or list(registered_scenes())
    print(f"{'scene':>22} {'steps s':>9} {'trackers s':>11} {'share':>6}")
    for name in names:
        solver, tracker, trackers = scene_costs(
            name, args.repeats, per_tracker=args.per_tracker
        )
        share = tracker / (solver + tracker)
        print(f"{name:>22} {solver:>9.3f} {tracker:>11.3f} {share:>6.0%}")
        for label, (calls, total, per_call) in sorted(
            trackers.items(), key=lambda item: -item[1][1]
        ):
            cost = f"{calls:>6} calls {total:>7.3f} s {per_call:>7.2f} ms"
            print(f"{label:>46} {cost}")


if __name__ == "__main__":
    main()
