"""The oscillon search script runs end to end on a tiny range, and resumes."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import pytest

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "oscillon_search.py"


@pytest.fixture(scope="module")
def search():
    """The script as a module."""
    spec = importlib.util.spec_from_file_location("oscillon_search", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def record(alpha, outcome, arrangement="none", count=0, label="bump-10-2", **kw):
    """A record of the coarse stage."""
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


def test_gaps_are_the_lower_edges_of_survival(search):
    """One gap per seed: its last decay below its first survival, unless that is
    a target already."""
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


def test_bisection_closes_in_on_the_lower_edge(search):
    """Midpoints that decay raise the lower end, others lower the upper end, and
    a target ends the chain."""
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


def test_candidates_one_per_seed_first(search):
    """Up to `per_kind` steady structures per family, epsilon and arrangement."""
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


@pytest.mark.slow
def test_search_end_to_end_and_resume(search, dask_client, tmp_path):
    """Two coarse trials, their refinement and confirmation; a resumed search
    simulates nothing and writes the same tables."""
    out = tmp_path / "search"
    argv = [
        "--out", str(out), "--scheduler", dask_client.scheduler.address,
        "--families", "paper", "--epsilons", "-2", "--fractions", "0.25",
        "--seeds", "bump-10-2", "dipole-9", "--size", "48", "--steps", "300",
        "--bisect", "1", "--confirm-seeds", "2", "--confirm-steps", "300",
        "--band-alpha", "0.3:3", "--band-points", "12", "--band-steps", "40",
    ]  # fmt: skip
    summary = search.main(argv)
    assert summary["trials"]["coarse"] == 2
    with open(out / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == sum(summary["trials"].values())
    assert {r["seed_label"] for r in rows} == {"bump-10-2", "dipole-9"}
    assert all(r["outcome"] in search.OUTCOMES for r in rows)
    with open(out / "bands.csv") as f:
        (band,) = list(csv.DictReader(f))
    assert 0.3 < float(band["extinction"]) < float(band["onset"]) < 3
    coarse = [r for r in rows if r["stage"] == "coarse"]
    expected = search.band_alpha(
        (float(band["extinction"]), float(band["onset"])), 0.25
    )
    assert {float(r["alpha"]) for r in coarse} == {expected}
    assert (out / "outcome_map.png").stat().st_size > 0
    assert json.loads((out / "search.json").read_text())["trials"] == summary["trials"]
    tables = {name: (out / name).read_bytes() for name in ("trials.csv", "bands.csv")}

    with pytest.raises(SystemExit, match="--resume"):
        search.main(argv)
    again = search.main([*argv, "--resume"])
    assert all(n == 0 for n in again["simulated"].values())
    assert again["trials"] == summary["trials"]
    for name, content in tables.items():
        assert (out / name).read_bytes() == content
    with pytest.raises(SystemExit, match="other settings"):
        search.main([*argv, "--resume", "--steps", "200"])
