"""Cost of classifying a pattern against steps of the map on the same grid.

The target: classifying a 128^2 field costs no more than 10 steps of the map. Prints
medians for squares, stripes and hexagons and the ratio classify / (10 steps), all
measured in the same run. Run: ``python benchmarks/bench_classify.py [--repeats 21]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import pde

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


def median_time(func, repeats: int) -> float:
    """Median wall time of `func` over `repeats` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()

    grid = pde.CartesianGrid([[0, args.size]] * 2, args.size, periodic=True)
    state = pdegran.initial_state(grid, seed=0)
    print(f"{'pattern':>9} {'classify':>10} {'10 steps':>10} {'ratio':>6}  kind")
    for name, conditions in PATTERNS.items():
        eq = pdegran.GranularPDE(conditions=conditions)
        pattern = eq.solve(state, t_range=300, tracker=None)
        classify(pattern)  # warm-up
        t_classify = median_time(lambda p=pattern: classify(p), args.repeats)
        # the solver's own stepper: 10 steps without the set-up of eq.solve
        stepper = pdegran.GranularMapSolver(eq).make_stepper(pattern)
        work = pattern.copy()
        t_steps = median_time(lambda s=stepper, w=work: s(w, 300, 310), args.repeats)
        print(
            f"{name:>9} {t_classify * 1e3:>8.2f}ms {t_steps * 1e3:>8.2f}ms "
            f"{t_classify / t_steps:>6.2f}  {classify(pattern).kind}"
        )


if __name__ == "__main__":
    main()
