"""Readable NumPy implementation of the first stage, the twin of the numba kernel.

It follows the paper's wording step by step with `np.roll`, and is used by the tests to
hold the compiled kernel to the definition. It is slow and needs no compilation. It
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
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the grain transfer to a periodic 2-D density, in float64.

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

    Returns:
        tuple: The density after the first stage and a boolean mask of the Case-2 sites
    """
    slope, mobility = python_function(slope), python_function(mobility)
    sigma = np.asarray(density, dtype=float)
    shape = make_disc(radius, dx, disc)
    offsets = list(zip(shape.di, shape.dj, shape.weights, strict=True))

    def at(field: np.ndarray, i: int, j: int) -> np.ndarray:
        """The value of `field` at r + (i, j) for every site r."""
        return np.roll(field, (-i, -j), axis=(0, 1))

    # the area S(N<) of the lower neighbours N< and their sum of a_q G, in units of
    # dx^2; S(N) is the sum of all weights (K on the lattice)
    lower_area = np.zeros_like(sigma)
    slope_sum = np.zeros_like(sigma)
    total_area = 0.0
    for i, j, weight in offsets:
        diff = sigma - at(sigma, i, j)
        lower = diff > 0
        lower_area += np.where(lower, weight, 0.0)
        slope_sum += np.where(lower, weight * slope(np.where(lower, diff, 1.0), c), 0)
        total_area += weight

    # demand delta * dx^2 = alpha / S(N) * a_q * G * M(status); its sum is Sigma(r)
    has_lower = lower_area > 0
    scale = np.zeros_like(sigma)
    status = lower_area[has_lower] / total_area
    with np.errstate(over="ignore"):  # a demand beyond the float range: Case 2
        scale[has_lower] = alpha / total_area * mobility(status, epsilon)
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
    for i, j, weight in offsets:
        diff = at(sigma, i, j) - sigma  # neighbours with more grains send to r
        higher = diff > 0
        sent = at(per_unit_slope, i, j) * weight * slope(np.where(higher, diff, 1.0), c)
        result += np.where(higher, sent, 0.0)
    return result, case2
