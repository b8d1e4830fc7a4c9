"""GranularPDE and Condition: construction, validation, refusals of generic use."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran


@pytest.fixture
def grid():
    """A small periodic grid the paper's disc fits."""
    return pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)


def test_repr_is_readable():
    """The repr shows the parameters a user set, like py-pde's PDEs do."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3)
    assert (
        repr(eq) == "GranularPDE(alpha=3, epsilon=-3, radius=6, diffusion=3.65, c=0.7)"
    )
    alt = pdegran.GranularPDE(
        conditions=[
            pdegran.Condition(alpha=5, epsilon=-3),
            pdegran.Condition(alpha=5, epsilon=3, radius=4),
        ]
    )
    assert "Condition(alpha=5, epsilon=3, radius=4)" in repr(alt)


def test_conditions_inherit_model_values_and_cycle():
    """Unset fields come from the model; the step from n applies conditions[n % m]."""
    eq = pdegran.GranularPDE(
        conditions=[
            pdegran.Condition(alpha=5, epsilon=-3, diffusion=2.0),
            pdegran.Condition(alpha=5, epsilon=3),
        ],
        radius=5,
    )
    assert eq.conditions[0].radius == 5
    assert eq.conditions[0].diffusion == 2.0
    assert eq.conditions[1].diffusion == 3.65
    assert eq.condition_at(0).epsilon == -3
    assert eq.condition_at(7).epsilon == 3
    assert eq.condition_at(8.0).epsilon == -3


def test_parameters_are_json_native():
    """The parameters survive JSON, so storages keep them."""
    import json

    eq = pdegran.GranularPDE(alpha=np.float64(3), epsilon=np.int64(-3))
    params = json.loads(json.dumps(eq.parameters))
    assert params["conditions"][0] == {
        "alpha": 3.0,
        "epsilon": -3.0,
        "radius": 6.0,
        "diffusion": 3.65,
        "c": 0.7,
        "disc": "lattice",
        "diffusion_method": "spectral",
        "diffusion_steps": None,
    }
    assert params["disc"] == "lattice"
    assert params["slope"] == "pdegran.models.granular.functions.paper_slope"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"alpha": 0, "epsilon": 0}, "alpha must be > 0"),
        ({"alpha": np.inf, "epsilon": 0}, "alpha must be finite"),
        ({"alpha": 1, "epsilon": 0, "c": -1}, "c must be >= 0"),
        ({"alpha": 1, "epsilon": 0, "diffusion": -1}, "diffusion must be >= 0"),
        ({"conditions": []}, "must not be empty"),
        ({"alpha": 1}, "Give alpha and epsilon"),
        ({"alpha": 1, "epsilon": 0, "conditions": []}, "not both"),
        ({"conditions": [(1, 0)]}, "sequence of pdegran.GranularCondition"),
    ],
)
def test_bad_model_parameters(kwargs, match):
    """Bad parameters fail when the model is made, not during a run."""
    with pytest.raises(ValueError, match=match):
        pdegran.GranularPDE(**kwargs)


@pytest.mark.parametrize(
    ("make_grid", "match"),
    [
        (lambda: pde.CartesianGrid([[0, 32], [0, 16]], 32, periodic=True), "same on"),
        (lambda: pde.CartesianGrid([[0, 32]], 32, periodic=True), "2-D"),
        (lambda: pde.PolarSymGrid(10, 32), "CartesianGrid"),
        (lambda: pde.CartesianGrid([[0, 10], [0, 10]], 10, periodic=True), "not fit"),
        (
            lambda: pde.CartesianGrid([[0, 256], [0, 256]], 32, periodic=True),
            "at least the grid spacing",
        ),
    ],
)
def test_bad_grids_are_refused_before_running(make_grid, match):
    """The grid is checked when the solver is built, before compiling."""
    grid = make_grid()
    state = pde.ScalarField(grid, 10)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3)
    with pytest.raises(ValueError, match=match):
        eq.solve(state, t_range=1, tracker=None)


@pytest.mark.parametrize(
    ("value", "match"), [(np.nan, "non-finite"), (-1.0, "must not be negative")]
)
def test_bad_states_are_refused(grid, value, match):
    """Non-finite or negative densities are refused before the first step."""
    state = pdegran.initial_state(grid, seed=1)
    state.data[3, 4] = value
    with pytest.raises(ValueError, match=match):
        pdegran.GranularPDE(alpha=3, epsilon=-3).solve(state, t_range=1, tracker=None)


def test_too_negative_epsilon_is_refused_for_the_disc(grid):
    """(1/K)^eps overflows for eps far below zero: refuse it with the reason."""
    state = pdegran.initial_state(grid, seed=1)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-400, radius=4)
    with pytest.raises(ValueError, match="epsilon is too negative"):
        eq.solve(state, t_range=1, tracker=None)


@pytest.mark.parametrize("solver", ["euler", "explicit", "scipy", "implicit"])
def test_generic_solvers_are_refused(grid, solver):
    """py-pde's integrators need an evolution rate, which a map does not have."""
    state = pdegran.initial_state(grid, seed=1)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3)
    with pytest.raises(ValueError, match="not a differential equation"):
        eq.solve(state, t_range=1, solver=solver)


