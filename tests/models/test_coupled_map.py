"""The continuum coupled map: its linear threshold, its conservation law, its cycle."""

from __future__ import annotations

import json
import math

import numpy as np
import pde
import pytest
from scipy import fft

import pdegran
from pdegran.models.coupled_map import (
    CoupledMapCondition,
    CoupledMapPDE,
    coupling_filter,
    filter_peak,
    flat_slope,
    flat_state,
    local_map,
    period_doubling_onset,
)

# beta = 2 puts the filter's peak at k = 1: eight wavelengths fit the box exactly
PEAK_GRID = pde.CartesianGrid([[0, 16 * np.pi]] * 2, 64, periodic=True)


def noisy_flat(grid, r, rng, noise=1e-9):
    """The flat state of the local map with small uniform noise."""
    data = flat_state(r) + rng.uniform(-noise, noise, grid.shape)
    return pde.ScalarField(grid, data)


@pytest.mark.parametrize("r", [0.5, 1.0, 1.3, 2.0, 5.0])
def test_flat_state_is_a_fixed_point_with_the_stated_slope(r):
    """xi* = M_r(xi*), and M_r'(xi*) agrees with a central difference."""
    xi = flat_state(r)
    assert local_map(np.array(xi), r) == pytest.approx(xi, abs=1e-14)
    h = 1e-6
    slope = (local_map(np.array(xi + h), r) - local_map(np.array(xi - h), r)) / (2 * h)
    assert flat_slope(r) == pytest.approx(slope, rel=1e-7, abs=1e-9)


@pytest.mark.parametrize("beta", [0.5, 2.0, 4.0, 10.0])
def test_filter_peak_and_onset(beta):
    """The stated peak is the filter's maximum; at r_c its multiplier is -1."""
    k2 = np.linspace(0, 20, 200_001)
    k2_peak, f_max = filter_peak(beta)
    assert coupling_filter(k2, beta).max() == pytest.approx(f_max, rel=1e-9)
    assert k2[np.argmax(coupling_filter(k2, beta))] == pytest.approx(k2_peak, abs=1e-3)
    r_c = period_doubling_onset(beta)
    assert f_max * flat_slope(r_c) == pytest.approx(-1, rel=1e-12)


@pytest.mark.parametrize(("factor", "grows"), [(0.98, False), (1.02, True)])
def test_flat_state_loses_stability_at_the_onset(rng, factor, grows):
    """Just below r_c noise decays, just above the peak mode grows, at the rate mu."""
    r = factor * period_doubling_onset(2.0)
    eq = CoupledMapPDE(r=r, beta=2.0)
    state = noisy_flat(PEAK_GRID, r, rng)
    steps = 40
    result = eq.solve(state, t_range=steps, tracker=None)
    peak = (8, 0)  # k = 1
    before = abs(fft.rfft2(state.data - flat_state(r))[peak])
    after = abs(fft.rfft2(result.data - flat_state(r))[peak])
    mu = eq.multipliers(state)[peak]
    assert np.abs(eq.multipliers(state)).max() == pytest.approx(abs(mu))
    assert (abs(mu) > 1) == grows
    # in the linear regime the mode is multiplied by mu in every step
    assert after / before == pytest.approx(abs(mu) ** steps, rel=1e-5)


def test_coupling_keeps_the_mean_of_the_local_map(rng):
    """The conservation law: f(0) = 1, so mean(xi_{n+1}) = mean(M_r(xi_n))."""
    grid = pde.CartesianGrid([[0, 20], [0, 30]], [40, 60], periodic=True)
    eq = CoupledMapPDE(r=1.7, beta=3.0)
    state = pde.ScalarField(grid, 2 + rng.normal(0, 0.5, grid.shape))
    step = eq.make_steps(state)[0]
    data = state.data.copy()
    for _ in range(20):
        expected = local_map(data, 1.7).mean()
        step(data)
        assert data.mean() == pytest.approx(expected, rel=1e-14)


def test_uniform_field_follows_the_local_map():
    """A uniform field stays uniform and maps by M_r alone."""
    grid = pde.CartesianGrid([[0, 10], [0, 10]], 16, periodic=True)
    eq = CoupledMapPDE(r=2.5, beta=4.0)
    result = eq.solve(pde.ScalarField(grid, 0.7), t_range=3, tracker=None)
    expected = 0.7
    for _ in range(3):
        expected = float(local_map(np.array(expected), 2.5))
    np.testing.assert_allclose(result.data, expected, rtol=1e-14)


def test_local_map_and_filter_take_their_literal_values():
    """M_r(1) = r, M_r(0) = 0, M_r(3) = 3 r e^-2; f(0) = 1, f(k^2 = 2) = (1 + beta)/e;
    a uniform 1 maps to r, then to r^2 e^{-(r - 1)^2 / 2}."""
    xi = np.array([0.0, 1.0, 3.0])
    np.testing.assert_allclose(
        local_map(xi, 2.5), [0, 2.5, 7.5 * math.exp(-2)], rtol=1e-15
    )
    np.testing.assert_allclose(
        coupling_filter(np.array([0.0, 2.0]), 3.0), [1, 4 / math.e], rtol=1e-15
    )
    grid = pde.CartesianGrid([[0, 10], [0, 10]], 16, periodic=True)
    ones = pde.ScalarField(grid, 1.0)
    eq = CoupledMapPDE(r=2.5, beta=4.0)
    once = eq.solve(ones, t_range=1, tracker=None)
    np.testing.assert_allclose(once.data, 2.5, rtol=1e-14)  # uniform: f(0) = 1
    twice = eq.solve(ones, t_range=2, tracker=None)
    np.testing.assert_allclose(twice.data, 6.25 * math.exp(-9 / 8), rtol=1e-14)


