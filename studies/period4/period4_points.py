"""The points of the period-4 search: one Dask task per cycle of conditions.

A point is a cycle of conditions ``[(alpha, epsilon), ...]`` (the step from t = n to
n + 1 applies ``conditions[n % len(conditions)]``), run from the paper's noisy flat
layer. Every task is a plain function of plain values, which Dask workers import from
this module (``run.py`` imports it by name: the workers it starts inherit its path).
"""

from __future__ import annotations

import math

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify, period
from pdegran.scenes import get_scene

PERIODS = tuple(range(1, 13))
"""tuple: the periods tried (a cycle of three conditions may give 3 or 6)"""
WINDOW = 2 * max(PERIODS) + 1
"""int: the last states kept for the period (two of the longest period tried)"""
CATEGORIES = ("flat", "1", "2", "4", "other")
"""tuple: what a point's long-time state is"""


def key(conditions, size: int, steps: int, seed: int) -> str:
    """The store key of a point: its conditions, grid, steps and noise seed."""
    cycle = "+".join(f"a{a:g}e{e:g}" for a, e in conditions)
    return f"{cycle}-n{size}-t{steps}-s{seed}"


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation of two states (0 where one is uniform)."""
    a, b = a - a.mean(), b - b.mean()
    norm = math.sqrt(float((a * a).sum() * (b * b).sum()))
    return float((a * b).sum()) / norm if norm > 0 else 0.0


def signature(states: list[np.ndarray]) -> str:
    """The temporal phases of the last four states: the sign of each one's
    correlation with the first of them ("+-+-": the pattern changes sign at every
    collision, as f/2 does; "++--": every second collision, f/4)."""
    return "".join("+" if correlation(s, states[0]) >= 0 else "-" for s in states)


def category(record: dict) -> str:
    """flat, 1, 2, 4 or other (any other period, or none)."""
    if record["flat"]:
        return "flat"
    p = record["period"]
    return str(p) if p in (1, 2, 4) else "other"


def describe(data: list[np.ndarray]) -> dict:
    """The long-time state of the consecutive states `data` (the last four are the
    phases: their kinds, standard deviations and signature)."""
    last = data[-4:]
    kinds = [classify(s).kind for s in last]
    step = max(float(np.abs(last[n + 1] - last[n]).max()) for n in range(3))
    two = max(float(np.abs(last[n + 2] - last[n]).max()) for n in range(2))
    record = {
        "period": period(data, periods=PERIODS),
        "flat": all(kind == "flat" for kind in kinds),
        "kinds": kinds,
        "std": [float(np.std(s)) for s in last],
        "signature": signature(last),
        # what period 2 misses, against the change per step (period 2: below 0.1)
        "beyond_2": two / step if step > 0 else 0.0,
    }
    return record | {"category": category(record)}


def last_states(eq, state, steps: int) -> list[np.ndarray]:
    """The last :data:`WINDOW` states of a run of `steps` collisions from `state`."""
    storage = pde.MemoryStorage()
    times = range(steps - WINDOW + 1, steps + 1)
    eq.solve(state, steps, tracker=storage.tracker(times))
    return [field.data.copy() for field in storage]


def run_point(conditions: list, size: int, steps: int, seed: int) -> dict:
    """Run a cycle of conditions from noise and say what its long-time state is.

    Args:
        conditions (list): ``[alpha, epsilon]`` of each collision of the cycle
        size (int): Cells per side of the periodic grid (L = size, dx = 1)
        steps (int): Collisions to run
        seed (int): Seed of the layer's noise

    Returns:
        dict: ``{"record": ..., "states": ...}``, the last four states (float32)
    """
    cycle = [pdegran.GranularCondition(alpha=a, epsilon=e) for a, e in conditions]
    eq = pdegran.GranularPDE(conditions=cycle)
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    data = last_states(eq, eq.initial_state(grid, seed=seed), steps)
    record = {
        "conditions": [[float(a), float(e)] for a, e in conditions],
        "size": size,
        "steps": steps,
        "seed": seed,
    }
    record |= describe(data)
    return {"record": record, "states": np.array(data[-4:], dtype=np.float32)}


def run_scene(name: str, seed: int) -> dict:
    """Run a registered scene with a noise seed; say what its long-time state is.

    Returns:
        dict: ``{"record": ...}`` (as :func:`run_point`'s, with the scene's name)
    """
    scene = get_scene(name).with_overrides(seed=seed)
    state, eq = scene.create()
    data = last_states(eq, state, scene.steps)
    return {"record": {"scene": name, "seed": seed} | describe(data)}
