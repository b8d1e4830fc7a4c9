"""Where py-pde's time steppers fail on the diffusion stage: a map of the (h, dx) plane.

One map step diffuses over D t_d = 3.65 (the paper's value) in n substeps of
h = D t_d / n. For each time-stepping method, grid spacing dx (on a fixed box of side
L = 32) and n, this script runs py-pde's own solver on ``DiffusionPDE`` directly (not
through pdegran's stage, which refuses the unstable settings before running) and
classifies the point:

- **unstable**: one map step amplifies the stiffest Fourier mode of py-pde's Laplacian
  (the checkerboard for its 5-point stencil): its root-mean-square amplitude grows by
  more than 1e-9 relative, or becomes non-finite;
- **not converged**: py-pde's fixed-point iteration (implicit Euler, Crank-Nicolson)
  raised its ConvergenceError (``maxiter`` = 100 iterations without the root-mean-square
  change falling below ``maxerror`` = 1e-4), on that mode or on the pattern below;
- **inaccurate**: stable and converged, but one map step applied to the density that a
  saturated squares pattern (alpha 3, eps -3, R 6, after 40 steps) hands to the second
  stage differs from the exact solution of the same finite-difference equation
  (``diffusion_method="spectral-fd"``) by more than 2 % (root-mean-square error relative
  to the fluctuation of the exact result);
- **stable and accurate**: otherwise.

Lines mark the bounds beyond which pdegran's stage refuses a method before running
(from the symbol of py-pde's Laplacian, max|lambda| = 8 / dx^2): explicit Euler
h <= dx^2/4, RK4 h <= 2.785 dx^2/8, implicit Euler's iteration h < dx^2/8,
Crank-Nicolson's with explicit_fraction = 0 h < dx^2/4; with pdegran's default
under-relaxation (``explicit_fraction=None``: none up to h = dx^2/8, then as much as
needed) Crank-Nicolson's iteration contracts for every h. Euler and RK4 run on
py-pde's numpy backend (the same py-pde code, no compilation), implicit Euler and
Crank-Nicolson on numba (numba compiles every point anew, seconds each: the run takes
tens of minutes). Writes a PNG and the CSV of every point.

Run: ``python benchmarks/stability_map.py [--out docs/stability_map.png]``
(``--replot`` redraws the PNG from the CSV)
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pde
from pde.solvers.base import ConvergenceError, SolverBase
from scipy import fft

import pdegran
from pdegran.models.granular import TransferStage
from pdegran.models.granular.condition import Condition
from pdegran.models.granular.diffusion.explicit import RK4_STABILITY_LIMIT
from pdegran.models.granular.diffusion.fixed_point import relaxation
from pdegran.models.granular.diffusion.symbol import (
    laplacian_symbol,
    periodic_grid,
)

DIFFUSION = 3.65
ACCURACY = 0.02
GROWTH_RTOL = 1e-9
PANELS = {
    "euler": ("euler", None, "numpy", 2.0),
    "runge-kutta (RK4)": ("runge-kutta", None, "numpy", RK4_STABILITY_LIMIT),
    "implicit": ("implicit", None, "numba", 1.0),
    "crank-nicolson, explicit_fraction=0 (py-pde)": (
        "crank-nicolson",
        0.0,
        "numba",
        2.0,
    ),
    "crank-nicolson, explicit_fraction=None (pdegran)": (
        "crank-nicolson",
        "pdegran",
        "numba",
        None,
    ),
}
"""dict: panel title -> (py-pde solver, explicit_fraction, backend, the bound on
h max|lambda| beyond which pdegran refuses, None if none)"""
CLASSES = {
    "stable and accurate": ("o", "tab:green"),
    "inaccurate": ("^", "tab:orange"),
    "not converged": ("s", "tab:purple"),
    "unstable": ("x", "tab:red"),
}


def pattern_input(length: float, dx: float) -> np.ndarray:
    """The density a saturated squares pattern hands to the second stage."""
    n = round(length / dx)
    grid = pde.CartesianGrid([[0, length], [0, length]], n, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=6, diffusion=DIFFUSION)
    state = eq.solve(pdegran.initial_state(grid, seed=0), t_range=40, tracker=None)
    density = state.data.copy()
    cond = Condition(alpha=3, epsilon=-3, radius=6, diffusion=DIFFUSION, c=0.7)
    TransferStage(density.shape, dx, cond)(density)
    return density


def stiffest_mode(shape: tuple[int, int], dx: float) -> np.ndarray:
    """10 plus the Fourier mode of the most negative eigenvalue of the Laplacian."""
    symbol = laplacian_symbol(shape, dx)
    iy, ix = np.unravel_index(np.argmin(symbol), symbol.shape)
    ky = 2 * np.pi * fft.fftfreq(shape[0])[iy]
    kx = 2 * np.pi * fft.rfftfreq(shape[1])[ix]
    y, x = np.indices(shape)
    return 10 + np.cos(ky * y + kx * x)


def make_run(name: str, fraction, backend: str, shape, dx: float, steps: int):
    """py-pde's solver over one map step, as a function of the density."""
    grid = periodic_grid(shape, dx)
    field = pde.ScalarField(grid)
    kwargs = {}
    if fraction is not None:
        if fraction == "pdegran":
            half = DIFFUSION / steps * float(-laplacian_symbol(shape, dx).min()) / 2
            fraction = relaxation(half)
        kwargs["explicit_fraction"] = fraction
    eq = pde.DiffusionPDE(diffusivity=DIFFUSION, bc="periodic")
    solver = SolverBase.from_name(name, eq, backend=backend, **kwargs)
    stepper = solver.make_stepper(field, dt=1 / steps)

    def run(density: np.ndarray) -> np.ndarray:
        field.data[...] = density
        with np.errstate(all="ignore"):
            stepper(field, 0.0, 1.0)
        return field.data.copy()

    return run


