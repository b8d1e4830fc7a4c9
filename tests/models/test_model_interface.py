"""Every model offers one interface: state checks, initial states, linear stability."""

from __future__ import annotations

import math

import numpy as np
import pde
import pytest

import pdegran
from pdegran.models.base import Onset, PatternModel


def grid(size: int = 32, spacing: float = 1.0) -> pde.CartesianGrid:
    length = size * spacing
    return pde.CartesianGrid([[0, length], [0, length]], size, periodic=True)


MODELS = {
    "granular": (
        lambda: pdegran.GranularPDE(alpha=3, epsilon=0),
        {"mean": 10.0, "noise": 1e-3},
        "alpha",
    ),
    "coupled_map": (lambda: pdegran.CoupledMapPDE(r=1.6), {"noise": 1e-3}, "r"),
    "order_parameter": (
        lambda: pdegran.OrderParameterPDE(gamma=2.8, omega=3.0),
        {"rho0": 0.5},
        "gamma",
    ),
}


@pytest.fixture(params=sorted(MODELS))
def model(request):
    make, state_args, parameter = MODELS[request.param]
    return make(), state_args, parameter


def test_every_model_is_a_pattern_model(model):
    """One base class names the interface of all three models."""
    eq, _, _ = model
    assert isinstance(eq, PatternModel)
    assert eq.growth_kind == (
        "rate" if eq.__class__.__name__ == "OrderParameterPDE" else "factor"
    )


def test_without_a_container_every_model_is_inside_everywhere(model):
    """inside(grid) is None (the whole grid) for every model without a container, so
    analysis that takes the mask works on any model's state."""
    eq, _, _ = model
    assert eq.inside(grid()) is None


def test_initial_state_is_reproducible_and_accepted(model):
    """initial_state(grid, seed=...) gives the same state for the same seed, which the
    model accepts, and another one for another seed."""
    eq, state_args, _ = model
    first = eq.initial_state(grid(), seed=1, **state_args)
    again = eq.initial_state(grid(), rng=np.random.default_rng(1), **state_args)
    other = eq.initial_state(grid(), seed=2, **state_args)
    eq.check_state(first)
    np.testing.assert_array_equal(first.data, again.data)
    assert not np.array_equal(first.data, other.data)
    with pytest.raises(ValueError, match="seed or rng"):
        eq.initial_state(grid(), seed=1, rng=np.random.default_rng(1), **state_args)


def test_check_state_refuses_non_finite_data_and_non_periodic_grids(model):
    """A state with nan is refused with a ValueError; one on a grid with walls too,
    except by the granular map, which has walls."""
    eq, state_args, _ = model
    state = eq.initial_state(grid(), seed=0, **state_args)
    state.data[..., 3, 4] = np.nan
    with pytest.raises(ValueError, match=r"non-finite|nan"):
        eq.check_state(state)
    walled = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=[True, False])
    state = eq.initial_state(grid(), seed=0, **state_args)
    moved = (
        state.__class__(walled, state.data)
        if not isinstance(state, pde.FieldCollection)
        else pde.FieldCollection([pde.ScalarField(walled, d) for d in state.data])
    )
    if isinstance(eq, pdegran.GranularPDE):
        eq.check_state(moved)
        return
    with pytest.raises(ValueError, match="periodic"):
        eq.check_state(moved)


def test_onset_is_where_the_growth_crosses_the_stability_limit(model):
    """Just above the onset on a grid, a mode grows; just below, none does."""
    eq, _, parameter = model
    g = grid(32, 1.0 if parameter == "alpha" else 0.5)
    onset = eq.flat_onset(g)
    assert isinstance(onset, Onset)
    assert onset.parameter == parameter
    unstable = {
        "factor": lambda growth: np.abs(growth).max() > 1 + 1e-12,
        "rate": lambda growth: growth.max() > 1e-12,
    }[eq.growth_kind]
    for factor, grows in ((1.001, True), (0.999, False)):
        value = onset.value * factor
        if parameter == "alpha":
            probe = pdegran.GranularPDE(alpha=value, epsilon=0)
        elif parameter == "r":
            probe = pdegran.CoupledMapPDE(r=value)
        else:
            probe = pdegran.OrderParameterPDE(gamma=value, omega=3.0)
        extra = {"rho0": 0.0} if parameter == "gamma" else {}
        growth = probe.linear_growth(g, **extra)
        assert growth.shape == g.shape
        assert unstable(growth) == grows, (parameter, factor)


