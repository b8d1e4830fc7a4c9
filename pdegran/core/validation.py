"""Checks at the boundary of the library: bad input gets a clear `ValueError`."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from pde import CartesianGrid

DENSITY_DTYPES = (np.dtype(np.float64), np.dtype(np.float32))
"""tuple: the floating point types the map computes in"""

NEGATIVE_RTOL = {np.dtype(np.float64): 1e-12, np.dtype(np.float32): 1e-5}
"""dict: how far below zero a density of each type may lie, relative to the largest
density. The spectral diffusion leaves round-off of this size where all grains left a
site."""


def check_finite_number(
    value: float, name: str, *, minimum: float | None = None, strict: bool = False
) -> float:
    """Return `value` as a float after checking that it is finite and in range.

    Args:
        value (float): The number to check
        name (str): Its name, for the error message
        minimum (float, optional): Lower bound
        strict (bool): Whether the bound itself is excluded

    Returns:
        float: the value
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        msg = f"{name} must be a number, not {value!r}"
        raise ValueError(msg) from None
    if not math.isfinite(number):
        msg = f"{name} must be finite, not {value!r}"
        raise ValueError(msg)
    if minimum is not None and (number < minimum or (strict and number == minimum)):
        relation = ">" if strict else ">="
        msg = f"{name} must be {relation} {minimum}, not {value!r}"
        raise ValueError(msg)
    return number


def check_integer(value: int, name: str, *, minimum: int) -> int:
    """Return `value` as an int after checking that it is a whole number >= minimum.

    Args:
        value (int): The number to check (a float with an integral value passes)
        name (str): Its name, for the error message
        minimum (int): Lower bound

    Returns:
        int: the value
    """
    try:
        whole = not isinstance(value, bool) and int(value) == value
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole or value < minimum:
        msg = f"{name} must be an integer >= {minimum}, not {value!r}"
        raise ValueError(msg)
    return int(value)


def random_generator(
    seed: int | None, rng: np.random.Generator | None
) -> np.random.Generator:
    """The generator of a random initial state: `rng`, or a new one from `seed`.

    Args:
        seed (int, optional): Seed of a new generator
        rng (:class:`~numpy.random.Generator`, optional): A generator to use instead

    Returns:
        :class:`~numpy.random.Generator`: the generator
    """
    if rng is None:
        return np.random.default_rng(seed)
    if seed is not None:
        msg = "Give seed or rng, not both"
        raise ValueError(msg)
    return rng


def check_grid(grid) -> float:
    """Check that a model can run on `grid` and return its spacing.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): The grid of the density field

    Returns:
        float: the grid spacing dx (= dy)
    """
    if not isinstance(grid, CartesianGrid) or grid.dim != 2:
        msg = f"The model needs a 2-D CartesianGrid, not {grid!r}"
        raise ValueError(msg)
    if not all(grid.periodic):
        msg = f"The model needs a grid periodic on both axes, not {grid!r}"
        raise ValueError(msg)
    dx, dy = grid.discretization
    if not math.isclose(dx, dy, rel_tol=1e-12):
        msg = f"The grid spacing must be the same on both axes, not dx={dx}, dy={dy}"
        raise ValueError(msg)
    return float(dx)


def check_dtype(dtype) -> np.dtype:
    """Return `dtype` as a NumPy dtype if the map computes in it (float32, float64)."""
    try:
        resolved = np.dtype(dtype)
    except TypeError:  # not the name of a type
        resolved = None
    # not `None in DENSITY_DTYPES`: NumPy compares None equal to float64
    if resolved is None or resolved not in DENSITY_DTYPES:
        name = dtype if resolved is None else resolved.name
        msg = f"The density must be float64 or float32, not {name}"
        raise ValueError(msg)
    return resolved


def check_density(data: np.ndarray) -> np.ndarray:
    """Check that `data` is a finite, non-negative 2-D density and return it.

    Densities may lie below zero by round-off (:data:`NEGATIVE_RTOL` of the maximum),
    as the spectral diffusion leaves them. float32 and float64 data keep their type;
    integers and booleans become float64.

    Args:
        data (:class:`~numpy.ndarray`): The density values

    Returns:
        :class:`~numpy.ndarray`: the data as a float32 or float64 array
    """
    data = np.asarray(data)
    if not np.isrealobj(data) or data.dtype.kind not in "biuf":
        msg = f"The density must be real numbers, not of type {data.dtype}"
        raise ValueError(msg)
    if data.dtype.kind != "f":
        data = data.astype(np.float64)
    check_dtype(data.dtype)
    if data.ndim != 2:
        msg = f"The density must be a 2-D array, not of shape {data.shape}"
        raise ValueError(msg)
    if not np.all(np.isfinite(data)):
        msg = "The density contains non-finite values (nan or inf)"
        raise ValueError(msg)
    lowest, highest = data.min(), data.max()
    if lowest < -NEGATIVE_RTOL[data.dtype] * max(highest, 0.0):
        msg = (
            f"The density must not be negative (beyond round-off), but its minimum is "
            f"{lowest:g} for a maximum of {highest:g}"
        )
        raise ValueError(msg)
    return data


