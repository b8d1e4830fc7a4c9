"""The float32 drift study on a small grid: its table, and its resumption."""

from __future__ import annotations

import csv

import pytest


@pytest.mark.slow
def test_small_drift_table_and_resume(run_study, tree, tmp_path):
    """32^2, 20 steps: both settings, float32 close to float64 after one step, the
    mass of both kept;
    a rerun with --resume reads the runs and writes the same table."""
    argv = ["--size", "32", "--steps", "20", "--workers", "1"]
    argv += ["--work", tmp_path / "work", "--out", tmp_path / "drift.csv"]
    first = run_study("float32_drift", *argv)
    assert "squares (alpha=3, epsilon=-3), 32^2:" in first.stdout
    with open(tmp_path / "drift.csv") as file:
        rows = list(csv.DictReader(file))
    assert [r["step"] for r in rows if r["setting"] == "stripes"] == [
        "1",
        "2",
        "5",
        "10",
        "20",
    ]
    for row in rows:
        assert float(row["rms_diff"]) <= float(row["max_diff"]) < 1
        assert abs(float(row["drift_float32"])) < 1e-5
        assert abs(float(row["drift_float64"])) < 1e-12
    first_steps = [float(r["max_diff"]) for r in rows if r["step"] == "1"]
    assert max(first_steps) < 1e-2  # both start from the same values
    before = tree(tmp_path)
    assert run_study("float32_drift", *argv, check=False).returncode == 2
    again = run_study("float32_drift", *argv, "--resume")
    assert again.stdout == first.stdout
    after = tree(tmp_path)
    for path, (content, mtime) in before.items():
        assert after[path][0] == content, path
        if path.startswith("work"):
            assert after[path][1] == mtime
