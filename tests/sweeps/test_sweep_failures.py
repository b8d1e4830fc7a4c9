"""Sweeps that meet failures: a killed Dask worker or scheduler, a full disk, a second
writer. Real ``dask scheduler`` and ``dask worker`` processes, real kills, a real
file-size limit; the sweep ends with the same files as an undisturbed one."""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pdegran.cli import CLUSTER_LOST, WRITE_FAILED, main
from pdegran.core.io import DirectoryLock
from pdegran.sweeps import TaskStore

# a tiny sweep: 24^2 (R = 3), two epsilons, five alphas, 60 steps per point; the
# patterns at eps = -2 carry states on, so points keep arrays (.npy)
TINY = ["--eps=-2:2:2", "--alpha=2:10:2", "--steps", "60", "--size", "24"]
TINY += ["--set", "radius=3", "--no-progress"]
ENV = os.environ | {"MPLBACKEND": "agg", "NUMBA_NUM_THREADS": "1"}
DASK = str(Path(sys.executable).with_name("dask"))


def sweep_files(out: Path) -> dict[str, bytes]:
    """The points' records and states and the tables of a sweep, by name."""
    paths = [*sorted((out / "points").iterdir()), out / "points.csv"]
    paths.append(out / "transitions.csv")
    return {path.name: path.read_bytes() for path in paths}


@pytest.fixture(scope="module")
def undisturbed_sweep(tmp_path_factory, dask_client) -> Path:
    """The tiny sweep, run without interruption."""
    out = tmp_path_factory.mktemp("undisturbed") / "tiny"
    argv = ["sweep", *TINY, "--out", str(out)]
    assert main([*argv, "--scheduler", dask_client.scheduler.address]) == 0
    return out


@pytest.fixture(scope="module")
def undisturbed(undisturbed_sweep) -> dict[str, bytes]:
    """The files of the undisturbed tiny sweep."""
    return sweep_files(undisturbed_sweep)


def sweep_process(out: Path, address: str, *extra: str, **kwargs) -> subprocess.Popen:
    """`pdegran sweep` of the tiny sweep in a process of its own."""
    argv = [sys.executable, "-m", "pdegran", "sweep", *TINY, "--out", str(out)]
    return subprocess.Popen(
        [*argv, "--scheduler", address, *extra],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kwargs,
    )


