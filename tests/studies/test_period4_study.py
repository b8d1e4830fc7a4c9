"""The period-4 search (``studies/period4``): its cycles, the signature of a state's
phases, and the script end to end on a tiny range, with its resumption.

The study's modules are not imported here: each test runs its code in the study's
folder (``python -c``), where they import by name as the script imports them.
"""

from __future__ import annotations

import csv
import json

import pytest


def test_cycles_signatures_and_categories(study_python):
    """Each family's cycle of conditions; the signs of the phases; the categories."""
    code = """
    import numpy as np

    import period4_points as pp
    import run

    args = run.parse_args(["--points", "2", "--epsilons", "-1", "0", "2",
                           "--work", "/nonexistent"])
    panels = {(p["family"], p["cycle"], p["epsilon"]): p for p in run.panels(args)}
    assert len(panels) == 1 + 4 + 4 * 2  # strength at eps -3 and 0
    assert panels["mobility", "AB", None]["y"] == [-1, 2]  # eps = 0 is one condition
    mobility = panels["mobility", "AABB", None]
    assert run.conditions(mobility, 5, 2) == [[5, 2], [5, 2], [5, -2], [5, -2]]
    strength = panels["strength", "AAB", -3]
    assert run.conditions(strength, 0.5, 20) == [[0.5, -3], [0.5, -3], [20, -3]]
    assert run.conditions(panels["single", "A", None], 12, -1) == [[12, -1]]

    rng = np.random.default_rng(1)
    s = rng.standard_normal((16, 16))
    assert pp.signature([s, -s, s, -s]) == "+-+-"
    assert pp.signature([s, 0.5 * s, -s, -2 * s]) == "++--"
    assert run.character("+-+-") == "f/2"
    assert run.character("+--+") == "f/4"
    assert run.character("+---") == "held"  # two weak collisions of AABB
    base = {"flat": False, "period": 4}
    assert pp.category(base) == "4"
    assert pp.category(base | {"period": 6}) == "other"
    assert pp.category(base | {"period": None}) == "other"
    assert pp.category(base | {"flat": True, "period": 1}) == "flat"
    assert pp.key([[0.1, 3], [40, 3]], 64, 360, 0) == "a0.1e3+a40e3-n64-t360-s0"
    """
    study_python("period4", code)


ARGV = [
    "--families", "single", "strength", "--points", "2", "--epsilons", "0",
    "--strength-epsilons", "0", "--size", "32", "--steps", "60", "--workers", "2",
]  # fmt: skip


@pytest.mark.slow
def test_search_end_to_end_and_resume(run_study, tree, tmp_path):
    """A tiny search (32^2, 60 collisions): flat below onset and period 2 far above
    it with one condition; a weak and a strong collision in turn (alpha 0.1 and 40)
    give period 4, changing sign every second collision. A resumed search runs
    nothing and writes the same files."""
    out, work = tmp_path / "out", tmp_path / "work"
    argv = ["--out", out, "--work", work, *ARGV]
    run_study("period4", *argv)
    with open(out / "points.csv") as file:
        rows = list(csv.DictReader(file))
    assert len(rows) == 2 + 4 * 4
    single = {float(r["x"]): r for r in rows if r["family"] == "single"}
    assert single[1.0]["category"] == "flat"
    assert single[100.0]["category"] == "2"
    pairs = [
        r
        for r in rows
        if r["cycle"] == "AB" and {float(r["x"]), float(r["y"])} == {0.1, 40.0}
    ]
    assert len(pairs) == 2  # (0.1, 40) and (40, 0.1): one cycle, shifted
    assert {(r["category"], r["character"]) for r in pairs} == {("4", "f/4")}
    summary = json.loads((out / "search.json").read_text())
    assert summary["points"] == len(rows)
    assert sum(summary["categories"].values()) == len(rows)
    for name in ("period_map.png", "period4_states.png"):
        assert (out / name).stat().st_size > 10_000
    before = tree(tmp_path, skip=("search.json",))
    refused = run_study("period4", *argv, check=False)
    assert refused.returncode == 2
    assert "--resume" in refused.stderr
    run_study("period4", *argv, "--resume")
    assert json.loads((out / "search.json").read_text())["computed"] == 0
    after = tree(tmp_path, skip=("search.json",))
    assert after.keys() == before.keys()
    for path, (content, mtime) in before.items():
        if path.endswith(".png"):
            continue  # the map's note gives the wall time
        assert after[path][0] == content, path
        if path.startswith("work"):
            assert after[path][1] == mtime
