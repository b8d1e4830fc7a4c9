"""Readable NumPy implementation of the first stage, the twin of the numba kernel.

It follows the paper's wording step by step, shifting the density by explicit padding
(periodic images on a periodic axis, nothing on a wall axis), and is used by the tests
to hold the compiled kernel to the definition. It is slow and needs no compilation. It
computes in float64 whatever the input's type, so it is also the reference of the
float32 kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .disc import make_disc
from .functions import paper_mobility, paper_slope, python_function

if TYPE_CHECKING:
    from collections.abc import Callable


def transfer_numpy(
    density: np.ndarray,
    *,
    alpha: float,
    epsilon: float,
    radius: float,
    c: float = 0.7,
    dx: float = 1.0,
    slope: Callable = paper_slope,
    mobility: Callable = paper_mobility,
    disc: str = "lattice",
    periodic: tuple[bool, bool] = (True, True),
    container: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the grain transfer to a 2-D density, in float64.

    The interaction region of r is N(r) = {r' inside | 0 < |r' - r| <= R}: the cells
    of the disc that are inside the domain (not beyond a wall, not outside the
    container), and S(N(r)) is the sum of their weights; cells outside send and
    receive nothing.

    Args:
        density (:class:`~numpy.ndarray`): Density sigma_n on a periodic grid
        alpha (float): Transfer strength
        epsilon (float): Mobility exponent
        radius (float): Radius R of the interaction region
        c (float): Parameter of the slope function
        dx (float): Grid spacing
        slope (callable): Slope function ``slope(x, c)``
        mobility (callable): Mobility function ``mobility(status, epsilon)``
        disc (str): "lattice" or "area": which offsets the disc holds and their
            weights a_q (areas in units of dx^2)
        periodic (tuple): Whether each axis is periodic (else walls at both ends)
        container (:class:`~numpy.ndarray`, optional): Boolean mask of the cells
            inside (True), all if omitted

    Returns:
        tuple: The density after the first stage and a boolean mask of the Case-2 sites
    """
    slope, mobility = python_function(slope), python_function(mobility)
    sigma = np.asarray(density, dtype=float)
    shape = make_disc(radius, dx, disc)
    offsets = list(zip(shape.di, shape.dj, shape.weights, strict=True))
    inside = np.ones(sigma.shape, bool) if container is None else np.asarray(container)
    reach = shape.reach

    def padded(field: np.ndarray, outside) -> np.ndarray:
        """`field` with a halo of the disc's reach: images or `outside` (walls)."""
        for axis, wraps in enumerate(periodic):
            width = [(0, 0), (0, 0)]
            width[axis] = (reach, reach)
            if wraps:
                field = np.pad(field, width, mode="wrap")
            else:
                field = np.pad(field, width, constant_values=outside)
        return field

    def shifted(field: np.ndarray, outside) -> Callable:
        """The values of `field` at r + (i, j) for every site r, as at(i, j)."""
        wide = padded(field, outside)
        n0, n1 = field.shape

        def at(i: int, j: int) -> np.ndarray:
            return wide[reach + i : reach + i + n0, reach + j : reach + j + n1]

        return at

    sigma_at, inside_at = shifted(sigma, 0.0), shifted(inside, False)

    # the area S(N<) of the lower neighbours N< and their sum of a_q G, in units of
    # dx^2; S(N) is the sum of the weights of the neighbours inside (K on the
    # lattice, away from walls)
    lower_area = np.zeros_like(sigma)
    slope_sum = np.zeros_like(sigma)
    total_area = np.zeros_like(sigma)
    for i, j, weight in offsets:
        neighbour = inside_at(i, j)
        diff = sigma - sigma_at(i, j)
        lower = neighbour & (diff > 0)
        lower_area += np.where(lower, weight, 0.0)
        slope_sum += np.where(lower, weight * slope(np.where(lower, diff, 1.0), c), 0)
        total_area += np.where(neighbour, weight, 0.0)

    # demand delta * dx^2 = alpha / S(N) * a_q * G * M(status); its sum is Sigma(r)
    has_lower = inside & (lower_area > 0)
    scale = np.zeros_like(sigma)
    size = total_area[has_lower]
    status = lower_area[has_lower] / size
    with np.errstate(over="ignore"):  # a demand beyond the float range: Case 2
        scale[has_lower] = alpha / size * mobility(status, epsilon)
        total_demand = scale * slope_sum

    # Case 1 meets every demand; Case 2 sends all grains (round-off negatives have none)
    available = np.maximum(sigma, 0.0)
    case2 = total_demand > available
    outflow = np.where(case2, available, total_demand)
    per_unit_slope = (
        scale.copy()
    )  # outflow to r' per unit of a_q G(sigma(r) - sigma(r'))
    np.divide(available, slope_sum, out=per_unit_slope, where=case2)

    result = sigma - outflow
    per_unit_at = shifted(per_unit_slope, 0.0)
    for i, j, weight in offsets:
        diff = sigma_at(i, j) - sigma  # neighbours inside with more grains send to r
        higher = inside & inside_at(i, j) & (diff > 0)
        # the per-unit outflow times the weighted G that the sender summed, so that
        # a weighted G lost below the subnormal range is lost on both sides
        sent = per_unit_at(i, j) * (weight * slope(np.where(higher, diff, 1.0), c))
        result += np.where(higher, sent, 0.0)
    return np.where(inside, result, 0.0), case2 & inside
