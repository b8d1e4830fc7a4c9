"""The oscillon scenes keep their structure for the seeds their descriptions name."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from pdegran.analysis import census, classify
from pdegran.scenes import get_scene, registered_scenes
from pdegran.trackers.localized import BURST, LocalizedStructureTracker

pytestmark = pytest.mark.slow  # five seeds of 1000 steps per structure

STRUCTURES = sorted(
    name
    for name, scene in registered_scenes().items()
    if getattr(scene, "structure", None) is not None
)


def test_the_oscillon_structures_are_registered():
    """A single oscillon, a dipole, a tetramer and the chain."""
    assert {"oscillon", "dipole", "tetramer", "oscillon-chain"} <= set(STRUCTURES)


@pytest.mark.parametrize("name", STRUCTURES)
def test_structure_survives_for_its_seeds(name):
    """Over the scene's run, seeds 0 to 4: the ones in `survives` end localized, of
    period 2, with the number and arrangement of oscillons; the others do not."""
    scene = get_scene(name)
    structure = scene.structure
    for seed in range(5):
        state, eq = scene.create(seed=seed)
        tracker = LocalizedStructureTracker(pde.ConstantInterrupts(100, t_start=100))
        eq.solve(state, t_range=scene.steps + BURST - 1, tracker=[tracker])
        outcome = tracker.outcome()
        kept = (
            outcome.kind == "localized"
            and outcome.count == structure.count
            and outcome.arrangement == structure.arrangement
        )
        assert kept == (seed in structure.survives), (seed, outcome)
        if not kept:
            continue
        assert outcome.period == 2
        phases = census(*tracker.states).phases
        if structure.arrangement in {"dipole", "tetramer"}:  # one against the rest
            assert sorted(np.unique(phases, return_counts=True)[1]) == [
                1,
                structure.count - 1,
            ]


def test_growth_past_the_upper_limit():
    """A tetramer nucleates oscillons at eps = -2; at eps = +3 one oscillon becomes
    stripes that fill the domain."""
    scene = get_scene("oscillon-nucleation")
    state, eq = scene.create()
    start = census(state, eq.solve(state, t_range=1, tracker=None))
    assert (start.count, start.arrangement) == (4, "tetramer")
    final = eq.solve(state, t_range=scene.steps, tracker=None)
    after = eq.solve(final, t_range=(scene.steps, scene.steps + 1), tracker=None)
    assert census(final, after).count > 3 * start.count
    assert classify(final).coverage > 0.75

    scene = get_scene("oscillon-elongation")
    state, eq = scene.create()
    early = eq.solve(state, t_range=10, tracker=None)
    found = census(early, eq.solve(early, t_range=(10, 11), tracker=None))
    assert (found.count, classify(early).coverage < 0.5) == (1, True)
    result = classify(eq.solve(early, t_range=(10, scene.steps), tracker=None))
    assert (result.kind, result.coverage) == ("stripes", 1.0)


# alpha just outside each structure's window (README: oscillon 1.08-1.12 on 48^2,
# dipole 1.0025-1.0125, tetramer 0.59-0.61): below it the seed decays, above it
# the structure grows into more oscillons
OUTSIDE = {"oscillon": (1.07, 1.13), "dipole": (1.0, 1.03), "tetramer": (0.58, 0.62)}


@pytest.mark.parametrize("name", sorted(OUTSIDE))
def test_structure_lives_in_a_window_of_alpha(name):
    """Below the window the seed decays; above it the structure does not stay."""
    scene = get_scene(name)
    outcomes = []
    for alpha in OUTSIDE[name]:
        state, eq = scene.with_overrides(alpha=alpha).create(seed=0)
        tracker = LocalizedStructureTracker(pde.ConstantInterrupts(100, t_start=100))
        eq.solve(state, t_range=scene.steps + BURST - 1, tracker=[tracker])
        outcomes.append(tracker.outcome())
    below, above = outcomes
    assert below.kind == "decayed"
    assert above.kind == "invaded" or above.count > scene.structure.count, above
