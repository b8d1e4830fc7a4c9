"""Extreme parameters: the map gives the limit the rules imply, or refuses clearly."""

from __future__ import annotations

import numpy as np
import pytest

import pdegran
from pdegran.models.granular.diffusion import registered_methods


@pytest.fixture
def density(rng):
    """A rough density as the first stage sees it."""
    return rng.uniform(5, 15, (16, 16))


def check_invariants(result, density):
    """Finite, non-negative, mass kept."""
    assert np.all(np.isfinite(result))
    assert result.min() >= 0
    assert result.sum() == pytest.approx(density.sum(), rel=1e-13)


def neighbours(density, radius):
    """The density at r + d for every offset d of the lattice disc, d != 0."""
    reach = int(radius)
    for i in range(-reach, reach + 1):
        for j in range(-reach, reach + 1):
            if 0 < i * i + j * j <= radius * radius:
                yield np.roll(density, (-i, -j), axis=(0, 1))


def test_huge_alpha_sends_everything_as_case_2(density):
    """For alpha -> infinity every site with a lower neighbour is in Case 2, whose
    outflow no longer depends on alpha: alpha = 1e300 acts as alpha = 1e6."""
    params = {"epsilon": 0, "radius": 3}
    huge = pdegran.transfer(density, alpha=1e300, **params)
    check_invariants(huge, density)
    np.testing.assert_array_equal(huge, pdegran.transfer(density, alpha=1e6, **params))
    has_lower = density > np.min(list(neighbours(density, 3)), axis=0)
    fraction = pdegran.case2_fraction(density, alpha=1e300, **params)
    assert fraction == pytest.approx(has_lower.mean())


def test_tiny_alpha_moves_nothing(density):
    """alpha = 1e-300 moves less than round-off."""
    out = pdegran.transfer(density, alpha=1e-300, epsilon=-3, radius=3)
    np.testing.assert_array_equal(out, density)


@pytest.mark.parametrize("epsilon", [2000, -150])
def test_far_epsilon_gives_the_limit_mobility(density, epsilon):
    """eps = +2000: M = status^eps vanishes below status 1 ((27/28)^2000 = 1e-32 for
    R = 3, K = 28), so only local maxima lose grains; eps = -150 (M up to 28^150)
    still fits a float."""
    out = pdegran.transfer(density, alpha=3, epsilon=epsilon, radius=3)
    check_invariants(out, density)
    if epsilon > 0:
        maxima = density > np.max(list(neighbours(density, 3)), axis=0)
        lost = out < density
        assert maxima.any()
        np.testing.assert_array_equal(lost & ~maxima, False)


def test_epsilon_beyond_the_float_range_is_refused(density):
    """eps = -250 overflows M at status 1/K (28^250) for R = 3: refused upfront."""
    with pytest.raises(ValueError, match="epsilon is too negative"):
        pdegran.transfer(density, alpha=3, epsilon=-250, radius=3)


def test_radius_at_the_grid_spacing(density):
    """R = dx leaves the four nearest neighbours; R just below dx is refused."""
    out = pdegran.transfer(density, alpha=3, epsilon=-3, radius=1.0)
    check_invariants(out, density)
    assert not np.array_equal(out, density)
    with pytest.raises(ValueError, match="at least the grid spacing"):
        pdegran.transfer(density, alpha=3, epsilon=-3, radius=0.99)


def test_huge_diffusion_flattens_or_is_refused(density):
    """D t_d = 1e6: the exact methods give the mean; Euler needs 4 million substeps."""
    for method in ("spectral", "spectral-fd"):
        out = pdegran.diffuse(density, diffusion=1e6, method=method)
        np.testing.assert_allclose(out, density.mean(), rtol=1e-14)
    with pytest.raises(ValueError, match="needs diffusion_steps >= 4000000"):
        pdegran.diffuse(
            density,
            diffusion=1e6,
            method="euler",
            steps=100,
            options={"backend": "numpy"},
        )


@pytest.mark.parametrize("method", registered_methods())
def test_zero_diffusion_is_the_identity(density, method):
    """D t_d = 0 leaves the field as it is, whatever the method (none is built)."""
    out = pdegran.diffuse(density, diffusion=0, method=method, steps=1)
    np.testing.assert_array_equal(out, density)
