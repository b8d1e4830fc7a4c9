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


def check_grid(grid, *, walls: bool = False) -> float:
    """Check that a model can run on `grid` and return its spacing.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): The grid of the density field
        walls (bool): Whether axes that are not periodic (walls at both ends) are
            allowed; without, the grid must be periodic on both axes

    Returns:
        float: the grid spacing dx (= dy)
    """
    if not isinstance(grid, CartesianGrid) or grid.dim != 2:
        msg = f"The model needs a 2-D CartesianGrid, not {grid!r}"
        raise ValueError(msg)
    if not walls and not all(grid.periodic):
        msg = f"The model needs a grid periodic on both axes, not {grid!r}"
        raise ValueError(msg)
    dx, dy = grid.discretization
    if not math.isclose(dx, dy, rel_tol=1e-12):
        msg = f"The grid spacing must be the same on both axes, not dx={dx}, dy={dy}"
        raise ValueError(msg)
    return float(dx)


WALLS = {"periodic": (True, True), "box": (False, False), "channel": (True, False)}
"""dict: the named walls of a square grid, as the periodicity of its two axes: none,
both axes (a box), the ends of the second axis (a channel along the first)"""


def check_walls(name: Any) -> str:
    """Return `name` if it names walls (:data:`WALLS`), else raise."""
    if not isinstance(name, str) or name not in WALLS:
        names = ", ".join(map(repr, WALLS))
        msg = f"walls must be one of {names}, not {name!r}"
        raise ValueError(msg)
    return name


CONTAINER_SHAPES = ("circle",)
"""tuple: the containers that can be named instead of given as a mask"""


def check_container_spec(container: Any) -> str | np.ndarray | None:
    """Check a container as given by the user, before any grid is known.

    Args:
        container: None (no container), "circle", or a boolean array (True = inside)

    Returns:
        The container: None, the name, or the mask as a read-only boolean array
    """
    if container is None:
        return None
    if isinstance(container, str):
        if container not in CONTAINER_SHAPES:
            names = ", ".join(map(repr, CONTAINER_SHAPES))
            msg = f"container must be {names} or a boolean array, not {container!r}"
            raise ValueError(msg)
        return container
    mask = np.asarray(container)
    if mask.dtype != np.bool_:
        msg = (
            "container must be a boolean array (True = inside), not an array of type "
            f"{mask.dtype}"
        )
        raise ValueError(msg)
    if mask.ndim != 2:
        msg = f"container must be a 2-D boolean array, not of shape {mask.shape}"
        raise ValueError(msg)
    if not mask.any():
        msg = "The container is empty: its mask has no cell inside (True)"
        raise ValueError(msg)
    mask = mask.copy()
    mask.flags.writeable = False
    return mask


def circle_mask(grid) -> np.ndarray:
    """The cells of `grid` whose centres r lie within rho of c (the circular cell).

    c is the grid's centre and rho half its shorter side.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): A 2-D grid

    Returns:
        :class:`~numpy.ndarray`: boolean mask indexed like the field's data
    """
    lower = np.array([bounds[0] for bounds in grid.axes_bounds])
    lengths = np.array([bounds[1] - bounds[0] for bounds in grid.axes_bounds])
    centre = lower + lengths / 2
    rho = lengths.min() / 2
    x, y = (coords - c for coords, c in zip(grid.axes_coords, centre, strict=True))
    distance2 = x[:, None] ** 2 + y[None, :] ** 2
    return distance2 <= rho**2 * (1 + 1e-12)


def check_container(container: Any, grid) -> np.ndarray | None:
    """The container's mask on `grid` (True = inside), or None without a container.

    Args:
        container: None, "circle" or a boolean array of the grid's shape
        grid (:class:`~pde.grids.CartesianGrid`): The 2-D grid of the density

    Returns:
        :class:`~numpy.ndarray`: the read-only boolean mask, or None
    """
    container = check_container_spec(container)
    if container is None:
        return None
    if isinstance(container, str):
        mask = circle_mask(grid)
        mask.flags.writeable = False
        return mask
    return check_mask(container, grid.shape)


def check_periodic(periodic: Any) -> tuple[bool, bool]:
    """Whether each of two axes is periodic, from one flag or one per axis."""
    flags = [periodic] * 2 if isinstance(periodic, (bool, np.bool_)) else periodic
    try:
        flags = list(flags)
    except TypeError:
        flags = None
    if (
        flags is None
        or len(flags) != 2
        or not all(isinstance(f, (bool, np.bool_)) for f in flags)
    ):
        msg = f"periodic must be True, False or one of them per axis, not {periodic!r}"
        raise ValueError(msg)
    return bool(flags[0]), bool(flags[1])


def check_mask(container: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    """A container's boolean mask for data of `shape` (None: no container).

    Args:
        container: None or a boolean array (True = inside)
        shape (tuple): The shape of the data

    Returns:
        :class:`~numpy.ndarray`: the read-only mask, or None
    """
    if isinstance(container, str):
        msg = f"container must be a boolean array here, not {container!r}"
        raise ValueError(msg)
    mask = check_container_spec(container)
    if mask is not None and mask.shape != tuple(shape):
        msg = (
            f"The container's mask has shape {mask.shape}, but the grid has "
            f"{tuple(shape)} cells (the mask is indexed like field.data)"
        )
        raise ValueError(msg)
    return mask


def container_of_run(info: dict | None, grid) -> np.ndarray | None:
    """The container's mask of a run, from the model's parameters in its info.

    Trackers see the model only through py-pde's info (``info["solver"]["model"]``,
    which :class:`~pdegran.MapSolver` fills with the model's parameters); a model
    with a container names it there ("circle", or the mask's rows as strings of 0 and
    1).

    Args:
        info (dict): The info py-pde hands to trackers
        grid (:class:`~pde.grids.CartesianGrid`): The grid of the run's state

    Returns:
        :class:`~numpy.ndarray`: the mask, or None without a container
    """
    model = ((info or {}).get("solver") or {}).get("model") or {}
    value = model.get("container")
    if value is None or isinstance(value, str):
        return check_container(value, grid)
    return check_container(np.array([[c == "1" for c in row] for row in value]), grid)


def check_outside_empty(data: np.ndarray, inside: np.ndarray | None) -> None:
    """Refuse a density with grains in the cells outside the container.

    Args:
        data (:class:`~numpy.ndarray`): The density
        inside (:class:`~numpy.ndarray`): The container's mask, or None
    """
    if inside is None:
        return
    outside = np.asarray(data)[~inside]
    if outside.size and np.any(outside != 0):
        count = int(np.count_nonzero(outside))
        msg = (
            f"The density has grains outside the container ({count} of "
            f"{outside.size} outside cells are not zero, up to "
            f"{np.abs(outside).max():g}); cells outside hold no grains"
        )
        raise ValueError(msg)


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