def test_step_of_stripes_of_zeros_and_ones_is_literal():
    """Stripes 1, 0, 1, 0 are 1/2 + cos(k x) / 2 with k = pi / dx; at dx = pi / sqrt 2
    k^2 = 2, so one step gives r/2 (1 +- (1 + beta)/e), computed by hand."""
    dx = np.pi / np.sqrt(2)
    grid = pde.CartesianGrid([[0, 8 * dx], [0, 4 * dx]], [8, 4], periodic=True)
    stripes = np.zeros(grid.shape)
    stripes[::2] = 1.0
    r, beta = 1.5, 3.0
    result = CoupledMapPDE(r=r, beta=beta).solve(
        pde.ScalarField(grid, stripes), t_range=1, tracker=None
    )
    mode = (1 + beta) / math.e
    expected = np.where(stripes == 1, r / 2 * (1 + mode), r / 2 * (1 - mode))
    np.testing.assert_allclose(result.data, expected, rtol=1e-13)


def test_step_is_local_map_then_filter(rng):
    """One step applies M_r on the grid, then multiplies the FFT by f(k)."""
    grid = pde.CartesianGrid([[0, 12], [0, 8]], [24, 16], periodic=True)
    state = pde.ScalarField(grid, 2 + 0.3 * rng.normal(size=grid.shape))
    result = CoupledMapPDE(r=1.5, beta=3.0).solve(state, t_range=1, tracker=None)
    kx = 2 * np.pi * np.fft.fftfreq(24, 0.5)[:, None]
    ky = 2 * np.pi * np.fft.fftfreq(16, 0.5)[None, :]
    spectrum = np.fft.fft2(local_map(state.data, 1.5))
    expected = np.fft.ifft2(spectrum * coupling_filter(kx**2 + ky**2, 3.0)).real
    np.testing.assert_allclose(result.data, expected, rtol=1e-12, atol=1e-14)


def test_cycled_conditions_continue_as_an_unbroken_run(rng):
    """conditions[n % m] with n absolute: a continued run equals an unbroken one."""
    conditions = [CoupledMapCondition(r=1.6), CoupledMapCondition(r=1.4, beta=4.0)]
    eq = CoupledMapPDE(conditions=conditions, beta=2.0)
    assert [cond.beta for cond in eq.conditions] == [2.0, 4.0]
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 32, periodic=True)
    state = noisy_flat(grid, 1.6, rng, noise=1e-3)
    full = eq.solve(state, t_range=9, tracker=None)
    part = eq.solve(state, t_range=5, tracker=None)
    rest = eq.solve(part, t_range=(5, 9), tracker=None)
    np.testing.assert_array_equal(rest.data, full.data)


def test_map_solver_and_storage_record_the_model(rng, tmp_path):
    """The 'granular' map solver runs it; HDF5 files keep its parameters."""
    eq = CoupledMapPDE(r=1.6)
    state = noisy_flat(PEAK_GRID, 1.6, rng)
    storage = pde.FileStorage(tmp_path / "ccm.h5")
    controller = pde.Controller(
        pdegran.GranularMapSolver(eq), 4, tracker=storage.tracker(2)
    )
    controller.run(state)
    stored = pde.FileStorage(tmp_path / "ccm.h5", write_mode="read_only")
    assert stored.times == pytest.approx([0, 2, 4])
    assert stored.info["solver"]["model"] == json.loads(json.dumps(eq.parameters))
    assert repr(eq) == "CoupledMapPDE(r=1.6, beta=2)"
    with pytest.raises(ValueError, match="map from one layer-plate collision"):
        eq.evolution_rate(state)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"r": 0}, "r must be > 0"),
        ({"r": 1.5, "beta": -1}, "beta must be >= 0"),
        ({"r": math.nan}, "r must be finite"),
        ({}, "Give either r or a list"),
        ({"r": 1.5, "conditions": [CoupledMapCondition(r=1.5)]}, "Give either r"),
    ],
)
def test_bad_parameters_are_refused(kwargs, match):
    """Bad parameters name the problem."""
    with pytest.raises(ValueError, match=match):
        CoupledMapPDE(**kwargs)


def test_bad_states_are_refused_before_running(tmp_path):
    """Non-finite data and non-periodic grids fail before a storage is written."""
    grid = pde.CartesianGrid([[0, 8], [0, 8]], 8, periodic=True)
    eq = CoupledMapPDE(r=1.5)
    data = np.full(grid.shape, 2.0)
    data[0, 0] = np.nan
    path = tmp_path / "never.h5"
    with pytest.raises(ValueError, match="non-finite"):
        eq.solve(
            pde.ScalarField(grid, data), 2, tracker=pde.FileStorage(path).tracker(1)
        )
    assert not path.exists()
    closed = pde.CartesianGrid([[0, 8], [0, 8]], 8, periodic=False)
    with pytest.raises(ValueError, match="periodic on both axes"):
        eq.solve(pde.ScalarField(closed, 2.0), 2, tracker=None)
    conditions = [CoupledMapCondition(r=1.5), CoupledMapCondition(r=1.6)]
    alternating = CoupledMapPDE(conditions=conditions)
    with pytest.raises(ValueError, match="one condition"):
        alternating.multipliers(pde.ScalarField(grid, 2.0))
