"""The kink study (``studies/kinks``): following two fronts across the periodic box,
their fates, and the script end to end on a tiny range, with its resumption; the
kinks of squares the same way.

The study's modules are not imported here: each test runs its code in the study's
folder (``python -c``), where they import by name as the script imports them.
"""

from __future__ import annotations

import csv
import json

import pytest


def test_tracks_fates_and_scene(study_python):
    """A front that crosses the box's edge is followed on; two fronts that meet
    annihilate, two lost far apart annihilate in place; the scene at another
    condition grows its stripes there too."""
    code = """
    import numpy as np
    import pytest

    import kink_points as kp

    series = [[1.0, 32.0], [31.8, 63.0], [31.5, 62.9], []]
    tracks = kp.unwrap(series, (0.0, 32.0))
    np.testing.assert_allclose(tracks[:3], [[1, 32], [-1, 31.8], [-1.1, 31.5]])
    assert np.isnan(tracks[3]).all()
    data = {"count": [2, 2, 2, 0], "amplitude": [2.0, 2.0, 2.0, 2.0]}
    assert kp.fate(tracks, data, 0.1) == "annihilate (in place)"
    meeting = kp.unwrap([[4.0, 32.0], [10.0, 27.0], [16.0, 22.0], []], (0.0, 32.0))
    assert kp.fate(meeting, data, 1.0) == "annihilate (met)"
    assert kp.fate(tracks, data | {"count": [2, 2, 2, 4]}, 1) == "broke up"
    decaying = data | {"amplitude": [2, 2, 2, 0.5]}
    assert kp.fate(meeting, decaying, 1) == "faded"
    dipped = {"count": [2, 2, 2, 2, 0], "amplitude": [2, 2, 2, 0.1, 2]}
    assert kp.fate(tracks, dipped, 1) == "annihilate (in place)"
    assert kp.fate(tracks, dipped | {"amplitude": [2] * 5}, 1) == "broke up"
    still = kp.unwrap([[0.0, 32.0]] * 3, (0.0, 32.0))
    assert kp.fate(still, data, 0.001) == "stay"
    assert kp.fate(still, data, 0.1) == "drift"
    jumped = kp.unwrap([[0.0, 32.0], [0.5, 32.0], [0.5, 45.0]], (0.0, 32.0))
    assert np.isnan(jumped[2]).all()  # another front, not the one at 32
    assert kp.fate(jumped, {"count": [2] * 3, "amplitude": [2] * 3}, 0) == "broke up"

    record = {"time": [0.0, 2.0, 4.0, 6.0], "count": [2, 2, 2, 0],
              "positions": [[0.0, 32.0], [63.8, 32.2], [63.6, 32.4], []],
              "widths": [[8.0, 9.0]] + [[8.0, 8.0]] * 2 + [[]],
              "amplitude": [2.0] * 4, "start_kind": "stripes"}  # fmt: skip
    summary = kp.summarize(record)
    np.testing.assert_allclose(summary["velocities"], [-0.1, 0.1])
    assert summary["speed"] == pytest.approx(0.1)
    assert (summary["lifetime"], summary["width"]) == (6.0, 8.5)
    assert summary["fate"] == "annihilate (in place)"
    assert kp.summarize(record | {"start_kind": "flat"})["fate"] == "no stripes"

    scene = kp.scene_at(5.0, -1.0, 3, 40)
    assert [(c.alpha, c.epsilon) for c in scene.conditions] == [(5.0, -1.0)]
    source = scene.initial.source
    assert [(c.alpha, c.epsilon) for c in source.conditions] == [(5.0, -1.0)]
    assert (scene.seed, scene.steps, source.steps) == (3, 40, 200)
    """
    study_python("kinks", code)


