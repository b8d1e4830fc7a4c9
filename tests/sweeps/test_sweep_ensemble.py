"""Sweeps of several noise realizations: seeds, files, resume, and the ensemble's
bookkeeping (counts, probabilities, Wilson intervals, crossings of one half)."""

from __future__ import annotations

import json
import signal

import numpy as np
import pytest
from sweep_outputs import files as _files
from sweep_outputs import table as _table

from pdegran.cli import main
from pdegran.sweeps import (
    SweepSpec,
    ensemble_points,
    ensemble_transitions,
    find_transitions,
    wilson_interval,
)
from pdegran.sweeps.ensemble import ensemble_table, half_crossing

# 24^2 (R = 3), alpha 1..6: from noise flat up to 4, patterned at 5 (a refined
# sweep probes 6, 3, 4 and 5), carried up to 6 and down to its extinction at 1
SMALL = [
    "--eps=-2:-2:1",
    "--alpha=1:6:1",
    "--steps",
    "60",
    "--size",
    "24",
    "--set",
    "radius=3",
    "--no-progress",
]


def _cli(out, client, *extra) -> int:
    """Run the small sweep through the command line on the shared cluster."""
    address = client.scheduler.address
    return main(["sweep", *SMALL, "--out", str(out), "--scheduler", address, *extra])


@pytest.fixture(scope="module")
def plain(tmp_path_factory, dask_client):
    """The small sweep without --realizations."""
    out = tmp_path_factory.mktemp("ensemble") / "plain"
    assert _cli(out, dask_client) == 0
    return out


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory, dask_client):
    """The small sweep with three realizations."""
    out = tmp_path_factory.mktemp("ensemble") / "three"
    assert _cli(out, dask_client, "--realizations", "3") == 0
    return out


# --- seeds and settings ----------------------------------------------------------
def test_realization_zero_has_the_seed_of_one_realization():
    """Realization 0's seeds are the formula of a sweep of one realization (the
    words seed, epsilon, alpha in a SeedSequence); others differ and repeat."""
    spec = SweepSpec(epsilons=(-2,), alphas=(1.5,), seed=7, realizations=4)
    words = [7, *(int(np.float64(v).view(np.uint64)) for v in (-2.0, 1.5))]
    formula = int(np.random.SeedSequence(words).generate_state(1, np.uint64)[0])
    assert spec.point_seed(-2, 1.5) == spec.point_seed(-2, 1.5, 0) == formula
    seeds = [spec.point_seed(-2, 1.5, r) for r in range(4)]
    assert len(set(seeds)) == 4
    again = SweepSpec(epsilons=(-2,), alphas=(1.5,), seed=7, realizations=4)
    assert seeds == [again.point_seed(-2, 1.5, r) for r in range(4)]
    other = SweepSpec(epsilons=(-2,), alphas=(1.5,), seed=8, realizations=4)
    assert not set(seeds) & {other.point_seed(-2, 1.5, r) for r in range(4)}
    a = spec.noise_state(-2, 1.5, 1).data
    assert not np.array_equal(a, spec.noise_state(-2, 1.5, 0).data)


def test_realizations_setting():
    """At least one; sweep.json leaves one out (0.2's and 0.3's files) and reads a
    missing one as one."""
    with pytest.raises(ValueError, match="realizations must be an integer >= 1"):
        SweepSpec(epsilons=(0,), alphas=(1,), realizations=0)
    one = SweepSpec(epsilons=(0,), alphas=(1,))
    assert "realizations" not in one.to_dict()
    assert SweepSpec.from_dict(one.to_dict()) == one
    five = SweepSpec(epsilons=(0,), alphas=(1,), realizations=5)
    assert five.to_dict()["realizations"] == 5
    assert SweepSpec.from_dict(five.to_dict()) == five


def test_cli_refuses_zero_realizations(tmp_path, capsys):
    out = tmp_path / "none"
    with pytest.raises(SystemExit) as stop:
        main(["sweep", *SMALL, "--out", str(out), "--realizations", "0"])
    assert stop.value.code == 2
    assert not out.exists()


