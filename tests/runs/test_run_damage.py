"""Runs whose files were damaged (cut at a random offset, a byte flipped), resumed:
the damage is found, the run falls back to the checkpoint before or is refused with
one line naming the file; it never continues from damaged data."""

from __future__ import annotations

import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
from run_outputs import results as frames

from pdegran.cli import main

ARGV = ["run", "hexagons", "--steps", "40", "--size", "32", "--set", "radius=3"]
ARGV += ["--no-progress", "--write-every-frame"]  # kills come at chosen writes

KILLER = """
import os, signal, sys
from pdegran.cli import main

count, replace, calls = int(sys.argv[1]), os.replace, []


def replace_then_die(src, dst):
    replace(src, dst)
    if os.path.basename(dst) == "state.npz":
        calls.append(dst)
        if len(calls) == count:  # the count-th checkpoint is written
            os.kill(os.getpid(), signal.SIGKILL)


os.replace = replace_then_die
sys.exit(main(sys.argv[2:]))
"""


@pytest.fixture(scope="module")
def unbroken(tmp_path_factory):
    """The results of the run without interruption."""
    out = tmp_path_factory.mktemp("unbroken") / "hex"
    assert main([*ARGV, "--out", str(out)]) == 0
    return frames(out)


def killed_run(out, *extra: str):
    """The run killed with SIGKILL just after its 25th checkpoint (t = 24)."""
    argv = [sys.executable, "-c", KILLER, "25", *ARGV, "--out", str(out), *extra]
    assert subprocess.run(argv, capture_output=True, timeout=300).returncode == -9
    saved = {p.name for p in (out / "checkpoint").glob("*.npz")}
    assert saved >= {"state.npz", "previous.npz"}
    return out


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """The run killed after its 25th checkpoint."""
    return killed_run(tmp_path_factory.mktemp("killed") / "hex")


@pytest.fixture(scope="module")
def killed_movie(tmp_path_factory):
    """The run with a movie (whose frames the checkpoints save) killed after its
    25th checkpoint."""
    return killed_run(tmp_path_factory.mktemp("killed") / "hex", "--movie")


def resume(out, capsys, *extra: str) -> tuple[int, str]:
    """``pdegran run --resume`` in `out`: the exit status and stderr."""
    capsys.readouterr()
    try:
        status = main([*ARGV, "--out", str(out), "--resume", *extra])
    except SystemExit as stop:
        status = stop.code
    return status, capsys.readouterr().err


def assert_refused(status: int, err: str, name: str) -> None:
    """Exit status 2 and one line that names the damaged file."""
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert f"{name} is damaged" in err


def assert_unbroken(out, unbroken) -> None:
    """The results are those of the unbroken run, bit for bit."""
    (t1, d1, s1), (t2, d2, s2) = frames(out), unbroken
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_array_equal(d1, d2)
    assert s1 == s2


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("how", ["cut", "flip"])
def test_a_damaged_last_checkpoint_falls_back_to_the_one_before(
    damage, killed, unbroken, tmp_path, capsys, caplog, how, seed
):
    """state.npz cut or flipped: the run resumes from previous.npz and ends as the
    unbroken run."""
    out = tmp_path / "hex"
    shutil.copytree(killed, out)
    damage(out / "checkpoint" / "state.npz", np.random.default_rng(seed), how)
    status, err = resume(out, capsys)
    assert status == 0, err
    assert "state.npz is damaged" in caplog.text  # said, as a warning
    assert "resuming from the checkpoint before" in caplog.text
    assert_unbroken(out, unbroken)


@pytest.mark.slow
def test_both_checkpoints_damaged_is_refused(damage, killed, tmp_path, capsys, rng):
    """state.npz and previous.npz damaged: refused with one line naming them."""
    out = tmp_path / "hex"
    shutil.copytree(killed, out)
    damage(out / "checkpoint" / "state.npz", rng, "cut")
    damage(out / "checkpoint" / "previous.npz", rng, "flip")
    status, err = resume(out, capsys)
    assert_refused(status, err, "state.npz")
    assert "previous.npz is damaged" in err
    assert not (out / "summary.json").exists()


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("how", ["cut", "flip"])
def test_a_damaged_trajectory_is_found(
    damage, killed, unbroken, tmp_path, capsys, how, seed
):
    """trajectory.h5 cut or flipped at a random offset: refused with one line naming
    it, or (where the damage hit bytes that hold no frame, or frames after the
    checkpoint before) resumed to the unbroken run's results."""
    out = tmp_path / "hex"
    shutil.copytree(killed, out)
    damage(out / "trajectory.h5", np.random.default_rng(seed), how)
    status, err = resume(out, capsys)
    if status == 0:
        assert how == "flip"  # a cut file never reads
        assert_unbroken(out, unbroken)
    else:
        assert_refused(status, err, "trajectory.h5")


@pytest.mark.slow
@pytest.mark.parametrize("how", ["cut", "flip"])
def test_damaged_saved_frames_are_found(
    damage, killed_movie, unbroken, tmp_path, capsys, caplog, how, rng
):
    """A file of saved frames cut or flipped: the checkpoint that needs it is not
    taken; resumed from one that does not, or refused naming the file."""
    out = tmp_path / "hex"
    shutil.copytree(killed_movie, out)
    saved = sorted((out / "checkpoint").glob("frames-*.npz"), key=_saved_at)
    damage(saved[-1], rng, how)  # only the last checkpoint lists the newest
    status, err = resume(out, capsys, "--movie")
    assert status == 0, err
    assert f"{saved[-1].name} is damaged" in caplog.text
    assert_unbroken(out, unbroken)
    assert (out / "movie.mp4").stat().st_size > 0
    damaged = tmp_path / "older"
    shutil.copytree(killed_movie, damaged)
    damage(damaged / "checkpoint" / saved[0].name, rng, how)  # both list it
    status, err = resume(damaged, capsys, "--movie")
    assert_refused(status, err, saved[0].name)


def _saved_at(path) -> float:
    """The time of the checkpoint that saved a file of frames first."""
    return float(path.stem.rsplit("-at-", 1)[1])


@pytest.mark.slow
def test_a_damaged_summary_is_named(damage, unbroken, tmp_path, capsys, rng):
    """A finished run whose summary.json is cut: --resume refuses, naming it."""
    out = tmp_path / "hex"
    assert main([*ARGV, "--out", str(out)]) == 0
    damage(out / "summary.json", rng, "cut")
    status, err = resume(out, capsys)
    assert_refused(status, err, "summary.json")
    assert "--overwrite" in err


@pytest.mark.slow
def test_a_changed_frame_only_the_last_checkpoint_needs_falls_back(
    killed, unbroken, tmp_path, capsys, caplog
):
    """The trajectory's frame 23 changed (HDF5 still reads it): the last checkpoint
    (24 frames) is not taken, the one before (23 frames) is, the trajectory is kept
    and cut to its frames, and the run ends as the unbroken one."""
    out = tmp_path / "hex"
    shutil.copytree(killed, out)
    with h5py.File(out / "trajectory.h5", "a") as hdf:
        assert len(hdf["data"]) >= 24
        hdf["data"][23] = hdf["data"][23] * 1.5
    status, err = resume(out, capsys)
    assert status == 0, err
    assert "trajectory.h5 is damaged" in caplog.text
    assert not (out / "checkpoint").exists()
    assert_unbroken(out, unbroken)
