"""The second stage's methods: exactness, convergence orders, invariants.

py-pde's solvers run on its numpy backend here: numba compiles a solver for every
grid, method and substep (5 to 60 s each on the shared machine), while the numpy
backend runs the same py-pde code uncompiled. Both apply py-pde's Laplacian from the
same factory; ``studies/stability_map/run.py`` runs the numba backend against
spectral-fd.
"""

from __future__ import annotations

import numpy as np
import pde
import pytest
from scipy import fft

import pdegran
from pdegran.models.granular.diffusion import (
    DiffusionStage,
    laplacian_symbol,
    registered_methods,
)
from pdegran.models.granular.diffusion.explicit import RK4_STABILITY_LIMIT
from pdegran.models.granular.diffusion.symbol import (
    laplacian_matrix,
    periodic_grid,
    stiffest_eigenvalue,
)

NUMPY = {"backend": "numpy"}

# every method, with settings that converge at D t_d = 1 on an 8 x 8 grid with dx = 1
SETTINGS = {
    "spectral": {},
    "spectral-fd": {},
    "euler": {"steps": 8, "options": NUMPY},
    "runge-kutta": {"steps": 4, "options": NUMPY},
    "implicit": {"steps": 16, "options": NUMPY},
    "crank-nicolson": {"steps": 4, "options": NUMPY},
    "scipy": {"options": NUMPY},
    "container-exact": {},
    "container-explicit": {"steps": 8},
}


def smooth_field(shape, rng, dx=1.0, mean=10.0):
    """A band-limited field: the mean and six low Fourier modes."""
    y, x = np.meshgrid(*(np.arange(n) for n in shape), indexing="ij")
    field = np.full(shape, mean)
    for my, mx in [(1, 0), (0, 1), (1, 1), (2, 1), (1, 2), (2, 2)]:
        phase = 2 * np.pi * (my * y / shape[0] + mx * x / shape[1])
        field += rng.uniform(0.2, 1) * np.cos(phase + rng.uniform(0, 2 * np.pi))
    return field


def five_point_symbol(shape, dx):
    """The symbol of the 5-point Laplacian on the rfft2 frequencies."""
    ky = 2 * np.pi * fft.fftfreq(shape[0], dx)[:, None]
    kx = 2 * np.pi * fft.rfftfreq(shape[1], dx)[None, :]
    return -4 / dx**2 * (np.sin(ky * dx / 2) ** 2 + np.sin(kx * dx / 2) ** 2)


def rms_error(result, reference):
    """Root-mean-square error relative to the reference's fluctuation."""
    return np.sqrt(np.mean((result - reference) ** 2)) / np.std(reference)


def test_every_method_is_tested():
    """The settings above cover the registry: register everything, test the registry."""
    assert sorted(registered_methods()) == sorted(SETTINGS)


def test_symbol_is_py_pde_five_point_laplacian(rng):
    """Read off py-pde's operator, the symbol is the 5-point stencil's."""
    shape, dx = (12, 10), 0.5
    np.testing.assert_allclose(
        laplacian_symbol(shape, dx), five_point_symbol(shape, dx), atol=1e-12
    )
    assert stiffest_eigenvalue(shape, dx) == pytest.approx(8 / dx**2, rel=1e-14)
    u = rng.uniform(0, 1, shape)
    expected = pde.ScalarField(periodic_grid(shape, dx), u).laplace("periodic")
    matrix = laplacian_matrix(shape, dx)
    np.testing.assert_allclose(matrix @ u.ravel(), expected.data.ravel(), atol=1e-12)
    assert matrix.nnz == 5 * u.size


def test_symbol_follows_py_pde_settings():
    """A 9-point stencil from py-pde's settings changes the symbol and Euler's bound."""
    with pde.config({"operators.cartesian.laplacian_2d_corner_weight": 1 / 3}):
        assert stiffest_eigenvalue((8, 8), 1.0) == pytest.approx(16 / 3)
        # 3.65 * 16/3 / 2 = 9.73: ten substeps instead of the 5-point stencil's 15
        with pytest.raises(ValueError, match="needs diffusion_steps >= 10"):
            DiffusionStage((8, 8), 1.0, 3.65, method="euler", steps=9, options=NUMPY)
    assert stiffest_eigenvalue((8, 8), 1.0) == pytest.approx(8)


@pytest.mark.parametrize("method", ["spectral", "spectral-fd"])
def test_spectral_methods_are_exact_on_modes(rng, method):
    """A mode decays by exp(D t_d lambda): -k^2, or the 5-point stencil's symbol."""
    shape, dx, diffusion = (12, 10), 0.5, 1.3
    y, x = np.meshgrid(*(np.arange(n) * dx for n in shape), indexing="ij")
    my, mx = rng.integers(1, 4, size=2)
    ky, kx = 2 * np.pi * my / (shape[0] * dx), 2 * np.pi * mx / (shape[1] * dx)
    mode = np.cos(ky * y + kx * x + 0.3)
    if method == "spectral":
        rate = -(kx**2 + ky**2)
    else:
        rate = -4 / dx**2 * (np.sin(kx * dx / 2) ** 2 + np.sin(ky * dx / 2) ** 2)
    out = pdegran.diffuse(10 + mode, diffusion=diffusion, dx=dx, method=method)
    np.testing.assert_allclose(out, 10 + np.exp(diffusion * rate) * mode, atol=1e-13)


