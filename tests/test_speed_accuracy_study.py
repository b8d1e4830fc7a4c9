"""A tiny run of ``benchmarks/speed_accuracy.py``: one grid, the exact-diffusion
choices, on a real Dask cluster; then its resumption, which computes nothing."""

from __future__ import annotations

import csv
import importlib
import logging
from pathlib import Path

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"


def test_tiny_study_writes_points_charts_and_resumes(tmp_path, monkeypatch, caplog):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    monkeypatch.setenv("MPLBACKEND", "agg")
    study = importlib.import_module("speed_accuracy")
    argv = ["--sizes", "32", "--workers", "1", "--observables", "field", "saturated"]
    argv += ["--steppers", "--out", str(tmp_path / "work")]
    argv += ["--docs", str(tmp_path / "docs")]
    with caplog.at_level(logging.INFO, logger="speed_accuracy"):
        study.main(argv)
    assert "30 points, 30 to compute" in caplog.text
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
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="speed_accuracy"):
        study.main([*argv, "--no-charts"])
    assert "30 points, 0 to compute" in caplog.text
