"""``pdegran sweep`` end to end on a shared Dask cluster: files, resume, refusals."""

from __future__ import annotations

import csv
import json
import signal

import pytest

from pdegran.cli import main

# a tiny dense sweep: 32^2 (R = 4), two epsilons, five alphas, 60 steps per point
TINY = [
    "--eps=-2:2:2",
    "--alpha=2:10:2",
    "--steps",
    "60",
    "--size",
    "32",
    "--set",
    "radius=4",
    "--no-progress",
    "--no-refine",  # the tests below count the points of the dense scan
]
RESULTS = ("points.csv", "transitions.csv")


def _sweep(out, client, *extra):
    """Run the tiny sweep through the command line on the shared cluster."""
    argv = ["sweep", *TINY, "--out", str(out), "--scheduler", client.scheduler.address]
    return main([*argv, *extra])


@pytest.fixture(scope="module")
def finished(tmp_path_factory, dask_client):
    """The tiny sweep, run once without interruption."""
    out = tmp_path_factory.mktemp("sweep") / "tiny"
    assert _sweep(out, dask_client) == 0
    return out


def test_workers_run_numba_single_threaded(dask_client):
    """The local cluster sets NUMBA_NUM_THREADS=1 before its workers start."""
    import numba

    threads = dask_client.run(lambda: numba.config.NUMBA_NUM_THREADS)
    assert set(threads.values()) == {1}
    assert len(threads) == 2


def test_tiny_sweep_writes_every_file(finished):
    """Settings, one record per point, both tables and the figure."""
    settings = json.loads((finished / "sweep.json").read_text())
    assert settings["sweep"]["epsilons"] == [-2.0, 2.0]
    assert settings["sweep"]["radius"] == 4
    with open(finished / "points.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == [
        "epsilon",
        "alpha",
        "direction",
        "kind",
        "phase",
        "amplitude",
        "wavelength",
        "case2_fraction",
        "settled",
        "steps",
    ]
    up = [r for r in rows if r["direction"] == "up"]
    assert len(up) == 10  # every up point runs
    assert all(int(r["steps"]) == 60 for r in up if r["kind"] == "flat")
    records = sorted((finished / "points").glob("*.json"))
    assert len(records) == len(rows)
    for r in rows:  # a down ramp ends at its first flat point
        if r["direction"] == "down" and r["kind"] == "flat":
            lower = [
                s
                for s in rows
                if s["direction"] == "down"
                and s["epsilon"] == r["epsilon"]
                and float(s["alpha"]) < float(r["alpha"])
            ]
            assert not lower
    with open(finished / "transitions.csv") as f:
        transitions = list(csv.DictReader(f))
    assert list(transitions[0]) == ["epsilon", "transition", "alpha_low", "alpha_high"]
    assert {t["transition"] for t in transitions} >= {"onset", "extinction"}
    for t in transitions:
        if t["alpha_low"] and t["alpha_high"]:
            assert float(t["alpha_low"]) < float(t["alpha_high"])
    assert (finished / "phase_diagram.png").stat().st_size > 10_000
    patterned = [r for r in rows if r["kind"] != "flat"]
    assert patterned  # the range reaches the onset at eps = -2
    top = max(float(r["alpha"]) for r in rows)
    carried = [
        r
        for r in rows  # the states carried on: patterns, and each up ramp's top
        if r["kind"] != "flat" or (r["direction"] == "up" and float(r["alpha"]) == top)
    ]
    assert len(list((finished / "points").glob("*.npy"))) == len(carried)


def test_finished_sweep_resumed_simulates_nothing(finished, dask_client, capsys):
    """--resume on a finished sweep: no point runs, the tables stay the same."""
    before = {p: p.stat().st_mtime_ns for p in (finished / "points").iterdir()}
    tables = {name: (finished / name).read_bytes() for name in RESULTS}
    capsys.readouterr()
    assert _sweep(finished, dask_client, "--resume") == 0
    assert "0 points computed" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in (finished / "points").iterdir()} == before
    for name, text in tables.items():
        assert (finished / name).read_bytes() == text


@pytest.mark.slow
def test_sigkilled_sweep_resumes_to_the_same_tables(
    finished, dask_client, tmp_path, killed_cli
):
    """Killed with SIGKILL just after its third point is written, then resumed:
    byte-identical CSV files, and the points finished before the kill are not
    recomputed."""
    out = tmp_path / "killed"
    address = dask_client.scheduler.address
    argv = ["sweep", *TINY, "--out", str(out), "--scheduler", address]
    killed = killed_cli(3, argv)
    assert killed.returncode == -signal.SIGKILL, killed.stderr.decode()[-2000:]
    done = {p: p.stat().st_mtime_ns for p in out.glob("points/*.json")}
    assert len(done) == 3
    assert len(done) < len(list((finished / "points").glob("*.json")))
    assert not (out / "points.csv").exists()
    assert _sweep(out, dask_client, "--resume") == 0
    for path, mtime in done.items():
        assert path.stat().st_mtime_ns == mtime
    for name in RESULTS:
        assert (out / name).read_bytes() == (finished / name).read_bytes()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--eps=1:0:1"], "start = stop"),
        (["--eps=0:1:0"], "positive integer"),
        (["--eps=0:1:2.5"], "whole number"),
        (["--eps=a:1:2"], "expected numbers"),
        (["--alpha=0:1:0.1"], "alpha start must be > 0"),
        (["--alpha=2:1:0.1"], "alpha stop must be >= 2"),
        (["--alpha=1:2:0"], "alpha step must be > 0"),
        (["--alpha=1:2"], "START:STOP:STEP"),
        (["--steps", "0"], "positive integer"),
        (["--size", "8"], "does not fit the grid"),
        (["--eps=-400:-400:1"], "epsilon is too negative"),
        (["--set", "foo=1"], "Unknown parameter 'foo'"),
        (["--set", "conditions.1.foo=1"], "Unknown condition field 'foo'"),
        (["--set", "c=-1"], "c must be >= 0"),
        (["--resume", "--overwrite"], "not allowed with"),
    ],
)
def test_bad_arguments_exit_2_before_writing(tmp_path, capsys, argv, message):
    """One line on stderr, status 2, no output directory."""
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["sweep", *argv, "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err
    assert len(err.splitlines()) == 1
    assert not out.exists()


def test_foreign_directories_are_refused(finished, tmp_path, capsys):
    """Another sweep (without --resume, or with other settings) and a directory of
    other files get status 2 and stay as they were."""
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    cases = [
        ([*TINY, "--out", str(finished)], "pass --resume"),
        ([*TINY, "--out", str(finished), "--resume", "--seed", "1"], "(seed)"),
        ([*TINY, "--out", str(other), "--overwrite"], "holds no sweep"),
    ]
    before = (finished / "sweep.json").read_text()
    for argv, message in cases:
        with pytest.raises(SystemExit) as exc:
            main(["sweep", *argv])
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip()
        assert message in err
        assert len(err.splitlines()) == 1
    assert (finished / "sweep.json").read_text() == before
    assert [p.name for p in other.iterdir()] == ["notes.txt"]


def test_help_documents_the_defaults(capsys):
    """--help names the Fig. 4 defaults."""
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = capsys.readouterr().out
    for default in ("-3:3:7", "0.1:12:0.1", "300", "128"):
        assert default in text