# --- the Wilson interval ---------------------------------------------------------
@pytest.mark.parametrize(
    ("count", "n", "low", "high"),
    # by hand: the roots of (k/n - p)^2 = z^2 p (1 - p) / n, z = 1.959964
    [
        (0, 4, 0.0, 0.489890840),
        (2, 4, 0.150038988, 0.849961012),
        (1, 10, 0.017876213, 0.404150030),
        (7, 8, 0.529111815, 0.977582509),
        (3, 3, 0.438502964, 1.0),
    ],
)
def test_wilson_interval_by_hand(count, n, low, high):
    assert wilson_interval(count, n) == pytest.approx((low, high), abs=1e-8)


@pytest.mark.parametrize(("count", "n"), [(1, 0), (-1, 3), (4, 3)])
def test_wilson_interval_refuses_impossible_counts(count, n):
    with pytest.raises(ValueError, match="Wilson interval"):
        wilson_interval(count, n)


# --- the bookkeeping on records --------------------------------------------------
def _record(alpha, direction, kind, r):
    return {
        "epsilon": 1.0,
        "alpha": float(alpha),
        "direction": direction,
        "kind": kind,
        "realization": r,
    }


# three realizations on alpha 1..5 of a refined sweep: the onset at 3, 4 and 5 (the
# searches skipped some flat points), the down ramps ending at 3, 2 and (never) 1
UP = {
    0: {2: "flat", 3: "stripes", 4: "squares", 5: "squares"},
    1: {1: "flat", 3: "flat", 4: "stripes", 5: "stripes"},
    2: {2: "flat", 4: "flat", 5: "squares"},
}
DOWN = {
    0: {5: "squares", 4: "squares", 3: "flat"},
    1: {5: "stripes", 4: "squares", 3: "squares", 2: "flat"},
    2: {5: "squares", 4: "squares", 3: "squares", 2: "squares", 1: "squares"},
}
RECORDS = [
    _record(a, direction, kind, r)
    for direction, ramps in (("up", UP), ("down", DOWN))
    for r, ramp in ramps.items()
    for a, kind in ramp.items()
]
SPEC = SweepSpec(epsilons=(1,), alphas=(1, 2, 3, 4, 5), realizations=3)


def test_ensemble_counts_skipped_up_points_flat_and_ended_down_ramps_not():
    points = {(p.direction, p.alpha): p for p in ensemble_points(RECORDS, SPEC)}
    up = [(points["up", a].n, points["up", a].counts) for a in (1, 2, 3, 4, 5)]
    assert up == [
        (3, {"flat": 3}),
        (3, {"flat": 3}),
        (3, {"stripes": 1, "flat": 2}),
        (3, {"squares": 1, "stripes": 1, "flat": 1}),
        (3, {"squares": 2, "stripes": 1}),
    ]
    down = [(points["down", a].n, points["down", a].counts) for a in (5, 4, 3, 2, 1)]
    assert down == [
        (3, {"squares": 2, "stripes": 1}),
        (3, {"squares": 3}),
        (3, {"flat": 1, "squares": 2}),
        (2, {"flat": 1, "squares": 1}),
        (1, {"squares": 1}),
    ]
    assert points["down", 2].probability("squares") == 0.5


def test_ensemble_table_columns_probabilities_and_intervals():
    header, rows = ensemble_table(ensemble_points(RECORDS, SPEC))
    kinds = ["flat", "squares", "stripes"]
    stats = [f"{k}_{c}" for k in kinds for c in ("count", "prob", "low", "high")]
    assert header == ["epsilon", "alpha", "direction", "n", *stats]
    row = dict(zip(header, rows[3], strict=True))  # up, alpha 4
    assert (row["alpha"], row["direction"], row["n"]) == (4.0, "up", 3)
    for kind in kinds:
        assert row[f"{kind}_count"] == 1
        assert row[f"{kind}_prob"] == 1 / 3
        assert (row[f"{kind}_low"], row[f"{kind}_high"]) == wilson_interval(1, 3)
    assert [r[2] for r in rows] == ["up"] * 5 + ["down"] * 5
    assert [r[1] for r in rows[5:]] == [5.0, 4.0, 3.0, 2.0, 1.0]


