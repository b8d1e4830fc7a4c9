"""One run of the float32 study: a setting in float64 and in float32 side by side.

A plain function of plain values (the Dask task of ``run.py``, which imports this
module by name: the workers it starts inherit its path; workers started elsewhere
need this folder on theirs).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify

SETTINGS = {"squares": (3.0, -3.0), "stripes": (11.0, 3.0)}
"""dict: (alpha, epsilon) of the paper's squares and stripes"""


def checkpoints(steps: int) -> list[int]:
    """1, 2, 5, 10, 20, 50, ... up to `steps`."""
    points = [m * 10**e for e in range(8) for m in (1, 2, 5) if m * 10**e < steps]
    return [*points, steps]


def drift_run(name: str, size: int, steps: int, seed: int) -> dict[str, Any]:
    """Run one setting in float64 and float32 from the same float32 noise.

    Returns:
        dict: ``{"record": ...}`` with a row per checkpoint (step, max and RMS
        difference relative to the float64 field's range, mass drift of each run)
        and the kinds of both final states
    """
    alpha, epsilon = SETTINGS[name]
    grid = pde.CartesianGrid([[0, size]] * 2, size, periodic=True)
    start = pdegran.initial_state(grid, seed=seed, dtype=np.float32)
    eq = pdegran.GranularPDE(alpha=alpha, epsilon=epsilon)
    states = {
        "float64": pde.ScalarField(grid, start.data, dtype=np.float64),
        "float32": start.copy(),
    }
    mass0 = start.data.sum(dtype=np.float64)
    rows, t = [], 0
    for step in checkpoints(steps):
        for key, state in states.items():
            states[key] = eq.solve(state, t_range=(t, step), tracker=None)
        t = step
        f64, f32 = states["float64"].data, states["float32"].data
        diff = f32.astype(np.float64) - f64
        extent = np.ptp(f64) or 1.0
        drifts = [s.data.sum(dtype=np.float64) / mass0 - 1 for s in states.values()]
        rows.append(
            {
                "step": step,
                "max_diff": float(np.abs(diff).max() / extent),
                "rms_diff": float(np.sqrt(np.mean(diff**2)) / extent),
                "drift_float64": float(drifts[0]),
                "drift_float32": float(drifts[1]),
            }
        )
    kinds = {key: classify(state).kind for key, state in states.items()}
    record = {"setting": name, "alpha": alpha, "epsilon": epsilon, "size": size}
    return {"record": record | {"seed": seed, "rows": rows, "kinds": kinds}}
