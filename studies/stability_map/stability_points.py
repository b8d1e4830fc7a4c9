"""The points of the stability map: one Dask task per grid spacing and method.

Every task is a plain function of plain values, which Dask workers import from this
module (``run.py`` imports it by name: the workers it starts inherit its path;
workers started elsewhere need this folder on theirs).
"""

from __future__ import annotations

import functools
import math
import time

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


@functools.lru_cache(maxsize=4)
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


def measure_panel(length: float, dx: float, title: str, window: int) -> dict:
    """Classify the points of one method (a panel) at one dx.

    Returns:
        dict: ``{"record": {"rows": [...]}}``, one row per substep count (nan as
        None)
    """
    density = pattern_input(length, dx)
    exact = pdegran.diffuse(density, diffusion=DIFFUSION, dx=dx, method="spectral-fd")
    probe = stiffest_mode(density.shape, dx)
    name, fraction, backend, _ = PANELS[title]
    rows = []
    for steps in substep_counts(dx, window):
        start = time.perf_counter()
        run = make_run(name, fraction, backend, density.shape, dx, steps)
        row = {"method": title, "dx": dx, "steps": steps}
        row |= {"h": DIFFUSION / steps, "h_over_dx2": DIFFUSION / steps / dx**2}
        row |= classify(run, probe, density, exact)
        row["seconds"] = time.perf_counter() - start
        rows.append({k: None if v != v else v for k, v in row.items()})  # nan
    return {"record": {"rows": rows}}
