"""How far a float32 run departs from float64, and how its mass drifts.

Runs the paper's squares (alpha 3, eps -3) and stripes (alpha 11, eps +3) at R = 6,
D t_d = 3.65 from the same noisy flat state (rounded to float32, so both runs start
from identical values) in float64 and in float32, and prints at logarithmically spaced
steps: the relative difference of the two fields (max and RMS, relative to the
float64 field's range) and the relative mass drift of each run (masses summed in
float64, so the drift is the state's and not that of the summation). At the end it
classifies both final states. Each setting is a task (``drift_runs.py``) run by
:func:`pdegran.sweeps.drive` and kept in its :class:`~pdegran.sweeps.TaskStore` in
``--work``; the table also goes to ``--out`` as CSV.

Run: ``python studies/float32_drift/run.py [--size 128] [--steps 10000]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import drift_runs

from pdegran.core.io import csv_table, write_atomic
from pdegran.sweeps import Task, TaskStore, connect, drive, single

COLUMNS = ["step", "max_diff", "rms_diff", "drift_float64", "drift_float32"]


def print_table(record: dict) -> None:
    """The table of one setting, as the study prints it."""
    print(
        f"{record['setting']} (alpha={record['alpha']:g}, "
        f"epsilon={record['epsilon']:+g}), {record['size']}^2:"
    )
    print(
        f"{'step':>7} {'max |d|/range':>14} {'rms d/range':>12} "
        f"{'drift f64':>10} {'drift f32':>10}"
    )
    for row in record["rows"]:
        print(
            f"{row['step']:>7} {row['max_diff']:>14.2e} {row['rms_diff']:>12.2e} "
            f"{row['drift_float64']:>10.2e} {row['drift_float32']:>10.2e}"
        )
    kinds = record["kinds"]
    print(f"final pattern: float64 {kinds['float64']}, float32 {kinds['float32']}")


def main(argv: list[str] | None = None) -> None:
    """Run (or read) both settings, print their tables, write the CSV."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--work", type=Path, default=Path("float32_drift_work"))
    parser.add_argument("--out", type=Path, default=Path("float32_drift.csv"))
    parser.add_argument("--resume", action="store_true", help="continue --work")
    args = parser.parse_args(argv)
    if not args.resume and args.work.is_dir() and any(args.work.iterdir()):
        parser.error(f"{args.work} holds runs: pass --resume to continue them")
    store = TaskStore(args.work)
    keys = {
        name: f"{name}-{args.size}-{args.steps}-s{args.seed}"
        for name in drift_runs.SETTINGS
    }
    chains = [
        single(
            Task(key, drift_runs.drift_run, (name, args.size, args.steps, args.seed))
        )
        for name, key in keys.items()
    ]
    with connect(workers=args.workers) as client:
        drive(chains, store, client)
    rows = []
    for key in keys.values():
        record = store.read(key)
        print_table(record)
        rows += [
            [record["setting"]] + [row[c] for c in COLUMNS] for row in record["rows"]
        ]
    write_atomic(args.out, csv_table(["setting", *COLUMNS], rows))


if __name__ == "__main__":
    main()