def test_half_crossings_by_hand():
    """Onset: patterned in 0, 0, 1/3, 2/3, 1 of the up ramps (alpha 1..5): one half
    crossed at 3.5; the extinction: flat or ended in 0, 0, 1/3, 2/3, 2/3 of the
    down ramps (alpha 5..1): at 2.5. Three realizations bound no probability away
    from one half, so the intervals are open on both sides."""
    points = ensemble_points(RECORDS, SPEC)
    up = [p for p in points if p.direction == "up"]
    down = [p for p in points if p.direction == "down"]
    assert half_crossing(up, "onset") == (pytest.approx(3.5), None, None)
    assert half_crossing(down, "extinction") == (pytest.approx(2.5), None, None)
    # squares on the up ramp: 0, 0, 0, 1/3, 2/3: between 4 and 5
    assert half_crossing(up, "up:stripes->squares")[0] == pytest.approx(4.5)
    assert half_crossing(up, "up:squares->stripes") == (None, None, None)


def test_half_crossing_interval_from_the_wilson_bounds():
    """With 20 realizations: 0/20 (upper bound 0.161) below one half, 20/20 above."""
    spec = SweepSpec(epsilons=(1,), alphas=(1, 2, 3, 4), realizations=20)
    onsets = [2] * 4 + [3] * 12 + [4] * 4  # patterned from there on
    records = [
        _record(a, "up", "flat" if a < onset else "squares", r)
        for r, onset in enumerate(onsets)
        for a in (1, 2, 3, 4)
    ]
    up = ensemble_points(records, spec)
    # patterned: 0, 4/20, 16/20, 1: one half between 2 and 3 at 2 + 0.3 / 0.6
    half, low, high = half_crossing(up, "onset")
    assert half == pytest.approx(2.5)
    assert wilson_interval(4, 20)[1] < 0.5 < wilson_interval(16, 20)[0]
    assert (low, high) == (2.0, 3.0)
    (onset,) = ensemble_transitions(records, spec)
    assert (onset.transition, onset.count) == ("onset", 20)
    assert (onset.alpha_low, onset.alpha_high) == (1.0, 4.0)
    assert (onset.alpha_half, onset.alpha_half_low, onset.alpha_half_high) == (
        half,
        2.0,
        3.0,
    )


def test_ensemble_transitions_bring_the_realizations_together():
    """Per transition: the realizations that found it within the range, the span of
    their brackets (open where one is open), the crossing of one half."""
    found = {(t.transition): t for t in ensemble_transitions(RECORDS, SPEC)}
    onset = found["onset"]
    assert (onset.count, onset.alpha_low, onset.alpha_high) == (3, 2.0, 5.0)
    extinction = found["extinction"]  # realization 2 is patterned down to 1
    assert (extinction.count, extinction.alpha_low, extinction.alpha_high) == (
        2,
        None,
        4.0,
    )
    change = found["up:stripes->squares"]
    assert (change.count, change.alpha_low, change.alpha_high) == (1, 3.0, 4.0)
    assert set(found) == {
        "onset",
        "up:stripes->squares",
        "extinction",
        "down:stripes->squares",
    }


# --- whole sweeps ----------------------------------------------------------------
def test_one_realization_writes_the_files_of_the_plain_sweep(
    plain, tmp_path, dask_client
):
    """--realizations 1: every file byte for byte as without the option."""
    out = tmp_path / "one"
    assert _cli(out, dask_client, "--realizations", "1") == 0
    assert _files(out) == _files(plain)
    assert "realizations" not in json.loads((out / "sweep.json").read_text())["sweep"]


