"""float32 densities are computed in float32, not in float64 and rounded at the end.

A result's dtype is fixed before any computation, so it does not show the precision
of the arithmetic. Fed the same values, a float32 computation differs from the float64
one by float32 round-off, so at many sites it is not the float64 result rounded to
float32 (which a float64 computation cast at the end would give at every site), yet it
stays within the float32 bound of the float64 result.
"""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran
from pdegran.models.granular.disc import make_disc

FLOAT32_ULP = 2.0**-24
"""float: the unit round-off of float32"""


def assert_computed_in_float32(single: np.ndarray, double: np.ndarray, bound):
    """`single` is a float32 computation of the float64 `double`, within `bound`."""
    assert single.dtype == np.float32
    assert double.dtype == np.float64
    assert np.mean(single != double.astype(np.float32)) > 0.05
    assert np.all(np.abs(single - double) <= bound)


@pytest.mark.parametrize("disc", ["lattice", "area"])
@pytest.mark.parametrize("seed", range(2))
def test_float32_transfer_computes_in_float32(disc, seed):
    """The compiled first stage in float32 against itself in float64, same values."""
    rng = np.random.default_rng(300 + seed)
    single = rng.uniform(5, 15, (32, 48)).astype(np.float32)
    params = {"alpha": 3.0, "epsilon": -3.0, "radius": 4.0, "disc": disc}
    out = pdegran.transfer(single, **params)
    reference = pdegran.transfer(single.astype(np.float64), **params)
    size = make_disc(4.0, 1.0, disc).size
    # sums of K + 4 rounded terms of one sign (see test_transfer_variants.py)
    bound = (size + 8) * FLOAT32_ULP * (np.abs(reference) + 2 * single)
    assert_computed_in_float32(out, reference, bound)


def test_float32_diffusion_computes_in_float32():
    """The compiled spectral second stage in float32 against float64, same values."""
    rng = np.random.default_rng(310)
    single = rng.uniform(5, 15, (32, 48)).astype(np.float32)
    out = pdegran.diffuse(single, diffusion=3.65)
    reference = pdegran.diffuse(single.astype(np.float64), diffusion=3.65)
    # two FFTs of 32 x 48 values: a few dozen float32 roundings of sums of ~15
    assert_computed_in_float32(out, reference, 100 * FLOAT32_ULP * 15)


def test_float32_model_run_computes_in_float32():
    """A float32 state runs both stages in float32 through py-pde's solve: after two
    steps it is float32 round-off away from the float64 run of the same start."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)
    start = pdegran.initial_state(grid, seed=1, dtype=np.float32)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=4)
    runs = {}
    for dtype in (np.float32, np.float64):
        state = pde.ScalarField(grid, start.data, dtype=dtype)
        storage = pde.MemoryStorage()
        runs[dtype] = eq.solve(state, t_range=2, tracker=storage.tracker(1)).data
        assert all(frame.data.dtype == dtype for frame in storage)
    single, double = runs[np.float32], runs[np.float64]
    # 160 ulps here: a status changes where float32 rounds two noisy sites to a tie
    assert_computed_in_float32(single, double, 1e3 * FLOAT32_ULP * double.max())
