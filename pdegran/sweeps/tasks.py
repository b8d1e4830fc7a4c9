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

A chain may also yield a :class:`Run`: tasks that each start from the result of the
one before (a ramp's points). A run goes to a worker as one Dask task that computes
as many of its tasks as it can in :data:`RUN_SECONDS` and returns their results, so
a ramp of short points does not wait for a round trip through the client and the
scheduler between points (about 30 ms on two busy cores, more than a 64^2 point).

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
import time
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


class _Previous:
    """The type of :data:`PREVIOUS` (one object, also once unpickled)."""

    def __repr__(self) -> str:
        return "PREVIOUS"

    def __reduce__(self) -> str:
        return "PREVIOUS"  # pickled by name: the module's own object


PREVIOUS = _Previous()
"""Among the arguments of a task of a :class:`Run`: the result of the task before it
(of the run's ``previous`` for its first task), as the dict that task returned."""

RUN_SECONDS = 1.0
"""float: a Dask task of a :class:`Run` returns after the first of its tasks that
ends this long after it started (what a killed client can lose of each run)"""


@dataclass(frozen=True)
class Run:
    """Tasks that run one after the other, each given the result of the one before.

    A chain that yields a run receives the list of its tasks' :class:`TaskResult`,
    in order, up to the first whose record meets `until` (or all of them). Tasks
    already in the store are read, and the run goes on after the last one read.
    """

    tasks: tuple[Task, ...]
    """tuple: the tasks, whose arguments hold :data:`PREVIOUS` where they take the
    result of the one before"""
    previous: TaskResult | None = None
    """:class:`TaskResult`: what :data:`PREVIOUS` stands for in the first task"""
    until: Callable[[dict[str, Any]], bool] | None = None
    """callable: a module-level function of a record; the run ends after the first
    task whose record it accepts (default: the run ends after its last task)"""

    def finished(self, done: list[TaskResult]) -> bool:
        """bool: whether the run ends with the results `done` of its first tasks"""
        if len(done) == len(self.tasks):
            return True
        return bool(done) and self.until is not None and self.until(done[-1].record)


def run_tasks(
    calls: list[tuple[Callable[..., dict[str, Any]], tuple]],
    previous: Any,
    until: Callable[[dict[str, Any]], bool] | None,
    seconds: float,
) -> list[dict[str, Any]]:
    """The Dask task of (part of) a :class:`Run`: call each function in turn.

    Args:
        calls (list): The tasks' functions and arguments
        previous: What :data:`PREVIOUS` stands for in the first call
        until (callable, optional): The run ends after a result whose record it
            accepts
        seconds (float): Return after the first call that ends this long after the
            first started

    Returns:
        list: the results of the calls made, in order
    """
    start, results = time.perf_counter(), []
    for function, args in calls:
        previous = function(*(previous if arg is PREVIOUS else arg for arg in args))
        results.append(previous)
        ended = until is not None and until(previous["record"])
        if ended or time.perf_counter() - start >= seconds:
            break
    return results


Chain = Generator[Task | Run, TaskResult | list[TaskResult], None]
"""A chain of tasks, which yields a task (or a :class:`Run`), receives its result (a
list of results) and yields the next."""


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
        self.runs: dict[str, tuple[Chain, Run, list[TaskResult]]] = {}
        self.token = uuid.uuid4().hex[:8]  # Dask keys unique on a shared scheduler
        self.computed = 0

    def _client(self) -> distributed.Client:
        """The client, connected when the first task is submitted."""
        if not hasattr(self.client, "submit"):
            self.client = self.client()
        return self.client

    def _submit(self, key: str, priority: float, function, *args) -> str:
        """Submit `function(*args)` through :func:`run_task`; its Dask key."""
        future = self._client().submit(
            run_task,
            function,
            *args,
            key=f"pdegran-{self.token}-{key}",
            priority=priority,
            pure=False,
        )
        if self.finished is None:
            from distributed import as_completed

            self.finished = as_completed([future])
        else:
            self.finished.add(future)
        return future.key

    def _stored(self, task: Task) -> TaskResult | None:
        """The result of `task` read from the store, or None."""
        known = self.store.read(task.key)
        if known is None:
            return None
        return TaskResult(task.key, known, name=task.array, store=self.store)

    def _read_run(self, run: Run, done: list[TaskResult]) -> bool:
        """Add the run's next tasks found in the store to `done`; whether it ended."""
        while not run.finished(done):
            stored = self._stored(run.tasks[len(done)])
            if stored is None:
                return False
            done.append(stored)
        return True

    def advance(self, chain: Chain, result=None) -> None:
        """Feed results to `chain` until it asks for a task not yet finished."""
        try:
            step = next(chain) if result is None else chain.send(result)
            while True:
                if isinstance(step, Run):
                    done: list[TaskResult] = []
                    if not self._read_run(step, done):
                        self._submit_run(chain, step, done)
                        return
                    step = chain.send(done)
                elif (stored := self._stored(step)) is not None:
                    step = chain.send(stored)
                else:
                    break
        except StopIteration:
            return
        if step.key not in self.waiting:  # two chains may ask for the same task
            args = map(_argument, step.args)
            dask_key = self._submit(step.key, step.priority, step.function, *args)
            self.keys[dask_key] = step.key
        self.waiting.setdefault(step.key, []).append((chain, step))

    def _submit_run(self, chain: Chain, run: Run, done: list[TaskResult]) -> None:
        """Submit the tasks of `run` after those in `done` as one Dask task."""
        rest = run.tasks[len(done) :]
        calls = [(task.function, task.args) for task in rest]
        previous = _argument(done[-1] if done else run.previous)
        args = (run_tasks, calls, previous, run.until, RUN_SECONDS)
        dask_key = self._submit(f"{rest[0].key}-run", rest[0].priority, *args)
        self.runs[dask_key] = (chain, run, done)

    def _write(self, task: Task, result: dict[str, Any]) -> TaskResult:
        """Write the result of a task that ran; the result as its chain gets it."""
        record = task.labels | result["record"]
        array = result.get(task.array) if task.array else None
        keep = task.keep is None or task.keep(record)
        self.store.write(task.key, record, array if keep else None)
        self.computed += 1
        if self.on_result is not None:
            self.on_result(task, record)
        return TaskResult(task.key, record, name=task.array, array=array)

    def collect(self, future) -> None:
        """Write a task that came back, then advance the chains waiting for it."""
        if future.key in self.runs:
            self._collect_run(future)
            return
        key = self.keys.pop(future.key)
        result = _result(future, key)
        for i, (chain, task) in enumerate(self.waiting.pop(key)):
            if i == 0:  # written (and counted) once, with the first chain's labels
                record = self._write(task, result).record
            else:
                record = task.labels | result["record"]
            array = result.get(task.array) if task.array else None
            done = TaskResult(key, record, name=task.array, array=array, future=future)
            self.advance(chain, done)

    def _collect_run(self, future) -> None:
        """Write the tasks of a run that came back; go on with the run or the chain."""
        chain, run, done = self.runs.pop(future.key)
        results = _result(future, run.tasks[len(done)].key)
        for task, result in zip(run.tasks[len(done) :], results, strict=False):
            done.append(self._write(task, result))
        if run.finished(done):
            self.advance(chain, done)
        else:
            self._submit_run(chain, run, done)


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
    record is written with the first chain's labels. The tasks of a :class:`Run` go
    to a worker together, as many as it computes in :data:`RUN_SECONDS` at a time.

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
MALLOC_SETTING = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
"""str: the Dask setting that :func:`local_cluster` sets to None. Dask starts its
worker processes with ``MALLOC_TRIM_THRESHOLD_=65536``, which makes glibc return
freed memory to the system at once and fixes its threshold for serving allocations
by ``mmap`` at 128 KiB, so a task that allocates and frees arrays the size of a 128^2
density faults their pages in anew each time (a third more time per point, spent in
the kernel); None keeps glibc's defaults (a value set in the environment still wins)."""


def default_workers() -> int:
    """int: the number of cores this process may use"""
    return (
        len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count() or 1
    )


def local_cluster(workers: int | None = None) -> distributed.LocalCluster:
    """A Dask cluster on this machine: one single-threaded worker process per core.

    Its workers start with glibc's own settings of memory allocation (see
    :data:`MALLOC_SETTING`).

    Args:
        workers (int, optional): Number of worker processes (default: the cores)

    Returns:
        :class:`distributed.LocalCluster`: the cluster (a dashboard, if bokeh is
        installed, on a free port: several sweeps may run side by side)
    """
    import dask
    from distributed import LocalCluster

    with dask.config.set({MALLOC_SETTING: None}):  # each Nanny reads it as it starts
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
