"""Refined sweeps against the dense scan: the same points, transitions and files."""

from __future__ import annotations

import json
import signal

import pytest
from sweep_outputs import files as _files
from sweep_outputs import table as _table

from pdegran.cli import main
from pdegran.sweeps import (
    SweepSpec,
    SweepStore,
    Task,
    drive,
    ramp_point,
)
from pdegran.sweeps.store import point_key

# a tiny sweep on 24^2 (R = 3): onset from noise between 4 and 4.5, the pattern carried
# up to 6 and down to its extinction between 1.5 and 2
TINY = [
    "--eps=-2:-2:1",
    "--alpha=1:6:0.5",
    "--steps",
    "60",
    "--size",
    "24",
    "--set",
    "radius=3",
    "--no-progress",
]
# smaller still, for the comparison of files with the dense code path
DENSE = ["--eps=-3:-3:1", "--alpha=1:4:1", "--steps", "30", "--size", "16"]

SETTINGS_0_2 = {
    "epsilons",
    "alphas",
    "steps",
    "size",
    "spacing",
    "radius",
    "diffusion",
    "c",
    "conditions",
    "mean",
    "noise",
    "seed",
    "settle_rtol",
    "check_every",
    "carry_up",
}
"""set: the settings in the ``sweep.json`` of pdegran 0.2"""


def _cli(out, client, *extra) -> int:
    """Run the tiny sweep through the command line on the shared cluster (later
    options win)."""
    address = client.scheduler.address
    return main(["sweep", *TINY, "--out", str(out), "--scheduler", address, *extra])


# --- the dense chain as pdegran 0.2 and 0.3.0.dev0 ran it, kept as the reference ------
def _dense_point(spec, direction, i, j, previous):
    top = len(spec.alphas) - 1

    def keep(record):
        return record["kind"] != "flat" or (record["direction"] == "up" and j == top)

    return Task(
        key=point_key(direction, i, j),
        function=ramp_point,
        args=(spec.to_dict(), spec.epsilons[i], spec.alphas[j], direction, previous),
        array="state",
        keep=keep,
    )


def _dense_ramps(spec, i):
    n = len(spec.alphas)
    previous = None
    for j in range(n):
        previous = yield _dense_point(spec, "up", i, j, previous)
    for j in range(n - 1, -1, -1):
        previous = yield _dense_point(spec, "down", i, j, previous)
        if previous.record["kind"] == "flat":
            return


def test_no_refine_writes_the_files_of_the_dense_scan(tmp_path, dask_client):
    """--no-refine: every file, byte for byte, as the dense chain writes it, and
    the settings of 0.2 (no ``refine`` in sweep.json)."""
    out = tmp_path / "dense"
    assert _cli(out, dask_client, *DENSE, "--no-refine") == 0
    settings = json.loads((out / "sweep.json").read_text())
    assert set(settings["sweep"]) == SETTINGS_0_2
    spec = SweepSpec.from_dict(settings["sweep"])
    reference = SweepStore(tmp_path / "reference", spec)
    reference.open()
    chains = [_dense_ramps(spec, i) for i in range(len(spec.epsilons))]
    drive(chains, reference.points, dask_client)
    reference.write_results(reference.records())
    assert _files(out) == _files(reference.path)


def _ramp_of(transition: str) -> str:
    """The ramp a transition lies on."""
    if ":" in transition:
        return transition.split(":")[0]
    return "up" if transition == "onset" else "down"


def assert_like_dense(refined, dense, step: float) -> None:
    """The refined sweep's rows are rows of the dense scan, and it has the dense
    scan's transitions: each side of every bracket within one alpha step (an open
    side open) and the same kinds on both sides of every bracket."""
    rows, dense_rows = _table(refined, "points.csv"), _table(dense, "points.csv")
    assert all(row in dense_rows for row in rows)

    def kinds(table):
        return {(r["epsilon"], r["direction"], r["alpha"]): r["kind"] for r in table}

    ours, theirs = kinds(rows), kinds(dense_rows)
    mine = _table(refined, "transitions.csv")
    other = _table(dense, "transitions.csv")
    assert [(t["epsilon"], t["transition"]) for t in mine] == [
        (t["epsilon"], t["transition"]) for t in other
    ]
    for a, b in zip(mine, other, strict=True):
        ramp = _ramp_of(a["transition"])
        for side in ("alpha_low", "alpha_high"):
            assert (a[side] == "") == (b[side] == ""), (a, b)
            if a[side]:
                assert abs(float(a[side]) - float(b[side])) <= step * (1 + 1e-9)
                kind = ours[a["epsilon"], ramp, a[side]]
                assert kind == theirs[b["epsilon"], ramp, b[side]], (a, b)


