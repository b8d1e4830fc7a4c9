"""Studies run as their users run them: ``python studies/<name>/run.py ...``."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

STUDIES = Path(__file__).parents[2] / "studies"


def _env() -> dict[str, str]:
    """The environment of a study: no display, one numba thread in the client."""
    return os.environ | {"MPLBACKEND": "agg", "NUMBA_NUM_THREADS": "1"}


@pytest.fixture
def run_study():
    """Run a study's script with arguments; return the finished process."""

    def run(name: str, *args, check: bool = True) -> subprocess.CompletedProcess:
        done = subprocess.run(
            [sys.executable, str(STUDIES / name / "run.py"), *map(str, args)],
            capture_output=True,
            text=True,
            env=_env(),
            timeout=600,
            check=False,
        )
        if check:
            assert done.returncode == 0, done.stderr[-3000:]
        return done

    return run


@pytest.fixture
def study_python():
    """Run Python code in a study's folder (its modules import by name, as its
    script imports them); the code's asserts decide."""

    def run(name: str, code: str) -> str:
        done = subprocess.run(
            [sys.executable, "-c", textwrap.dedent(code)],
            cwd=STUDIES / name,
            capture_output=True,
            text=True,
            env=_env(),
            timeout=300,
            check=False,
        )
        assert done.returncode == 0, done.stderr[-3000:]
        return done.stdout

    return run


@pytest.fixture
def tree():
    """Every file below a folder (but those named in `skip`) with its content and
    modification time."""

    def files(folder: Path, *, skip: tuple[str, ...] = ()) -> dict[str, tuple]:
        return {
            str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name not in skip
        }

    return files