def check_slope_range(
    data: np.ndarray, slope: Callable[[np.ndarray], Any], weight: float, *, c: float
) -> None:
    """Refuse a density whose sums of slopes could overflow its type in the map.

    No difference of two densities exceeds the mass (densities are non-negative and
    the map keeps the mass), so where ``weight * slope(mass)`` is finite in the
    density's type, no sum of slopes over a disc of total weight `weight` overflows
    at any step. (A demand that overflows is harmless: it exceeds what a site holds,
    Case 2.)

    Args:
        data (:class:`~numpy.ndarray`): A density checked by :func:`check_density`
        slope (callable): The slope function of one difference, ``G(x)``
        weight (float): The total weight S(N) of the disc
        c (float): The slope function's parameter, for the message
    """
    limit = np.finfo(data.dtype).max
    mass = float(np.sum(data, dtype=np.float64))
    with np.errstate(all="ignore"):
        bound = weight * float(np.asarray(slope(np.array([mass])))[0])
    if not bound < limit:  # nan included
        msg = (
            f"The density is too large for the map in {data.dtype.name}: the slope of "
            f"its mass {mass:.3g} (c={c:g}) times the disc's weight {weight:g} exceeds "
            f"{limit:.3g}; scale the density down"
        )
        raise ValueError(msg)


def check_real_field(data: np.ndarray, name: str) -> np.ndarray:
    """Check that `data` holds finite real numbers and return it as a float array.

    Args:
        data (:class:`~numpy.ndarray`): The values
        name (str): What they are, for the error message

    Returns:
        :class:`~numpy.ndarray`: the data as a float array
    """
    data = np.asarray(data)
    if data.dtype.kind not in "biuf":
        msg = f"{name} must hold real numbers, not of type {data.dtype}"
        raise ValueError(msg)
    if not np.all(np.isfinite(data)):
        msg = f"{name} contains non-finite values (nan or inf)"
        raise ValueError(msg)
    return data.astype(float, copy=False)


ANALYSIS_LIMIT = 1e100
"""float: the largest magnitude of a value the analysis takes: its moments and power
spectra (cubes, squares of sums) stay far inside the float range below it"""


def check_analysis_range(data: np.ndarray, name: str = "Field") -> None:
    """Refuse values the analysis cannot take: nan, inf, or beyond
    :data:`ANALYSIS_LIMIT` in magnitude.

    Args:
        data (:class:`~numpy.ndarray`): The values
        name (str): What they are, for the error message
    """
    check_finite_values(data, name)
    largest = float(np.max(np.abs(data), initial=0.0))
    if largest > ANALYSIS_LIMIT:
        msg = (
            f"{name} has values up to {largest:.3g}, beyond the range of the analysis "
            f"(|value| <= {ANALYSIS_LIMIT:g}); scale it down"
        )
        raise ValueError(msg)


def check_finite_values(data: np.ndarray, name: str) -> None:
    """Refuse `data` (real or complex) if it holds nan or inf.

    Args:
        data (:class:`~numpy.ndarray`): The values
        name (str): What they are, for the error message
    """
    if not np.all(np.isfinite(data)):
        msg = f"{name} contains non-finite values (nan or inf)"
        raise ValueError(msg)


OptionCheck = Callable[[Any, str], Any]
"""callable: a check of a named option, ``check(value, name) -> value``"""


def positive_number(value: Any, name: str) -> float:
    """Check an option that must be a finite number > 0."""
    return check_finite_number(value, name, minimum=0, strict=True)


def positive_count(value: Any, name: str) -> int:
    """Check an option that must be a whole number >= 1."""
    return check_integer(value, name, minimum=1)


def fraction(value: Any, name: str) -> float:
    """Check an option that must be a number in [0, 1)."""
    number = check_finite_number(value, name, minimum=0)
    if number >= 1:
        msg = f"{name} must be in [0, 1), not {value!r}"
        raise ValueError(msg)
    return number


def flag(value: Any, name: str) -> bool:
    """Check an option that must be True or False."""
    if not isinstance(value, (bool, np.bool_)):
        msg = f"{name} must be True or False, not {value!r}"
        raise ValueError(msg)
    return bool(value)


def one_of(*choices: str) -> OptionCheck:
    """A check that an option is one of `choices`."""

    def check(value: Any, name: str) -> str:
        if value not in choices:
            names = ", ".join(repr(choice) for choice in choices)
            msg = f"{name} must be one of {names}, not {value!r}"
            raise ValueError(msg)
        return value

    return check
