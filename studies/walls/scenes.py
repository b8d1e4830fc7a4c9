"""Measure the wall and container scenes over seeds 0 to 4 (what their descriptions say).

For each scene and seed: the kind of the last two states (classified inside the
container), and for the stripe scenes the orientation of the stripes at the walls:
in the band within one wavelength of a wall (corners left out), the share of the
squared gradient along the wall, ``perpendicular = <(d/dt sigma)^2> / <|grad
sigma|^2>`` with t the direction along the wall: 1 for stripes that meet the wall at
right angles, 0 for stripes parallel to it, 1/2 for no preferred orientation.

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


def wall_orientation(data: np.ndarray, periodic, wavelength: float) -> float | None:
    """The share of the squared gradient along the walls, in bands one wavelength
    wide (None without walls)."""
    band = max(2, int(round(wavelength)))
    g0, g1 = np.gradient(data)
    along, total = 0.0, 0.0
    inner = slice(band, data.shape[0] - band)  # leave the corners out
    for axis, wraps in enumerate(periodic):
        if wraps:
            continue
        for edge in (slice(0, band), slice(data.shape[axis] - band, None)):
            part = (edge, inner) if axis == 0 else (inner, edge)
            tangential = g1 if axis == 0 else g0
            along += float(np.sum(tangential[part] ** 2))
            total += float(np.sum(g0[part] ** 2 + g1[part] ** 2))
    return None if total == 0 else along / total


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
        results[name] = {"expected": expected, "shown": shown, "runs": runs}
        print(name, shown, [r["kinds"] for r in runs],
              [round(r.get("perpendicular") or 0, 2) for r in runs],
              round(sum(r["seconds"] for r in runs)), "s", flush=True)
        RESULTS.parent.mkdir(exist_ok=True)
        write_json(RESULTS, results, indent=1)


if __name__ == "__main__":
    main()
