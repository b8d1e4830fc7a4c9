"""Accuracy against cost: the same physical run at grid spacings dx = 2, 1, 0.5, 0.25.

The box (L = 64), R = 6 and D t_d = 3.65 stay fixed while the grid is refined, so the
disc holds K ~ pi (R/dx)^2 points and a step costs ~ N K ~ dx^-4. For squares
(alpha 3, eps -3) and stripes (alpha 11, eps +3) after 200 steps it prints the median
time per step, the dominant wavelength, the peak density and the Case-2 fraction
(means over seeds), and their relative deviation from the finest grid: what a
coarser grid costs in accuracy. Deviations below the seed-to-seed scatter of the means
(printed too) are not resolved by the number of seeds. ``--plot FILE`` charts the
deviation of the peak density against cost (dotted: the scatter).

Run: ``python benchmarks/bench_resolution.py [--seeds 3] [--plot resolution.png]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pde

import pdegran
from pdegran.analysis import dominant_wavelength

LENGTH = 64
SPACINGS = (2.0, 1.0, 0.5, 0.25)
PATTERNS = {"squares": (3, -3), "stripes": (11, 3)}
OBSERVABLES = ("wavelength", "peak", "case2")


def run(alpha: float, epsilon: float, dx: float, seed: int) -> dict[str, float]:
    """Observables of one run and its cost per step."""
    n = round(LENGTH / dx)
    grid = pde.CartesianGrid([[0, LENGTH], [0, LENGTH]], n, periodic=True)
    eq = pdegran.GranularPDE(alpha=alpha, epsilon=epsilon, radius=6, diffusion=3.65)
    state = pdegran.initial_state(grid, seed=seed)
    eq.solve(state, t_range=1, tracker=None)  # warm-up
    start = time.perf_counter()
    final, info = eq.solve(state, t_range=200, tracker=None, ret_info=True)
    return {
        "ms": (time.perf_counter() - start) / 200 * 1e3,
        "wavelength": dominant_wavelength(final),
        "peak": float(final.data.max()),
        "case2": info["solver"]["case2_fraction"],
    }


def main() -> None:
    """Print the table and optionally plot it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--plot", default=None, help="write a chart to this file")
    args = parser.parse_args()

    rows = {}
    for name, (alpha, epsilon) in PATTERNS.items():
        for dx in SPACINGS:
            runs = [run(alpha, epsilon, dx, seed) for seed in range(args.seeds)]
            rows[name, dx] = {
                key: float(np.mean([r[key] for r in runs])) for key in OBSERVABLES
            }
            rows[name, dx]["ms"] = statistics.median(r["ms"] for r in runs)
            # scatter of the seed mean: deviations below it are not resolved
            rows[name, dx]["scatter"] = {
                key: float(np.std([r[key] for r in runs]) / np.sqrt(len(runs)))
                / rows[name, dx][key]
                for key in OBSERVABLES
            }

    print(
        f"{'pattern':>8} {'dx':>5} {'ms/step':>8} {'lambda':>7} {'peak':>6} "
        f"{'case2':>6}   deviation from dx={SPACINGS[-1]}: lambda, peak, case2"
    )
    for name in PATTERNS:
        best = rows[name, SPACINGS[-1]]
        for dx in SPACINGS:
            r = rows[name, dx]
            dev = [abs(r[k] / best[k] - 1) for k in OBSERVABLES]
            print(
                f"{name:>8} {dx:>5g} {r['ms']:>8.3f} {r['wavelength']:>7.2f} "
                f"{r['peak']:>6.2f} {r['case2']:>6.3f}   "
                + "  ".join(f"{d:6.1%}" for d in dev)
            )
        scatter = "  ".join(f"{best['scatter'][k]:.1%}" for k in OBSERVABLES)
        print(f"{'':>8} seed scatter of the means at dx={SPACINGS[-1]:g}: {scatter}")
    if args.plot:
        plot(rows, args.plot)


def plot(rows: dict, filename: str) -> None:
    """Chart the deviation of the peak density against the cost per step."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    for name in PATTERNS:
        best = rows[name, SPACINGS[-1]]
        dxs = SPACINGS[:-1]
        cost = [rows[name, dx]["ms"] for dx in dxs]
        dev = [abs(rows[name, dx]["peak"] / best["peak"] - 1) for dx in dxs]
        (line,) = ax.loglog(cost, dev, "o-", label=name)
        ax.axhline(best["scatter"]["peak"], ls=":", color=line.get_color())
        for c, d, dx in zip(cost, dev, dxs, strict=True):
            ax.annotate(f"dx={dx:g}", (c, d))
    ax.set_xlabel("time per step [ms]")
    ax.set_ylabel("relative deviation of the peak density")
    ax.legend()
    fig.savefig(filename, dpi=100)


if __name__ == "__main__":
    main()
