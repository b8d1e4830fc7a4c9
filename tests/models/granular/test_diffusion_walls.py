"""The second stage with walls (DCT, Neumann) and in a container (no flux outside)."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from test_diffusion_methods import NUMPY, SETTINGS, rms_error

import pdegran
from pdegran.core.validation import circle_mask
from pdegran.models.granular.diffusion import (
    DiffusionStage,
    finite_volume_laplacian,
    method_class,
    smallest_diffusion_steps,
)
from pdegran.models.granular.diffusion.symbol import domain_grid, stiffest_eigenvalue

WALLED = [(False, False), (True, False), (False, True)]
"""list: a box and the two channels"""


def bump(shape, dx, centre, width=None):
    """A Gaussian away from the walls (its normal derivative there is negligible)."""
    x, y = (np.arange(n) * dx + dx / 2 for n in shape)
    lengths = np.array(shape) * dx
    width = width or lengths.min() / 10
    centre = np.asarray(centre) * lengths
    r2 = (x[:, None] - centre[0]) ** 2 + (y[None, :] - centre[1]) ** 2
    return 10 + 5 * np.exp(-r2 / (2 * width**2))


def smooth_even(shape, dx, periodic):
    """A field with no flux through the walls whose even extension is smooth (it is
    a smooth function of cos(pi x / L) on a wall axis), and not band-limited."""
    phase = 0.0
    for axis, n in enumerate(shape):
        x = (np.arange(n) + 0.5) / n
        x = x.reshape([-1 if a == axis else 1 for a in range(2)])
        phase = phase + (
            np.sin(2 * np.pi * x + 1) if periodic[axis] else np.cos(np.pi * x)
        )
    return 10 + 3 * np.exp(phase)


@pytest.mark.parametrize("periodic", WALLED)
@pytest.mark.parametrize("method", ["spectral", "spectral-fd"])
def test_dct_methods_are_exact_on_cosine_modes(rng, periodic, method):
    """cos(pi m (x - x0) / L) on a wall axis decays by exp(-D t_d k^2) (spectral) or by
    the 5-point Neumann symbol's exponential (spectral-fd)."""
    shape, dx, diffusion = (12, 10), 0.5, 1.3
    modes = rng.integers(1, 4, size=2)
    field, rate = np.ones(shape), 0.0
    for axis, (n, m) in enumerate(zip(shape, modes, strict=True)):
        i = np.arange(n).reshape([-1 if a == axis else 1 for a in range(2)])
        if periodic[axis]:
            k, wave = 2 * np.pi * m / (n * dx), np.cos(2 * np.pi * m * i / n + 0.3)
        else:
            k, wave = np.pi * m / (n * dx), np.cos(np.pi * m * (i + 0.5) / n)
        field = field * wave
        rate += -(k**2) if method == "spectral" else 2 * (np.cos(k * dx) - 1) / dx**2
    out = pdegran.diffuse(
        10 + field, diffusion=diffusion, dx=dx, method=method, periodic=periodic
    )
    np.testing.assert_allclose(out, 10 + np.exp(diffusion * rate) * field, atol=1e-13)


def test_dct_diffusion_converges_to_py_pde_neumann_laplacian_at_second_order():
    """The exact continuum solution (DCT) and that of py-pde's Neumann Laplacian
    (spectral-fd, whose symbol is checked against py-pde's operator) approach each
    other as dx^2 on a box of fixed size."""
    errors = []
    for n in (16, 32, 64):
        dx = 32 / n
        density = smooth_even((n, n), dx, (False, False))
        exact, stencil = (
            pdegran.diffuse(density, diffusion=3.65, dx=dx, method=m, periodic=False)
            for m in ("spectral", "spectral-fd")
        )
        errors.append(np.abs(exact - stencil).max())
    rates = np.log2(np.divide(errors[:-1], errors[1:]))
    np.testing.assert_allclose(rates, 2, atol=0.1)


def test_py_pde_neumann_laplacian_converges_to_the_dct_laplacian():
    """py-pde's Laplacian with Neumann conditions approaches -k^2 in DCT space as
    dx^2, and its 5-point symbol is exactly the spectral-fd symbol."""
    from pdegran.models.granular.diffusion.symbol import (
        forward_transform,
        inverse_transform,
        walled_symbol,
    )

    errors = []
    for n in (32, 64, 128):
        dx, periodic = 32 / n, (False, True)
        density = smooth_even((n, n), dx, periodic)
        field = pde.ScalarField(domain_grid((n, n), dx, periodic), density)
        direct = field.laplace(bc="auto_periodic_neumann").data
        spectrum = forward_transform(density, periodic)
        symbol = walled_symbol((n, n), dx, periodic, stencil=False)
        continuum = inverse_transform(spectrum * symbol, periodic, (n, n))
        errors.append(np.abs(direct - continuum).max())
    rates = np.log2(np.divide(errors[:-1], errors[1:]))
    np.testing.assert_allclose(rates, 2, atol=0.1)


