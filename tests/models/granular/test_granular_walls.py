"""The granular model in a box, a channel and a container: checks, defaults, mass."""

from __future__ import annotations

import json

import numpy as np
import pde
import pytest

import pdegran


def box(size=24, periodic=False) -> pde.CartesianGrid:
    """A square grid of `size` cells with walls (or periodic per axis)."""
    return pde.CartesianGrid([[0, size], [0, size]], size, periodic=periodic)


def model(**kwargs) -> pdegran.GranularPDE:
    """The squares condition at R = 3."""
    return pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3, **kwargs)


def test_defaults_follow_the_container():
    """spectral without a container, container-exact with one."""
    assert model().diffusion_method == "spectral"
    eq = model(container="circle")
    assert eq.diffusion_method == "container-exact"
    assert "container='circle'" in repr(eq)
    assert "diffusion_method" not in repr(eq)
    assert (
        model(
            container="circle",
            diffusion_method="container-explicit",
            diffusion_steps=16,
        ).diffusion_method
        == "container-explicit"
    )


@pytest.mark.parametrize(
    ("container", "match"),
    [
        (np.ones((20, 24), bool), "shape"),
        (np.zeros((24, 24), bool), "empty"),
        (np.ones((24, 24), int), "boolean"),
        ("hexagon", "container must be"),
    ],
)
def test_bad_containers_are_refused_before_any_step(container, match):
    """A mask of the wrong shape, an empty one, or a bad name: one ValueError, when
    the model is made or when it sees the grid, before anything runs."""
    state = pde.ScalarField(box(), 1.0)
    with pytest.raises(ValueError, match=match):
        model(container=container).solve(state, t_range=2, tracker=None)
    assert (state.data == 1).all()


def test_grains_outside_are_refused_before_any_step():
    """A state with grains outside the container is refused; nothing is simulated."""
    state = pde.ScalarField(box(), 1.0)
    eq = model(container="circle")
    with pytest.raises(ValueError, match="outside the container"):
        eq.solve(state, t_range=2, tracker=None)
    assert (state.data == 1).all()


def test_methods_without_container_support_are_refused_by_the_model():
    """A condition that asks for the FFT in a container is refused before it runs."""
    eq = model(container="circle", diffusion_method="spectral")
    state = eq.initial_state(box(), seed=0)
    with pytest.raises(ValueError, match="cannot diffuse in a container"):
        eq.check_state(state)


def run_keeping_grains(periodic, container, *, seed: int, steps: int):
    """Both stages from a noisy layer for `steps`; asserts the mass to 1e-12 and the
    outside empty, returns the final state."""
    eq = model(container=container)
    grid = box(periodic=periodic)
    state = eq.initial_state(grid, seed=seed, noise=1)
    mass = state.data.sum()
    result = eq.solve(state, t_range=steps, tracker=None)
    assert result.data.sum() == pytest.approx(mass, rel=1e-12)
    inside = eq.inside(grid)
    if inside is not None:
        assert not result.data[~inside].any()
    return result


@pytest.mark.parametrize(
    ("periodic", "container"),
    [(False, None), ([True, False], None), (True, "circle"), (False, "circle")],
)
def test_map_conserves_mass_and_leaves_the_outside_empty(periodic, container):
    """Both stages together keep every grain inside, to 1e-12 over 200 steps."""
    result = run_keeping_grains(periodic, container, seed=1, steps=200)
    assert result.data.std() > 1  # a pattern formed
    assert result.data.min() > -1e-12 * result.data.max()


def test_initial_state_is_empty_outside_and_case2_counts_inside():
    """The model's initial state holds no grains outside; the Case-2 fraction is one
    of the sites inside."""
    eq = model(container="circle")
    grid = box()
    state = eq.initial_state(grid, seed=0)
    inside = eq.inside(grid)
    assert not state.data[~inside].any()
    assert (state.data[inside] > 9).all()
    steps = eq.make_steps(state)
    case2 = steps[0](state.data)
    assert eq.step_info(case2, state)["case2_fraction"] == case2 / inside.sum()


def test_parameters_name_the_container_as_json():
    """The container is recorded: its name, or the mask's rows."""
    assert model(container="circle").parameters["container"] == "circle"
    assert model().parameters["container"] is None
    mask = np.zeros((4, 3), bool)
    mask[1:3, 1] = True
    rows = json.loads(json.dumps(model(container=mask).parameters))["container"]
    assert rows == ["000", "010", "010", "000"]
    assert np.array_equal(np.array([[c == "1" for c in r] for r in rows]), mask)


@pytest.mark.slow
@pytest.mark.parametrize(("periodic", "container"), [(False, None), (True, "circle")])
def test_map_conserves_mass_over_1000_steps(periodic, container):
    """Both stages over 1000 steps: mass to 1e-12, the outside empty."""
    run_keeping_grains(periodic, container, seed=2, steps=1000)
