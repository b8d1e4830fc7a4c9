"""The period-4 scenes: the state repeats every four collisions, not every two."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from pdegran.analysis import classify, period
from pdegran.scenes import get_scene

pytestmark = pytest.mark.slow

SIGN_EVERY = {"f4-squares": 2, "f4-stripes": 2, "f4-hexagons": 1}
"""dict: collisions between the pattern's changes of sign (2: f/4, 1: as f/2)"""


def last_states(scene, seed: int, count: int = 25) -> list[np.ndarray]:
    """The last `count` states of the scene's run with a noise seed."""
    scene = scene.with_overrides(seed=seed)
    state, eq = scene.create()
    storage = pde.MemoryStorage()
    times = range(scene.steps - count + 1, scene.steps + 1)
    eq.solve(state, t_range=scene.steps, tracker=storage.tracker(times))
    return [field.data for field in storage]


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


@pytest.mark.parametrize("name", sorted(SIGN_EVERY))
@pytest.mark.parametrize("seed", range(5))
def test_period_four_for_five_seeds(name, seed):
    """Period 4 among 1 to 12 for seeds 0 to 4, as the scene states; the pattern
    changes sign every collision (f/2 character) or every second one (f/4)."""
    scene = get_scene(name)
    states = last_states(scene, seed)
    assert period(states, periods=range(1, 13)) == 4
    next_one = correlation(states[-1], states[-2])
    second = correlation(states[-1], states[-3])
    if SIGN_EVERY[name] == 2:
        assert second < -0.5  # one of the last two collisions kept the sign
        assert max(next_one, correlation(states[-2], states[-3])) > 0.5
    else:
        assert next_one < -0.9
        assert second > 0.5
    if seed == scene.seed:
        assert classify(pde.ScalarField(scene.make_grid(), states[-1])).kind == (
            scene.expected
        )
