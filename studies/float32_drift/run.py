"""How far a float32 run departs from float64, and how its mass drifts.

Runs the paper's squares (alpha 3, eps -3) and stripes (alpha 11, eps +3) at R = 6,
D t_d = 3.65 from the same noisy flat state (rounded to float32, so both runs start
from identical values) in float64 and in float32, and prints at logarithmically spaced
steps: the relative difference of the two fields (max and RMS, relative to the
float64 field's range) and the relative mass drift of each run (masses summed in
float64, so the drift is the state's and not that of the summation). At the end it
classifies both final states.

Run: ``python benchmarks/float32_drift.py [--size 128] [--steps 10000]``
"""

from __future__ import annotations

import argparse

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify

SETTINGS = {"squares": (3.0, -3.0), "stripes": (11.0, 3.0)}


def checkpoints(steps: int) -> list[int]:
    """1, 2, 5, 10, 20, 50, ... up to `steps`."""
    points = [m * 10**e for e in range(8) for m in (1, 2, 5) if m * 10**e < steps]
    return [*points, steps]


def main() -> None:
    """Print the table for each setting."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    grid = pde.CartesianGrid([[0, args.size]] * 2, args.size, periodic=True)
    start = pdegran.initial_state(grid, seed=args.seed, dtype=np.float32)
    for name, (alpha, epsilon) in SETTINGS.items():
        eq = pdegran.GranularPDE(alpha=alpha, epsilon=epsilon)
        states = {
            "float64": pde.ScalarField(grid, start.data, dtype=np.float64),
            "float32": start.copy(),
        }
        mass0 = start.data.sum(dtype=np.float64)
        print(f"{name} (alpha={alpha:g}, epsilon={epsilon:+g}), {args.size}^2:")
        print(
            f"{'step':>7} {'max |d|/range':>14} {'rms d/range':>12} "
            f"{'drift f64':>10} {'drift f32':>10}"
        )
        t = 0
        for step in checkpoints(args.steps):
            for key, state in states.items():
                states[key] = eq.solve(state, t_range=(t, step), tracker=None)
            t = step
            f64, f32 = states["float64"].data, states["float32"].data
            diff = f32.astype(np.float64) - f64
            extent = np.ptp(f64) or 1.0
            drifts = [s.data.sum(dtype=np.float64) / mass0 - 1 for s in states.values()]
            print(
                f"{step:>7} {np.abs(diff).max() / extent:>14.2e} "
                f"{np.sqrt(np.mean(diff**2)) / extent:>12.2e} "
                f"{drifts[0]:>10.2e} {drifts[1]:>10.2e}"
            )
        kinds = {key: classify(state).kind for key, state in states.items()}
        print(f"final pattern: float64 {kinds['float64']}, float32 {kinds['float32']}")


if __name__ == "__main__":
    main()
