"""Initial conditions: noisy flat layer, Gaussian bump, patch cut from a pattern."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran


@pytest.fixture
def grid():
    """A periodic grid with spacing 0.5."""
    return pde.CartesianGrid([[0, 32], [0, 32]], 64, periodic=True)


def test_gaussian_bump_has_its_height_and_wraps(grid):
    """The bump peaks at its centre, and a centre on the edge wraps around."""
    bump = pdegran.gaussian_bump(grid, amplitude=5, width=2, mean=10, center=(8, 8))
    assert bump.data.max() == pytest.approx(15, abs=0.2)
    assert bump.data.min() == pytest.approx(10, abs=1e-6)
    edge = pdegran.gaussian_bump(grid, amplitude=5, width=2, center=(0, 0))
    assert edge.data[0, 0] == pytest.approx(edge.data[-1, -1])


def test_cut_patch_keeps_the_pattern_inside_and_recentres(grid):
    """Inside the window the pattern survives; outside the background; centred."""
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    pattern = pde.ScalarField(
        grid, 10 + 5 * np.cos(2 * np.pi * x / 8) * np.cos(2 * np.pi * y / 8)
    )
    patch = pdegran.cut_patch(pattern, width=3, center=(4, 4))
    middle = tuple(n // 2 for n in grid.shape)
    assert patch.data[middle] == pytest.approx(pattern.data.max(), rel=0.02)
    assert np.abs(patch.data[0] - pattern.data.mean()).max() < 1e-3
    assert patch.data.min() >= 0
    assert patch.integral == pytest.approx(pattern.integral, rel=1e-2)
    kept = pdegran.cut_patch(pattern, width=3, center=(4, 4), recenter=False)
    assert np.unravel_index(kept.data.argmax(), grid.shape) != middle


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"width": 0}, "width must be > 0"), ({"width": 2, "background": -1}, ">= 0")],
)
def test_cut_patch_refuses_bad_values(grid, kwargs, match):
    """Windows need a positive width, backgrounds a non-negative density."""
    with pytest.raises(ValueError, match=match):
        pdegran.cut_patch(pdegran.initial_state(grid, seed=0), **kwargs)


def test_bump_refuses_negative_densities(grid):
    """A dip deeper than the mean would make densities negative."""
    with pytest.raises(ValueError, match="amplitude must be >= -10"):
        pdegran.gaussian_bump(grid, amplitude=-11, width=2)
