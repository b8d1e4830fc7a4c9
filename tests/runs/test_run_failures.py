"""Runs that meet a full disk or a second writer: refused or stopped, nothing lost."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time

import numpy as np
import pde
import pytest
from run_outputs import results

from pdegran.core.io import DirectoryBusyError, DirectoryLock
from pdegran.runs.directory import SUMMARY

RUN = [sys.executable, "-m", "pdegran", "run", "hexagons", "--no-progress"]
SMALL = ["--size", "32", "--steps", "60"]


def pdegran_run(out, *args, limit: int | None = None, **kwargs):
    """`pdegran run` in a process of its own, optionally under a file-size limit."""

    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run(
        [*RUN, *SMALL, "--out", str(out), *args],
        capture_output=True,
        text=True,
        preexec_fn=set_limit if limit else None,
        env=os.environ | {"MPLBACKEND": "agg", "NUMBA_NUM_THREADS": "1"},
        timeout=600,
        **kwargs,
    )


@pytest.mark.slow
def test_a_full_disk_stops_the_run_with_one_line_and_resume_finishes_it(tmp_path):
    """Under a file-size limit the run stops (status 74) naming the file; the frames
    written before stay readable, and --resume without the limit ends as an unbroken
    run does, bit for bit."""
    out, unbroken = tmp_path / "full", tmp_path / "unbroken"
    stopped = pdegran_run(out, limit=40_000)
    assert stopped.returncode == 74, stopped.stderr
    lines = stopped.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "File too large" in lines[0]
    assert "cannot write" in lines[0]
    assert str(out) in lines[0]
    with pde.FileStorage(out / "trajectory.h5", write_mode="read_only") as stored:
        assert 1 <= len(stored) < 60  # complete and readable, as far as it got
    assert not (out / SUMMARY).exists()
    assert pdegran_run(out, "--resume").returncode == 0
    assert pdegran_run(unbroken).returncode == 0
    (t1, d1, s1), (t2, d2, s2) = results(out), results(unbroken)
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_array_equal(d1, d2)
    assert s1 == s2


def test_a_second_lock_on_a_directory_is_refused_at_once(tmp_path):
    """Two locks of one directory: the second is refused; after the first is
    released, it is free again; locking writes nothing."""
    first = DirectoryLock(tmp_path)
    first.acquire()
    try:
        with pytest.raises(DirectoryBusyError, match="written by another process"):
            DirectoryLock(tmp_path).acquire()
    finally:
        first.release()
    with DirectoryLock(tmp_path):
        pass
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_a_second_writer_is_refused_and_a_killed_writers_lock_is_taken_over(tmp_path):
    """While a run writes a directory, another `pdegran run` there is refused with one
    line and status 2, with --resume and --overwrite too, and the first goes on; once
    the first is killed, its lock is free and the next run takes the directory."""
    out = tmp_path / "run"
    first = subprocess.Popen(
        [*RUN, "--size", "32", "--steps", "100000", "--out", str(out)],
        env=os.environ | {"MPLBACKEND": "agg", "NUMBA_NUM_THREADS": "1"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 300
        while not (out / "trajectory.h5").is_file():  # it holds the lock and writes
            assert first.poll() is None, "the first run ended early"
            assert time.monotonic() < deadline
            time.sleep(0.05)
        for extra in ([], ["--resume"], ["--overwrite"]):
            second = pdegran_run(out, *extra)
            assert second.returncode == 2, second.stderr
            assert second.stderr.count("\n") == 1
            assert "is being written by another process" in second.stderr
        assert first.poll() is None  # undisturbed
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    with DirectoryLock(out):  # the dead process's lock is free
        pass
    replaced = pdegran_run(out, "--overwrite")  # and the next run takes it over
    assert replaced.returncode == 0, replaced.stderr
    assert json.loads((out / SUMMARY).read_text())["steps"] == 60
