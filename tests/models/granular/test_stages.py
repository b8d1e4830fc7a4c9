"""The diffusion stage and the functional API on plain arrays."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran


@pytest.mark.parametrize(("shape", "dx"), [((64, 64), 1.0), ((48, 80), 0.5)])
def test_diffusion_damps_each_mode_exactly(rng, shape, dx):
    """A Fourier mode decays by exp(-D t_d k^2), the paper's Eq. (3)."""
    y, x = np.meshgrid(*(np.arange(n) * dx for n in shape), indexing="ij")
    my, mx = rng.integers(1, 6, size=2)
    ky, kx = 2 * np.pi * my / (shape[0] * dx), 2 * np.pi * mx / (shape[1] * dx)
    mode = np.cos(ky * y + kx * x + 0.3)
    out = pdegran.diffuse(10 + mode, diffusion=3.65, dx=dx)
    expected = 10 + np.exp(-3.65 * (kx**2 + ky**2)) * mode
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-13)


def test_diffusion_agrees_with_py_pde_diffusion_equation(rng):
    """The spectral stage solves the same equation as py-pde's DiffusionPDE."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)
    field = pde.ScalarField.random_normal(grid, rng=rng).smooth(2) + 5
    expected = pde.DiffusionPDE(diffusivity=0.5).solve(
        field, t_range=1, dt=1e-3, tracker=None, solver="euler", backend="numpy"
    )
    out = pdegran.diffuse(field.data, diffusion=0.5)
    # py-pde uses second-order finite differences; the smoothed field is well resolved
    np.testing.assert_allclose(out, expected.data, rtol=2e-3)


def test_diffusion_conserves_mass_and_zero_is_identity(rng):
    """Diffusion keeps the mean; D t_d = 0 leaves the field unchanged."""
    density = rng.uniform(0, 20, (40, 56))
    assert pdegran.diffuse(density, diffusion=3.65).sum() == pytest.approx(
        density.sum(), rel=1e-14
    )
    np.testing.assert_array_equal(pdegran.diffuse(density, diffusion=0), density)


def test_functional_api_does_not_modify_input(rng):
    """transfer and diffuse return new arrays."""
    density = rng.uniform(0, 20, (32, 32))
    copy = density.copy()
    pdegran.transfer(density, alpha=3, epsilon=-3, radius=4)
    pdegran.diffuse(density, diffusion=1)
    np.testing.assert_array_equal(density, copy)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"alpha": 0}, "alpha must be > 0"),
        ({"alpha": -1}, "alpha must be > 0"),
        ({"alpha": np.inf}, "alpha must be finite"),
        ({"alpha": np.nan}, "alpha must be finite"),
        ({"c": -0.1}, "c must be >= 0"),
        ({"epsilon": np.nan}, "epsilon must be finite"),
        ({"radius": 0.5}, "at least the grid spacing"),
        ({"radius": 16}, "does not fit the grid"),
        ({"epsilon": -200}, "epsilon is too negative"),
        ({"dx": 0}, "dx must be > 0"),
    ],
)
def test_transfer_refuses_bad_parameters(rng, kwargs, match):
    """Each bad parameter gets its own clear error."""
    params = {"alpha": 3, "epsilon": -3, "radius": 6} | kwargs
    with pytest.raises(ValueError, match=match):
        pdegran.transfer(rng.uniform(1, 2, (32, 48)), **params)


@pytest.mark.parametrize(
    ("density", "match"),
    [
        (np.full((16, 16), np.nan), "non-finite"),
        (np.full((16, 16), np.inf), "non-finite"),
        (np.full(16, 1.0), "2-D"),
        (np.where(np.eye(16) > 0, -1e-6, 1.0), "must not be negative"),
    ],
)
def test_bad_densities_are_refused(density, match):
    """Non-finite, negative or non-2-D densities get a clear error."""
    with pytest.raises(ValueError, match=match):
        pdegran.transfer(density, alpha=3, epsilon=-3, radius=3)
    with pytest.raises(ValueError, match=match):
        pdegran.diffuse(density, diffusion=1)


def test_diffuse_refuses_negative_diffusion():
    """D t_d < 0 would amplify short waves."""
    with pytest.raises(ValueError, match="diffusion must be >= 0"):
        pdegran.diffuse(np.ones((8, 8)), diffusion=-1)


def test_lone_peaks_above_case_two_send_everything():
    """Peaks of 20 on 1 at alpha = 50 send all their grains, equally to each neighbour.

    Each peak has all K = 28 sites of the R = 3 disc lower by 19, a demand of
    alpha (19 + c 19^2) >> 20: Case 2, which sends sigma = 20 in proportion to G, the
    same for every neighbour. The background has no lower neighbour and sends nothing;
    the discs of peaks 8 apart do not overlap. So 16 of 1024 sites are in Case 2.
    """
    density = np.full((32, 32), 1.0)
    density[::8, ::8] = 20.0
    params = {"alpha": 50, "epsilon": 0, "radius": 3}
    assert pdegran.case2_fraction(density, **params) == 16 / 1024
    out = pdegran.transfer(density, **params)
    i, j = np.mgrid[-3:4, -3:4]
    disc = (i**2 + j**2 <= 9) & (i**2 + j**2 > 0)  # 28 sites
    assert disc.sum() == 28
    expected = np.full((32, 32), 1.0)
    for pi in range(0, 32, 8):
        for pj in range(0, 32, 8):
            expected[pi, pj] = 0.0
            rows, cols = (pi + i[disc]) % 32, (pj + j[disc]) % 32
            expected[rows, cols] += 20 / 28
    assert np.all(out[::8, ::8] == 0)  # emptied exactly
    np.testing.assert_allclose(out, expected, rtol=1e-14)
    flat = np.full((32, 32), 1.0)
    assert pdegran.case2_fraction(flat, **params) == 0
