"""Tasks on Dask workers: how many threads numba may use inside each of them.

A sweep's parallelism is across tasks, one per worker thread, so each task runs
numba on a single thread. Setting ``NUMBA_NUM_THREADS`` in a worker's environment
is not enough: numba reads it when it is first imported, and a spawned worker
imports the parent's main module (the ``pdegran`` command imports numba) before
Dask applies the environment. :func:`run_task` therefore sets the count itself, in
the thread that runs the task (numba's count is per thread), on every worker: local
clusters, workers started by hand with ``dask worker``, and workers with several
threads.

Before it sets the count, :func:`run_task` has numba read its environment again: a
worker that imported numba before Dask applied ``NUMBA_NUM_THREADS`` would otherwise
launch its thread pool with the old size and then fail at its next compilation
("Cannot set NUMBA_NUM_THREADS to a different value once the threads have been
launched"), since numba rereads its environment whenever it compiles.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

TASK_THREADS = 1
"""int: numba threads per task (parallelism is across tasks)"""


def run_task(function: Callable[..., Any], *args: Any, threads: int = TASK_THREADS):
    """Call ``function(*args)`` with numba limited to `threads` in this thread.

    Args:
        function (callable): A module-level function (the task)
        *args: Its arguments (results of other tasks may be futures)
        threads (int): numba threads it may use (at most the process's pool)

    Returns:
        what `function` returns
    """
    import numba
    from numba.core import config

    config.reload_config()  # before the pool starts: its size from the environment
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return function(*args)
