"""One Dask cluster for all sweep tests (starting one costs seconds), and a client
process killed for real."""

from __future__ import annotations

import subprocess
import sys

import pytest

KILLER = """
import os, pathlib, signal, sys
from pdegran.cli import main

count, replace, records = int(sys.argv[1]), os.replace, []


def replace_then_die(src, dst):
    replace(src, dst)
    dst = pathlib.Path(dst)
    if dst.parent.name == "points" and dst.suffix == ".json":
        records.append(dst)
        if len(records) == count:  # the count-th point is written: die
            os.kill(os.getpid(), signal.SIGKILL)


os.replace = replace_then_die
sys.exit(main(sys.argv[2:]))
"""


@pytest.fixture(scope="session")
def dask_client():
    """A client of a two-worker :func:`~pdegran.sweeps.local_cluster`."""
    from distributed import Client

    from pdegran.sweeps import local_cluster

    with local_cluster(2) as cluster, Client(cluster) as client:
        yield client


@pytest.fixture
def killed_cli():
    """A function running ``pdegran ARGV`` in a new process that kills itself with
    SIGKILL just after it wrote its `count`-th point record."""

    def run(count: int, argv: list[str]) -> subprocess.CompletedProcess:
        command = [sys.executable, "-c", KILLER, str(count), *argv]
        return subprocess.run(command, capture_output=True, timeout=300, check=False)

    return run