def classify(run, probe: np.ndarray, density: np.ndarray, exact: np.ndarray) -> dict:
    """Classify one point as the module docstring says."""
    result = {"growth": math.nan, "error": math.nan}
    try:
        out = run(probe)
    except ConvergenceError:
        return result | {"class": "not converged"}
    result["growth"] = float(np.std(out) / np.std(probe))
    if not np.isfinite(result["growth"]) or result["growth"] > 1 + GROWTH_RTOL:
        return result | {"class": "unstable"}
    try:
        out = run(density)
    except ConvergenceError:
        return result | {"class": "not converged"}
    result["error"] = float(np.sqrt(np.mean((out - exact) ** 2)) / np.std(exact))
    accurate = result["error"] <= ACCURACY
    return result | {"class": "stable and accurate" if accurate else "inaccurate"}


def substep_counts(dx: float, window: int) -> list[int]:
    """Substep counts around the explicit Euler bound for this dx, factor 2 apart."""
    euler = DIFFUSION * 8 / dx**2 / 2
    counts = {
        max(1, round(euler * 2 ** (j + 0.25))) for j in range(-window, window + 1)
    }
    return sorted(counts)


def measure(length: float, spacings, window: int, log) -> list[dict]:
    """Classify every point of the map."""
    rows = []
    for dx in spacings:
        density = pattern_input(length, dx)
        exact = pdegran.diffuse(
            density, diffusion=DIFFUSION, dx=dx, method="spectral-fd"
        )
        probe = stiffest_mode(density.shape, dx)
        for title, (name, fraction, backend, _) in PANELS.items():
            for steps in substep_counts(dx, window):
                start = time.perf_counter()
                run = make_run(name, fraction, backend, density.shape, dx, steps)
                row = {"method": title, "dx": dx, "steps": steps}
                row |= {"h": DIFFUSION / steps, "h_over_dx2": DIFFUSION / steps / dx**2}
                row |= classify(run, probe, density, exact)
                row["seconds"] = time.perf_counter() - start
                rows.append(row)
                log(row)
    return rows


def plot(rows: list[dict], path: Path) -> None:
    """One panel per method in the (h, dx) plane, with pdegran's refusal bounds."""
    fig, grid = plt.subplots(2, 3, figsize=(12, 7.5), sharex=True, sharey=True)
    axes = grid.ravel()
    spacings = sorted({row["dx"] for row in rows})
    dx_line = np.geomspace(min(spacings) / 1.3, max(spacings) * 1.3)
    for ax, (title, (*_, bound)) in zip(axes, PANELS.items(), strict=False):
        for label, (marker, color) in CLASSES.items():
            points = [r for r in rows if r["method"] == title and r["class"] == label]
            ax.scatter(
                [r["h"] for r in points],
                [r["dx"] for r in points],
                marker=marker,
                color=color,
                label=label,
            )
        if bound is not None:  # h max|lambda| = bound with max|lambda| = 8 / dx^2
            label = "pdegran refuses beyond"
            ax.plot(bound * dx_line**2 / 8, dx_line, "k--", lw=1, label=label)
        ax.set(xscale="log", yscale="log", title=title)
        ax.title.set_fontsize(10)
    for ax in grid[1]:
        ax.set_xlabel("h = D t_d / diffusion_steps")
    for ax in grid[:, 0]:
        ax.set_ylabel("dx")
    axes[0].set_yticks(spacings, [f"{dx:g}" for dx in spacings])
    axes[0].yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    handles, labels = axes[0].get_legend_handles_labels()
    axes[-1].axis("off")
    axes[-1].legend(handles, labels, loc="center", frameon=False)
    fig.suptitle(
        f"py-pde's time steppers over one map step of D t_d = {DIFFUSION} on a box "
        f"of side 32 (inaccurate: > {ACCURACY:.0%} error against spectral-fd)",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(path, dpi=100)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=32.0)
    parser.add_argument("--spacings", type=float, nargs="+", default=[2, 1, 0.5, 0.25])
    parser.add_argument("--window", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("docs/stability_map.png"))
    parser.add_argument(
        "--replot", action="store_true", help="only plot the CSV written before"
    )
    args = parser.parse_args()
    table = args.out.with_suffix(".csv")
    if args.replot:
        with open(table, newline="") as file:
            rows = list(csv.DictReader(file))
        for row in rows:
            row["h"], row["dx"] = float(row["h"]), float(row["dx"])
        plot(rows, args.out)
        return

    def log(row: dict) -> None:
        print(
            f"{row['method']:46s} dx={row['dx']:<5g} n={row['steps']:<5d} "
            f"h/dx^2={row['h_over_dx2']:<8.3g} {row['class']:20s} "
            f"growth={row['growth']:.4g} error={row['error']:.3g} "
            f"({row['seconds']:.0f} s)",
            flush=True,
        )

    rows = measure(args.length, args.spacings, args.window, log)
    with open(table, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, args.out)


if __name__ == "__main__":
    main()
