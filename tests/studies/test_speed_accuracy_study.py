"""A tiny run of the speed-accuracy study: one grid, the field of the exact-diffusion
choices, on a real Dask cluster; then its resumption, which computes nothing."""

from __future__ import annotations

import csv

import pytest


@pytest.mark.slow
def test_tiny_study_writes_points_charts_and_resumes(run_study, tree, tmp_path):
    """Ten points, the tables and charts; a rerun needs --resume, then computes
    nothing and writes the same files."""
    argv = ["--sizes", "32", "--workers", "2", "--observables", "field"]
    argv += ["--steppers", "--out", tmp_path / "work", "--docs", tmp_path / "docs"]
    first = run_study("speed_accuracy", *argv)
    assert "10 points, 10 to compute" in first.stderr
    docs = tmp_path / "docs"
    for name in ("field", "saturated", "onset"):
        assert (docs / f"speed_accuracy_{name}.png").stat().st_size > 1000
    with (docs / "speed_accuracy.csv").open() as file:
        rows = list(csv.DictReader(file))
    same_grid = {
        (r["pattern"], r["choice"]): float(r["error"])
        for r in rows
        if r["observable"] == "field-same-grid"
    }
    for pattern in ("squares", "stripes"):
        # float32 rounds at 1e-7; ten steps amplify it, but not to the percent
        assert same_grid[pattern, "lattice spectral float32"] < 1e-3
        # spectral against spectral-fd on the grid: the stencil's error at dx = 4
        assert 1e-3 < same_grid[pattern, "lattice spectral float64"] < 1
    errors = [r for r in rows if r["observable"] == "field" and r["error"]]
    assert {r["choice"] for r in errors} >= {"lattice spectral float64"}
    assert all(float(r["cost"]) > 0 for r in errors)
    assert len(list((tmp_path / "work").glob("*.npy"))) == 10
    before = tree(tmp_path)
    refused = run_study("speed_accuracy", *argv, check=False)
    assert refused.returncode == 2
    assert "pass --resume" in refused.stderr
    again = run_study("speed_accuracy", *argv, "--resume")
    assert "10 points, 0 to compute" in again.stderr
    after = tree(tmp_path)
    assert after.keys() == before.keys()
    for path, (content, mtime) in before.items():
        assert after[path][0] == content, path
        if path.startswith("work"):
            assert after[path][1] == mtime  # read, not recomputed
