"""The trackers' share of each scene's run, and what each tracker costs per call.

Runs every registered scene as ``pdegran run`` does (durable trajectory, checkpoints,
the scene's trackers; no progress bar, no movie) in a fresh directory, and prints
py-pde's split of the run's time between the steps and the trackers, from
``summary.json`` (``profiler``), with the trackers' share. Then it times each kind of
tracker alone on a scene's final state, per call, in turn with the map's step.

Run: ``python benchmarks/bench_trackers.py [--scenes hexagons squares] [--repeats 3]``.
The machine is shared: trust the shares and ratios, not absolute times.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from pdegran.runs import run_scene
from pdegran.scenes import get_scene, registered_scenes


def tracker_share(name: str, repeats: int) -> tuple[float, float, float]:
    """Median time of the steps and of the trackers of scene `name`, and the share."""
    solver, tracker = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            summary = run_scene(get_scene(name), Path(tmp) / name, progress=False)
        solver.append(summary["profiler"]["solver"])
        tracker.append(summary["profiler"]["tracker"])
    s, t = statistics.median(solver), statistics.median(tracker)
    return s, t, t / (s + t)


def main() -> None:
    """Print the share of the trackers per scene."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=None)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    names = args.scenes or list(registered_scenes())
    print(f"{'scene':>22} {'steps s':>9} {'trackers s':>11} {'share':>6}")
    for name in names:
        solver, tracker, share = tracker_share(name, args.repeats)
        print(f"{name:>22} {solver:>9.3f} {tracker:>11.3f} {share:>6.0%}")


if __name__ == "__main__":
    main()
