"""The oscillon search (``studies/oscillon_search``): its trials, its stages' logic
and the script end to end on a tiny range, with its resumption.

The study's modules are not imported here: each test runs its code in the study's
folder (``python -c``), where they import by name as the script imports them.
"""

from __future__ import annotations

import csv
import json
import textwrap

import pytest

TRIALS = """
import numpy as np
import pytest

from pdegran.scenes import get_scene
from oscillon_trials import Trial, make_seed, run_trial
"""

SEARCH = """
import pytest

import run as search

def record(alpha, outcome, arrangement="none", count=0, label="bump-10-2", **kw):
    # a record of the coarse stage
    return {
        "family": "paper",
        "epsilon": -2.0,
        "seed_label": label,
        "alpha": alpha,
        "outcome": outcome,
        "arrangement": arrangement,
        "count": count,
        "drift": 0.0,
        "key": f"{label}-{alpha}",
    } | kw
"""


@pytest.mark.slow
def test_tracker_stops_a_decaying_or_invading_run(study_python):
    """With `stop`, the run ends at the census that found decay or invasion."""
    code = """
    trial = Trial(
        epsilon=-3, alpha=0.3, seed={"kind": "bump", "amplitude": 4, "width": 2}
    )
    record = run_trial(trial.to_dict() | {"size": 32, "steps": 600})["record"]
    assert record["outcome"] == "decayed"
    assert record["times"] == [100.0]  # stopped at its first census
    noisy = trial.to_dict() | {"size": 32, "steps": 600, "alpha": 3.0}
    record = run_trial(noisy)["record"]
    assert record["outcome"] == "invaded"
    assert record["times"][-1] < 600
    assert record["coverage"] >= 0.5
"""
    study_python("oscillon_search", TRIALS + textwrap.dedent(code))


@pytest.mark.slow
def test_trial_round_trip_key_and_bad_input(study_python):
    """Plain values in and out; the key names the settings; bad input is refused."""
    code = """
    trial = Trial(
        epsilon=-2,
        alpha=0.8,
        seed={"kind": "dipole", "amplitude": 10, "width": 2, "distance": 8},
        conditions=({}, {"epsilon": 3}),
    )
    again = Trial.from_dict(trial.to_dict())
    assert again == trial
    assert again.key == trial.key
    assert Trial.from_dict(trial.to_dict() | {"noise_seed": 1}).key != trial.key
    eq = trial.model()
    assert [c.epsilon for c in eq.conditions] == [-2, 3]
    assert [c.alpha for c in eq.conditions] == [0.8, 0.8]
    with pytest.raises(ValueError, match="Unknown seed kind 'blob'"):
        Trial(epsilon=0, alpha=1, seed={"kind": "blob"})
    with pytest.raises(ValueError, match="Bad bump seed"):
        Trial(epsilon=0, alpha=1, seed={"kind": "bump", "amplitude": 1})
    with pytest.raises(ValueError, match="Unknown condition field 'beta'"):
        Trial(
            epsilon=0,
            alpha=1,
            seed={"kind": "bump", "amplitude": 1, "width": 1},
            conditions=({"beta": 1},),
        )
    bump = {"kind": "bump", "amplitude": 1, "width": 1}
    with pytest.raises(ValueError, match="must be at least check_every"):
        Trial(epsilon=0, alpha=1, seed=bump, steps=50, check_every=100)
    with pytest.raises(ValueError, match="Unknown scene 'nosuch'"):
        Trial(
            epsilon=0, alpha=1, seed={"kind": "patch", "source": "nosuch", "width": 4}
        )
    with pytest.raises(ValueError, match="mean must be > 0"):
        Trial(epsilon=0, alpha=1, seed=bump | {"mean": -1})
    with pytest.raises(ValueError, match="steps must be an integer >= 1"):
        Trial(
            epsilon=0,
            alpha=1,
            seed={"kind": "bump", "amplitude": 1, "width": 1},
            steps=0,
        )
"""
    study_python("oscillon_search", TRIALS + textwrap.dedent(code))


@pytest.mark.slow
def test_patch_seed_is_cut_from_its_source_scene(study_python):
    """A patch seed runs the source scene with the noise seed, then cuts it."""
    code = """
    seed = make_seed({"kind": "patch", "source": "squares", "width": 4.0, "steps": 20})
    assert seed.source == get_scene("squares")
    pinned = {"kind": "patch", "source": "stripes", "width": 4.0}
    pinned["settings"] = {"disc": "lattice", "dtype": "float64"}
    assert make_seed(pinned).source.disc == "lattice"
    assert get_scene("stripes").disc == "area"  # the scene's own choice
    with pytest.raises(ValueError, match="disc must be one of"):
        make_seed(pinned | {"settings": {"disc": "disk"}})
    trial = Trial(
        epsilon=-3,
        alpha=0.4,
        seed={"kind": "patch", "source": "squares", "width": 4.0, "steps": 20},
        size=32,
    )
    state = trial.initial_state()
    assert state.grid.shape == (32, 32)
    np.testing.assert_array_equal(state.data, trial.initial_state().data)
    assert np.ptp(state.data[16 - 2 : 16 + 2, 16 - 2 : 16 + 2]) > np.ptp(
        state.data[:4, :4]
    )
"""
    study_python("oscillon_search", TRIALS + textwrap.dedent(code))


