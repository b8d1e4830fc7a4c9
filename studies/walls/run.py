"""Does the map in a box agree with the periodic grid away from the walls?

Three measurements (README.md):

1. ``middle``: squares (3, -3), stripes (11, +3) and hexagons (5, -3 / 5, +3) from
   the paper's noise on a box and on the periodic grid of the same size: the kind,
   the wavelength and the Case-2 fraction of the last state in the middle of the
   grid (the central square of half the side, analysed as a window, the Case-2 sites
   of the next transfer counted there), per seed.
2. ``onset``: the alpha above which noise grows at eps = 0, in a box and on the
   periodic grid, by bisection: a run grows when the standard deviation of the
   density at step 300 exceeds the one at step 150 (and round-off) or 0.1 (a
   pattern formed).
3. ``column``: one column of the phase diagram (Fig. 4) at eps = -3, ramps up and
   down in alpha, in a circular cell and on the periodic grid (pdegran.sweeps with
   ``walls="box", container="circle"``).

Run: ``NUMBA_NUM_THREADS=1 python studies/walls/run.py [--part middle onset column]
[--size 128] [--seeds 3] [--quick]``; writes ``results/<part>.json`` and prints
tables. ``--quick`` is a tiny version for the tests.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify
from pdegran.core.io import json_native, write_json
from pdegran.models.granular._transfer_numpy import transfer_numpy
from pdegran.sweeps import SweepSpec, run_sweep

RESULTS = Path(__file__).with_name("results")

PATTERNS = {
    "squares": ([pdegran.Condition(alpha=3, epsilon=-3)], 100),
    "stripes": ([pdegran.Condition(alpha=11, epsilon=3)], 200),
    "hexagons": (
        [pdegran.Condition(alpha=5, epsilon=-3), pdegran.Condition(alpha=5, epsilon=3)],
        200,
    ),
}
"""dict: conditions and steps of each pattern (the periodic scenes')"""


def grid(size: int, walls: bool) -> pde.CartesianGrid:
    """A square grid with walls on both axes or periodic."""
    return pde.CartesianGrid([[0, size], [0, size]], size, periodic=not walls)


def middle_mask(size: int) -> np.ndarray:
    """The central square of half the side."""
    mask = np.zeros((size, size), bool)
    quarter = size // 4
    mask[quarter : size - quarter, quarter : size - quarter] = True
    return mask


def middle_row(name: str, size: int, seed: int, walls: bool) -> dict:
    """Kind, wavelength and Case-2 fraction in the middle of one run."""
    conditions, steps = PATTERNS[name]
    eq = pdegran.GranularPDE(conditions=conditions)
    state = eq.initial_state(grid(size, walls), seed=seed)
    final = eq.solve(state, t_range=steps, tracker=None)
    middle = middle_mask(size)
    verdict = classify(final, inside=middle)
    cond = eq.condition_at(steps)
    _, case2 = transfer_numpy(
        final.data,
        alpha=cond.alpha,
        epsilon=cond.epsilon,
        radius=eq.radius,
        c=eq.c,
        periodic=(not walls, not walls),
    )
    return {
        "pattern": name,
        "seed": seed,
        "walls": walls,
        "kind": verdict.kind,
        "wavelength": json_native(verdict.wavelength),
        "case2_middle": float(case2[middle].mean()),
    }


def part_middle(size: int, seeds: int, names) -> list[dict]:
    """Measurement 1."""
    rows = []
    for name in names:
        for seed in range(seeds):
            for walls in (False, True):
                rows.append(middle_row(name, size, seed, walls))
                row = rows[-1]
                print(
                    f"{name:9} seed {seed} {'box' if walls else 'periodic':8} "
                    f"{row['kind']:10} wavelength {row['wavelength']:.3f} "
                    f"Case 2 {row['case2_middle']:.3f}",
                    flush=True,
                )
    return rows


PATTERN_STD = 0.1
"""float: a standard deviation of the density far above the initial noise's (5.8e-4):
a pattern formed"""


ROUND_OFF_STD = 1e-9
"""float: a standard deviation below this (1e-10 of the mean density) is round-off:
the noise decayed"""


def grows(alpha: float, size: int, walls: bool, seed: int) -> bool:
    """Whether noise grows at eps = 0 and this alpha: the standard deviation at step
    300 exceeds the one at step 150 (and is above round-off), or a pattern formed."""
    eq = pdegran.GranularPDE(alpha=alpha, epsilon=0)
    state = eq.initial_state(grid(size, walls), seed=seed)
    middle = eq.solve(state, t_range=150, tracker=None)
    final = eq.solve(middle, t_range=(150, 300), tracker=None)
    spread = final.data.std()
    if spread < ROUND_OFF_STD:  # decayed to round-off, whose level wanders
        return False
    return bool(spread > middle.data.std() or spread > PATTERN_STD)


def onset(size: int, walls: bool, seed: int, *, low=3.0, high=7.0, rounds=8) -> dict:
    """The onset bracketed by bisection."""
    if grows(low, size, walls, seed) or not grows(high, size, walls, seed):
        msg = f"The onset is not in [{low}, {high}]"
        raise RuntimeError(msg)
    for _ in range(rounds):
        mid = (low + high) / 2
        low, high = (low, mid) if grows(mid, size, walls, seed) else (mid, high)
    return {"walls": walls, "seed": seed, "low": low, "high": high}


def part_onset(size: int, seeds: int, rounds: int) -> dict:
    """Measurement 2, with the periodic grid's linear onset for reference."""
    rows = [
        onset(size, walls, seed, rounds=rounds)
        for walls in (False, True)
        for seed in range(seeds)
    ]
    linear = pdegran.GranularPDE(alpha=1, epsilon=0).flat_onset(grid(size, False))
    for row in rows:
        print(
            f"onset {'box' if row['walls'] else 'periodic':8} seed {row['seed']}: "
            f"{row['low']:.4f} .. {row['high']:.4f}",
            flush=True,
        )
    print(f"linear onset of the periodic grid: {linear.value:.4f}")
    return {"size": size, "rows": rows, "linear_periodic": linear.value}


def part_column(size: int, alphas, steps: int, out: Path) -> dict:
    """Measurement 3: one column of Fig. 4 in a circular cell and periodic."""
    result = {}
    for label, domain in (
        ("circle", {"walls": "box", "container": "circle"}),
        ("periodic", {}),
    ):
        spec = SweepSpec(
            epsilons=(-3.0,), alphas=tuple(alphas), steps=steps, size=size, **domain
        )
        sweep = run_sweep(spec, out / label, workers=1, overwrite=True, progress=False)
        records = sorted(sweep.records, key=lambda r: (r["direction"], r["alpha"]))
        result[label] = [
            {key: r[key] for key in ("direction", "alpha", "kind", "case2_fraction")}
            for r in records
        ]
        for r in result[label]:
            print(
                f"column {label:8} {r['direction']:4} alpha {r['alpha']:5.2f} "
                f"{r['kind']:10} Case 2 {r['case2_fraction']:.3f}",
                flush=True,
            )
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", nargs="+", default=["middle", "onset", "column"])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for part in args.part:
        start = time.perf_counter()
        if part == "middle":
            names = ["squares"] if args.quick else list(PATTERNS)
            data = part_middle(args.size, args.seeds, names)
        elif part == "onset":
            data = part_onset(args.size, args.seeds, rounds=2 if args.quick else 8)
        elif part == "column":
            alphas = (2.0, 3.0) if args.quick else (0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
            steps = 20 if args.quick else 200
            data = part_column(args.size, alphas, steps, args.out / "sweeps")
        else:
            msg = f"Unknown part {part!r}"
            raise SystemExit(msg)
        seconds = time.perf_counter() - start
        write_json(args.out / f"{part}.json", {"seconds": seconds, "data": data})
        print(f"{part}: {seconds:.0f} s", flush=True)


if __name__ == "__main__":
    main()
