"""The order-parameter model: rates, linear threshold, dt limit, mass of rho."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from pdegran.models.order_parameter import (
    OrderParameterPDE,
    evolution_rate_compiled,
    laplacian_eigenvalues,
    mass_rate_numpy,
)


def random_state(grid, rng, rho0=0.5):
    """A rough state: psi of order 1, rho positive and uneven."""
    state = OrderParameterPDE.make_state(grid, rho0=rho0, noise=0.7, rng=rng)
    state[2].data[...] = rho0 * (0.2 + rng.random(grid.shape))
    return state


def amplitude(state) -> float:
    """Largest |psi|."""
    return float(np.hypot(state[0].data, state[1].data).max())


@pytest.mark.parametrize(
    "params",
    [
        {"gamma": 2.7, "omega": 3.0, "b": 2.0, "alpha": 0.2, "beta": 0.1},
        {"gamma": 0.0, "omega": -1.5, "b": 0.0, "alpha": 0.0, "beta": 1.0},
        {"gamma": 5.0, "omega": 0.5, "b": -3.0, "alpha": 20.0, "beta": 0.01},
    ],
)
def test_compiled_rate_equals_numpy_rate(rng, params):
    """The numba kernel and evolution_rate agree over the parameter range."""
    grid = pde.CartesianGrid([[0, 9], [0, 15]], [12, 20], periodic=True)  # dx = 0.75
    eq = OrderParameterPDE(**params)
    for _ in range(3):
        state = random_state(grid, rng)
        expected = eq.evolution_rate(state).data
        out = np.empty_like(state.data)
        evolution_rate_compiled(state.data, out, 0.75, *params.values())
        np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)


PARAMS = {"gamma": 2.7, "omega": 3.0, "b": 2.0, "alpha": 0.2, "beta": 0.1}


def hand_states():
    """States whose rates are computed by hand, on 12 x 4 cells of dx = 1.

    A mode cos(k x) has the 5-point Laplacian (2 cos(k dx) - 2) / dx^2 cos(k x); with a
    uniform rho the Scharfetter-Gummel flux is -alpha rho grad |psi|^2 exactly, so
    drho = alpha rho lap |psi|^2, and |psi|^2 = a^2 cos^2(k x) = a^2 (1 + cos 2 k x)/2.
    """
    g, w, b, alpha, beta = PARAMS.values()
    x = np.arange(12)[:, None] + 0.5 + np.zeros((1, 4))
    k = 2 * np.pi / 12
    mode, lap = np.cos(k * x), 2 * np.cos(k) - 2
    zero = np.zeros_like(x)
    # uniform: u = 0.3, v = -0.4, rho = 0.5 (|psi|^2 = 0.25): rates by hand
    uniform = [0.3 + zero, -0.4 + zero, 0.5 + zero]
    yield uniform, [1.485 + zero, 2.68 + zero, zero]
    # u = a cos(k x), v = 0, rho = c
    a, c = 0.8, 0.6
    u = a * mode
    du = g * u - (1 + u**2 + c) * u + lap * u
    dv = w * u + b * lap * u
    drho = alpha * c * a**2 / 2 * (2 * np.cos(2 * k) - 2) * np.cos(2 * k * x)
    yield [u, zero, c + zero], [du, dv, drho]
    # psi = 0, rho = c + d cos(k x): pure diffusion of the mass
    d = 0.3
    yield [zero, zero, c + d * mode], [zero, zero, beta * lap * d * mode]


@pytest.mark.parametrize("case", range(3))
def test_rates_of_hand_computed_states(case):
    """Both the NumPy rate and the compiled kernel give the rates worked out by hand."""
    fields, rates = list(hand_states())[case]
    grid = pde.CartesianGrid([[0, 12], [0, 4]], [12, 4], periodic=True)
    state = pde.FieldCollection([pde.ScalarField(grid, f) for f in fields])
    expected = np.array(rates)
    eq = OrderParameterPDE(**PARAMS)
    np.testing.assert_allclose(
        eq.evolution_rate(state).data, expected, rtol=1e-12, atol=1e-13
    )
    out = np.empty_like(state.data)
    evolution_rate_compiled(state.data, out, 1.0, *PARAMS.values())
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-13)


def test_py_pde_numba_backend_uses_the_kernel(rng):
    """py-pde's compiled right-hand side equals the NumPy one (py-pde's convention)."""
    grid = pde.CartesianGrid([[0, 8], [0, 8]], 8, periodic=True)
    eq = OrderParameterPDE(gamma=2.7, omega=3.0, alpha=0.3)
    state = random_state(grid, rng)
    rhs = eq.make_pde_rhs(state, backend="numba")
    np.testing.assert_allclose(
        rhs(state.data, 0.0), eq.evolution_rate(state).data, rtol=1e-12, atol=1e-12
    )


def test_mass_flux_vanishes_at_the_drift_diffusion_equilibrium(rng):
    """rho = exp(-alpha |psi|^2 / beta) makes the Scharfetter-Gummel flux zero."""
    amp2 = rng.random((16, 16)) * 2
    rho = np.exp(-5.0 * amp2)  # alpha / beta = 5
    rate = mass_rate_numpy(rho, amp2, 0.5, alpha=0.5, beta=0.1)
    assert np.abs(rate).max() < 1e-13


def spectral_mass_rate(rho, phi, alpha, beta):
    """alpha div(rho grad phi) + beta lap rho with exact (spectral) derivatives."""
    n = rho.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n, 2 * np.pi / n)

    def derivative(f, axis):
        shape = [1, 1]
        shape[axis] = n
        return np.fft.ifft(
            1j * k.reshape(shape) * np.fft.fft(f, axis=axis), axis=axis
        ).real

    flux = [rho * derivative(phi, axis) for axis in (0, 1)]
    lap = sum(derivative(derivative(rho, axis), axis) for axis in (0, 1))
    return alpha * sum(derivative(flux[axis], axis) for axis in (0, 1)) + beta * lap


def test_mass_flux_converges_to_the_continuum():
    """On smooth fields the rate approaches the continuum one at second order."""
    errors = []
    for n in (32, 64):
        x = (np.arange(n) + 0.5) * 2 * np.pi / n
        xx, yy = np.meshgrid(x, x, indexing="ij")
        phi = 0.5 + 0.4 * np.cos(xx) * np.sin(2 * yy)
        rho = 1 + 0.5 * np.sin(xx + yy)
        exact = spectral_mass_rate(rho, phi, alpha=0.7, beta=0.3)
        rate = mass_rate_numpy(rho, phi, 2 * np.pi / n, alpha=0.7, beta=0.3)
        errors.append(np.abs(rate - exact).max())
    assert errors[1] == pytest.approx(errors[0] / 4, rel=0.1)  # second order
    assert errors[1] < 5e-3 * np.abs(exact).max()


@pytest.mark.parametrize("omega", [0.2, 3.0])
def test_threshold_is_the_minimum_over_k(omega):
    """gamma_c^2 = min_k (1 + rho0 + k^2)^2 + (omega - b k^2)^2."""
    eq = OrderParameterPDE(gamma=1.0, omega=omega, b=2.0)
    k2 = np.linspace(0, 10, 100_001)
    for rho0 in (0.0, 0.7):
        brute = np.sqrt(((1 + rho0 + k2) ** 2 + (omega - 2 * k2) ** 2).min())
        assert eq.threshold(rho0) == pytest.approx(brute, rel=1e-9)


def euler(eq, state, t_end, dt):
    """Explicit Euler steps of the compiled right-hand side (fast for long runs)."""
    data = state.data.copy()
    rate = np.empty_like(data)
    dx = state.grid.discretization[0]
    params = (eq.gamma, eq.omega, eq.b, eq.alpha, eq.beta)
    for _ in range(round(t_end / dt)):
        evolution_rate_compiled(data, rate, dx, *params)
        data += dt * rate
    result = state.copy()
    result.data[...] = data
    return result


@pytest.mark.parametrize(
    ("omega", "grid"),
    [
        # k_c = 1: two wavelengths per side at dx = pi / 6
        (3.0, pde.CartesianGrid([[0, 4 * np.pi]] * 2, 24, periodic=True)),
        # b omega < 1: the uniform mode goes first, k_c = 0
        (0.3, pde.CartesianGrid([[0, 6]] * 2, 6, periodic=True)),
    ],
)
@pytest.mark.parametrize(("factor", "grows"), [(0.97, False), (1.03, True)])
def test_flat_state_threshold_with_rho_zero(rng, omega, grid, factor, grows):
    """Just below gamma_c noise decays, just above it grows at the predicted rate."""
    probe = OrderParameterPDE(gamma=0.0, omega=omega)
    gamma_c = probe.threshold(0.0, grid=grid)
    assert gamma_c == pytest.approx(probe.threshold(0.0), rel=0.01)
    eq = OrderParameterPDE(gamma=factor * gamma_c, omega=omega)
    state = OrderParameterPDE.make_state(grid, rho0=0.0, noise=1e-6, rng=rng)
    dt = 0.9 * eq.stable_dt(grid)
    middle = euler(eq, state, 60, dt)
    final = euler(eq, middle, 40, dt)
    assert (amplitude(final) > amplitude(state)) == grows
    assert np.all(final[2].data == 0)  # rho = 0 stays 0
    rate = np.log(amplitude(final) / amplitude(middle)) / 40
    predicted = eq.growth_rates(grid).max()
    assert rate == pytest.approx(predicted, abs=0.003)


@pytest.mark.parametrize("solver", ["euler", "runge-kutta"])
def test_explicit_schemes_are_stable_below_the_stated_dt(rng, solver):
    """Grid-scale noise stays bounded at 0.95 of stable_dt and explodes at 1.05."""
    grid = pde.CartesianGrid([[0, 4], [0, 4]], 8, periodic=True)  # dx = 0.5
    eq = OrderParameterPDE(gamma=1.5, omega=2.0, alpha=0.2, beta=0.1)  # below onset
    state = OrderParameterPDE.make_state(grid, rho0=0.5, noise=1e-6, rng=rng)
    limit = eq.stable_dt(grid, 0.5, scheme=solver)
    for factor, stable in [(0.95, True), (1.05, False)]:
        dt = factor * limit
        try:
            result = eq.solve(
                state, 200 * dt, dt=dt, solver=solver, backend="numpy", tracker=None
            )
        except FloatingPointError:  # overflow: unstable
            bounded = False
        else:
            bounded = amplitude(result) < amplitude(state)
        assert bounded == stable


def test_dt_limit_approaches_the_fine_grid_estimate():
    """For fine grids the Euler limit tends to dx^2 / (4 (1 + b^2))."""
    eq = OrderParameterPDE(gamma=2.0, omega=3.0, b=2.0)
    dx = 0.05
    grid = pde.CartesianGrid([[0, 64 * dx]] * 2, 64, periodic=True)
    assert eq.stable_dt(grid) == pytest.approx(dx**2 / 20, rel=0.01)
    assert np.min(laplacian_eigenvalues(grid)) == 0


def test_mass_of_rho_is_conserved_and_stays_positive(rng):
    """Developed pattern, the compiled rate (py-pde's numba backend calls it, see
    test_py_pde_numba_backend_uses_the_kernel): the mass drifts by round-off only."""
    grid = pde.CartesianGrid([[0, 4 * np.pi]] * 2, 24, periodic=True)
    eq = OrderParameterPDE(gamma=2.9, omega=3.0, alpha=0.5, beta=0.1)
    state = OrderParameterPDE.make_state(grid, rho0=0.5, noise=0.3, rng=rng)
    dt = 0.9 * eq.stable_dt(grid, 0.5)
    storage = [state]
    for _ in range(10):
        storage.append(euler(eq, storage[-1], 10, dt))
    mass0 = state[2].integral
    drift = max(abs(frame[2].integral - mass0) / mass0 for frame in storage)
    assert drift < 1e-13
    assert amplitude(storage[-1]) > 0.3  # a pattern formed: mass really moved
    assert np.ptp(storage[-1][2].data) > 0.1
    assert min(frame[2].data.min() for frame in storage) >= 0


@pytest.mark.parametrize(
    ("state", "match"),
    [
        (pde.ScalarField(pde.CartesianGrid([[0, 4]] * 2, 4, periodic=True)), "three"),
        (
            pde.FieldCollection.scalar_random_uniform(
                3, pde.CartesianGrid([[0, 4]] * 2, 4, periodic=[True, False])
            ),
            "periodic on both",
        ),
    ],
)
def test_bad_states_are_refused(state, match):
    """States the model cannot evolve are refused with the reason."""
    eq = OrderParameterPDE(gamma=1, omega=1)
    with pytest.raises(ValueError, match=match):
        eq.solve(state, 1, dt=0.01, tracker=None)


def test_negative_mass_and_bad_parameters_are_refused():
    """rho < 0, beta <= 0 and unknown schemes are refused."""
    grid = pde.CartesianGrid([[0, 4]] * 2, 4, periodic=True)
    state = OrderParameterPDE.make_state(grid, rho0=0.1)
    state[2].data[0, 0] = -0.01
    eq = OrderParameterPDE(gamma=1, omega=1)
    with pytest.raises(ValueError, match="rho must not be negative"):
        eq.solve(state, 1, dt=0.01, tracker=None)
    with pytest.raises(ValueError, match="beta must be > 0"):
        OrderParameterPDE(gamma=1, omega=1, beta=0)
    with pytest.raises(ValueError, match="scheme"):
        eq.stable_dt(grid, scheme="leapfrog")