def test_spectral_fd_is_py_pde_fine_step_limit(rng):
    """spectral-fd agrees with py-pde's own DiffusionPDE integrated in fine steps."""
    density = 10 + rng.uniform(-1, 1, (12, 10))
    field = pde.ScalarField(periodic_grid((12, 10), 0.5), density)
    fine = pde.DiffusionPDE(diffusivity=0.7, bc="periodic").solve(
        field, t_range=1, dt=1 / 400, solver="runge-kutta", backend="numpy"
    )
    exact = pdegran.diffuse(density, diffusion=0.7, dx=0.5, method="spectral-fd")
    # RK4 at h max|lambda| = 0.056: local error ~ (0.056)^5 / 120 per substep
    np.testing.assert_allclose(exact, fine.data, atol=1e-9)


@pytest.mark.parametrize(
    ("method", "steps", "options", "order"),
    [
        ("euler", [8, 16, 32], {}, 1),
        ("runge-kutta", [8, 16, 32], {}, 4),
        ("implicit", [16, 32, 64], {"maxerror": 1e-13}, 1),
        ("crank-nicolson", [4, 8, 16], {"maxerror": 1e-13}, 2),
    ],
)
def test_time_steppers_converge_at_their_order(rng, method, steps, options, order):
    """The error against spectral-fd falls as diffusion_steps^-order."""
    density = smooth_field((8, 8), rng)
    exact = pdegran.diffuse(density, diffusion=1, method="spectral-fd")
    errors = [
        rms_error(
            pdegran.diffuse(
                density, diffusion=1, method=method, steps=n, options=NUMPY | options
            ),
            exact,
        )
        for n in steps
    ]
    rates = np.log2(np.divide(errors[:-1], errors[1:]))
    np.testing.assert_allclose(rates, order, atol=0.3 if order == 4 else 0.05)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("method", sorted(SETTINGS))
def test_every_method_conserves_mass_and_keeps_dtype(rng, method, dtype):
    """Mass is kept to round-off (also by the iterations, whatever maxerror); float32
    densities are computed in float32, not in float64 and rounded at the end."""
    density = rng.uniform(0, 20, (8, 8)).astype(dtype)
    settings = SETTINGS[method]

    def diffuse(values):
        return pdegran.diffuse(
            values,
            diffusion=1,
            method=method,
            steps=settings.get("steps"),
            options=settings.get("options"),
        )

    out = diffuse(density)
    assert out.dtype == dtype
    rtol = 1e-14 if dtype == np.float64 else 1e-6
    total = density.sum(dtype=np.float64)
    assert out.sum(dtype=np.float64) == pytest.approx(total, rel=rtol)
    assert out.std() < density.std()  # and it smooths
    if dtype == np.float32:
        double = diffuse(density.astype(np.float64))  # the same values in float64
        # rounding a float64 result would give double.astype(float32) everywhere
        assert np.mean(out != double.astype(np.float32)) > 0.05
        np.testing.assert_allclose(out, double, rtol=0, atol=20 * 2.0**-24 * 20)


def test_explicit_euler_at_its_bound_keeps_the_checkerboard():
    """At D t_d / diffusion_steps = dx^2 / 4 the checkerboard flips without decaying."""
    checkerboard = np.indices((8, 8)).sum(axis=0) % 2 - 0.5
    out = pdegran.diffuse(
        10 + checkerboard, diffusion=1, method="euler", steps=4, options=NUMPY
    )
    np.testing.assert_allclose(out, 10 + checkerboard, atol=1e-13)  # (-1)^4 = 1


def test_rk4_stability_limit_is_where_its_factor_returns_to_one():
    """R(-z*) = 1 for the classical Runge-Kutta factor."""
    z = -RK4_STABILITY_LIMIT
    assert 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24 == pytest.approx(1, abs=1e-14)


@pytest.mark.parametrize("method", ["implicit", "crank-nicolson"])
def test_paper_settings_converge_with_tight_maxerror(rng, method):
    """At D t_d = 3.65, dx = 1: CN with 32 substeps and implicit with 64 converge,
    also with maxerror = 1e-8, on a rough field as the first stage leaves it."""
    density = np.clip(rng.normal(10, 8, (8, 8)), 0, None)
    steps = 32 if method == "crank-nicolson" else 64
    loose, tight = (
        pdegran.diffuse(
            density,
            diffusion=3.65,
            method=method,
            steps=steps,
            options=NUMPY | {"maxerror": maxerror},
        )
        for maxerror in (1e-4, 1e-8)
    )
    # each substep stops within about maxerror of its fixed point
    np.testing.assert_allclose(loose, tight, atol=steps * 1e-4)