class Cluster:
    """A ``dask scheduler`` and ``dask worker`` processes, started and killed for
    real."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.processes: list[subprocess.Popen] = []
        self.address = ""

    def _start(self, *argv: str, log: str) -> subprocess.Popen:
        with (self.folder / log).open("w") as file:
            process = subprocess.Popen(
                [DASK, *argv], env=ENV, stdout=file, stderr=subprocess.STDOUT
            )
        self.processes.append(process)
        return process

    def scheduler(self) -> subprocess.Popen:
        """Start a scheduler on a free port; wait until it writes its address."""
        info = self.folder / f"scheduler-{len(self.processes)}.json"
        process = self._start(
            "scheduler",
            "--port=0",
            "--no-dashboard",
            f"--scheduler-file={info}",
            log=f"{info.stem}.log",
        )
        wait_for(lambda: scheduler_address(info), process)
        self.address = scheduler_address(info)
        return process

    def worker(self) -> subprocess.Popen:
        """Start a worker (no nanny, so that a kill is final) of one thread."""
        return self._start(
            "worker",
            self.address,
            "--no-nanny",
            "--nthreads=1",
            "--no-dashboard",
            "--death-timeout=60",
            log=f"worker-{len(self.processes)}.log",
        )

    def close(self) -> None:
        """Kill whatever still runs."""
        for process in self.processes:
            if process.poll() is None:
                process.kill()
            process.wait()


@pytest.fixture
def cluster(tmp_path):
    """A :class:`Cluster` whose processes are killed at the end of the test."""
    started = Cluster(tmp_path)
    yield started
    started.close()


def scheduler_address(info: Path) -> str | None:
    """The address in a scheduler file, None until Dask has written all of it (the
    file appears before its contents)."""
    try:
        return json.loads(info.read_text())["address"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return None


def wait_for(condition, *processes: subprocess.Popen, timeout: float = 300) -> None:
    """Wait until `condition()` holds, while each of `processes` keeps running."""
    deadline = time.monotonic() + timeout
    while not condition():
        for process in processes:
            assert process.poll() is None, f"{process.args} ended early"
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def records(out: Path) -> int:
    """The number of finished points of the sweep in `out`."""
    return len(list((out / "points").glob("*.json")))


@pytest.mark.slow
def test_a_killed_worker_leaves_the_sweep_as_if_undisturbed(
    cluster, undisturbed, tmp_path
):
    """SIGKILL of the only worker in the middle of the sweep, a new worker joins:
    Dask computes the lost points again and the sweep ends with the same records,
    states and tables as the undisturbed one."""
    cluster.scheduler()
    first = cluster.worker()
    out = tmp_path / "sweep"
    sweep = sweep_process(out, cluster.address)
    wait_for(lambda: records(out) >= 4, sweep, first)
    first.send_signal(signal.SIGKILL)
    first.wait()
    done = records(out)
    assert done < len(undisturbed) // 2  # killed midway
    cluster.worker()
    stderr = sweep.communicate(timeout=300)[1]
    assert sweep.returncode == 0, stderr
    assert sweep_files(out) == undisturbed


@pytest.mark.slow
def test_a_killed_scheduler_stops_the_sweep_and_resume_finishes_it(
    cluster, undisturbed, tmp_path
):
    """SIGKILL of the scheduler: one line naming it, exit status 75, the points
    finished before are kept; --resume on a new scheduler ends as the undisturbed
    sweep."""
    scheduler = cluster.scheduler()
    cluster.worker()
    out = tmp_path / "sweep"
    sweep = sweep_process(out, cluster.address)
    wait_for(lambda: records(out) >= 4, sweep)
    scheduler.send_signal(signal.SIGKILL)
    stderr = sweep.communicate(timeout=300)[1]
    assert sweep.returncode == CLUSTER_LOST, stderr
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert "lost the connection to the Dask scheduler" in stderr
    assert "--resume" in stderr
    kept = records(out)
    assert 4 <= kept < len(undisturbed) // 2
    cluster.scheduler()
    cluster.worker()
    resumed = sweep_process(out, cluster.address, "--resume")
    assert resumed.communicate(timeout=300)[1] == ""
    assert resumed.returncode == 0
    assert sweep_files(out) == undisturbed


def test_an_unreachable_scheduler_is_one_line(tmp_path, capsys, monkeypatch):
    """A scheduler address where nothing listens: one line, exit status 75."""
    monkeypatch.setenv("DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT", "1s")
    import dask

    dask.config.refresh()
    try:
        argv = ["sweep", *TINY, "--out", str(tmp_path / "out")]
        with pytest.raises(SystemExit) as stop:
            main([*argv, "--scheduler", "tcp://127.0.0.1:9"])
    finally:
        monkeypatch.undo()
        dask.config.refresh()
    assert stop.value.code == CLUSTER_LOST
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err


@pytest.mark.slow
def test_a_full_disk_stops_the_sweep_and_resume_finishes_it(
    dask_client, undisturbed_sweep, undisturbed, tmp_path
):
    """Under a file-size limit smaller than a point's state the sweep stops at the
    first state it keeps: one line naming the file and the cause, exit status 74; the
    files written before (settings, records) are whole; --resume without the limit
    ends as the undisturbed sweep."""
    limit = 3000  # a record fits, a 24^2 state (4.7 kB) does not

    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    out = tmp_path / "sweep"
    address = dask_client.scheduler.address
    stopped = sweep_process(out, address, preexec_fn=set_limit)
    stderr = stopped.communicate(timeout=300)[1]
    assert stopped.returncode == WRITE_FAILED, stderr
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert "File too large" in stderr
    assert f"cannot write {out / 'points'}" in stderr
    assert ".npy" in stderr
    settings = (undisturbed_sweep / "sweep.json").read_bytes()
    assert (out / "sweep.json").read_bytes() == settings  # written before: whole
    for path in (out / "points").glob("*.json"):  # whole, as the undisturbed ones
        assert path.read_bytes() == undisturbed[path.name]
    assert not list((out / "points").glob("*.npy"))
    assert not (out / "points.csv").exists()
    resumed = sweep_process(out, address, "--resume")
    assert resumed.communicate(timeout=300)[1] == ""
    assert resumed.returncode == 0
    assert sweep_files(out) == undisturbed


@pytest.mark.slow
def test_a_second_sweep_writer_is_refused_and_a_killed_ones_lock_is_taken_over(
    dask_client, tmp_path, capsys
):
    """While a sweep writes a directory, a second `pdegran sweep` there is refused at
    once with one line and exit status 2, also with --resume and --overwrite, and
    the first goes on; once the first is killed, its lock is free."""
    out = tmp_path / "sweep"
    address = dask_client.scheduler.address
    long = ["sweep", *TINY, "--alpha=2:400:2", "--out", str(out)]
    argv = [sys.executable, "-m", "pdegran", *long, "--scheduler", address]
    first = subprocess.Popen(argv, env=ENV, stderr=subprocess.PIPE, text=True)
    try:
        wait_for(lambda: records(out) >= 1, first)
        for extra in ([], ["--resume"], ["--overwrite"]):
            started = time.monotonic()
            with pytest.raises(SystemExit) as stop:
                main([*long, "--scheduler", address, *extra])
            assert time.monotonic() - started < 5  # at once
            assert stop.value.code == 2
            err = capsys.readouterr().err
            assert err.count("\n") == 1
            assert "is being written by another process" in err
        done = records(out)
        wait_for(lambda: records(out) > done, first)  # undisturbed: it goes on
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    with DirectoryLock(out):  # the dead process's lock is free
        pass
    argv = ["sweep", *TINY, "--out", str(out), "--overwrite", "--scheduler", address]
    assert main(argv) == 0  # and the next sweep takes the directory over
    assert json.loads((out / "sweep.json").read_text())["sweep"]["alphas"][-1] == 10


def test_task_store_finds_any_cut_or_flipped_byte(damage, tmp_path, rng):
    """A record or array cut at any offset or with any byte flipped is damaged: the
    task counts as not finished (it runs again); never an exception, never other
    values (a flip that turns JSON's white space into other white space leaves the
    record as it was)."""
    store = TaskStore(tmp_path)
    record = {"alpha": 2.5, "kind": "squares", "steps": 60, "settled": True}
    array = rng.random((4, 4))
    store.write("good", record, array)
    assert store.read("good") == record
    np.testing.assert_array_equal(store.read_array("good"), array)
    for suffix in (".json", ".npy"):
        path = store.record_path("good").with_suffix(suffix)
        intact = path.read_bytes()
        for offset in {0, len(intact) - 1, *rng.integers(len(intact), size=30)}:
            path.write_bytes(intact[:offset])
            assert store.read("good") is None
        for _ in range(50):
            damage(path, rng, "flip")
            assert store.read("good") in (None, record)
            if suffix == ".npy":  # its checksum is of the file's bytes
                assert store.read("good") is None
            path.write_bytes(intact)
    legacy = store.record_path("legacy")  # pdegran 0.2: no checksum, run again
    legacy.write_text(json.dumps(record))
    assert store.read("legacy") is None
    assert store.keys() == ["good", "legacy"]
    assert store.records() == [record]


@pytest.mark.slow
def test_damaged_points_are_computed_again_on_resume(
    damage, undisturbed_sweep, undisturbed, dask_client, tmp_path, rng, capsys
):
    """Records and states of a finished sweep cut or flipped at random offsets:
    --resume computes those points again (their neighbours are kept) and ends with
    the undisturbed sweep's files."""
    out = tmp_path / "damaged"
    shutil.copytree(undisturbed_sweep, out)
    (out / "points.csv").unlink()
    states = sorted((out / "points").glob("*.npy"))
    plain = sorted((out / "points").glob("*.json"))
    damaged = [states[1], states[-1], plain[0], plain[5]]
    for path, how in zip(damaged, ["cut", "flip", "cut", "flip"], strict=True):
        damage(path, rng, how)
    argv = ["sweep", *TINY, "--out", str(out), "--resume"]
    capsys.readouterr()
    assert main([*argv, "--scheduler", dask_client.scheduler.address]) == 0
    computed = int(capsys.readouterr().out.split("\n")[-2].split()[0])
    assert 4 <= computed < len(plain) // 2
    assert sweep_files(out) == undisturbed
