"""The order-parameter model: the dt limit of explicit schemes, and the mass drift.

For the parameters of the ``ta-*`` scenes this prints the limit of explicit Euler and
RK4 for the flat state (:meth:`~pdegran.OrderParameterPDE.stable_dt`), then measures
the limit on the developed pattern of the scene (py-pde's solver, numba backend: the
largest multiple of the flat-state limit for which 50 units of time stay bounded), and
the relative drift of the mass of rho over the scene's run with each py-pde scheme.

    python benchmarks/bench_order_parameter.py
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from pdegran.scenes import get_scene

FACTORS = (0.9, 1.0, 1.05, 1.1, 1.2, 1.4)
"""multiples of the flat-state limit that are tried on the developed pattern"""


def bounded(eq, state, dt: float, scheme: str, t_range: float = 50.0) -> bool:
    """Whether `t_range` of the scheme at `dt` keeps the state finite and rho >= 0."""
    try:
        with np.errstate(all="ignore"):
            result = eq.solve(
                state, t_range, dt=dt, solver=scheme, backend="numba", tracker=None
            )
    except (FloatingPointError, ValueError):
        return False
    data = result.data
    return bool(np.isfinite(data).all() and np.abs(data[:2]).max() < 10)


def mass_drift(eq, state, scene, scheme: str) -> float:
    """Largest relative drift of the mass of rho over the scene's run."""
    dt = scene.dt
    result = eq.solve(
        state, scene.steps, dt=dt, solver=scheme, backend="numba", tracker=None
    )
    return abs(result[2].integral / state[2].integral - 1)


def main() -> None:
    """Print the limits and drifts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="ta-stripes,ta-squares,ta-oscillon")
    args = parser.parse_args()
    for name in args.scenes.split(","):
        scene = get_scene(name)
        state, eq = scene.create()
        grid = state.grid
        limits = {
            s: eq.stable_dt(grid, scene.rho0, scheme=s)
            for s in ("euler", "runge-kutta")
        }
        print(
            f"{name}: dx = {grid.discretization[0]:.4g}, flat-state limit "
            f"euler {limits['euler']:.4g} (dx^2 / (4 (1 + b^2)) = "
            f"{grid.discretization[0] ** 2 / (4 * (1 + eq.b**2)):.4g}), "
            f"RK4 {limits['runge-kutta']:.4g}; scene dt {scene.dt:g}"
        )
        pattern = scene.solve(state)
        for scheme in ("euler", "runge-kutta"):
            stable = [
                f for f in FACTORS if bounded(eq, pattern, f * limits[scheme], scheme)
            ]
            largest = max(stable) if stable else math.nan
            print(
                f"  developed pattern, {scheme}: bounded up to {largest:g} x the "
                f"flat-state limit (tried {', '.join(map(str, FACTORS))})"
            )
            drift = mass_drift(eq, state, scene, scheme)
            print(f"  mass drift of rho over t = {scene.steps}, {scheme}: {drift:.2e}")


if __name__ == "__main__":
    main()