@pytest.mark.parametrize("periodic", WALLED)
def test_py_pde_solvers_with_walls_approach_spectral_fd(rng, periodic):
    """py-pde's solvers with its Neumann conditions converge to spectral-fd."""
    density = bump((8, 8), 1.0, (0.3, 0.6)) + rng.uniform(-0.1, 0.1, (8, 8))
    exact = pdegran.diffuse(
        density, diffusion=1, method="spectral-fd", periodic=periodic
    )
    for method, steps, limit in [("runge-kutta", 16, 1e-5), ("euler", 64, 0.02)]:
        out = pdegran.diffuse(
            density,
            diffusion=1,
            method=method,
            steps=steps,
            options=NUMPY,
            periodic=periodic,
        )
        assert rms_error(out, exact) < limit
        assert out.sum() == pytest.approx(density.sum(), rel=1e-14)
    tight = NUMPY | {"rtol": 1e-10, "atol": 1e-10}
    out = pdegran.diffuse(
        density, diffusion=1, method="scipy", options=tight, periodic=periodic
    )
    assert rms_error(out, exact) < 1e-7


def test_finite_volume_laplacian_of_a_box_is_py_pde_neumann_laplacian(rng):
    """With every cell inside, the container's operator (also scipy's Jacobian with
    walls) is py-pde's 5-point Laplacian with Neumann conditions."""
    for periodic in WALLED:
        shape, dx = (9, 12), 0.7
        u = rng.uniform(0, 1, shape)
        field = pde.ScalarField(domain_grid(shape, dx, periodic), u)
        expected = field.laplace(bc="auto_periodic_neumann").data
        matrix = finite_volume_laplacian(shape, dx, periodic)
        np.testing.assert_allclose(matrix @ u.ravel(), expected.ravel(), atol=1e-12)
        assert stiffest_eigenvalue(shape, dx, periodic) < 8 / dx**2


@pytest.mark.parametrize("periodic", [(True, True), *WALLED])
def test_full_container_equals_spectral_fd_of_the_box(rng, periodic):
    """A container that covers the whole grid is the grid: container-exact equals
    spectral-fd."""
    density = rng.uniform(0, 20, (16, 12))
    everything = np.ones(density.shape, bool)
    exact = pdegran.diffuse(
        density,
        diffusion=3.65,
        method="container-exact",
        periodic=periodic,
        container=everything,
    )
    box = pdegran.diffuse(
        density, diffusion=3.65, method="spectral-fd", periodic=periodic
    )
    np.testing.assert_allclose(exact, box, rtol=0, atol=1e-12 * 20)


def circle_state(rng, size=24):
    """A random density in the circular cell of a size x size box, and the mask."""
    mask = circle_mask(pde.CartesianGrid([[0, size]] * 2, size, periodic=False))
    return np.where(mask, rng.uniform(0, 20, mask.shape), 0.0), mask


def test_container_diffusion_keeps_grains_inside(rng):
    """No flux to outside: the mass stays, the outside stays empty, and the explicit
    substeps converge to the exact operator at first order."""
    density, mask = circle_state(rng)
    where = {"periodic": False, "container": mask, "diffusion": 3.65}
    exact = pdegran.diffuse(density, method="container-exact", **where)
    assert exact.sum() == pytest.approx(density.sum(), rel=1e-14)
    assert not exact[~mask].any()
    assert exact[mask].std() < density[mask].std()
    errors = []
    for steps in (32, 64, 128):
        out = pdegran.diffuse(
            density, method="container-explicit", steps=steps, **where
        )
        assert out.sum() == pytest.approx(density.sum(), rel=1e-14)
        errors.append(rms_error(out, exact))
    rates = np.log2(np.divide(errors[:-1], errors[1:]))
    np.testing.assert_allclose(rates, 1, atol=0.1)


def test_container_explicit_refuses_unstable_substeps(rng):
    """Too few substeps for the Gershgorin bound are refused with the smallest."""
    density, mask = circle_state(rng)
    with pytest.raises(ValueError, match="needs diffusion_steps >= 15"):
        pdegran.diffuse(
            density,
            diffusion=3.65,
            method="container-explicit",
            steps=14,
            container=mask,
        )
    smallest = smallest_diffusion_steps(
        "container-explicit", mask.shape, 1.0, 3.65, container=mask
    )
    assert smallest == 15


@pytest.mark.parametrize(
    "method", [m for m in SETTINGS if not method_class(m).in_container]
)
def test_methods_that_know_no_container_refuse_one(rng, method):
    """The FFT and DCT methods and py-pde's solvers refuse a container clearly."""
    _, mask = circle_state(rng, 8)
    settings = SETTINGS[method]
    with pytest.raises(ValueError, match=r"cannot diffuse in a container.*container-"):
        DiffusionStage(
            mask.shape,
            1.0,
            1.0,
            method=method,
            steps=settings.get("steps"),
            options=settings.get("options"),
            inside=mask,
        )


def test_grains_outside_are_refused_by_diffuse(rng):
    """diffuse refuses a density with grains outside its container."""
    density, mask = circle_state(rng, 8)
    with pytest.raises(ValueError, match="outside the container"):
        pdegran.diffuse(
            density + 1, diffusion=1, method="container-exact", container=mask
        )


@pytest.mark.parametrize("diffusion", [0.3, 3.65, 40.0])
def test_container_exact_equals_expm_multiply(rng, diffusion):
    """The Chebyshev series is scipy's expm_multiply of the same operator."""
    from scipy.sparse.linalg import expm_multiply

    density, mask = circle_state(rng)
    out = pdegran.diffuse(
        density, diffusion=diffusion, method="container-exact", container=mask
    )
    operator = diffusion * finite_volume_laplacian(mask.shape, 1.0, (True, True), mask)
    expected = expm_multiply(operator, density.ravel()).reshape(mask.shape)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * 20)
