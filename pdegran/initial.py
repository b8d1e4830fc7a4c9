"""Initial densities: the paper's noisy flat layer, a bump, a patch of a pattern."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from pde import ScalarField

from . import paper
from .core.validation import (
    check_dtype,
    check_finite_number,
    check_grid,
    random_generator,
)

if TYPE_CHECKING:
    from numpy.typing import DTypeLike


def noisy_flat(
    grid,
    *,
    mean: float,
    noise: float,
    seed: int | None = None,
    rng: np.random.Generator | None = None,
    label: str | None = None,
    dtype: DTypeLike = np.float64,
) -> ScalarField:
    """A uniform field with uniform deviations in [-noise, noise] (any real mean).

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): 2-D grid, periodic or with walls
        mean (float): The uniform value
        noise (float): Half-width of the deviations (>= 0)
        seed (int, optional): Seed of a new random generator
        rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
        label (str, optional): The field's label
        dtype: float64 or float32; the noise is drawn in float64 and rounded

    Returns:
        :class:`~pde.fields.ScalarField`: the field
    """
    check_grid(grid, walls=True)
    mean = check_finite_number(mean, "mean")
    noise = check_finite_number(noise, "noise", minimum=0)
    rng = random_generator(seed, rng)
    data = mean + rng.uniform(-noise, noise, size=grid.shape)
    return ScalarField(grid, data, label=label, dtype=check_dtype(dtype))


def initial_state(
    grid,
    *,
    mean: float = paper.MEAN_DENSITY,
    noise: float = paper.NOISE,
    seed: int | None = None,
    rng: np.random.Generator | None = None,
    dtype: DTypeLike = np.float64,
) -> ScalarField:
    """A flat layer with small uniform noise, as the paper starts its runs.

    A float32 state (``dtype=np.float32``) runs the map in float32 throughout; to
    convert another field, use ``pde.ScalarField(field.grid, field.data,
    dtype=np.float32)``.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
        mean (float): Mean density sigma_0 (the paper uses 10)
        noise (float): Deviations are uniform in [-noise, noise] (the paper: 1e-3)
        seed (int, optional): Seed of a new random generator
        rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
        dtype: float64 (the default) or float32; the noise is drawn in float64 and
            rounded

    Returns:
        :class:`~pde.fields.ScalarField`: the density
    """
    mean = check_finite_number(mean, "mean", minimum=0)
    noise = check_finite_number(noise, "noise", minimum=0)
    if noise > mean:
        msg = f"noise={noise} larger than mean={mean} would make densities negative"
        raise ValueError(msg)
    return noisy_flat(
        grid, mean=mean, noise=noise, seed=seed, rng=rng, label="density", dtype=dtype
    )


def periodic_distance(grid, center=None) -> np.ndarray:
    """Minimum-image distance of every cell centre from `center`, or from each of
    several centres (images only along periodic axes; across a wall, none).

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): 2-D grid, periodic or with walls
        center (array-like, optional): One point (2,), or several (..., 2); the
            grid's centre by default

    Returns:
        :class:`~numpy.ndarray`: the distances, of shape ``grid.shape`` followed by
        the shape of the centres without their last axis
    """
    lower = np.array([bounds[0] for bounds in grid.axes_bounds])
    lengths = np.array([bounds[1] - bounds[0] for bounds in grid.axes_bounds])
    if center is None:
        center = lower + lengths / 2
    center = np.asarray(center, dtype=float)
    coords = grid.cell_coords.reshape(grid.shape + (1,) * (center.ndim - 1) + (2,))
    delta = coords - center
    wraps = np.asarray(grid.periodic, dtype=float)
    delta -= wraps * lengths * np.round(delta / lengths)
    return np.sqrt((delta**2).sum(axis=-1))


def gaussian_bump(
    grid,
    *,
    amplitude: float,
    width: float,
    mean: float = 10.0,
    center: tuple[float, float] | None = None,
) -> ScalarField:
    """A flat layer with one Gaussian bump, to probe hysteresis and oscillons.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): 2-D grid, periodic or with walls
        amplitude (float): Height of the bump above the mean (may be negative)
        width (float): Standard deviation of the Gaussian, in length units
        mean (float): Density far from the bump
        center (tuple, optional): Position of the bump; the grid's centre by default

    Returns:
        :class:`~pde.fields.ScalarField`: the density
    """
    check_grid(grid, walls=True)
    width = check_finite_number(width, "width", minimum=0, strict=True)
    mean = check_finite_number(mean, "mean", minimum=0)
    amplitude = check_finite_number(amplitude, "amplitude", minimum=-mean)
    bump = np.exp(-(periodic_distance(grid, center) ** 2) / (2 * width**2))
    return ScalarField(grid, mean + amplitude * bump, label="density")


def cut_patch(
    pattern: ScalarField,
    *,
    width: float,
    center: tuple[float, float] | None = None,
    background: float | None = None,
    recenter: bool = True,
) -> ScalarField:
    """A patch of `pattern` on a flat background, cut with a Gaussian window.

    The result is ``background + (pattern - background) * w`` with
    ``w = exp(-r^2 / (2 width^2))``, so it stays non-negative and, with the pattern's
    mean as background, keeps nearly the same mass.

    Args:
        pattern (:class:`~pde.fields.ScalarField`): A developed pattern
        width (float): Standard deviation of the window, in length units
        center (tuple, optional): Centre of the patch; the grid's centre by default
        background (float, optional): Density outside; the pattern's mean by default
        recenter (bool): Whether to shift the pattern periodically (by whole cells) so
            that the patch lies in the middle of the grid, where figures show it whole

    Returns:
        :class:`~pde.fields.ScalarField`: the density
    """
    grid = pattern.grid
    check_grid(grid)
    width = check_finite_number(width, "width", minimum=0, strict=True)
    if background is None:
        background = float(pattern.data.mean())
    background = check_finite_number(background, "background", minimum=0)
    data = pattern.data
    if recenter and center is not None:
        middle = np.array([(lower + upper) / 2 for lower, upper in grid.axes_bounds])
        shift = np.round((middle - np.asarray(center)) / grid.discretization)
        data = np.roll(data, shift.astype(int), axis=(0, 1))
        center = center + shift * grid.discretization
    window = np.exp(-(periodic_distance(grid, center) ** 2) / (2 * width**2))
    return ScalarField(grid, background + (data - background) * window, label="density")
