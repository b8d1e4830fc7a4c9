"""A tiny run of the speed-accuracy study: one grid, the field of the exact-diffusion
choices, on a real Dask cluster; then its resumption, which computes nothing. The same
in a circular cell, and the plan of a domain."""

from __future__ import annotations

import csv

import numpy as np
import pde
import pytest

import pdegran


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


@pytest.mark.slow
def test_tiny_study_in_a_circular_cell(run_study, tmp_path):
    """Every point in the circular cell: the container's methods only, no grains
    outside, its own files beside the periodic ones; its folder is not analysed as
    another domain's."""
    work, docs = tmp_path / "work", tmp_path / "docs"
    argv = ["--sizes", "32", "--workers", "2", "--observables", "field"]
    first = run_study(
        "speed_accuracy", *argv, "--container", "circle", "--out", work, "--docs", docs
    )
    # 2 patterns x (2 discs x 2 precisions + container-explicit at 3 counts)
    assert "14 points, 14 to compute" in first.stderr
    for name in ("field", "saturated", "onset"):
        assert (docs / f"speed_accuracy_circle_{name}.png").stat().st_size > 1000
    assert not (docs / "speed_accuracy.csv").exists()
    with (docs / "speed_accuracy_circle.csv").open() as file:
        rows = list(csv.DictReader(file))
    assert {r["choice"].split()[1].split("(")[0] for r in rows} == {
        "container-exact",
        "container-explicit",
    }
    for pattern in ("squares", "stripes"):
        same_grid = [
            r
            for r in rows
            if r["observable"] == "field-same-grid" and r["pattern"] == pattern
        ]
        errors = {r["choice"]: float(r["error"]) for r in same_grid}
        assert errors["lattice container-exact float32"] < 1e-3
        explicit = sorted(
            (int(r["steps"]), float(r["error"]))
            for r in same_grid
            if "explicit" in r["choice"]
        )
        assert len(explicit) == 3
        assert explicit[0][1] > explicit[1][1] > explicit[2][1]  # more substeps
    grid = pde.CartesianGrid([[0, 128], [0, 128]], 32, periodic=False)
    outside = ~pdegran.GranularPDE(alpha=3, epsilon=-3, container="circle").inside(grid)
    masses = {"squares": [], "stripes": []}
    for path in work.glob("*.npy"):
        data = np.load(path).astype(float)
        assert np.all(data[outside] == 0)
        assert data.min() >= 0
        masses[path.name.split("-")[1]].append(data.sum())
    for values in masses.values():  # one start per pattern, every method keeps its mass
        assert len(values) == 7
        np.testing.assert_allclose(values, values[0], rtol=1e-5)  # float32 sums
    refused = run_study(
        "speed_accuracy", "--analyse", *argv, "--out", work, "--docs", docs, check=False
    )
    assert refused.returncode == 2
    assert "container='circle'" in refused.stderr


def test_plan_in_a_container_holds_no_fourier_method(study_python):
    """In a circular cell: the container's exact method and its explicit substeps
    (the FFT and DCT methods and py-pde's steppers, which refuse it, left out),
    the onsets in the cell; in a box: the DCT, spectral-fd and py-pde's steppers."""
    study_python(
        "speed_accuracy",
        """
        import accuracy_points as sa
        import run

        def methods(domain, steppers):
            points = run.plan((64, 128, 256), steppers=steppers, domain=domain)
            onsets = [p for p in points if p.key.startswith("onset")]
            assert onsets and all(p.args[5] == domain.to_dict() for p in onsets)
            spec = sa.onset_spec(64, "lattice", sa.Domain(**onsets[0].args[5]))
            onset = spec.model(0.0, 1.0).conditions[0].diffusion_method
            choices = [p for p in points if not p.key.startswith("onset")]
            return onset, {p.args[2]["method"] for p in choices}

        circle = sa.Domain(walls="box", container="circle")
        onset, used = methods(circle, run.ALL_STEPPERS)
        assert onset == "container-exact"
        assert used == {"container-exact", "container-explicit"}, used
        onset, used = methods(sa.Domain(walls="box"), run.STEPPERS)
        assert onset == "spectral"
        assert used == {"spectral", "spectral-fd", *run.STEPPERS}, used
        """,
    )
