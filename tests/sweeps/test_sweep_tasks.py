"""The resumable task store and the driver of chains of tasks on Dask."""

from __future__ import annotations

import hashlib
import json
import pickle
import signal
import subprocess
import sys

import numpy as np
import pytest

from pdegran.core.io import json_digest
from pdegran.sweeps import (
    PREVIOUS,
    Run,
    SweepSpec,
    Task,
    TaskStore,
    drive,
    ramp_point,
    single,
)
from pdegran.sweeps import tasks as tasks_module
from pdegran.sweeps.tasks import run_tasks

TINY = SweepSpec(
    epsilons=(-3.0, 3.0), alphas=(2.0, 3.0, 4.0), steps=20, size=16, radius=3.0
)


def ramp(spec: SweepSpec, i: int, seen: list):
    """A chain: the up ramp of epsilon `i`, each point from the previous one."""
    previous = None
    for j, alpha in enumerate(spec.alphas):
        previous = yield Task(
            key=f"e{i}-a{j}",
            function=ramp_point,
            args=(spec.to_dict(), spec.epsilons[i], alpha, "up", previous),
            array="state",
            labels={"chain": i},
        )
        seen.append((previous.record, previous.array))


def refuse():
    """A client factory for runs that must submit nothing."""
    pytest.fail("a finished task was submitted")


def test_store_writes_array_then_record(tmp_path):
    """A record marks a finished task; its array reads back; nan is refused."""
    store = TaskStore(tmp_path / "tasks")
    assert store.read("a") is None
    assert not store.done("a")
    store.write("b", {"x": 1.5}, np.arange(4.0))
    store.write("a", {"x": None})
    assert store.keys() == ["a", "b"]
    assert store.records() == [{"x": None}, {"x": 1.5}]
    np.testing.assert_array_equal(store.read_array("b"), np.arange(4.0))
    assert store.read_array("a") is None
    written = json.loads((tmp_path / "tasks" / "b.json").read_text())
    assert written == {"x": 1.5, "sha256": written["sha256"]}  # and its checksums
    npy = hashlib.sha256((tmp_path / "tasks" / "b.npy").read_bytes()).hexdigest()
    assert written["sha256"] == {"record": json_digest({"x": 1.5}), "array": npy}
    with pytest.raises(ValueError, match="JSON compliant"):
        store.write("c", {"x": float("nan")})
    assert not store.done("c")
    assert sorted(p.name for p in (tmp_path / "tasks").iterdir()) == [
        "a.json",
        "b.json",
        "b.npy",
    ]


def test_chains_run_and_resume_without_submitting(tmp_path, dask_client):
    """Each chain gets its results in order; run again, every task is read from the
    store (nothing is submitted) and the chains get the same records and arrays."""
    store = TaskStore(tmp_path)
    first: list[list] = [[], []]
    ran = drive([ramp(TINY, i, first[i]) for i in (0, 1)], store, dask_client)
    assert ran == 6
    assert [len(seen) for seen in first] == [3, 3]
    assert [record["alpha"] for record, _ in first[0]] == [2.0, 3.0, 4.0]
    assert all(record["chain"] == 0 for record, _ in first[0])
    again: list[list] = [[], []]
    assert drive([ramp(TINY, i, again[i]) for i in (0, 1)], store, refuse) == 0
    for mine, theirs in zip(first, again, strict=True):
        for (r1, a1), (r2, a2) in zip(mine, theirs, strict=True):
            assert r1 == r2
            np.testing.assert_array_equal(a1, a2)
    assert len(store.keys()) == 6


def test_chains_asking_for_one_task_share_its_run(tmp_path, dask_client):
    """Two chains asking for the same key: one run, written with the first chain's
    labels, each chain getting the record with its own."""
    store = TaskStore(tmp_path)
    got = []

    def chain(label):
        task = Task(
            "same", ramp_point, (TINY.to_dict(), -3.0, 2.0, "up", None), labels=label
        )
        got.append((yield task).record["who"])

    assert drive([chain({"who": 1}), chain({"who": 2})], store, dask_client) == 1
    assert got == [1, 2]
    assert store.read("same")["who"] == 1
    assert drive([single(Task("same", ramp_point))], store, refuse) == 0


def up_run(spec: SweepSpec, i: int, *, until=None) -> Run:
    """The up ramp of epsilon `i` as a run (the keys and labels of :func:`ramp`)."""
    tasks = (
        Task(
            key=f"e{i}-a{j}",
            function=ramp_point,
            args=(spec.to_dict(), spec.epsilons[i], alpha, "up", PREVIOUS),
            array="state",
            labels={"chain": i},
        )
        for j, alpha in enumerate(spec.alphas)
    )
    return Run(tuple(tasks), until=until)


def run_chain(run: Run, got: list):
    """A chain of one run, which puts the results it gets into `got`."""
    got.extend((yield run))


def past_three(record) -> bool:
    """A run's end: the first point at alpha 3 or more."""
    return record["alpha"] >= 3.0


def test_previous_pickles_as_itself():
    """PREVIOUS is one object, also after a trip to a worker."""
    assert pickle.loads(pickle.dumps(PREVIOUS)) is PREVIOUS
    assert repr(PREVIOUS) == "PREVIOUS"


