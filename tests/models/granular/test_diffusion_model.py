"""The diffusion method as an option of the model and of each condition."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pde
import pytest

import pdegran

NUMPY = {"backend": "numpy"}


@pytest.fixture
def state():
    """A flat layer with noise on a small grid."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    return pdegran.initial_state(grid, seed=2)


def hexagon_model(**kwargs):
    """The alternating conditions, the first with its own diffusion method."""
    conditions = [
        pdegran.Condition(alpha=5, epsilon=-3, diffusion_method="spectral-fd"),
        pdegran.Condition(alpha=5, epsilon=3),
    ]
    return pdegran.GranularPDE(conditions=conditions, radius=3, **kwargs)


def test_method_is_recorded_in_parameters_info_and_files(state, tmp_path):
    """The method, its substeps and options reach solver.info and HDF5 files."""
    options = NUMPY | {"maxerror": 1e-6}
    eq = hexagon_model(
        diffusion_method="crank-nicolson", diffusion_steps=8, diffusion_options=options
    )
    assert [cond.diffusion_method for cond in eq.conditions] == [
        "spectral-fd",
        "crank-nicolson",
    ]
    path = tmp_path / "run.h5"
    eq.solve(state, t_range=2, tracker=pde.FileStorage(path).tracker(1))
    model = pde.FileStorage(path, write_mode="read_only").info["solver"]["model"]
    assert model == json.loads(json.dumps(eq.parameters))
    assert model["diffusion_method"] == "crank-nicolson"
    assert model["diffusion_steps"] == 8
    assert model["diffusion_options"] == options
    assert model["conditions"][0]["diffusion_method"] == "spectral-fd"
    assert model["conditions"][1]["diffusion_steps"] == 8
    assert "diffusion_method='crank-nicolson'" in repr(eq)
    assert "diffusion_method='spectral-fd'" in repr(eq)  # the first condition's own


def test_default_is_the_spectral_stage(state):
    """Naming the default changes nothing, bit for bit."""
    default = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    named = pdegran.GranularPDE(
        alpha=3, epsilon=-3, radius=3, diffusion_method="spectral"
    )
    np.testing.assert_array_equal(
        default.solve(state, t_range=5, tracker=None).data,
        named.solve(state, t_range=5, tracker=None).data,
    )


def test_stages_are_built_once_and_shared(state):
    """solve builds the steps twice; py-pde's solver is built once, and conditions
    with the same diffusion share it. A model with built stages still pickles."""
    eq = pdegran.GranularPDE(
        conditions=[
            pdegran.Condition(alpha=5, epsilon=-3),
            pdegran.Condition(alpha=5, epsilon=3),
        ],
        radius=3,
        diffusion_method="euler",
        diffusion_steps=16,
        diffusion_options=NUMPY,
    )
    first = eq.solve(state, t_range=4, tracker=None)
    stages = [stage for _, stage in eq.make_stages(state)]
    assert stages[0] is stages[1]
    assert eq.solve(state, t_range=4, tracker=None) == first
    assert eq.make_stages(state)[0][1] is stages[0]
    copy = pickle.loads(pickle.dumps(eq))
    again = copy.solve(state, t_range=4, tracker=None)
    np.testing.assert_array_equal(again.data, first.data)


def test_float32_state_runs_the_second_stage_in_float32(state):
    """py-pde's solvers compute a float32 state in float32, not float64 rounded.

    The field py-pde steps is float32, and against the float64 run of the same values
    the result is off by float32 round-off at most sites, where a float64 computation
    rounded at the end would equal the float64 result rounded to float32.
    """
    values = state.data.astype(np.float32)
    eq = pdegran.GranularPDE(
        alpha=3,
        epsilon=-3,
        radius=3,
        diffusion_method="runge-kutta",
        diffusion_steps=12,
        diffusion_options=NUMPY,
    )
    results = {}
    for dtype in (np.float32, np.float64):
        field = pde.ScalarField(state.grid, values, dtype=dtype)
        diffuse = eq.make_stages(field)[0][1]
        data = field.data.copy()
        diffuse(data)
        assert data.dtype == dtype
        assert diffuse.method._field.data.dtype == dtype  # the field py-pde steps
        results[dtype] = data
    single, double = results[np.float32], results[np.float64]
    assert np.mean(single != double.astype(np.float32)) > 0.05
    np.testing.assert_allclose(single, double, rtol=20 * 2.0**-24)
