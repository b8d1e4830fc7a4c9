"""Run a sweep on Dask: one chain of tasks per epsilon and realization, results
streamed back.

Each point is a task (:func:`~pdegran.sweeps.point.ramp_point`) that starts from the
previous point of its ramp, so the points of one epsilon and noise realization form
a chain (the up ramp, then the down ramp from the up ramp's top) and the chains of
all epsilons and realizations run side by side on
:func:`~pdegran.sweeps.tasks.drive`. The points a ramp carries on go to the
workers as a :class:`~pdegran.sweeps.tasks.Run`, many points per Dask task. The
client writes each point into the output directory as it comes back; the workers
need no shared file system.

A refined sweep (``SweepSpec.refine``, the default) runs the points of an up ramp
that start from fresh noise as a search for the onset (a coarse scan, then a
bisection, on the alpha grid) and the rest of the chain as the dense scan does
(docs/guide/sweeps.md states what that assumes).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tqdm.auto import tqdm

from .ensemble import EnsembleTransition
from .point import ramp_point
from .store import NOISE, SweepStore, point_key
from .tasks import (
    PREVIOUS,
    WORKER_ENV,
    Chain,
    Run,
    Task,
    TaskResult,
    connect,
    default_workers,
    drive,
    local_cluster,
)
from .transitions import Transition

if TYPE_CHECKING:
    import distributed

    from .spec import SweepSpec

__all__ = [
    "WORKER_ENV",
    "SweepResult",
    "default_workers",
    "local_cluster",
    "run_sweep",
]

_logger = logging.getLogger(__name__)


@dataclass
class SweepResult:
    """What a sweep computed and found."""

    spec: SweepSpec
    """:class:`~pdegran.sweeps.SweepSpec`: the settings"""
    records: list[dict[str, Any]]
    """list: the record of every point, in the order of ``points.csv``"""
    transitions: list[Transition] | list[EnsembleTransition]
    """list: the transitions, as in ``transitions.csv`` (of the ensemble, for several
    realizations)"""
    computed: int
    """int: points simulated in this call (0 when a finished sweep is resumed)"""
    wall_time: float
    """float: seconds this call took"""


COARSE_STRIDE = 16
"""int: alpha indices between the probes of a refined sweep's coarse scan for the
onset from noise (then a bisection halves the last interval)"""


def _keeps_state(record: dict[str, Any], spec: SweepSpec, alpha_index: int) -> bool:
    """Whether a point's state is carried on: patterns, and the up ramp's top."""
    top = record["direction"] == "up" and alpha_index == len(spec.alphas) - 1
    return record["kind"] != "flat" or top


def _point(
    spec: SweepSpec,
    direction: str,
    i: int,
    j: int,
    r: int,
    previous: TaskResult | None,
    *,
    prefix: str | None = None,
) -> Task:
    """The task of the point (direction, epsilon index i, alpha index j) of
    realization `r`, stored under the key with `prefix` (default: `direction`). The
    records of a sweep of several realizations carry their ``realization``."""
    return Task(
        key=point_key(prefix or direction, i, j, r),
        function=ramp_point,
        args=(
            spec.to_dict(),
            spec.epsilons[i],
            spec.alphas[j],
            direction,
            previous,
            r,
        ),
        array="state",
        keep=lambda record: _keeps_state(record, spec, j),
        labels={"realization": r} if spec.realizations > 1 else {},
    )


def _is_flat(record: dict[str, Any]) -> bool:
    """Whether a point ended flat: a down ramp ends there, and an up ramp goes on
    from fresh noise."""
    return record["kind"] == "flat"


def _carried(
    spec: SweepSpec,
    direction: str,
    i: int,
    r: int,
    alphas: range,
    previous: TaskResult,
) -> Run:
    """The points at `alphas` (indices) of a ramp, the first from `previous` and
    each other from the one before, up to the first flat one."""
    points = (_point(spec, direction, i, j, r, PREVIOUS) for j in alphas)
    return Run(tuple(points), previous, until=_is_flat)


def _down(spec: SweepSpec, i: int, r: int, top: TaskResult, ended: list[int]) -> Chain:
    """The down ramp of epsilon `i` and realization `r` from the up ramp's `top`,
    which ends after its first flat point (the number of points it skips goes to
    `ended`)."""
    n = len(spec.alphas)
    points = yield _carried(spec, "down", i, r, range(n - 1, -1, -1), top)
    ended.append(n - len(points))


def _ramps(spec: SweepSpec, i: int, r: int, ended: list[int]) -> Chain:
    """The chain of epsilon `i` and realization `r`, dense: the up ramp, then the
    down ramp from its top."""
    up = (_point(spec, "up", i, j, r, PREVIOUS) for j in range(len(spec.alphas)))
    points = yield Run(tuple(up))  # the first point, given None, starts from noise
    yield from _down(spec, i, r, points[-1], ended)


def _noise(spec: SweepSpec, i: int, j: int, r: int) -> Task:
    """The up point at alpha index `j` from fresh noise: stored as ``noise-...``,
    since it does not depend on the ramp before it."""
    return _point(spec, "up", i, j, r, None, prefix=NOISE)


def _onset_search(
    spec: SweepSpec, i: int, r: int, found: dict[int, TaskResult]
) -> Chain:
    """The up ramp's points from fresh noise that bracket the onset: every
    :data:`COARSE_STRIDE`-th alpha until one is patterned (or the top is reached),
    then a bisection of the last interval down to neighbouring alphas. Each result
    goes into `found` by alpha index."""
    n = len(spec.alphas)
    flat, patterned = -1, None  # -1: below the range
    while patterned is None and flat < n - 1:
        j = min(flat + COARSE_STRIDE, n - 1)
        found[j] = yield _noise(spec, i, j, r)
        if found[j].record["kind"] == "flat":
            flat = j
        else:
            patterned = j
    while patterned is not None and patterned - flat > 1:
        j = (flat + patterned) // 2
        found[j] = yield _noise(spec, i, j, r)
        if found[j].record["kind"] == "flat":
            flat = j
        else:
            patterned = j


def _refined_ramps(spec: SweepSpec, i: int, r: int, ended: list[int]) -> Chain:
    """The chain of epsilon `i` and realization `r`, refined: the onset from noise by
    :func:`_onset_search` (the flat points below it that it did not run are assumed
    flat), then the up ramp from the onset on and the down ramp as in the dense
    scan. Points from fresh noise are stored as ``noise-...`` and those carried as
    ``up-...``, so each key is one computation whichever path reaches it."""
    n = len(spec.alphas)
    found: dict[int, TaskResult] = {}
    yield from _onset_search(spec, i, r, found)
    onset = min(
        (j for j, r in found.items() if r.record["kind"] != "flat"), default=n - 1
    )
    ended.append(onset + 1 - len(found))  # skipped flat points, less the extra probes
    previous, j = found[onset], onset + 1
    while j < n:
        if _is_flat(previous.record) or not spec.carry_up:
            previous, j = (yield _noise(spec, i, j, r)), j + 1
        else:
            points = yield _carried(spec, "up", i, r, range(j, n), previous)
            previous, j = points[-1], j + len(points)
    yield from _down(spec, i, r, previous, ended)


def _missing(store: SweepStore) -> int:
    """The number of points of the dense scan not yet finished (the chains take
    those they skip off the count)."""
    spec = store.spec
    total = 2 * len(spec.epsilons) * len(spec.alphas) * spec.realizations
    return total - len(store.points.keys())


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    client: distributed.Client | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
) -> SweepResult:
    """Run (or continue) a sweep and write its results into `out`.

    Everything is checked before the directory is touched. The points run on
    `client`, on the cluster at `scheduler`, or on a new
    :func:`local_cluster` of `workers` processes; a finished sweep that is resumed
    starts no cluster and simulates nothing.

    Args:
        spec (:class:`~pdegran.sweeps.SweepSpec`): The settings
        out (str or :class:`~pathlib.Path`): Output directory
        client (:class:`distributed.Client`, optional): A client to use
        scheduler (str, optional): Address of a running Dask scheduler
        workers (int, optional): Processes of the local cluster (default: cores)
        resume (bool): Continue the sweep in `out` (same settings); a missing or
            empty directory starts it
        overwrite (bool): Replace a sweep in `out`
        progress (bool): Show a progress bar over points

    Returns:
        :class:`SweepResult`
    """
    start = time.perf_counter()
    spec.check()
    store = SweepStore(out, spec)
    store.check(resume=resume, overwrite=overwrite)
    store.open(overwrite=overwrite)
    ended: list[int] = []  # points the chains will not run (down ramps' ends, searches)
    with (
        tqdm(total=_missing(store), disable=not progress, unit="point") as bar,
        connect(client, scheduler=scheduler, workers=workers) as get_client,
    ):

        def count(task: Task | None = None, record: Any = None) -> None:
            bar.total -= sum(ended)
            ended.clear()
            if task is not None:
                bar.update()

        bar.set_description("sweep")
        ramps = _refined_ramps if spec.refine else _ramps
        chains = [
            ramps(spec, i, r, ended)
            for i in range(len(spec.epsilons))
            for r in range(spec.realizations)
        ]
        computed = drive(chains, store.points, get_client, on_result=count)
        count()
        bar.refresh()
    records = store.records()
    transitions = store.write_results(records)
    wall_time = time.perf_counter() - start
    _logger.info("Sweep in %s: %d points computed in %.1f s", out, computed, wall_time)
    return SweepResult(spec, records, transitions, computed, wall_time)
