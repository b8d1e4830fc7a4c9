"""Linear stability of the flat layer, exact for the map at epsilon = 0.

At :math:`\\varepsilon = 0` the mobility is :math:`M = s^0 = 1` for every status, so a
site's outflow no longer depends on the ranks of its neighbours. A small perturbation
of the flat state keeps every site in Case 1 (the total demand is far below the
density), and :math:`G(x) = x + c x^2` is linear at first order. Each site then
gives :math:`\\alpha / S(N)\\, (\\sigma(r) - \\sigma(r'))` to every lower neighbour and
receives as much from every higher one, so the first stage is exactly

.. math::
    \\sigma \\to \\sigma
    + \\alpha\\,(\\langle\\sigma\\rangle_{\\mathrm{disc}} - \\sigma),

and the second stage multiplies each Fourier mode by :math:`e^{-D t_d k^2}`. A mode of
wave vector :math:`\\vec k` is multiplied per step by

.. math::
    \\lambda(\\vec k) = \\bigl(1 + \\alpha\\,(h(\\vec k) - 1)\\bigr)\\, e^{-D t_d k^2},
    \\qquad h(\\vec k) = \\frac{1}{K} \\sum_{\\vec q} \\cos(\\vec k \\cdot \\vec q),

with :math:`\\vec q` the K lattice offsets of the disc (in the continuum
:math:`h = 2 J_1(kR) / (kR)`). The area disc (``disc="area"``) weighs each offset by
the covered fraction :math:`a_q` of its cell, :math:`h(\\vec k) = \\sum_q a_q
\\cos(\\vec k \\cdot \\vec q) / \\sum_q a_q` (the same derivation, with
:math:`S(N) = dx^2 \\sum_q a_q`). Since :math:`h \\le 1`, :math:`\\lambda < 1`: the flat
state loses stability only through :math:`\\lambda < -1`, a period-2 (f/2) instability,
first at :math:`\\alpha_c = \\min_{\\vec k} (1 + e^{D t_d k^2}) / (1 - h(\\vec k))` over
the wave vectors of the grid. For :math:`\\varepsilon \\ne 0` the mobility depends on
the ranks of the noise, which no small-amplitude expansion captures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import fft, optimize, special

from ...core.fourier import wavevectors
from ..base import Onset
from .disc import make_disc


@dataclass(frozen=True)
class FlatOnset(Onset):
    """Where the flat state of the map at epsilon = 0 first becomes unstable.

    The parameter is alpha; :attr:`alpha` is its critical value.
    """

    disc_transform: float = math.nan
    """float: h(k) of the critical mode"""

    @property
    def alpha(self) -> float:
        """float: the critical alpha_c, above which a mode grows"""
        return self.value


def disc_transform(
    shape: tuple[int, int],
    dx: float,
    radius: float,
    *,
    disc: str = "lattice",
    real: bool = True,
) -> np.ndarray:
    """The transform h(k) of the disc average on the grid's wave vectors.

    Args:
        shape (tuple): Number of grid points (n0, n1)
        dx (float): Grid spacing
        radius (float): Radius R of the interaction region
        disc (str): Discretization of the disc, "lattice" or "area"
        real (bool): The layout of :func:`scipy.fft.rfft2`, shape (n0, n1 // 2 + 1),
            instead of the full one of :func:`scipy.fft.fft2`

    Returns:
        :class:`~numpy.ndarray`: h on the wave vectors of the chosen layout
    """
    k0, k1 = wavevectors(shape, dx, real=real)
    h = np.zeros_like(k0)
    offsets = make_disc(radius, dx, disc)
    for i, j, weight in zip(offsets.di, offsets.dj, offsets.weights, strict=True):
        h += weight * np.cos(k0 * i * dx + k1 * j * dx)
    return h / offsets.weights.sum()


def flat_growth_factors(
    shape: tuple[int, int],
    dx: float,
    *,
    alpha: float,
    radius: float,
    diffusion: float,
    disc: str = "lattice",
    real: bool = True,
) -> np.ndarray:
    """The factor lambda(k) by which one step multiplies each mode of a flat layer.

    Exact at first order for epsilon = 0 (see the module's description).

    Args:
        shape (tuple): Number of grid points (n0, n1)
        dx (float): Grid spacing
        alpha (float): Transfer strength
        radius (float): Radius R of the interaction region
        diffusion (float): D t_d
        disc (str): Discretization of the disc, "lattice" or "area"
        real (bool): The layout of :func:`scipy.fft.rfft2` (default) instead of the
            full one of :func:`scipy.fft.fft2`

    Returns:
        :class:`~numpy.ndarray`: lambda on the wave vectors of the chosen layout
    """
    k0, k1 = wavevectors(shape, dx, real=real)
    h = disc_transform(shape, dx, radius, disc=disc, real=real)
    return (1 + alpha * (h - 1)) * np.exp(-diffusion * (k0**2 + k1**2))


def linear_evolution(
    density: np.ndarray,
    steps: int,
    *,
    alpha: float,
    radius: float,
    diffusion: float,
    dx: float = 1.0,
    disc: str = "lattice",
) -> np.ndarray:
    """A nearly flat density after `steps` steps of the map linearised at epsilon = 0.

    Each Fourier mode is multiplied by ``lambda(k) ** steps``: what the map does to
    small perturbations, until they grow into the nonlinear range.

    Args:
        density (:class:`~numpy.ndarray`): Periodic 2-D density close to its mean
        steps (int): Number of steps
        alpha (float): Transfer strength
        radius (float): Radius R of the interaction region
        diffusion (float): D t_d
        dx (float): Grid spacing
        disc (str): Discretization of the disc, "lattice" or "area"

    Returns:
        :class:`~numpy.ndarray`: the linearly evolved density
    """
    density = np.asarray(density, dtype=float)
    lam = flat_growth_factors(
        density.shape, dx, alpha=alpha, radius=radius, diffusion=diffusion, disc=disc
    )
    spectrum = fft.rfft2(density) * lam**steps
    return fft.irfft2(spectrum, s=density.shape)


def flat_onset(
    shape: tuple[int, int],
    dx: float,
    *,
    radius: float,
    diffusion: float,
    disc: str = "lattice",
) -> FlatOnset:
    """The alpha above which the flat state at epsilon = 0 is unstable on this grid.

    Args:
        shape (tuple): Number of grid points (n0, n1)
        dx (float): Grid spacing
        radius (float): Radius R of the interaction region
        diffusion (float): D t_d
        disc (str): Discretization of the disc, "lattice" or "area"

    Returns:
        :class:`FlatOnset`: alpha_c, a critical wave vector and its h(k)
    """
    k0, k1 = wavevectors(shape, dx, real=True)
    h = disc_transform(shape, dx, radius, disc=disc)
    # lambda < -1  <=>  alpha (1 - h) > 1 + exp(D t_d k^2); h = 1 only for k = 0
    damping = 1 - h
    usable = damping > 1e-12
    threshold = np.full(h.shape, np.inf)
    with np.errstate(over="ignore"):  # strongly damped modes give inf: never critical
        growth = 1 + np.exp(diffusion * (k0**2 + k1**2)[usable])
    threshold[usable] = growth / damping[usable]
    index = np.unravel_index(np.argmin(threshold), threshold.shape)
    return FlatOnset(
        parameter="alpha",
        value=float(threshold[index]),
        wavevector=(float(k0[index]), float(k1[index])),
        disc_transform=float(h[index]),
    )


def continuum_onset(*, radius: float, diffusion: float) -> FlatOnset:
    """The critical alpha of the continuum map at epsilon = 0 (no grid).

    In the plane the disc average has the transform :math:`h(k) = 2 J_1(kR) / (kR)`,
    so :math:`\alpha_c = \\min_k (1 + e^{D t_d k^2}) / (1 - h(k))`: the limit of
    :func:`flat_onset` as the grid spacing goes to zero.

    Args:
        radius (float): Radius R of the interaction region
        diffusion (float): D t_d

    Returns:
        :class:`FlatOnset`: alpha_c, the critical wave vector (along axis 0) and h
    """

    def threshold(k: float) -> float:
        h = 2 * special.j1(k * radius) / (k * radius)
        return (1 + math.exp(min(diffusion * k * k, 700.0))) / (1 - h)

    # the first minimum of h lies at kR = 5.1356; the threshold's minimum lies below it
    ks = np.linspace(0.05, 6.0, 600) / radius
    best = ks[int(np.argmin([threshold(k) for k in ks]))]
    step = ks[1] - ks[0]
    found = optimize.minimize_scalar(
        threshold,
        bounds=(best - step, best + step),
        method="bounded",
        options={"xatol": 1e-12},
    )
    k = float(found.x)
    h = 2 * special.j1(k * radius) / (k * radius)
    return FlatOnset(
        parameter="alpha",
        value=float(found.fun),
        wavevector=(k, 0.0),
        disc_transform=float(h),
    )
