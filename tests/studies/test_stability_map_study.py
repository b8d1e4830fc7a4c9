"""The stability map on one grid spacing, narrow window: classes, files, resume."""

from __future__ import annotations

import csv

import pytest

CLASSES = {"stable and accurate", "inaccurate", "not converged", "unstable"}


@pytest.mark.slow
def test_one_spacing_classifies_every_method_and_resumes(run_study, tree, tmp_path):
    """dx = 2, three substep counts per method on py-pde's numpy backend (Euler and
    RK4: nothing to compile): the CSV and PNG; explicit Euler at its largest step is
    unstable; a rerun with --resume writes the same files."""
    argv = ["--spacings", "2", "--window", "1", "--workers", "2", "--numpy-only"]
    argv += ["--out", tmp_path / "map.png", "--work", tmp_path / "work"]
    run_study("stability_map", *argv)
    with open(tmp_path / "map.csv") as file:
        rows = list(csv.DictReader(file))
    assert len(rows) == 6  # two methods, three counts each
    assert {r["method"] for r in rows} == {"euler", "runge-kutta (RK4)"}
    assert {r["class"] for r in rows} <= CLASSES
    euler = [r for r in rows if r["method"] == "euler"]
    assert euler[0]["class"] == "unstable"
    assert euler[0]["error"] == "nan"
    assert (tmp_path / "map.png").stat().st_size > 10_000
    assert len(list((tmp_path / "work").glob("*.json"))) == 2
    before = tree(tmp_path)
    assert run_study("stability_map", *argv, check=False).returncode == 2
    run_study("stability_map", *argv, "--resume")
    after = tree(tmp_path)
    for path, (content, mtime) in before.items():
        assert after[path][0] == content, path
        if path.startswith("work"):
            assert after[path][1] == mtime
