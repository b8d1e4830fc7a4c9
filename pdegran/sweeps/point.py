"""One point of a sweep: run the map from a given state, classify what it became.

:func:`run_point` runs one (epsilon, alpha) from a given state and returns its record
and final state; :func:`ramp_point` is the task of a ramp (the Dask task), which picks
the starting state by the ramp protocol. Both are plain module-level functions on
plain values (dicts and arrays), so they run on any Dask worker.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pde

from ..analysis import classify
from ..trackers import PeriodicStateTracker
from .spec import SweepSpec

RECORD_FIELDS = (
    "epsilon",
    "alpha",
    "direction",
    "kind",
    "phase",
    "amplitude",
    "wavelength",
    "case2_fraction",
    "settled",
    "steps",
)
"""tuple: the columns of ``points.csv``, in order (a record holds more)"""

DIRECTIONS = ("up", "down")
"""tuple: the two ramps of every epsilon"""


def run_point(
    spec: SweepSpec,
    epsilon: float,
    alpha: float,
    state: np.ndarray,
    *,
    t_start: int = 0,
) -> tuple[dict[str, Any], np.ndarray]:
    """Run one point of a sweep from `state` and classify its final state.

    The map runs up to ``spec.steps`` collisions from time `t_start` (which sets the
    phase of an alternating cycle) and stops earlier only when the state is a
    pattern with period 1, 2 or 4 at the tolerance ``spec.settle_rtol``, and then
    at the end of a cycle of conditions, so that every point of a sweep ends after
    the same condition.

    Args:
        spec (:class:`SweepSpec`): The sweep's settings
        epsilon (float): The point's epsilon
        alpha (float): The point's alpha
        state (:class:`~numpy.ndarray`): The starting density on ``spec.grid()``
        t_start (int): Collision number of `state`

    Returns:
        tuple: the record (a dict of JSON-native values, with the columns of
        :data:`RECORD_FIELDS` and ``period``, ``t_end``, ``psi4``, ``psi6``,
        ``stripe_coherence``, ``coverage``, ``n_spots``) and the final density
    """
    eq = spec.model(epsilon, alpha)
    field = pde.ScalarField(spec.grid(), np.array(state, dtype=float), label="density")
    settled = PeriodicStateTracker(spec.check_every, rtol=spec.settle_rtol)
    final, info = eq.solve(
        field,
        t_range=(t_start, t_start + spec.steps),
        tracker=[settled],
        ret_info=True,
    )
    t_end = round(info["controller"]["t_final"])
    case2 = info["solver"]["case2_fraction"]
    rest = -(t_end - t_start) % spec.period
    if rest:  # stopped early within a cycle: end after its last condition
        final, info = eq.solve(
            final, t_range=(t_end, t_end + rest), tracker=None, ret_info=True
        )
        t_end, case2 = t_end + rest, info["solver"]["case2_fraction"]
    verdict = classify(final, inside=eq.inside(final.grid))
    record = {
        "epsilon": float(epsilon),
        "alpha": float(alpha),
        "direction": None,
        "kind": verdict.kind,
        "phase": verdict.phase,
        "amplitude": verdict.amplitude,
        "wavelength": _finite(verdict.wavelength),
        "case2_fraction": float(case2),
        "settled": settled.period is not None,
        "steps": t_end - t_start,
        "period": settled.period,
        "t_end": t_end,
        "psi4": verdict.psi4,
        "psi6": verdict.psi6,
        "stripe_coherence": verdict.stripe_coherence,
        "coverage": verdict.coverage,
        "n_spots": verdict.n_spots,
    }
    return record, final.data


def _finite(value: float) -> float | None:
    """`value`, or None where it is infinite (JSON has no infinity)."""
    return float(value) if np.isfinite(value) else None


def ramp_point(
    spec: dict[str, Any],
    epsilon: float,
    alpha: float,
    direction: str,
    previous: dict[str, Any] | None,
    realization: int = 0,
) -> dict[str, Any] | None:
    """The task of one point of a ramp: choose its start, run it.

    Up: a point whose predecessor is flat (or that has none) starts from fresh
    noise with the seed :meth:`SweepSpec.point_seed` of its realization; after a
    pattern it starts from the previous state (from fresh noise, too, if
    ``carry_up`` is false). Down:
    every point starts from the previous state (the first from the up ramp's top
    point), and the ramp ends after its first flat point.

    Args:
        spec (dict): The sweep's settings (:meth:`SweepSpec.to_dict`)
        epsilon (float): The point's epsilon
        alpha (float): The point's alpha
        direction (str): "up" or "down"
        previous (dict, optional): The result of the ramp's previous point
        realization (int): The noise realization the ramp belongs to

    Returns:
        dict: ``{"record": ..., "state": ...}``, or None for a point after the end of
        a down ramp
    """
    if direction not in DIRECTIONS:
        msg = f"direction must be 'up' or 'down', not {direction!r}"
        raise ValueError(msg)
    sweep = SweepSpec.from_dict(spec)
    if direction == "down" and (
        previous is None  # a point after the end
        or (
            previous["record"]["direction"] == "down"
            and previous["record"]["kind"] == "flat"
        )
    ):
        return None  # the down ramp ended before this point
    fresh = previous is None or (
        direction == "up"
        and (previous["record"]["kind"] == "flat" or not sweep.carry_up)
    )
    if fresh:
        start = sweep.noise_state(epsilon, alpha, realization).data
        t_start, seed = 0, sweep.point_seed(epsilon, alpha, realization)
    else:
        start, t_start = previous["state"], previous["record"]["t_end"]
        seed = None
    record, state = run_point(sweep, epsilon, alpha, start, t_start=t_start)
    record.update(
        direction=direction, start="noise" if fresh else "previous", seed=seed
    )
    return {"record": record, "state": state}
