"""The command line: each subcommand, its files, and its errors."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pde
import pytest

from pdegran.cli import SWEEP_EPILOG, SWEEP_OPTIONS, main, make_parser, sweep_settable
from pdegran.scenes import (
    CoupledMapScene,
    GranularScene,
    OrderParameterScene,
    get_scene,
    registered_scenes,
)
from pdegran.scenes.listing import WIDTH, grid_text
from pdegran.sweeps import SweepSpec

MODELS = {
    GranularScene: "Ko-Jeong-Moon map",
    CoupledMapScene: "continuum coupled map",
    OrderParameterScene: "order-parameter model",
}


def test_scenes_lists_each_scene_once_under_its_model(capsys):
    """A heading per model, one line per scene (name, figure, shows, grid), every
    line within 100 columns."""
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= WIDTH == 100
    headings = [line for line in lines if line and not line.startswith(" ")]
    assert headings[:3] == list(MODELS.values())
    assert headings[3].startswith("pdegran scenes NAME")
    heading, listed = None, []
    for line in lines:
        if line in MODELS.values():
            heading = line
        elif line.startswith("  "):
            name = line.split()[0]
            scene = get_scene(name)
            assert heading == MODELS[type(scene)]
            assert scene.figure in line
            assert scene.shows in line
            assert line.endswith(grid_text(scene))
            listed.append(name)
    assert sorted(listed) == sorted(registered_scenes())


@pytest.mark.parametrize("name", sorted(registered_scenes()))
def test_scenes_name_describes_the_scene(capsys, name):
    """Description, parameters, expected result, trackers and the command that
    reproduces it, which the parser takes; every line within 100 columns."""
    scene = get_scene(name)
    assert main(["scenes", name]) == 0
    text = capsys.readouterr().out
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= WIDTH
    assert lines[0].startswith(f"{name}: {MODELS[type(scene)]}")
    description = lines[1 : lines.index("")]
    assert " ".join(line.strip() for line in description) == scene.description
    assert f"steps {scene.steps} " in " ".join(text.split())
    assert f"kind {scene.expected} " in " ".join(text.split())
    for tracker in scene.trackers:
        assert f"{tracker} ({tracker}.json)" in text
    command = lines[lines.index("run") + 1].split()
    assert command[:4] == ["pdegran", "run", name, "--out"]
    args = make_parser().parse_args(command[1:])
    assert (args.scene, args.out) == (name, name)


def test_scenes_name_shows_conditions_and_structure(capsys):
    """Each condition by the key that sets it, the oscillons a scene ends with, and
    the parameters of the model and of how the map is computed."""
    assert main(["scenes", "hexagons"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "conditions.0 alpha=5 epsilon=-3 conditions.1 alpha=5 epsilon=3" in text
    for part in (
        "radius 6",
        "diffusion 3.65",
        "c 0.7",
        "disc lattice",
        "dtype float64",
    ):
        assert part in text
    assert main(["scenes", "oscillon-chain"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "3 oscillons (chain)" in text
    assert "it stays for seeds 0, 1, 3 (of 0 to 4)" in text
    assert "initial PatchOf(source=squares, width=4, steps=200, center=cell)" in text
    assert main(["scenes", "dipole"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "2 oscillons (dipole)" in text
    assert "it stays for seeds 0 to 4 (of 0 to 4)" in text
    assert "offsets=((-4.5, 0), (4.5, 0)), phases=(1, -1)," in text
    assert main(["scenes", "ta-oscillon"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "steps 500 units of time" in text
    assert "changes all but solver, backend, initial)" in text


def test_module_entry_point_runs():
    """``python -m pdegran`` is the same command."""
    out = subprocess.run(
        [sys.executable, "-m", "pdegran", "--help"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    assert "epsilon=-3" in out


@pytest.mark.slow
def test_run_writes_results_that_read_back(tmp_path, capsys):
    """HDF5 trajectory, two PNGs, a summary and a movie of one phase."""
    out = tmp_path / "hex"
    argv = [
        "run",
        "hexagons",
        "--steps",
        "40",
        "--size",
        "32",
        "--seed",
        "2",
        "--set",
        "radius=3",
        "--set",
        "conditions.0.epsilon=-2.5",
        "--out",
        str(out),
        "--movie",
        "--no-progress",
    ]
    assert main(argv) == 0
    assert "results in" in capsys.readouterr().out
    storage = pde.FileStorage(out / "trajectory.h5", write_mode="read_only")
    assert storage.times[-1] == 40
    model = storage.info["solver"]["model"]
    assert model["conditions"][0]["epsilon"] == -2.5
    assert model["radius"] == model["conditions"][1]["radius"] == 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 40
    assert [p["t"] for p in summary["phases"]] == [39, 40]
    assert summary["phases"][0]["after"] == {"alpha": 5.0, "epsilon": -2.5}
    assert summary["mass_drift"] < 1e-12
    np.testing.assert_array_equal(storage[-1].data.shape, (32, 32))
    pattern = json.loads((out / "pattern.json").read_text())  # the scene's tracker
    assert pattern["time"][-1] == 40
    for name in ("shadowgraph.png", "perspective.png", "movie.mp4"):
        assert (out / name).stat().st_size > 1000


@pytest.mark.slow
def test_run_of_the_order_parameter_model(tmp_path):
    """The field collection is stored; figures, movie and summary use +-Re psi."""
    out = tmp_path / "ta"
    argv = ["run", "ta-oscillon", "--steps", "100", "--out", str(out), "--movie"]
    assert main([*argv, "--no-progress"]) == 0
    storage = pde.FileStorage(out / "trajectory.h5", write_mode="read_only")
    assert storage[-1].labels == ["Re psi", "Im psi", "rho"]
    summary = json.loads((out / "summary.json").read_text())
    assert [p["t"] for p in summary["phases"]] == [100, 100]
    assert [p["after"] for p in summary["phases"]] == [None, None]
    plus, minus = summary["phases"]
    assert plus["amplitude"] == pytest.approx(minus["amplitude"])
    assert summary["mass_drift"] < 1e-12
    assert summary["case2_fraction"] is None
    # the oscillon formed and drove the grains out from under it
    assert [p["kind"] for p in summary["phases"]] == ["localized", "localized"]
    final = storage[-1]
    centre = np.argmax(np.hypot(final[0].data, final[1].data))
    assert final[2].data.flat[centre] < 0.05  # the layer has rho0 = 1
    assert final[2].data.max() > 1
    for name in ("shadowgraph.png", "perspective.png", "movie.mp4"):
        assert (out / name).stat().st_size > 1000


def test_run_of_the_coupled_map(tmp_path):
    """Both phases are consecutive collisions; the mean is recorded, not enforced."""
    out = tmp_path / "ccm"
    argv = ["run", "ccm-oscillon", "--steps", "20", "--size", "48", "--out", str(out)]
    assert main([*argv, "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [p["t"] for p in summary["phases"]] == [19, 20]
    assert summary["phases"][1]["after"] == {"r": 1.38}
    assert summary["model"]["beta"] == 4.0
    assert summary["mass_drift"] > 1e-6  # the coupled map conserves nothing
    assert (out / "pattern.json").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "no-such-scene"], "Unknown scene"),
        (["run", "squares", "--set", "foo=1"], "Unknown parameter 'foo'"),
        (["run", "squares", "--set", "alpha=-1"], "alpha must be > 0"),
        (["run", "squares", "--set", "alpha"], "expected KEY=VALUE"),
        (["run", "squares", "--set", "alpha=abc"], "must be a number"),
        (["run", "squares", "--steps", "-3"], "positive integer"),
        (["run", "squares", "--size", "8"], "does not fit the grid"),
        (["run", "squares", "--set", "epsilon=-400"], "epsilon is too negative"),
        (["run", "ccm-stripes", "--set", "r=-1"], "r must be > 0"),
        (["run", "squares", "--set", "disc=disk"], "disc must be one of"),
        (["run", "squares", "--set", "dtype=float16"], "float64 or float32"),
        (["run", "squares", "--set", "dtype=garbage"], "float64 or float32"),
        (["run", "squares", "--set", "diffusion_method=fft"], "must be one of"),
        (["run", "squares", "--set", "diffusion_method=euler"], "at least 15"),
        (["run", "squares", "--set", "diffusion_steps=0"], "must be an integer >= 1"),
        (["run", "ta-stripes", "--set", "dt=1"], "above the stability limit"),
        (["run", "ta-stripes", "--set", "conditions.0.r=1"], "Unknown parameter"),
        (["frobnicate"], "invalid choice"),
        (["scenes", "no-such-scene"], "Unknown scene 'no-such-scene'"),
        (["scenes", "squares", "hexagons"], "unrecognized arguments"),
        (["sweep", "--set", "foo=1"], "Unknown parameter 'foo'; known: c, carry_up"),
        (["sweep", "--set", "steps=5"], "Unknown parameter 'steps'"),  # --steps
        (["sweep", "--set", "conditions.x.alpha=1"], "the index of a condition"),
    ],
)
def test_errors_print_one_line_and_exit_2(tmp_path, capsys, argv, message):
    """Bad arguments: one clear line on stderr, status 2, nothing written."""
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out)] if argv[0] in ("run", "sweep") else argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err
    assert len(err.splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("setting", ["r=1e308", "beta=1e308", "r=1e200"])
def test_a_state_beyond_the_float_range_is_one_line(tmp_path, capsys, setting):
    """Settings that pass the bounds but drive the field to overflow stop the run at
    the step where it happens: one line naming the step, status 2, also where numpy
    only warns (its default)."""
    argv = ["run", "ccm-stripes", "--steps", "3", "--size", "24", "--no-progress"]
    with np.errstate(all="warn"), pytest.raises(SystemExit) as exc:
        main([*argv, "--set", setting, "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "In the step n=" in err
    assert "overflow" in err


def test_sweep_settings_are_the_fields_of_the_sweep(capsys):
    """--set takes every field of SweepSpec but those with options of their own and
    the conditions; the help names each of them and each of the options."""
    fields = {f.name for f in dataclasses.fields(SweepSpec)}
    settable = sweep_settable()
    assert set(SWEEP_OPTIONS) <= fields
    assert settable | set(SWEEP_OPTIONS) | {"conditions"} == fields
    assert not settable & set(SWEEP_OPTIONS)
    assert {"radius", "c", "settle_rtol", "carry_up"} <= settable
    for name in settable:
        assert f"{name}=" in SWEEP_EPILOG
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = capsys.readouterr().out
    for option in SWEEP_OPTIONS.values():
        assert f"{option} " in text


def test_movie_without_ffmpeg_fails_before_running(tmp_path, capsys, monkeypatch):
    """No ffmpeg anywhere: --movie stops at once with a hint, writing nothing."""
    import matplotlib as mpl

    monkeypatch.setitem(mpl.rcParams, "animation.ffmpeg_path", "no-such-ffmpeg")
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if not installed
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["run", "squares", "--movie", "--out", str(out)])
    assert exc.value.code == 2
    assert "imageio-ffmpeg" in capsys.readouterr().err
    assert not out.exists()


SMALL = ["run", "squares", "--size", "32", "--steps", "4", "--no-progress"]


def files_and_times(folder):
    """Every path below `folder` with its modification time."""
    return {path: path.stat().st_mtime_ns for path in folder.rglob("*")}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The output directory of a finished small run."""
    out = tmp_path_factory.mktemp("finished") / "squares"
    assert main([*SMALL, "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "already holds a run: continue it with --resume"),
        (["--resume", "--steps", "5"], "other settings (scene.steps: 4 -> 5)"),
        (["--resume", "--overwrite"], "not allowed with argument"),
    ],
)
def test_a_directory_holding_a_run_is_refused(finished, capsys, extra, message):
    """No second run into the same directory without --resume or --overwrite."""
    before = files_and_times(finished)
    with pytest.raises(SystemExit) as exc:
        main([*SMALL, "--out", str(finished), *extra])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err
    assert len(err.splitlines()) == 1
    assert files_and_times(finished) == before


@pytest.mark.parametrize("where", ["under a file", "/proc", "a file"])
def test_unwritable_output_exits_2_before_running(tmp_path, capsys, where):
    """An output that cannot be created or written: one line, nothing simulated."""
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a directory")
    out = {
        "under a file": blocker / "out",
        "/proc": Path("/proc/pdegran-out"),
        "a file": blocker,
    }[where]
    if where == "/proc" and not Path("/proc").is_dir():
        pytest.skip("no /proc")
    with pytest.raises(SystemExit) as exc:
        main(["run", "nucleation", "--out", str(out)])  # would simulate 900 steps
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "directory" in err
    assert len(err.splitlines()) == 1
    assert not out.exists() or out == blocker
    assert blocker.read_text() == "not a directory"