def test_kinks_of_squares_end_where_squares_turn_into_stripes(study_python):
    """A run of squares is followed until the first look that finds stripes (turned
    into stripes, if both fronts were still followed then), is no squares where the
    source grew none, and has the stripes' fates otherwise; a tiny point runs."""
    code = """
    import numpy as np

    import kink_points as kp

    record = {"time": [0.0, 2.0, 4.0, 6.0], "count": [2] * 4,
              "positions": [[0.0, 32.0]] * 4, "widths": [[8.0, 8.0]] * 4,
              "amplitude": [2.0] * 4, "start_kind": "disordered",
              "pattern": "squares", "source_kind": "squares",
              "kind_time": [0.0, 4.0], "kinds": ["disordered", "squares"]}  # fmt: skip
    assert kp.summarize(record)["fate"] == "stay"
    last = kp.summarize(record | {"positions": [[0.0, 32.0]] * 3 + [[5.0, 60.0]]})
    assert (last["final_fronts"], last["final_gap"]) == (2, 9.0)
    changed = kp.summarize(record | {"kinds": ["squares", "stripes"]})
    assert (changed["fate"], changed["lifetime"]) == ("turned into stripes", 4.0)
    assert changed["formed"] and len(changed["tracks"]) == 2  # the records before
    at_once = kp.summarize(record | {"kinds": ["stripes", "stripes"]})
    assert (at_once["fate"], at_once["lifetime"]) == ("turned into stripes", 0.0)
    lost = kp.summarize(record | {
        "count": [2, 2, 0, 0], "positions": [[0.0, 32.0]] * 2 + [[]] * 2,
        "kind_time": [0.0, 6.0], "kinds": ["squares", "stripes"]})  # fmt: skip
    assert (lost["fate"], lost["lifetime"]) == ("annihilate (in place)", 4.0)
    none = kp.summarize(record | {"source_kind": "flat"})
    assert (none["fate"], none["formed"]) == ("no squares", False)

    scene = kp.scene_at(3.0, -3.0, 1, 20, squares=4)
    lattice = scene.initial.source.initial
    assert (lattice.axes, lattice.wavelengths) == ((0, 1), 4)
    point = kp.run_point(3.0, -3.0, 0, 10, 2, 4)["record"]
    assert (point["pattern"], point["wavelengths"]) == ("squares", 4)
    assert point["source_kind"] == "squares"
    assert abs(point["source_wavelength"] - 16) < 0.5  # the lattice's, grown
    assert point["kind_time"] == [0.0, 10.0]
    np.testing.assert_allclose(point["positions"][0], [1.0, 31.0], atol=1.5)
    assert kp.summarize(point)["fate"] in kp.FATES
    """
    study_python("kinks", code)


ARGV = ["--alphas", "8", "--epsilons", "1", "3", "--seeds", "1", "--steps", "40"]


@pytest.mark.slow
def test_study_end_to_end_and_resume(run_study, tree, tmp_path):
    """Two conditions, 40 collisions: at eps +1 the kinks stay where they start,
    at eps +3 they are gone within 20 collisions. A resumed study runs nothing and
    writes the same table."""
    out, work = tmp_path / "out", tmp_path / "work"
    argv = ["--out", out, "--work", work, "--workers", "2", *ARGV]
    run_study("kinks", *argv)
    with open(out / "kinks.csv") as file:
        rows = {float(r["epsilon"]): r for r in csv.DictReader(file)}
    assert rows[1.0]["fate"] == "stay"
    assert float(rows[1.0]["speed"]) < 0.01
    assert rows[3.0]["fate"].startswith("annihilate")
    assert float(rows[3.0]["lifetime"]) <= 20
    assert (out / "kink_velocity.png").stat().st_size > 10_000
    before = tree(tmp_path, skip=("kinks.json", "kink_velocity.png"))
    assert run_study("kinks", *argv, check=False).returncode == 2
    run_study("kinks", *argv, "--resume")
    assert json.loads((out / "kinks.json").read_text())["computed"] == 0
    after = tree(tmp_path, skip=("kinks.json", "kink_velocity.png"))
    assert after.keys() == before.keys()
    for path, (content, mtime) in before.items():
        assert after[path][0] == content, path
        if path.startswith("work"):
            assert after[path][1] == mtime


@pytest.mark.slow
def test_squares_end_to_end(run_study, tmp_path):
    """Kinks of squares from the command line, tiny: a lattice of four wavelengths at
    alpha 3, eps -3 (squares) and +1 (the source decays: no squares), into their own
    files beside the stripes' names."""
    out, work = tmp_path / "out", tmp_path / "work"
    argv = ["--pattern", "squares", "--wavelengths", "4", "--alphas", "3"]
    argv += ["--epsilons", "-3", "1", "--seeds", "1", "--steps", "20"]
    run_study("kinks", *argv, "--out", out, "--work", work, "--workers", "2")
    assert sorted(p.name for p in out.iterdir()) == [
        "kink_squares.png", "kinks_squares.csv", "kinks_squares.json"]  # fmt: skip
    with open(out / "kinks_squares.csv") as file:
        rows = {float(r["epsilon"]): r for r in csv.DictReader(file)}
    assert rows[1.0]["fate"] == "no squares"
    assert rows[-3.0]["source_kind"] == "squares"
    assert rows[-3.0]["fate"] in {"stay", "drift", "turned into stripes"}
    summary = json.loads((out / "kinks_squares.json").read_text())
    assert summary["settings"]["pattern"] == "squares"
    assert summary["settings"]["wavelengths"] == [4]
