"""The walls study on a small grid: the middle of a box and the onset in it."""

from __future__ import annotations

import json

import pytest


@pytest.mark.slow
def test_small_walls_study(run_study, tmp_path):
    """48^2, one seed: squares in the middle of the box and of the periodic grid,
    Case-2 fractions above 85 % (the paper's squares), and an onset bracket in
    [3, 7] for both."""
    argv = ["--quick", "--size", "48", "--seeds", "1", "--out", tmp_path]
    done = run_study("walls", *argv, "--part", "middle", "onset")
    assert "onset periodic" in done.stdout
    middle = json.loads((tmp_path / "middle.json").read_text())["data"]
    assert {row["walls"] for row in middle} == {True, False}
    assert all(row["case2_middle"] > 0.85 for row in middle)
    onset = json.loads((tmp_path / "onset.json").read_text())["data"]
    for row in onset["rows"]:
        assert 3 <= row["low"] < row["high"] <= 7