def test_ensemble_sweep_files(ensemble, plain):
    """Realization 0 is the plain sweep (its points' states byte for byte, its
    records but for the realization); the others have their own seeds; each
    realization has its own rows, and ensemble.csv counts them."""
    rows = _table(ensemble, "points.csv")
    assert list(rows[0])[:4] == ["epsilon", "alpha", "direction", "realization"]
    zero = [
        {k: v for k, v in r.items() if k != "realization"}
        for r in rows
        if r["realization"] == "0"
    ]
    assert zero == _table(plain, "points.csv")
    seeds = {}
    for path in sorted((plain / "points").iterdir()):
        twin = ensemble / "points" / path.name
        if path.suffix == ".npy":
            assert twin.read_bytes() == path.read_bytes()
            continue
        record = json.loads(twin.read_text())
        plain_record = json.loads(path.read_text())
        assert record.pop("realization") == 0
        record.pop("sha256")  # of the record, its realization included
        plain_record.pop("sha256")
        assert record == plain_record
    for path in (ensemble / "points").glob("*.json"):
        record = json.loads(path.read_text())
        assert path.stem.endswith(f"-r{record['realization']:02d}") == (
            record["realization"] > 0
        )
        if record["seed"] is not None:
            seeds.setdefault(record["seed"], set()).add(path.stem)
    assert all(len(keys) == 1 for keys in seeds.values())  # no seed used twice
    table = _table(ensemble, "ensemble.csv")
    for row in table:
        mine = [
            r
            for r in rows
            if (r["alpha"], r["direction"]) == (row["alpha"], row["direction"])
        ]
        kinds = {k[: -len("_count")] for k in row if k.endswith("_count")}
        assert sum(int(row[f"{k}_count"]) for k in kinds) == int(row["n"])
        if row["direction"] == "down":
            assert int(row["n"]) == len(mine)
        else:
            assert int(row["n"]) == 3
        for kind in kinds:
            ran = sum(r["kind"] == kind for r in mine)
            count = int(row[f"{kind}_count"])
            assert count == ran or (kind == "flat" and count > ran)  # skipped flat
            assert float(row[f"{kind}_prob"]) == count / int(row["n"])
    transitions = _table(ensemble, "transitions.csv")
    assert [t["transition"] for t in transitions][:1] == ["onset"]
    assert list(transitions[0]) == [
        "epsilon",
        "transition",
        "count",
        "alpha_low",
        "alpha_high",
        "alpha_half",
        "alpha_half_low",
        "alpha_half_high",
    ]
    onset = transitions[0]
    brackets = []
    for k in range(3):
        mine = [
            {**r, "alpha": float(r["alpha"]), "epsilon": float(r["epsilon"])}
            for r in rows
            if r["realization"] == str(k)
        ]
        brackets.append(find_transitions(mine)[0])
    assert int(onset["count"]) == 3
    assert float(onset["alpha_low"]) == min(t.alpha_low for t in brackets)
    assert float(onset["alpha_high"]) == max(t.alpha_high for t in brackets)
    assert (ensemble / "phase_diagram.png").stat().st_size > 0


@pytest.mark.slow
def test_sigkilled_ensemble_sweep_resumes_to_identical_files(
    ensemble, dask_client, tmp_path, killed_cli
):
    """Killed with SIGKILL after its fifth point, then resumed: the points written
    before are not recomputed, and every file is as in the unbroken sweep."""
    out = tmp_path / "killed"
    address = dask_client.scheduler.address
    argv = ["sweep", *SMALL, "--out", str(out), "--scheduler", address]
    killed = killed_cli(5, [*argv, "--realizations", "3"])
    assert killed.returncode == -signal.SIGKILL, killed.stderr.decode()[-2000:]
    done = {p: p.stat().st_mtime_ns for p in out.glob("points/*.json")}
    assert len(done) == 5
    assert not (out / "ensemble.csv").exists()
    assert _cli(out, dask_client, "--resume", "--realizations", "3") == 0
    for path, mtime in done.items():
        assert path.stat().st_mtime_ns == mtime
    assert _files(out) == _files(ensemble)


def test_phase_diagram_of_an_ensemble():
    """The band where the up ramp is flat and the down ramp patterned in more than
    half the realizations (alpha 3 only: 2/3 and 2/3), the cells that differ."""
    import matplotlib.pyplot as plt

    from pdegran.sweeps import phase_diagram
    from pdegran.sweeps.plot import _draw_ensemble, _edges

    fig, ax = plt.subplots()
    x, y = _edges(SPEC.epsilons), _edges(SPEC.alphas)
    halves = np.sort(np.concatenate([x, (x[1:] + x[:-1]) / 2]))
    band, present, mixed = _draw_ensemble(ax, RECORDS, SPEC, halves, y)
    assert band[:, 0].tolist() == [False, False, True, False, False]
    assert present == {"flat", "squares", "stripes"}
    assert mixed
    plt.close(fig)
    transitions = ensemble_transitions(RECORDS, SPEC)
    figure = phase_diagram(RECORDS, transitions, spec=SPEC)
    assert "3 realizations" in figure.axes[0].get_title()
    plt.close(figure)
