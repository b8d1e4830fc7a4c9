"""The phase-diagram study reruns the stored sweeps (tiny here) and resumes."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

STORED = Path(__file__).parents[2] / "studies" / "phase_diagram" / "results"


def test_stored_sweeps_hold_their_settings():
    """Every result folder holds the settings the script reruns, and its tables."""
    for name in ("fig4", "wide-c0.7", "noise-c0.7", "wide-c1.0", "noise-c1.0"):
        settings = json.loads((STORED / name / "sweep.json").read_text())
        assert settings["format"] == 1
        with open(STORED / name / "transitions.csv") as file:
            assert {r["transition"] for r in csv.DictReader(file)} >= {"onset"}
    fig4 = json.loads((STORED / "fig4" / "sweep.json").read_text())["sweep"]
    assert len(fig4["epsilons"]) == 7
    assert fig4["size"] == 128


@pytest.mark.slow
def test_tiny_sweeps_run_and_resume_to_the_same_files(run_study, tree, tmp_path):
    """Two tiny sweeps from their stored settings; a rerun needs --resume and then
    recomputes nothing (no file is rewritten but the tables) and writes the same
    files."""
    out = tmp_path / "diagrams"
    args = ["--out", out, "--tiny", "--workers", "1", "--sweeps", "fig4", "wide-c1.0"]
    run_study("phase_diagram", *args)
    for name in ("fig4", "wide-c1.0"):
        settings = json.loads((out / name / "sweep.json").read_text())["sweep"]
        assert settings["size"] == 32
        assert len(settings["alphas"]) == 3
        assert (out / name / "phase_diagram.png").stat().st_size > 1000
    assert (
        json.loads((out / "wide-c1.0" / "sweep.json").read_text())["sweep"]["c"] == 1.0
    )
    before = tree(out)
    refused = run_study("phase_diagram", *args, check=False)
    assert refused.returncode == 2
    assert "pass --resume" in refused.stderr
    run_study("phase_diagram", *args, "--resume")
    after = tree(out)
    assert after.keys() == before.keys()
    for path, (content, mtime) in before.items():
        assert after[path][0] == content
        if "/points/" in path:
            assert after[path][1] == mtime  # read, not recomputed