@pytest.mark.slow
def test_gaps_are_the_lower_edges_of_survival(study_python):
    """One gap per seed: its last decay below its first survival, unless that is
    a target already."""
    code = """
    rows = [
        record(0.5, "decayed"),
        record(0.6, "decayed"),
        record(0.7, "localized", "chain", 4),
        record(0.8, "invaded"),
        record(0.5, "decayed", label="dipole-9"),
        record(0.6, "localized", "dipole", 2, label="dipole-9"),
        record(0.5, "invaded", label="ring-15-6"),
    ]
    assert search.gaps(rows) == [("paper", -2.0, "bump-10-2", 0.6, 0.7)]
"""
    study_python("oscillon_search", SEARCH + textwrap.dedent(code))


def test_bisection_closes_in_on_the_lower_edge(study_python):
    """Midpoints that decay raise the lower end, others lower the upper end, and
    a target ends the chain."""
    code = """
    args = search.parse_args(["--bisect", "4"])
    chain = search.bisection("paper", -2.0, "bump-10-2", 0.6, 0.7, args)
    trial = next(chain)
    assert trial.alpha == pytest.approx(0.65)
    trial = chain.send(record(trial.alpha, "decayed"))
    assert trial.alpha == pytest.approx(0.675)
    trial = chain.send(record(trial.alpha, "invaded"))
    assert trial.alpha == pytest.approx(0.6625)
    with pytest.raises(StopIteration):
        chain.send(record(trial.alpha, "localized", "single", 1))
"""
    study_python("oscillon_search", SEARCH + textwrap.dedent(code))


def test_candidates_one_per_seed_first(study_python):
    """Up to `per_kind` steady structures per family, epsilon and arrangement."""
    code = """
    rows = [
        record(0.81, "localized", "single", 1),
        record(0.82, "localized", "single", 1),
        record(0.83, "drifted", "single", 1, label="ring-15-6"),
        record(0.84, "unsettled", "single", 1, label="ring-15-9"),
        record(0.62, "localized", "chain", 4, label="dipole-9"),
    ]
    chosen = search.candidates(rows, 2)
    assert [(r["alpha"], r["seed_label"]) for r in chosen] == [
        (0.62, "dipole-9"),
        (0.81, "bump-10-2"),
        (0.83, "ring-15-6"),
    ]
"""
    study_python("oscillon_search", SEARCH + textwrap.dedent(code))


ARGV = [
    "--families", "paper", "--epsilons", "-2", "--fractions", "0.25",
    "--seeds", "bump-10-2", "dipole-9", "--size", "48", "--steps", "300",
    "--bisect", "1", "--confirm-seeds", "2", "--confirm-steps", "300",
    "--band-alpha", "0.3:3", "--band-points", "12", "--band-steps", "40",
    "--workers", "2",
]  # fmt: skip


@pytest.mark.slow
def test_search_end_to_end_and_resume(run_study, tree, tmp_path):
    """Two coarse trials, their refinement and confirmation; a resumed search
    simulates nothing and writes the same files (but its wall times)."""
    out = tmp_path / "search"
    argv = ["--out", out, *ARGV]
    run_study("oscillon_search", *argv)
    summary = json.loads((out / "search.json").read_text())
    assert summary["trials"]["coarse"] == 2
    with open(out / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == sum(summary["trials"].values())
    assert {r["seed_label"] for r in rows} == {"bump-10-2", "dipole-9"}
    outcomes = {"decayed", "invaded", "unsettled", "drifted", "localized"}
    assert {r["outcome"] for r in rows} <= outcomes
    with open(out / "bands.csv") as f:
        (band,) = list(csv.DictReader(f))
    extinction, onset = float(band["extinction"]), float(band["onset"])
    assert 0.3 < extinction < onset < 3
    coarse = [r for r in rows if r["stage"] == "coarse"]
    expected = round(extinction + 0.25 * (onset - extinction), 4)
    assert {float(r["alpha"]) for r in coarse} == {expected}
    assert (out / "outcome_map.png").stat().st_size > 0
    assert len(list((out / "trials").glob("*.json"))) == len(rows)
    before = tree(out, skip=("search.json",))

    refused = run_study("oscillon_search", *argv, check=False)
    assert "--resume" in refused.stderr
    run_study("oscillon_search", *argv, "--resume")
    again = json.loads((out / "search.json").read_text())
    assert all(n == 0 for n in again["simulated"].values())
    assert again["trials"] == summary["trials"]
    after = tree(out, skip=("search.json",))
    assert after.keys() == before.keys()
    for path, (content, mtime) in before.items():
        assert after[path][0] == content, path
        if path.startswith("trials/"):
            assert after[path][1] == mtime  # read, not recomputed
    other = run_study(
        "oscillon_search", *argv, "--resume", "--steps", "200", check=False
    )
    assert "other settings" in other.stderr
