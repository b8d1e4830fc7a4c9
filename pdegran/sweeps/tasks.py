"""Resumable chains of tasks on Dask: a store of finished tasks and a driver.

A task is a module-level function on plain values whose result is a dict with a
``"record"`` (JSON-native values) and optionally an array. :class:`TaskStore` keeps
each finished task in a folder, under a string key::

    <key>.npy     its array, where one is kept (written first)
    <key>.json    its record: a task counts as finished once this file exists

Every file goes through :func:`~pdegran.core.io.write_atomic`, so a client killed
at any moment (even with SIGKILL) leaves whole files only. The record also holds the
SHA-256 of itself and of the array (the entry ``"sha256"``, left out when it is read):
a file that a crash of the machine damaged is found, and its task runs again.

:func:`drive` runs *chains*: generators that yield a :class:`Task` and receive its
:class:`TaskResult` before they yield the next one (a ramp of a sweep, a bisection,
a series of grids). A chain's next task is submitted as soon as its previous one is
back, so all chains run side by side; a task whose record is in the store is read
instead of run, so a resumed study recomputes nothing that was finished. The client
writes each result as it comes back; the workers need no shared file system.

Each task runs through :func:`run_task`, which runs numba on one thread in the
task's thread: parallelism is across tasks. Setting ``NUMBA_NUM_THREADS`` in a
worker's environment is not enough, since numba reads it when it is first imported
and a spawned worker imports the parent's main module (the ``pdegran`` command
imports numba) before Dask applies the environment; numba's thread count is per
thread, so :func:`run_task` sets it where the task runs, on any worker (local
clusters, workers started by hand with ``dask worker``, several threads per worker).
Before it does, numba reads its environment again: a worker that imported numba
before Dask set ``NUMBA_NUM_THREADS`` would otherwise launch its thread pool with the
old size and then fail at its next compilation ("Cannot set NUMBA_NUM_THREADS to a
different value once the threads have been launched"); where the pool started before
(something ran numba in the worker outside a task), the variable is set back to the
pool's size, so that compiling works, and the task still runs on one thread.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import os
import uuid
from collections.abc import Callable, Generator, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.io import CHECKSUM, DamagedFileError, json_digest, write_atomic

if TYPE_CHECKING:
    import distributed

_logger = logging.getLogger(__name__)


class ClusterError(RuntimeError):
    """The Dask cluster was lost or cannot be reached; the finished tasks are kept.

    Raised by :func:`drive` when the scheduler goes away (its connection is lost,
    the futures are cancelled) or a task killed every worker that ran it (Dask's
    :class:`~distributed.KilledWorker`), and when the scheduler cannot be reached.
    A worker that dies once is not an error: Dask runs its tasks again elsewhere.
    """


TASK_THREADS = 1
"""int: numba threads per task (parallelism is across tasks)"""

WORKER_ENV = {"NUMBA_NUM_THREADS": "1"}
"""dict: environment of the workers of :func:`local_cluster` (Dask already sets
OMP_NUM_THREADS, MKL_NUM_THREADS and OPENBLAS_NUM_THREADS to 1). It keeps numba's
thread pool at one thread where numba is imported after Dask applies it; every task
runs on one thread anyway, through :func:`run_task`."""


def run_task(function: Callable[..., Any], *args: Any, threads: int = TASK_THREADS):
    """Call ``function(*args)`` with numba limited to `threads` in this thread.

    Args:
        function (callable): A module-level function (the task)
        *args: Its arguments
        threads (int): numba threads it may use (at most the process's pool)

    Returns:
        what `function` returns
    """
    import numba
    from numba.core import config

    try:
        config.reload_config()  # before the pool starts: its size from the environment
    except RuntimeError:  # the pool started before Dask changed the environment
        os.environ["NUMBA_NUM_THREADS"] = str(config.NUMBA_NUM_THREADS)
        config.reload_config()  # the environment as the pool is: compiling works
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return function(*args)


# --- the store -----------------------------------------------------------------------
class TaskStore:
    """Finished tasks in a folder: a JSON record per key, and optionally an array."""

    def __init__(self, path: str | Path):
        """
        Args:
            path (str or :class:`~pathlib.Path`): The folder (created on the first
                write)
        """
        self.path = Path(path)

    def record_path(self, key: str) -> Path:
        """The record file of a task (its array has the suffix ``.npy``)."""
        return self.path / f"{key}.json"

    def done(self, key: str) -> bool:
        """bool: whether the task `key` is finished"""
        return self.record_path(key).is_file()

    def read(self, key: str) -> dict[str, Any] | None:
        """The record of a finished task, or None (also where it is damaged).

        A record (or the array it lists) that does not match its checksum is damaged,
        by a crash of the machine for instance: it is logged and the task counts as
        not finished, so that it is run again and written anew.
        """
        path = self.record_path(key)
        if not path.is_file():
            return None
        try:
            return self._checked(path)
        except DamagedFileError as err:
            _logger.warning("%s: the task %s is run again", err, key)
            return None

    def _checked(self, path: Path) -> dict[str, Any]:
        """The record in `path`, checked against its checksums (a record without
        them, as pdegran 0.2 wrote, counts as damaged: its task runs again)."""
        try:
            record = json.loads(path.read_bytes())
        except ValueError as err:  # UnicodeDecodeError too
            raise DamagedFileError(path, str(err)) from None
        if not isinstance(record, dict):
            raise DamagedFileError(path, "not a record")
        sums = record.pop(CHECKSUM, None)
        if not isinstance(sums, dict) or sums.get("record") != json_digest(record):
            raise DamagedFileError(path, "its checksum does not match its content")
        if "array" in sums:
            array = path.with_suffix(".npy")
            try:
                content = array.read_bytes()
            except FileNotFoundError:
                raise DamagedFileError(array, "missing") from None
            if hashlib.sha256(content).hexdigest() != sums["array"]:
                reason = "its checksum in the record does not match its content"
                raise DamagedFileError(array, reason)
        return record

    def read_array(self, key: str) -> np.ndarray | None:
        """The array kept with a task, or None."""
        path = self.record_path(key).with_suffix(".npy")
        if not path.is_file():
            return None
        try:
            return np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as err:
            raise DamagedFileError(path, str(err)) from None

    def write(
        self, key: str, record: dict[str, Any], array: np.ndarray | None = None
    ) -> None:
        """Write a finished task: its array (if given), then its record.

        The record holds the checksums of both (under ``"sha256"``), which
        :meth:`read` checks.

        Args:
            key (str): The task's key (a file name without suffix)
            record (dict): JSON-native values (nan and inf are refused)
            array (:class:`~numpy.ndarray`, optional): An array to keep with it
        """
        self.path.mkdir(parents=True, exist_ok=True)
        path = self.record_path(key)
        sums = {"record": json_digest(record)}
        if array is not None:
            buffer = io.BytesIO()
            np.save(buffer, np.asarray(array), allow_pickle=False)
            sums["array"] = hashlib.sha256(buffer.getvalue()).hexdigest()
            write_atomic(path.with_suffix(".npy"), buffer.getvalue())
        text = json.dumps({**record, CHECKSUM: sums}, indent=1, allow_nan=False)
        write_atomic(path, text.encode())

    def keys(self) -> list[str]:
        """The keys of all finished tasks, sorted."""
        return sorted(p.stem for p in self.path.glob("*.json"))

    def records(self) -> list[dict[str, Any]]:
        """The records of all finished tasks, sorted by key (damaged ones left out)."""
        records = (self.read(key) for key in self.keys())
        return [record for record in records if record is not None]


# --- tasks and chains ---------------------------------------------------------------
@dataclass(frozen=True)
class Task:
    """One task of a chain: its key in the store, its function and arguments.

    A :class:`TaskResult` among the arguments is passed to the function as the dict
    the task returned (``{"record": ..., <array>: ...}``): for a task that ran in
    this drive, as its future (the data stays on the worker that holds it), for one
    read from the store, with its array read only when the task is submitted.
    """

    key: str
    """str: the task's key in the store (a file name without suffix)"""
    function: Callable[..., dict[str, Any]]
    """callable: a module-level function returning ``{"record": ..., ...}``"""
    args: tuple = ()
    """tuple: its arguments (plain values, or results of earlier tasks)"""
    array: str | None = None
    """str: the entry of the result kept as the task's array, if any"""
    keep: Callable[[dict[str, Any]], bool] | None = None
    """callable: whether to keep the array, given the record (default: always)"""
    labels: dict[str, Any] = field(default_factory=dict)
    """dict: values added to the record before it is written (the result's own
    values win)"""
    priority: float = 0.0
    """float: Dask's priority (higher runs first among tasks ready at once)"""


class TaskResult:
    """A finished task, as its chain gets it back: the record and the array."""

    def __init__(
        self,
        key: str,
        record: dict[str, Any],
        *,
        name: str | None = None,
        array: np.ndarray | None = None,
        store: TaskStore | None = None,
        future: distributed.Future | None = None,
    ):
        """
        Args:
            key (str): The task's key
            record (dict): Its record
            name (str, optional): The result's entry that holds the array
            array (:class:`~numpy.ndarray`, optional): The array, if in memory
            store (:class:`TaskStore`, optional): Where to read the array from
            future (:class:`distributed.Future`, optional): The task's future, if it
                ran in this drive
        """
        self.key = key
        self.record = record
        self.name = name
        self.future = future
        self._array = array
        self._store = store

    @property
    def array(self) -> np.ndarray | None:
        """:class:`~numpy.ndarray`: the task's array (read from the store once)"""
        if self._array is None and self._store is not None and self.name:
            self._array = self._store.read_array(self.key)
            self._store = None
        return self._array

    def payload(self) -> dict[str, Any]:
        """The result as the task's function returned it: record and array."""
        if self.name is None:
            return {"record": self.record}
        return {"record": self.record, self.name: self.array}


Chain = Generator[Task, TaskResult, None]
"""A chain of tasks, which yields a task, receives its result and yields the next."""


def single(task: Task) -> Chain:
    """A chain of one task.

    Args:
        task (:class:`Task`): The task
    """
    yield task


def _argument(value: Any) -> Any:
    """An argument to submit: an earlier task's future, or its payload."""
    if not isinstance(value, TaskResult):
        return value
    return value.future if value.future is not None else value.payload()


class _Driver:
    """The state of one :func:`drive`: the futures and the chains waiting for them."""

    def __init__(self, store: TaskStore, client, on_result):
        self.store = store
        self.client = client
        self.on_result = on_result
        self.finished: distributed.as_completed | None = None  # from the first task
        self.waiting: dict[str, list[tuple[Chain, Task]]] = {}
        self.keys: dict[str, str] = {}
        self.token = uuid.uuid4().hex[:8]  # Dask keys unique on a shared scheduler
        self.computed = 0

    def _client(self) -> distributed.Client:
        """The client, connected when the first task is submitted."""
        if not hasattr(self.client, "submit"):
            self.client = self.client()
        return self.client

    def advance(self, chain: Chain, result: TaskResult | None = None) -> None:
        """Feed results to `chain` until it asks for a task not yet finished."""
        try:
            task = next(chain) if result is None else chain.send(result)
            while (known := self.store.read(task.key)) is not None:
                stored = TaskResult(task.key, known, name=task.array, store=self.store)
                task = chain.send(stored)
        except StopIteration:
            return
        if task.key not in self.waiting:  # two chains may ask for the same task
            future = self._client().submit(
                run_task,
                task.function,
                *map(_argument, task.args),
                key=f"pdegran-{self.token}-{task.key}",
                priority=task.priority,
                pure=False,
            )
            self.keys[future.key] = task.key
            if self.finished is None:
                from distributed import as_completed

                self.finished = as_completed([future])
            else:
                self.finished.add(future)
        self.waiting.setdefault(task.key, []).append((chain, task))

    def collect(self, future) -> None:
        """Write a task that came back, then advance the chains waiting for it."""
        key = self.keys.pop(future.key)
        result = _result(future, key)
        for i, (chain, task) in enumerate(self.waiting.pop(key)):
            record = task.labels | result["record"]
            array = result.get(task.array) if task.array else None
            if i == 0:  # written (and counted) once, with the first chain's labels
                keep = task.keep is None or task.keep(record)
                self.store.write(key, record, array if keep else None)
                self.computed += 1
                if self.on_result is not None:
                    self.on_result(task, record)
            done = TaskResult(key, record, name=task.array, array=array, future=future)
            self.advance(chain, done)


def _result(future: distributed.Future, key: str) -> dict[str, Any]:
    """The result of the task `key`; a lost cluster raises a :class:`ClusterError`."""
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError
    from distributed.comm import CommClosedError

    lost = f"lost the connection to the Dask scheduler while task {key} ran"
    try:
        return future.result()
    except CommClosedError as err:  # the scheduler died while it sent the result
        raise ClusterError(lost) from err
    except FutureCancelledError as err:
        if err.reason != "scheduler-connection-lost":
            lost = f"the Dask cluster cancelled task {key} ({err.reason})"
        raise ClusterError(lost) from err
    except KilledWorker as err:
        msg = f"task {key} ran on {err.allowed_failures + 1} Dask workers and all "
        msg += f"of them died (the last one {err.last_worker.address})"
        raise ClusterError(msg) from err


def drive(
    chains: Iterable[Chain],
    store: TaskStore,
    client: distributed.Client | Callable[[], distributed.Client],
    *,
    on_result: Callable[[Task, dict[str, Any]], None] | None = None,
) -> int:
    """Run chains of tasks on Dask, keeping every result in `store`.

    Each chain's next task is submitted as soon as the previous one is back (results
    stream back with :class:`distributed.as_completed`); a task already in the store
    is read, not run. Two chains that ask for the same key share one run, and its
    record is written with the first chain's labels.

    Args:
        chains (iterable of generators): The chains (see :data:`Chain`)
        store (:class:`TaskStore`): Where finished tasks are kept
        client (:class:`distributed.Client` or callable): The client, or a function
            returning it, called when the first task is to run (so that a finished
            study starts no cluster)
        on_result (callable, optional): Called with the task and its record after
            each task that ran is written

    Returns:
        int: the number of tasks that ran
    """
    driver = _Driver(store, client, on_result)
    for chain in chains:
        driver.advance(chain)
    for future in driver.finished or ():
        driver.collect(future)
    _logger.debug("%d tasks ran into %s", driver.computed, store.path)
    return driver.computed


# --- clusters -----------------------------------------------------------------------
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


def _scheduler_client(address: str) -> distributed.Client:
    """A client of the scheduler at `address`, or a :class:`ClusterError`."""
    from distributed import Client

    try:
        return Client(address)
    except (OSError, ValueError) as err:  # unreachable, or not an address
        msg = f"cannot reach the Dask scheduler at {address}: {err}"
        raise ClusterError(msg) from err


@contextlib.contextmanager
def connect(
    client: distributed.Client | None = None,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
) -> Iterator[Callable[[], distributed.Client]]:
    """A function returning the client to run tasks on, started at its first call.

    It returns `client` if given, else a client of the cluster at `scheduler`, else
    one of a new :func:`local_cluster` of `workers` processes; what it started is
    closed when the block ends.

    Args:
        client (:class:`distributed.Client`, optional): A client to use
        scheduler (str, optional): Address of a running Dask scheduler
        workers (int, optional): Processes of the local cluster (default: cores)

    Yields:
        callable: the function, for :func:`drive`
    """
    started: list[Any] = []

    def get() -> distributed.Client:
        if client is not None:
            return client
        if not started:
            from distributed import Client

            if scheduler is None:
                started.append(local_cluster(workers))
                started.insert(0, Client(started[0]))
            else:
                started.insert(0, _scheduler_client(scheduler))
        return started[0]

    try:
        yield get
    finally:
        for thing in started:  # the client, then the cluster
            thing.close()
