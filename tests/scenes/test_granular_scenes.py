"""Every registered scene shows what it promises."""

from __future__ import annotations

import dataclasses

import pytest

import pdegran
from pdegran.analysis import classify
from pdegran.scenes import (
    GranularScene,
    NoisyFlat,
    SceneBase,
    get_scene,
    register_scene,
    registered_scenes,
    registry,
)

pytestmark = pytest.mark.slow


def run(scene: SceneBase):
    """The initial and final state of a scene's run."""
    state, _ = scene.create()
    return state, scene.solve(state)


@pytest.mark.parametrize("name", sorted(registered_scenes()))
def test_scene_shows_its_result(name):
    """The final state has the promised kind (shrunk where the scene allows it)."""
    scene = get_scene(name)
    if scene.quick_size is not None:
        scene = scene.with_overrides(size=scene.quick_size)
    initial, final = run(scene)
    inside = scene.make_equation().inside(final.grid)  # classified in the container
    result = classify(final, inside=inside)
    assert result.kind == scene.expected, result
    if scene.grows:
        assert result.coverage > 1.5 * classify(initial, inside=inside).coverage
    if scene.expected == "localized":
        assert 0 < result.coverage < 0.5


def test_hexagon_scene_alternates_peak_and_cellular_phase():
    """After the eps = -3 step the peaks, after eps = +3 the cells (Fig. 5)."""
    scene = get_scene("hexagons")
    state, eq = scene.create()
    after_high = eq.solve(state, t_range=scene.steps + 1, tracker=None)  # odd t
    after_low = eq.solve(
        after_high, t_range=(scene.steps + 1, scene.steps + 2), tracker=None
    )
    assert classify(after_high).phase == "peaks"
    assert classify(after_low).phase == "cells"


def test_overrides_set_every_or_one_condition():
    """alpha sets every condition, conditions.1.alpha one of them."""
    scene = get_scene("hexagons")
    _, eq = scene.create(alpha=4)
    assert [c.alpha for c in eq.conditions] == [4, 4]
    _, eq = scene.create(**{"conditions.1.alpha": 6, "epsilon": -2})
    assert [c.alpha for c in eq.conditions] == [5, 6]
    assert [c.epsilon for c in eq.conditions] == [-2, -2]
    state, _ = scene.create(size=32, seed=4)
    assert state.grid.shape == (32, 32)
    _, eq = scene.create(radius=4, **{"conditions.0.radius": 3})
    assert eq.radius == 4
    assert [c.radius for c in eq.conditions] == [3, 4]


def test_overrides_choose_how_the_map_is_computed():
    """disc, the second stage's method and substeps and the precision are settable
    by name and reach the model and the initial state."""
    scene = get_scene("squares").with_overrides(
        disc="area", diffusion_method="euler", diffusion_steps=20, dtype="float32"
    )
    eq = scene.make_equation()
    assert (eq.disc, eq.diffusion_method, eq.diffusion_steps) == ("area", "euler", 20)
    state = scene.initial_state()
    assert state.dtype == "float32"
    assert state.data == pytest.approx(get_scene("squares").initial_state().data)
    fourier = scene.with_overrides(diffusion_method="spectral-fd")  # nothing compiles
    fourier.check(state, fourier.make_equation())  # the model takes float32 states


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"foo": 1}, "Unknown parameter 'foo'"),
        ({"disc": "disk"}, "disc must be one of"),
        ({"disc": 1}, "disc must be a name"),
        ({"diffusion_method": "fft"}, "diffusion_method must be one of"),
        ({"diffusion_steps": 1.5}, "diffusion_steps must be an integer"),
        ({"dtype": "float16"}, "float64 or float32"),
        ({"conditions.5.alpha": 1}, "conditions 0..1"),
        ({"alpha": -1}, "alpha must be > 0"),
        ({"steps": 0}, "steps must be an integer >= 1"),
        ({"size": 2.5}, "size must be an integer"),
        ({"spacing": 0}, "spacing must be > 0"),
    ],
)
def test_bad_overrides(overrides, match):
    """Bad overrides name the problem."""
    with pytest.raises(ValueError, match=match):
        get_scene("hexagons").create(**overrides)


def test_unknown_scene_lists_known_ones():
    """The error lists the registered scenes."""
    with pytest.raises(ValueError, match="squares"):
        get_scene("nothing")


def test_users_register_their_own_scene():
    """A user's scene is found by name; names are not silently replaced."""
    scene = GranularScene(
        name="test-bump",
        description="a user's scene",
        conditions=(pdegran.Condition(alpha=1, epsilon=0),),
        steps=5,
        size=32,
        initial=NoisyFlat(mean=5),
    )
    register_scene(scene)
    try:
        assert get_scene("test-bump") is scene
        state, eq = scene.create()
        assert state.data.mean() == pytest.approx(5, abs=1e-3)
        assert eq.conditions[0].alpha == 1
        with pytest.raises(ValueError, match="exists"):
            register_scene(scene)
        register_scene(dataclasses.replace(scene, steps=7), replace=True)
        assert get_scene("test-bump").steps == 7
    finally:
        registry._SCENES.pop("test-bump")
