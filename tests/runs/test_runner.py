"""Scene runs that survive a kill: resumed runs end exactly as unbroken ones."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pde
import pytest

from pdegran.cli import main
from pdegran.trackers.checkpoint import read_checkpoint, saved_checkpoints

ARGV = ["hexagons", "--steps", "40", "--size", "32", "--set", "radius=3"]
ARGV += ["--no-progress", "--write-every-frame"]  # kills come at chosen writes

KILLER = """
import os, signal, sys
from pdegran.cli import main
from pdegran.trackers.checkpoint import read_checkpoint, saved_checkpoints

target, count, when = sys.argv[1], int(sys.argv[2]), sys.argv[3]
replace, calls = os.replace, []


def replace_then_die(src, dst):
    hit = os.path.basename(dst) == target and len(calls) == count - 1
    if os.path.basename(dst) == target:
        calls.append(dst)
    if hit and when == "before":  # the new file is written, not yet in place
        os.kill(os.getpid(), signal.SIGKILL)
    replace(src, dst)
    if hit and when == "after":
        os.kill(os.getpid(), signal.SIGKILL)


os.replace = replace_then_die
sys.exit(main(sys.argv[4:]))
"""


def run(out, *extra):
    """``pdegran run`` of the small hexagon run into `out`."""
    assert main(["run", *ARGV, "--out", str(out), *extra]) == 0


def assert_same_results(out, reference):
    """Same frames, times, tracker series, settings and summary (but runtime)."""
    with (
        pde.FileStorage(out / "trajectory.h5", write_mode="read_only") as mine,
        pde.FileStorage(reference / "trajectory.h5", write_mode="read_only") as ref,
    ):
        np.testing.assert_array_equal(mine.times[:], ref.times[:])
        np.testing.assert_array_equal(mine.data[:], ref.data[:])
        assert mine.info["solver"]["steps"] == ref.info["solver"]["steps"] == 40
    summaries = []
    for folder in (out, reference):
        summary = json.loads((folder / "summary.json").read_text())
        assert summary.pop("runtime_s") > 0
        assert set(summary.pop("profiler")) == {"solver", "tracker"}
        summaries.append(summary)
    assert summaries[0] == summaries[1]
    for name in ("pattern.json", "run.json"):
        assert (out / name).read_text() == (reference / name).read_text()
    assert not (out / "checkpoint").exists()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The unbroken run."""
    out = tmp_path_factory.mktemp("unbroken") / "hex"
    run(out)
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("target", "count", "when", "t_saved"),
    [
        ("state.npz", 15, "after", 14),  # just after a checkpoint
        ("trajectory.h5", 20, "before", 18),  # while a frame is written
        ("state.npz", 25, "before", 23),  # while a checkpoint is written
    ],
)
def test_run_killed_with_sigkill_resumes_exactly(
    tmp_path, reference, target, count, when, t_saved
):
    """A SIGKILL at a chosen moment; --resume ends as the unbroken run."""
    out = tmp_path / "hex"
    argv = [target, str(count), when, "run", *ARGV, "--out", str(out)]
    killed = subprocess.run(
        [sys.executable, "-c", KILLER, *argv], capture_output=True, timeout=300
    )
    assert killed.returncode == -9
    with pde.FileStorage(out / "trajectory.h5", write_mode="read_only") as stored:
        assert len(stored) >= t_saved  # every frame before the kill reads back
        np.testing.assert_array_equal(stored.times, np.arange(len(stored)))
    assert not (out / "summary.json").exists()
    last = saved_checkpoints(out / "checkpoint")[0]
    writing = (target, when) == ("state.npz", "before")  # the last one is lost
    assert last.name == ("previous.npz" if writing else "state.npz")
    assert read_checkpoint(last.parent, name=last.name).t == t_saved
    run(out, "--resume")
    assert_same_results(out, reference)


@pytest.mark.parametrize("stage", ["first checkpoint", "summary"])
def test_resume_after_failing_before_anything_saved_or_at_the_end(
    tmp_path, reference, monkeypatch, stage
):
    """Nothing saved yet: --resume starts the run; results lost: they are redone."""
    import pdegran.runs.directory
    import pdegran.trackers.checkpoint

    def fail(*args, **kwargs):
        raise OSError(stage)

    module, name = {
        "first checkpoint": (pdegran.trackers.checkpoint, "write_npz"),
        "summary": (pdegran.runs.directory, "write_json"),
    }[stage]
    out = tmp_path / "hex"
    with monkeypatch.context() as patch:
        if stage == "summary":  # run.json is written with it too: fail the second
            original = module.write_json
            calls = iter([original])
            patch.setattr(module, name, lambda *a: next(calls, fail)(*a))
        else:
            patch.setattr(module, name, fail)
        with pytest.raises(OSError, match=stage):
            run(out)
    assert (out / "run.json").exists()
    assert not (out / "summary.json").exists()
    run(out, "--resume")
    assert_same_results(out, reference)


def test_resume_of_a_finished_run_changes_nothing(reference, capsys):
    """--resume on a finished run prints its result and writes nothing."""
    before = {p: p.stat().st_mtime_ns for p in reference.rglob("*")}
    run(reference, "--resume")
    assert "results in" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in reference.rglob("*")} == before


def test_overwrite_replaces_every_file_of_the_earlier_run(tmp_path):
    """--overwrite removes what the earlier run wrote, e.g. its tracker series."""
    out = tmp_path / "hex"
    run(out, "--steps", "4")
    (out / "notes.txt").write_text("mine")  # not a run file: kept
    squares = ["run", "squares", "--size", "32", "--steps", "4", "--no-progress"]
    assert main([*squares, "--out", str(out), "--overwrite"]) == 0
    assert not (out / "pattern.json").exists()  # the hexagon run's tracker
    assert (out / "mobility.json").exists()
    assert (out / "notes.txt").read_text() == "mine"
    assert json.loads((out / "summary.json").read_text())["scene"] == "squares"
    assert os.listdir(out / "..") == ["hex"]


def test_scene_tracker_without_checkpoint_support_runs_without_checkpoints(
    tmp_path, monkeypatch, caplog
):
    """A tracker a checkpoint cannot restore: the run works, says it is not
    resumable and saves no checkpoint (so --resume would start it anew)."""
    import dataclasses

    import pdegran.trackers.checkpoint
    from pdegran.runs import run_scene
    from pdegran.scenes import get_scene

    saved = []
    tracker = pdegran.trackers.checkpoint.CheckpointTracker
    monkeypatch.setattr(tracker, "_write", lambda *a: saved.append(a))
    scene = dataclasses.replace(
        get_scene("squares"), trackers=("mobility", "steady_state"), size=32, steps=4
    )
    summary = run_scene(scene, tmp_path / "out", progress=False)
    assert summary["steps"] == 4
    assert "cannot be resumed" in caplog.text
    assert "SteadyStateTracker" in caplog.text
    assert saved == []
    assert (tmp_path / "out" / "mobility.json").exists()
