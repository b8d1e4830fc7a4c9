"""Cost of the second stage's methods relative to the exact spectral stage.

For grids of N^2 sites (dx = 1, D t_d = 3.65, the paper's settings) it builds every
method with the substeps its bounds allow (see the README: Euler 15, RK4 11, implicit
64, Crank-Nicolson 32, and 8 where pdegran relaxes its iteration; SciPy chooses its
own), on py-pde's default numba backend and, where that is cheaper to set up, on its
numpy backend. It prints the time to build the stage and call it once (numba compiles
py-pde's solver there), the warm median time of one diffusion step, the ratio to
"spectral" (the median of per-repeat ratios, each method timed right after a warm call
of "spectral", so that a slow phase of the shared machine affects both alike) and the
error of one step against "spectral-fd" (root-mean-square, relative to the fluctuation
of the result) on the density a saturated squares pattern hands to the second stage.
Times are the process's CPU time (run with NUMBA_NUM_THREADS=1: the code is single-
threaded), which other work on a shared machine disturbs less than wall time; still,
trust ratios, not absolute times.

Run: ``NUMBA_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_diffusion.py
[--sizes 128 256 512] [--repeats 5]`` (SciPy's Runge-Kutta steps use BLAS, whose
threads slow them tenfold on a busy machine)
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pde

import pdegran
from pdegran.models.granular import TransferStage
from pdegran.models.granular.condition import Condition
from pdegran.models.granular.diffusion import DiffusionStage
from pdegran.models.granular.diffusion.scipy_ivp import SPARSE_LU_MAX_SITES

DIFFUSION = 3.65
NUMPY = {"backend": "numpy"}
METHODS = {
    "spectral": {},
    "spectral-fd": {"method": "spectral-fd"},
    "euler 15": {"method": "euler", "steps": 15},
    "euler 15 (numpy)": {"method": "euler", "steps": 15, "options": NUMPY},
    "runge-kutta 11": {"method": "runge-kutta", "steps": 11},
    "runge-kutta 11 (numpy)": {"method": "runge-kutta", "steps": 11, "options": NUMPY},
    "implicit 64": {"method": "implicit", "steps": 64},
    "crank-nicolson 32": {"method": "crank-nicolson", "steps": 32},
    "crank-nicolson 8 (relaxed)": {"method": "crank-nicolson", "steps": 8},
    "scipy BDF": {"method": "scipy"},
    "scipy RK45": {"method": "scipy", "options": {"method": "RK45"}},
}


def first_stage_output(size: int) -> np.ndarray:
    """What the second stage receives once squares have saturated."""
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=6, diffusion=DIFFUSION)
    state = eq.solve(pdegran.initial_state(grid, seed=0), t_range=60, tracker=None)
    cond = Condition(alpha=3, epsilon=-3, radius=6, diffusion=DIFFUSION, c=0.7)
    density = state.data.copy()
    TransferStage(density.shape, 1.0, cond)(density)
    return density


def feasible(name: str, size: int) -> bool:
    """Skip what the stage refuses (scipy's stiff methods on large grids)."""
    if not name.startswith("scipy"):
        return True
    method = METHODS[name].get("options", {}).get("method", "BDF")
    return size**2 <= SPARSE_LU_MAX_SITES.get(method, size**2)


def measure(size: int, repeats: int) -> list[dict]:
    """Build and time every method on one grid."""
    density = first_stage_output(size)
    exact = density.copy()
    DiffusionStage(density.shape, 1.0, DIFFUSION, method="spectral-fd")(exact)
    spread = np.std(exact)
    rows, stages = [], {}
    for name, settings in METHODS.items():
        if not feasible(name, size):
            continue
        start = time.perf_counter()
        stages[name] = DiffusionStage(density.shape, 1.0, DIFFUSION, **settings)
        out = density.copy()
        stages[name](out)  # the first call compiles what is left (SciPy's rhs)
        build = time.perf_counter() - start
        error = np.sqrt(np.mean((out - exact) ** 2)) / spread
        rows.append({"name": name, "build": build, "error": error})
        rows[-1] |= {"times": [], "ratios": []}
    for _ in range(repeats):
        for row in rows:  # each method right after the reference, so that both
            times = []  # see the same state of the shared machine; the reference
            for name in ("spectral", "spectral", row["name"]):  # runs warm
                data = density.copy()
                start = time.process_time()
                stages[name](data)
                times.append(time.process_time() - start)
            row["times"].append(times[2])
            row["ratios"].append(times[2] / times[1])
    for row in rows:
        row["median"] = statistics.median(row["times"])
        row["ratio"] = statistics.median(row["ratios"])
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 512])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    for size in args.sizes:
        print(f"\n{size}^2 sites, dx = 1, D t_d = {DIFFUSION}")
        print(
            f"{'method':28s} {'build s':>8s} {'ms/step':>9s} {'x spectral':>11s} "
            f"{'error':>9s}"
        )
        for row in measure(size, args.repeats):
            print(
                f"{row['name']:28s} {row['build']:8.1f} {row['median'] * 1e3:9.2f} "
                f"{row['ratio']:11.1f} {row['error']:9.2e}",
                flush=True,
            )


if __name__ == "__main__":
    main()
