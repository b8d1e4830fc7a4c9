"""The ensembles study (``studies/ensembles``) end to end on a tiny range: the
stripes -> squares part, its tables of crossings and Case-2 fractions, and its
figure of their distributions."""

from __future__ import annotations

import csv

import pytest


@pytest.mark.slow  # a Dask cluster and a tiny ensemble sweep: 30-80 s
def test_stripes_part_writes_crossings_and_case2_distributions(tmp_path, run_study):
    """Two realizations at two alphas: a row per (c, eps) in ``stripes.csv``, a row
    per square or stripe point of every realization in ``case2.csv``, the histogram
    figure and each sweep's kept tables."""
    results = tmp_path / "results"
    run_study(
        "ensembles", "stripes", "--out", tmp_path / "work", "--results", results,
        "--size", 24, "--steps", 40, "--eps", 0.5, "--alpha", 10, 20, 10,
        "--cs", 0.7, "--realizations", 2, "--workers", 1,
    )  # fmt: skip
    with open(results / "stripes.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["c"], r["epsilon"]) for r in rows] == [("0.7", "0.5")]
    with open(results / "case2.csv") as f:
        points = list(csv.DictReader(f))
    assert {p["kind"] for p in points} <= {"squares", "stripes"}
    assert {p["realization"] for p in points} <= {"0", "1"}
    assert all(0 <= float(p["case2_fraction"]) <= 1 for p in points)
    assert (results / "case2.png").stat().st_size > 0
    kept = results / "stripes-c0.7-24"
    for name in ("sweep.json", "transitions.csv", "ensemble.csv"):
        assert (kept / name).is_file(), name
    with open(kept / "ensemble.csv") as f:
        ups = [r for r in csv.DictReader(f) if r["direction"] == "up"]
    assert [(float(r["alpha"]), r["n"]) for r in ups] == [(10, "2"), (20, "2")]
