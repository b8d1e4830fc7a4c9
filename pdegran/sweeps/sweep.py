"""Run a sweep on Dask: one chain of futures per ramp, results streamed back.

Each point is a task (:func:`~pdegran.sweeps.point.ramp_point`) that depends on the
previous point of its ramp, so the ramps of all epsilons run side by side and every
point comes back as soon as it is done (:func:`distributed.as_completed`). The client
writes each point into the output directory; the workers need no shared file system.
"""

from __future__ import annotations

import logging
import os
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tqdm.auto import tqdm

from .point import ramp_point
from .store import SweepStore
from .tasks import run_task
from .transitions import Transition

if TYPE_CHECKING:
    import distributed

    from .spec import SweepSpec

_logger = logging.getLogger(__name__)

WORKER_ENV = {"NUMBA_NUM_THREADS": "1"}
"""dict: environment of the workers of :func:`local_cluster` (Dask already sets
OMP_NUM_THREADS, MKL_NUM_THREADS and OPENBLAS_NUM_THREADS to 1). It keeps numba's
thread pool at one thread where numba is imported after Dask applies it; a worker
that imported numba before (a spawned worker imports the parent's main module) still
runs every point on one thread, since each point runs through
:func:`~pdegran.sweeps.tasks.run_task`."""


def default_workers() -> int:
    """int: the number of cores this process may use"""
    return (
        len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count() or 1
    )


def local_cluster(workers: int | None = None) -> distributed.LocalCluster:
    """A Dask cluster on this machine: one single-threaded worker process per core.

    Args:
        workers (int, optional): Number of worker processes (default: the cores)

    Returns:
        :class:`distributed.LocalCluster`: the cluster (a dashboard, if bokeh is
        installed, on a free port: several sweeps may run side by side)
    """
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers or default_workers(),
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        env=WORKER_ENV,
    )


@dataclass
class SweepResult:
    """What a sweep computed and found."""

    spec: SweepSpec
    """:class:`~pdegran.sweeps.SweepSpec`: the settings"""
    records: list[dict[str, Any]]
    """list: the record of every point, in the order of ``points.csv``"""
    transitions: list[Transition]
    """list: the transitions, as in ``transitions.csv``"""
    computed: int
    """int: points simulated in this call (0 when a finished sweep is resumed)"""
    wall_time: float
    """float: seconds this call took"""


@dataclass
class _Chain:
    """The remaining points of one ramp and the result its first one starts from."""

    direction: str
    eps_index: int
    alpha_indices: list[int]
    previous: Any  # a result dict, a future, or None


def _resume_up(store: SweepStore, i: int) -> _Chain:
    """The unfinished part of the up ramp of epsilon `i`."""
    n = len(store.spec.alphas)
    j = 0
    while j < n and store.point_path("up", i, j).is_file():
        j += 1
    previous = None
    if j > 0:
        record = store.read_point("up", i, j - 1)["record"]
        carried = record["kind"] != "flat" or j == n
        previous = store.read_point("up", i, j - 1, state=carried)
    return _Chain("up", i, list(range(j, n)), previous)


def _resume_down(store: SweepStore, i: int) -> _Chain:
    """The unfinished part of the down ramp of epsilon `i` (empty if it ended)."""
    n = len(store.spec.alphas)
    order = list(range(n - 1, -1, -1))
    k = 0
    while k < n and store.point_path("down", i, order[k]).is_file():
        k += 1
    if k == 0:
        return _Chain("down", i, order, None)  # starts from the up ramp's top
    last = store.read_point("down", i, order[k - 1])
    if last["record"]["kind"] == "flat":
        return _Chain("down", i, [], None)
    return _Chain(
        "down", i, order[k:], store.read_point("down", i, order[k - 1], state=True)
    )


def _keeps_state(record: dict[str, Any], spec: SweepSpec, alpha_index: int) -> bool:
    """Whether a point's state is carried on: patterns, and the up ramp's top."""
    top = record["direction"] == "up" and alpha_index == len(spec.alphas) - 1
    return record["kind"] != "flat" or top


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
    continuing = store.check(resume=resume, overwrite=overwrite)
    store.open(overwrite=overwrite)
    chains = []
    for i in range(len(spec.epsilons)):
        if continuing:
            chains += [_resume_up(store, i), _resume_down(store, i)]
        else:
            n = len(spec.alphas)
            chains += [
                _Chain("up", i, list(range(n)), None),
                _Chain("down", i, list(range(n - 1, -1, -1)), None),
            ]
    todo = sum(len(chain.alpha_indices) for chain in chains)
    computed = 0
    if todo:
        computed = _compute(
            spec, store, chains, todo, client, scheduler, workers, progress
        )
    records = store.records()
    transitions = store.write_results(records)
    wall_time = time.perf_counter() - start
    _logger.info("Sweep in %s: %d points computed in %.1f s", out, computed, wall_time)
    return SweepResult(spec, records, transitions, computed, wall_time)


def _compute(
    spec: SweepSpec,
    store: SweepStore,
    chains: list[_Chain],
    todo: int,
    client: distributed.Client | None,
    scheduler: str | None,
    workers: int | None,
    progress: bool,
) -> int:
    """Submit the chains, write each point as it comes back; return the count."""
    from distributed import Client

    cluster = owned = None
    if client is None:
        cluster = local_cluster(workers) if scheduler is None else None
        client = owned = Client(cluster if cluster is not None else scheduler)
    try:
        return _collect(spec, store, _submit(spec, chains, client), todo, progress)
    finally:
        if owned is not None:
            owned.close()
        if cluster is not None:
            cluster.close()


def _submit(
    spec: SweepSpec, chains: list[_Chain], client: distributed.Client
) -> dict[Any, tuple[str, int, int]]:
    """One chain of futures per ramp; each down ramp hangs on its up ramp's top.

    Returns:
        dict: the (direction, epsilon index, alpha index) of each future
    """
    settings = spec.to_dict()
    token = uuid.uuid4().hex[:8]  # keys unique on a shared scheduler
    where: dict[Any, tuple[str, int, int]] = {}
    tops: dict[int, Any] = {}
    for chain in sorted(chains, key=lambda c: c.direction != "up"):
        previous = chain.previous
        if chain.direction == "down" and previous is None and chain.alpha_indices:
            previous = tops[chain.eps_index]
        epsilon = spec.epsilons[chain.eps_index]
        for j in chain.alpha_indices:
            key = f"pdegran-sweep-{token}-{chain.direction}-e{chain.eps_index}-a{j}"
            previous = client.submit(
                run_task,
                ramp_point,
                settings,
                epsilon,
                spec.alphas[j],
                chain.direction,
                previous,
                key=key,
            )
            where[previous] = (chain.direction, chain.eps_index, j)
        if chain.direction == "up":
            tops[chain.eps_index] = previous
    return where


def _collect(
    spec: SweepSpec,
    store: SweepStore,
    where: dict[Any, tuple[str, int, int]],
    todo: int,
    progress: bool,
) -> int:
    """Write the points in the order they finish; return how many ran."""
    from distributed import as_completed

    computed = 0
    finished = as_completed(list(where))
    with tqdm(total=todo, disable=not progress, unit="point", desc="sweep") as bar:
        for future in finished:
            direction, i, j = where.pop(future)  # drop the future once written
            result = future.result()
            if result is None:  # after the end of a down ramp
                bar.total -= 1
                bar.refresh()
                continue
            keep = _keeps_state(result["record"], spec, j)
            store.write_point(direction, i, j, result, keep_state=keep)
            computed += 1
            bar.update()
    return computed