def test_run_gives_what_single_tasks_give(tmp_path, dask_client):
    """A run of a ramp's points (each from the one before) writes the same files as
    the chain of single tasks, and its chain gets all results in order."""
    singles, runs = TaskStore(tmp_path / "singles"), TaskStore(tmp_path / "runs")
    seen: list = []
    assert drive([ramp(TINY, i, seen) for i in (0, 1)], singles, dask_client) == 6
    got: list[list] = [[], []]
    chains = [run_chain(up_run(TINY, i), got[i]) for i in (0, 1)]
    assert drive(chains, runs, dask_client) == 6
    assert [[r.record["alpha"] for r in results] for results in got] == [
        [2.0, 3.0, 4.0]
    ] * 2
    by_point = {(record["chain"], record["alpha"]): array for record, array in seen}
    for result in got[0] + got[1]:
        record = result.record
        np.testing.assert_array_equal(
            result.array, by_point[record["chain"], record["alpha"]]
        )
    names = sorted(p.name for p in singles.path.iterdir())
    assert sorted(p.name for p in runs.path.iterdir()) == names
    for name in names:
        assert (runs.path / name).read_bytes() == (singles.path / name).read_bytes()


def test_run_ends_after_until_and_resumes(tmp_path, dask_client):
    """A run ends after the first record `until` accepts; resumed, it reads what
    the store holds and computes only the tasks after it."""
    store = TaskStore(tmp_path)
    got: list = []
    assert (
        drive([run_chain(up_run(TINY, 0, until=past_three), got)], store, dask_client)
        == 2
    )
    assert [r.record["alpha"] for r in got] == [2.0, 3.0]
    assert store.keys() == ["e0-a0", "e0-a1"]
    full = TaskStore(tmp_path / "full")
    assert drive([run_chain(up_run(TINY, 0), [])], full, dask_client) == 3
    (full.path / "e0-a2.json").unlink()  # a client killed before the last record
    again: list = []
    assert drive([run_chain(up_run(TINY, 0), again)], full, dask_client) == 1
    assert [r.record["alpha"] for r in again] == [2.0, 3.0, 4.0]
    assert drive([run_chain(up_run(TINY, 0), [])], full, refuse) == 0


def test_run_goes_on_where_its_time_is_up(tmp_path, dask_client, monkeypatch):
    """With no time per Dask task, each task of a run is a Dask task of its own,
    and the files are those of a run in one piece."""
    from distributed import get_task_stream

    calls = [(ramp_point, task.args) for task in up_run(TINY, 1).tasks]
    assert len(run_tasks(calls, None, None, 0.0)) == 1
    assert len(run_tasks(calls, None, None, 60.0)) == 3
    whole, pieces = TaskStore(tmp_path / "whole"), TaskStore(tmp_path / "pieces")
    with get_task_stream(dask_client) as stream:
        assert drive([run_chain(up_run(TINY, 1), [])], whole, dask_client) == 3
    assert len(stream.data) == 1
    monkeypatch.setattr(tasks_module, "RUN_SECONDS", 0.0)
    with get_task_stream(dask_client) as stream:
        assert drive([run_chain(up_run(TINY, 1), [])], pieces, dask_client) == 3
    assert len(stream.data) == 3
    for name in sorted(p.name for p in whole.path.iterdir()):
        assert (pieces.path / name).read_bytes() == (whole.path / name).read_bytes()


def test_failing_task_raises_and_writes_nothing(tmp_path, dask_client):
    """A task's error reaches the caller; the store holds no record of it."""
    store = TaskStore(tmp_path)
    task = Task("bad", ramp_point, (TINY.to_dict(), -3.0, 2.0, "sideways", None))
    with pytest.raises(ValueError, match="direction must be"):
        drive([single(task)], store, dask_client)
    assert not store.done("bad")


SCRIPT = """
import os, pathlib, signal, sys

from distributed import Client

from pdegran.sweeps import SweepSpec, Task, TaskStore, drive, ramp_point

out, kill_after = pathlib.Path(sys.argv[1]), int(sys.argv[2])
replace, written = os.replace, []


def replace_then_die(src, dst):
    replace(src, dst)
    if str(dst).endswith(".json"):
        written.append(dst)
        if len(written) == kill_after:
            os.kill(os.getpid(), signal.SIGKILL)


def ramp(spec, i):
    previous = None
    for j, alpha in enumerate(spec.alphas):
        previous = yield Task(
            key=f"e{i}-a{j}",
            function=ramp_point,
            args=(spec.to_dict(), spec.epsilons[i], alpha, "up", previous),
            array="state",
        )


if __name__ == "__main__":
    os.replace = replace_then_die
    spec = SweepSpec.from_dict(%s)
    with Client(processes=False, n_workers=1, threads_per_worker=2,
                dashboard_address=":0") as client:
        print(drive([ramp(spec, i) for i in (0, 1)], TaskStore(out), client))
"""


def _drive(tmp_path, out, kill_after: int) -> subprocess.CompletedProcess:
    """Run the script's two chains into `out`, killed after `kill_after` records."""
    script = tmp_path / "chains.py"
    script.write_text(SCRIPT % repr(TINY.to_dict()))
    return subprocess.run(
        [sys.executable, str(script), str(out), str(kill_after)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


@pytest.mark.slow
def test_killed_client_resumes_to_identical_files(tmp_path):
    """A client killed with SIGKILL after its second record, then run again: it
    computes only the four missing tasks, and every file is as in an unbroken run."""
    unbroken = _drive(tmp_path, tmp_path / "unbroken", 0)
    assert unbroken.returncode == 0, unbroken.stderr[-2000:]
    assert unbroken.stdout.split()[-1] == "6"
    out = tmp_path / "killed"
    killed = _drive(tmp_path, out, 2)
    assert killed.returncode == -signal.SIGKILL
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")}
    assert len(before) == 2
    resumed = _drive(tmp_path, out, 0)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert resumed.stdout.split()[-1] == "4"
    for name, mtime in before.items():
        assert (out / name).stat().st_mtime_ns == mtime
    names = sorted(p.name for p in (tmp_path / "unbroken").iterdir())
    assert sorted(p.name for p in out.iterdir()) == names
    for name in names:
        assert (out / name).read_bytes() == (tmp_path / "unbroken" / name).read_bytes()
