"""Cost of classifying a pattern, against pdegran 0.3.0's classifier and the map's step.

For each grid (56^2 and 128^2 by default) and each pattern (squares, stripes and
hexagons after 300 steps of the map, a localized oscillon state, the flat noisy layer)
prints the median time per call of ``classify`` and of 0.3.0's classifier
(``_classify_0_3_0.py``, kept as data), timed in turn round by round (so a slow phase
of the shared machine affects both alike), the median of the per-round ratios, and the
ratio of ``classify`` to 10 steps of the map (the squares condition) on the same grid
(the pattern tracker classifies every 10 steps). The clock is the process's CPU time
(one thread), which other jobs descheduling it do not inflate.

Run: ``NUMBA_NUM_THREADS=1 python benchmarks/bench_classify.py [--sizes 56 128]
[--rounds 21] [--calls 5]``. The machine is shared: trust ratios, not absolute times.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pde
from _baseline import load_baseline

import pdegran
from pdegran.analysis import classify

PATTERNS = {
    "squares": [pdegran.Condition(alpha=3, epsilon=-3)],
    "stripes": [pdegran.Condition(alpha=11, epsilon=3)],
    "hexagons": [
        pdegran.Condition(alpha=5, epsilon=-3),
        pdegran.Condition(alpha=5, epsilon=3),
    ],
}
OSCILLON = [pdegran.Condition(alpha=0.40, epsilon=-3)]
"""The high-mobility condition of the scene "oscillon-chain", in whose hysteresis band
a patch cut from squares around a cell stays localized"""


classify_0_3_0 = load_baseline("_classify_0_3_0").classify_0_3_0


def patterns(size: int) -> dict[str, pde.ScalarField]:
    """The states to classify on a periodic grid of `size`^2 cells."""
    grid = pde.CartesianGrid([[0, size]] * 2, size, periodic=True)
    state = pdegran.initial_state(grid, seed=0)
    result = {}
    for name, conditions in PATTERNS.items():
        eq = pdegran.GranularPDE(conditions=conditions)
        result[name] = eq.solve(state, t_range=300, tracker=None)
    # a patch of squares around a cell, 100 steps in the hysteresis band
    squares = result["squares"]
    cell = np.unravel_index(np.argmin(squares.data), squares.data.shape)
    patch = pdegran.cut_patch(squares, width=4.0, center=grid.cell_coords[cell])
    eq = pdegran.GranularPDE(conditions=OSCILLON)
    result["oscillon"] = eq.solve(patch, t_range=100, tracker=None)
    result["flat"] = state
    return result


def cpu_time(func, calls: int) -> float:
    """CPU time of the process per call of `func`, over `calls` calls."""
    start = time.process_time()
    for _ in range(calls):
        func()
    return (time.process_time() - start) / calls


def compare(pattern, rounds: int, calls: int) -> tuple[float, float, float]:
    """Median time per call of classify and 0.3.0's, and the median per-round ratio."""
    new, old = [], []
    for _ in range(rounds):
        new.append(cpu_time(lambda: classify(pattern), calls))
        old.append(cpu_time(lambda: classify_0_3_0(pattern), calls))
    ratio = statistics.median(n / o for n, o in zip(new, old, strict=True))
    return statistics.median(new), statistics.median(old), ratio


def ten_steps(pattern, rounds: int) -> float:
    """Median time of 10 steps of the map (the solver's stepper, as runs make them)."""
    eq = pdegran.GranularPDE(conditions=PATTERNS["squares"])
    stepper = pdegran.GranularMapSolver(eq).make_stepper(pattern)
    work = pattern.copy()
    return statistics.median(
        cpu_time(lambda: stepper(work, 300, 310), 1) for _ in range(rounds)
    )


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[56, 128])
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--calls", type=int, default=5)
    args = parser.parse_args()

    print(
        f"{'grid':>5} {'pattern':>9} {'kind':>10} {'new':>9} {'0.3.0':>9} "
        f"{'new/0.3.0':>9} {'10 steps':>9} {'new/10 steps':>12}"
    )
    for size in args.sizes:
        states = patterns(size)
        t_steps = ten_steps(states["squares"], args.rounds)
        for name, pattern in states.items():
            verdict, before = classify(pattern), classify_0_3_0(pattern)  # warm-up
            if (verdict.kind, verdict.spot_sign, verdict.n_spots) != (
                before.kind,
                before.spot_sign,
                before.n_spots,
            ):
                print(f"  {name}: the verdict differs from 0.3.0's: {before}")
            t_new, t_old, ratio = compare(pattern, args.rounds, args.calls)
            print(
                f"{size:>4}² {name:>9} {verdict.kind:>10} {t_new * 1e3:>7.2f}ms "
                f"{t_old * 1e3:>7.2f}ms {ratio:>9.2f} {t_steps * 1e3:>7.2f}ms "
                f"{t_new / t_steps:>12.2f}"
            )


if __name__ == "__main__":
    main()