def assert_dense_points(refined, dense) -> None:
    """Every point file of the refined sweep is the dense scan's, byte for byte,
    but for the probes from noise above an onset (where the dense scan carries the
    pattern on), which are patterned."""
    for path in sorted((refined / "points").glob("*.json")):
        twin = dense / "points" / path.name.replace("noise-", "up-")
        if (
            json.loads(twin.read_text())["start"]
            != json.loads(path.read_text())["start"]
        ):
            assert path.name.startswith("noise-")
            assert json.loads(path.read_text())["kind"] != "flat"
            continue
        assert path.read_bytes() == twin.read_bytes()
        state = path.with_suffix(".npy")
        if state.exists():
            assert state.read_bytes() == twin.with_suffix(".npy").read_bytes()


@pytest.fixture(scope="module")
def refined(tmp_path_factory, dask_client):
    """The tiny sweep, refined (the default), run once without interruption."""
    out = tmp_path_factory.mktemp("refine") / "refined"
    assert _cli(out, dask_client) == 0
    return out


def test_refined_tiny_sweep_runs_dense_points_only(refined, tmp_path, dask_client):
    """The onset from noise by bisection: fewer points, each one of the dense
    scan's (its files byte for byte), the same transitions."""
    dense = tmp_path / "dense"
    assert _cli(dense, dask_client, "--no-refine") == 0
    assert json.loads((refined / "sweep.json").read_text())["sweep"]["refine"]
    rows = _table(refined, "points.csv")
    assert len(rows) < len(_table(dense, "points.csv"))
    assert_like_dense(refined, dense, 0.5)
    assert_dense_points(refined, dense)
    assert _table(refined, "transitions.csv") == _table(dense, "transitions.csv")


@pytest.mark.slow
def test_sigkilled_refined_sweep_resumes_to_identical_files(
    refined, dask_client, tmp_path, killed_cli
):
    """Killed with SIGKILL during the onset search (after its third probe), then
    resumed: the probes written before are not recomputed, and every file (the
    figure and the points included) is as in an unbroken refined sweep."""
    out = tmp_path / "killed"
    address = dask_client.scheduler.address
    argv = ["sweep", *TINY, "--out", str(out), "--scheduler", address]
    killed = killed_cli(3, argv)
    assert killed.returncode == -signal.SIGKILL, killed.stderr.decode()[-2000:]
    done = {p: p.stat().st_mtime_ns for p in out.glob("points/*.json")}
    assert len(done) == 3
    assert all(p.name.startswith("noise-") for p in done)
    assert not (out / "points.csv").exists()
    assert _cli(out, dask_client, "--resume") == 0
    for path, mtime in done.items():
        assert path.stat().st_mtime_ns == mtime
    assert _files(out) == _files(refined)


# sweeps with onsets, changes of kind on both ramps, extinctions and open sides
WIDE = ["--eps=-2:2:3", "--alpha=1:20:0.5", "--steps", "60", "--size", "24"]


@pytest.mark.slow
@pytest.mark.parametrize("carry_up", ["1", "0"])
def test_refined_sweeps_have_the_transitions_of_the_dense_scan(
    tmp_path, dask_client, carry_up
):
    """Three epsilons, 39 alphas, the pattern carried up or every up point from
    noise: rows of the dense scan, its transitions (brackets within one step, the
    same kinds), open sides open."""
    runs = {}
    for option in ("--refine", "--no-refine"):
        runs[option] = tmp_path / option.strip("-")
        extra = [*WIDE, "--set", f"carry_up={carry_up}", option]
        assert _cli(runs[option], dask_client, *extra) == 0
    refined, dense = runs["--refine"], runs["--no-refine"]
    assert len(_table(refined, "points.csv")) < len(_table(dense, "points.csv")) - 40
    transitions = _table(dense, "transitions.csv")
    assert any(":" in t["transition"] for t in transitions)  # changes of kind
    assert any(t["alpha_high"] == "" for t in transitions)  # open sides
    assert_like_dense(refined, dense, 0.5)
    assert_dense_points(refined, dense)


def test_phase_diagram_draws_skipped_points_below_the_onset_flat():
    """The up points a refined sweep skipped below the onset are drawn flat; above
    the onset and on the down ramp nothing is filled in."""
    from pdegran.sweeps.plot import KIND_COLORS, _kind_grids

    spec = SweepSpec(epsilons=(0,), alphas=(1, 2, 3, 4, 5, 6))
    up = {2.0: "flat", 4.0: "flat", 5.0: "squares"}  # 1 and 3 skipped, 6 not run
    records = [
        {"epsilon": 0.0, "alpha": alpha, "direction": "up", "kind": kind}
        for alpha, kind in up.items()
    ]
    kinds = list(KIND_COLORS)
    grid_up, grid_down = _kind_grids(records, spec)
    flat, squares = kinds.index("flat"), kinds.index("squares")
    assert grid_up[:, 0].tolist() == [flat, flat, flat, flat, squares, -1]
    assert grid_down[:, 0].tolist() == [-1] * 6