def test_evolution_rate_and_direct_solvers_explain(grid):
    """Calling py-pde's machinery directly gives the same explanation."""
    state = pdegran.initial_state(grid, seed=1)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3)
    with pytest.raises(ValueError, match="not a differential equation"):
        eq.evolution_rate(state)
    controller = pde.Controller(pde.EulerSolver(eq), t_range=1, tracker=None)
    with pytest.raises(ValueError, match="not a differential equation"):
        controller.run(state, dt=0.1)


@pytest.mark.parametrize("t_range", [10.5, (0.5, 6.5), (0, np.inf)])
def test_fractional_time_ranges_are_refused(grid, t_range):
    """Time counts whole collisions; a half step has no meaning."""
    state = pdegran.initial_state(grid, seed=1)
    with pytest.raises(ValueError, match="whole numbers of collisions"):
        pdegran.GranularPDE(alpha=3, epsilon=-3).solve(state, t_range=t_range)


def test_bad_state_is_refused_before_storages_write(grid, tmp_path):
    """Validation runs before py-pde's trackers start, so no file is left behind."""
    state = pdegran.initial_state(grid, seed=1)
    state.data[0, 0] = np.nan
    path = tmp_path / "run.h5"
    with pytest.raises(ValueError, match="non-finite"):
        pdegran.GranularPDE(alpha=3, epsilon=-3).solve(
            state, t_range=2, tracker=pde.FileStorage(path).tracker(1)
        )
    assert not path.exists()


def test_complex_state_is_refused(grid):
    """A complex density gets a clear error, not a numba typing error."""
    state = pde.ScalarField(grid, 10 + 0j)
    with pytest.raises(ValueError, match="real numbers"):
        pdegran.GranularPDE(alpha=3, epsilon=-3).solve(state, t_range=1, tracker=None)


@pytest.mark.parametrize("dt", [0.5, 2, 0.1])
def test_other_time_steps_are_refused(grid, dt):
    """One step is one collision."""
    state = pdegran.initial_state(grid, seed=1)
    with pytest.raises(ValueError, match="dt must be 1"):
        pdegran.GranularPDE(alpha=3, epsilon=-3).solve(state, t_range=2, dt=dt)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"noise": -1}, "noise must be >= 0"), ({"mean": 1, "noise": 2}, "negative")],
)
def test_initial_state_refuses_bad_values(grid, kwargs, match):
    """The noisy flat state must stay non-negative."""
    with pytest.raises(ValueError, match=match):
        pdegran.initial_state(grid, **kwargs)


def test_initial_state_is_uniform_noise(grid):
    """Deviations lie in [-noise, noise] and are reproducible by seed."""
    state = pdegran.initial_state(grid, mean=10, noise=1e-3, seed=4)
    assert np.abs(state.data - 10).max() <= 1e-3
    np.testing.assert_array_equal(
        state.data, pdegran.initial_state(grid, mean=10, noise=1e-3, seed=4).data
    )
