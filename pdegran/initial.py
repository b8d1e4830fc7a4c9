"""Initial densities: the paper's noisy flat layer."""

from __future__ import annotations

import numpy as np
from pde import ScalarField

from .validation import check_finite_number, check_grid


def initial_state(
    grid,
    *,
    mean: float = 10.0,
    noise: float = 1e-3,
    seed: int | None = None,
    rng: np.random.Generator | None = None,
) -> ScalarField:
    """A flat layer with small uniform noise, as the paper starts its runs.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
        mean (float): Mean density sigma_0 (the paper uses 10)
        noise (float): Deviations are uniform in [-noise, noise] (the paper: 1e-3)
        seed (int, optional): Seed of a new random generator
        rng (:class:`~numpy.random.Generator`, optional): Generator to use instead

    Returns:
        :class:`~pde.fields.ScalarField`: the density
    """
    check_grid(grid)
    mean = check_finite_number(mean, "mean", minimum=0)
    noise = check_finite_number(noise, "noise", minimum=0)
    if noise > mean:
        msg = f"noise={noise} larger than mean={mean} would make densities negative"
        raise ValueError(msg)
    if rng is None:
        rng = np.random.default_rng(seed)
    elif seed is not None:
        msg = "Give seed or rng, not both"
        raise ValueError(msg)
    data = mean + rng.uniform(-noise, noise, size=grid.shape)
    return ScalarField(grid, data, label="density")
