"""Every task runs numba on one thread, whatever the worker's numba pool holds."""

from __future__ import annotations

import os
import subprocess
import sys

import numba
import pytest

from pdegran.sweeps.tasks import run_task


def _threads() -> int:
    """numba's thread count in the thread that runs the task."""
    import numba

    return numba.get_num_threads()


@pytest.fixture(scope="module")
def wide_client():
    """One worker process with two threads and a numba pool of three threads (as a
    worker gets that imported numba before Dask applied its environment)."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=1,
            threads_per_worker=2,
            processes=True,
            dashboard_address=":0",
            env={"NUMBA_NUM_THREADS": "3"},
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def test_plain_task_sees_the_whole_pool(wide_client):
    """Without run_task, a task may use all three threads of the pool."""
    assert wide_client.submit(_threads, pure=False).result() == 3


def test_run_task_limits_numba_to_one_thread(wide_client):
    """Through run_task, every worker thread runs numba single-threaded."""
    futures = [wide_client.submit(run_task, _threads, pure=False) for _ in range(8)]
    assert [f.result() for f in futures] == [1] * 8
    two = wide_client.submit(run_task, _threads, threads=2, pure=False)
    assert two.result() == 2
    assert wide_client.submit(run_task, _threads, threads=9, pure=False).result() == 3


PARENT = """
import numba  # imported by the main module, as the pdegran command does
from distributed import Client, LocalCluster

from pdegran.sweeps.tasks import run_task


def probe():
    before = numba.get_num_threads()
    numba.njit(lambda x: x + 1)(1)  # numba rereads its environment when compiling
    return before, numba.get_num_threads()


def pool():
    return numba.get_num_threads()  # starts the pool, outside any task


if __name__ == "__main__":
    import sys

    env = {"NUMBA_NUM_THREADS": "1"}
    with (
        LocalCluster(n_workers=1, processes=True, dashboard_address=":0", env=env)
        as cluster,
        Client(cluster) as client,
    ):
        if sys.argv[1:] == ["started"]:
            print(list(client.run(pool).values()))
        print(client.submit(run_task, probe).result())
"""


def run_script(path, text: str, args: list[str], *, unset: str) -> list[str]:
    """The lines that the script `text`, written to `path`, prints when run with
    `args` in a new process whose environment lacks the variable `unset`."""
    path.write_text(text)
    env = {k: v for k, v in os.environ.items() if k != unset}
    done = subprocess.run(
        [sys.executable, str(path), *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.strip().splitlines()


@pytest.mark.slow
@pytest.mark.parametrize("started", [False, True])
def test_worker_that_imported_numba_early_runs_one_thread(tmp_path, started):
    """A worker whose main module imported numba before Dask set its environment
    (the ``pdegran`` command's workers) runs tasks on one thread and compiles, also
    where its pool was started (with two threads) before the first task."""
    args = ["started"] if started else []
    lines = run_script(tmp_path / "parent.py", PARENT, args, unset="NUMBA_NUM_THREADS")
    assert lines[-1] == "(1, 1)"
    if started:
        default = numba.config.NUMBA_DEFAULT_NUM_THREADS  # as numba first read it
        assert lines[0] == f"[{default}]"


MALLOC = """
import os

from distributed import Client, LocalCluster

from pdegran.sweeps import local_cluster


def trim():
    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


if __name__ == "__main__":
    with local_cluster(1) as cluster, Client(cluster) as client:
        print(list(client.run(trim).values()))
    with (
        LocalCluster(n_workers=1, processes=True, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        print(list(client.run(trim).values()))
"""


@pytest.mark.slow
def test_local_cluster_workers_keep_the_default_malloc(tmp_path):
    """The workers of local_cluster start without Dask's MALLOC_TRIM_THRESHOLD_
    (which makes every task's large arrays fault their pages in anew); Dask's own
    LocalCluster, started after it in the same process, still sets it."""
    import dask
    import distributed  # noqa: F401 (its import loads Dask's settings of workers)

    from pdegran.sweeps.tasks import MALLOC_SETTING

    lines = run_script(
        tmp_path / "malloc.py", MALLOC, [], unset="MALLOC_TRIM_THRESHOLD_"
    )
    dasks = dask.config.get(MALLOC_SETTING, None)
    assert lines == ["[None]", f"[{None if dasks is None else str(dasks)!r}]"]