def test_continuum_onsets_match_closed_forms():
    """Literal values of the three thresholds in the plane."""
    # Tsimring-Aranson: k^2 = (b omega - 1 - rho0) / (1 + b^2) = 1, gamma_c = sqrt(5)
    op = pdegran.OrderParameterPDE(gamma=2.8, omega=3.0, b=2.0)
    assert op.flat_onset().value == pytest.approx(math.sqrt(5), rel=1e-12)
    assert op.critical_wavenumber() == pytest.approx(1.0, rel=1e-12)
    # coupled map, beta = 2: f_max = 2 exp(-1/2) at k^2 = 1; s (s + 1) = 1 + 1 / f_max
    f_max = 2 * math.exp(-0.5)
    s = (-1 + math.sqrt(5 + 4 / f_max)) / 2
    ccm = pdegran.CoupledMapPDE(r=1.6, beta=2.0)
    assert ccm.flat_onset().value == pytest.approx(math.exp(s * s / 2), rel=1e-12)
    assert ccm.critical_wavenumber() == pytest.approx(1.0, rel=1e-12)
    # Ko-Jeong-Moon: the minimum of (1 + e^(D k^2)) / (1 - 2 J1(kR) / (kR)) over k
    from scipy.special import j1

    k = np.linspace(1e-3, 1.0, 200001)
    threshold = (1 + np.exp(3.65 * k**2)) / (1 - 2 * j1(6 * k) / (6 * k))
    granular = pdegran.GranularPDE(alpha=3, epsilon=0).flat_onset()
    assert granular.value == pytest.approx(threshold.min(), rel=1e-9)
    assert granular.wavenumber == pytest.approx(k[threshold.argmin()], abs=1e-5)


def test_granular_onset_on_finer_grids_approaches_the_continuum_at_second_order():
    """On the area disc the grid's onset nears the plane's as dx^2: within 0.4 % at
    dx = 0.5, four times closer than at dx = 1 (1.3 %)."""
    eq = pdegran.GranularPDE(alpha=3, epsilon=0, disc="area")
    plane = eq.flat_onset().value
    errors = [
        abs(eq.flat_onset(grid(n, 128 / n)).value / plane - 1) for n in (128, 256)
    ]
    assert errors[1] < 4e-3
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.2)


@pytest.mark.slow  # 2.4e8 cosines: 1800 offsets on 512 x 257 wave vectors
def test_granular_onset_on_fine_grids_approaches_the_continuum():
    """On the area disc at dx = 0.25 the grid's onset is within 0.2 % of the plane's."""
    fine = pde.CartesianGrid([[0, 128], [0, 128]], 512, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=0, disc="area")
    assert eq.flat_onset(fine).value == pytest.approx(eq.flat_onset().value, rel=2e-3)


def test_cycles_multiply_growth_factors_and_onsets_need_shared_settings():
    """Two conditions: one cycle's factor is the product of both; an onset needs the
    same R, D t_d and disc in every condition."""
    g = grid(16)
    cond = pdegran.GranularCondition
    eq = pdegran.GranularPDE(
        conditions=[cond(alpha=2, epsilon=0), cond(alpha=5, epsilon=0)]
    )
    single = [pdegran.GranularPDE(alpha=a, epsilon=0).linear_growth(g) for a in (2, 5)]
    np.testing.assert_allclose(eq.linear_growth(g), single[0] * single[1], rtol=1e-14)
    mixed = pdegran.GranularPDE(
        conditions=[cond(alpha=2, epsilon=0), cond(alpha=5, epsilon=0, radius=4)]
    )
    with pytest.raises(ValueError, match="same R"):
        mixed.flat_onset(g)


def test_old_names_remain():
    """0.2's names still work: Condition, GranularMapSolver, solver="granular"."""
    assert pdegran.Condition is pdegran.GranularCondition
    assert issubclass(pdegran.GranularMapSolver, pdegran.MapSolver)
    assert {"map", "granular"} <= set(pde.solvers.registered_solvers())
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3)
    state = eq.initial_state(grid(16), seed=0)
    for solver in ("map", "granular", pdegran.MapSolver):
        result = eq.solve(state, t_range=2, solver=solver, tracker=None)
        assert result.data.shape == (16, 16)
    with pytest.raises(ValueError, match="cannot use solver 'euler'"):
        eq.solve(state, t_range=2, solver="euler", tracker=None)
    op = pdegran.OrderParameterPDE(gamma=2.8, omega=3.0)
    assert op.critical_wavenumber(0.0) == op.critical_wavenumber(rho0=0.0)


def test_module_paths_of_0_2_still_work():
    """0.2's module paths and the names scenes imported from them still import."""
    import importlib
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        old = importlib.import_module("pdegran.solver")
        assert pdegran.solver.GranularMapSolver is pdegran.GranularMapSolver
        from pdegran.scenes.base import GaussianBump, get_scene, register_scene

    assert old.__spec__.name == "pdegran.core.solver"
    assert get_scene is pdegran.scenes.get_scene
    assert register_scene is pdegran.scenes.register_scene
    assert GaussianBump is pdegran.scenes.GaussianBump
