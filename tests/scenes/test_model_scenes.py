"""Scenes of the coupled map and the order-parameter model: overrides and checks.

That each scene shows its promised kind is tested for every registered scene in
``test_granular_scenes.py``.
"""

from __future__ import annotations

import pytest

from pdegran.analysis import classify, find_oscillons
from pdegran.scenes import CoupledMapScene, OrderParameterScene, get_scene
from pdegran.trackers import PeriodicStateTracker


def test_coupled_map_scene_overrides():
    """r sets every condition, conditions.<i>.beta one, beta the model's."""
    scene = get_scene("ccm-stripes")
    assert isinstance(scene, CoupledMapScene)
    _, eq = scene.create(r=1.5, beta=3)
    assert [(c.r, c.beta) for c in eq.conditions] == [(1.5, 3.0)]
    _, eq = scene.create(**{"conditions.0.beta": 5})
    assert (eq.beta, eq.conditions[0].beta) == (2.0, 5.0)
    with pytest.raises(ValueError, match="r must be > 0"):
        scene.create(r=0)


def test_order_parameter_scene_overrides_and_dt_limit():
    """Overrides reach the model and the initial state; dt above the limit fails."""
    scene = get_scene("ta-stripes")
    assert isinstance(scene, OrderParameterScene)
    state, eq = scene.create(rho0=0.8, gamma=3.1, size=24)
    assert state[2].average == pytest.approx(0.8)
    assert state.grid.shape == (24, 24)
    assert eq.gamma == 3.1
    bad = scene.with_overrides(dt=1.0)
    with pytest.raises(ValueError, match="above the stability limit"):
        bad.check(*bad.create())
    with pytest.raises(ValueError, match="beta must be > 0"):
        scene.create(beta=0)


@pytest.mark.slow
def test_coupled_map_oscillon_is_single_and_period_two():
    """One oscillon, repeating every two collisions."""
    scene = get_scene("ccm-oscillon").with_overrides(size=64)
    state, eq = scene.create()
    tracker = PeriodicStateTracker(interrupts=scene.steps)
    final = eq.solve(state, scene.steps + 8, tracker=tracker)
    assert classify(final).kind == "localized"
    assert find_oscillons(final).count == 1
    assert tracker.period == 2
