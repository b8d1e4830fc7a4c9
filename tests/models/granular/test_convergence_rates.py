"""The orders of convergence in dx that theory predicts for the map's field.

Both tests start from a few long-wave cosines of small amplitude at eps = 0, where the
transfer is a smooth map, and take one step, so that the errors are those of the
discretizations and not of the pattern's growth (``studies/speed_accuracy/run.py``
charts them over many steps).
"""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran

LENGTH = 64.0
"""float: side of the periodic box (the disc's R = 6 fits 5 times)"""


def one_step(size: int, **options) -> np.ndarray:
    """The density after one step from two cosines, grid points at ``i * dx``."""
    dx = LENGTH / size
    grid = pde.CartesianGrid([[-dx / 2, LENGTH - dx / 2]] * 2, size, periodic=True)
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    k = 2 * np.pi / LENGTH
    data = 10 + 0.05 * (np.cos(k * (x + 2 * y) + 0.3) + np.cos(k * (y - 2 * x) + 1.1))
    state = pde.ScalarField(grid, data)
    eq = pdegran.GranularPDE(alpha=3, epsilon=0, **options)
    eq.make_steps(state)[0](state.data)
    return state.data


def order(errors: list[float]) -> float:
    """The order p of errors that fall as dx^p when dx halves."""
    return float(np.log2(errors[0] / errors[1]))


def test_spectral_fd_differs_from_spectral_at_second_order():
    """The 5-point Laplacian's symbol is k^2 - k^4 dx^2 / 12 + ..., so exp(-D t_d k^2)
    and its finite-difference twin differ by O(dx^2) on a smooth field."""
    errors = []
    for size in (32, 64):
        exact = one_step(size)
        errors.append(np.std(one_step(size, diffusion_method="spectral-fd") - exact))
    assert order(errors) == pytest.approx(2, abs=0.2)


def test_area_disc_converges_at_second_order():
    """The area disc sums cell values with the exact covered areas: a midpoint rule
    whose cut cells err by O(dx^3) each along O(R / dx) of them, O(dx^2) in all. The
    differences of successive grids (dx = 2, 1, 0.5) fall at that order."""
    fields = {size: one_step(size, disc="area") for size in (32, 64, 128)}
    steps = [np.std(fields[size] - fields[2 * size][::2, ::2]) for size in (32, 64)]
    assert order(steps) == pytest.approx(2, abs=0.35)
