"""Measure the wall and container scenes over seeds 0 to 4 (for their descriptions).

For each scene and seed: the kind of the last two states (classified inside the
container), and for the scenes with walls the orientation of the pattern at each wall:
in the band within one wavelength of the wall (corners left out), the share of the
squared gradient along the wall, ``<(d sigma / dt)^2> / <|grad sigma|^2>`` with t the
direction along the wall: near 1 for stripes that meet the wall at right angles, near
0 for stripes parallel to it; a wall counts as "perpendicular" above 2/3, "parallel"
below 1/3, "mixed" between.

Run: ``NUMBA_NUM_THREADS=1 python studies/walls/scenes.py [NAME ...]``; writes
``studies/walls/results/scenes.json``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from pdegran.analysis import classify
from pdegran.core.io import json_native, write_json
from pdegran.scenes import get_scene

SCENES = [
    "box-squares",
    "box-stripes",
    "channel-stripes",
    "circle-squares",
    "circle-stripes",
    "circle-hexagons",
    "circle-oscillon",
]
RESULTS = Path(__file__).with_name("results") / "scenes.json"


def wall_orientation(data: np.ndarray, periodic, wavelength: float) -> list[float]:
    """For each wall, the share of the squared gradient along it in the band one
    wavelength wide beside it (corners left out)."""
    band = max(2, round(wavelength))
    g0, g1 = np.gradient(data)
    inner = slice(band, data.shape[0] - band)
    shares = []
    for axis, wraps in enumerate(periodic):
        if wraps:
            continue
        tangential = g1 if axis == 0 else g0
        for edge in (slice(0, band), slice(data.shape[axis] - band, None)):
            part = (edge, inner) if axis == 0 else (inner, edge)
            total = float(np.sum(g0[part] ** 2 + g1[part] ** 2))
            shares.append(float(np.sum(tangential[part] ** 2)) / total)
    return shares


def orientation_counts(runs: list[dict]) -> dict[str, int]:
    """How many walls the stripes meet at right angles, run parallel to, or neither
    (share above 2/3, below 1/3, between)."""
    shares = [share for run in runs for share in run.get("perpendicular", [])]
    return {
        "perpendicular": sum(share > 2 / 3 for share in shares),
        "parallel": sum(share < 1 / 3 for share in shares),
        "mixed": sum(1 / 3 <= share <= 2 / 3 for share in shares),
    }


def measure(name: str, seed: int) -> dict:
    """Run one scene with one seed and measure its final states."""
    scene = get_scene(name).with_overrides(seed=seed)
    state, eq = scene.create()
    start = time.perf_counter()
    before = scene.solve(state, steps=scene.steps - 1)
    last = eq.solve(before, t_range=(scene.steps - 1, scene.steps), tracker=None)
    inside = eq.inside(last.grid)
    kinds = [classify(f, inside=inside) for f in (before, last)]
    result = {
        "seed": seed,
        "kinds": [k.kind for k in kinds],
        "wavelength": json_native(kinds[-1].wavelength),
        "seconds": time.perf_counter() - start,
    }
    if scene.container is None and scene.walls != "periodic":
        result["perpendicular"] = wall_orientation(
            last.data, last.grid.periodic, kinds[-1].wavelength
        )
    return result


def main() -> None:
    names = sys.argv[1:] or SCENES
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    for name in names:
        runs = [measure(name, seed) for seed in range(5)]
        expected = get_scene(name).expected
        shown = sum(expected in run["kinds"] for run in runs)
        walls = orientation_counts(runs)
        results[name] = {"expected": expected, "shown": shown, "runs": runs}
        if any(walls.values()):
            results[name]["walls"] = walls
        seconds = sum(run["seconds"] for run in runs)
        kinds = [run["kinds"] for run in runs]
        print(f"{name}: {shown}/5 {kinds} walls {walls} ({seconds:.0f} s)", flush=True)
        RESULTS.parent.mkdir(exist_ok=True)
        write_json(RESULTS, results, indent=1)


if __name__ == "__main__":
    main()
