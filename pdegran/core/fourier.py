"""The wave vectors of a periodic grid's Fourier modes, in py-pde's axis order.

py-pde's axis 0 is x and axis 1 is y, so a field's ``data[i, j]`` sits at
``(x_i, y_j)``. The modes of :func:`scipy.fft.fft2` (``real=False``) or
:func:`scipy.fft.rfft2` (``real=True``, the half plane of the last axis) of such data
have the wave vector ``(k0[m, n], k1[m, n])`` returned here: k0 along x, k1 along y.
Every spectral operation of pdegran (the diffusion stage, the coupled map's filter,
linear stability, the structure factor) takes its wave vectors from this module.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import fft


def wavevectors(
    shape: Sequence[int], spacing: float | Sequence[float], *, real: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The components of the wave vector of every Fourier mode of a 2-D grid.

    Args:
        shape (tuple): Number of grid points (n0, n1) along axes 0 (x) and 1 (y)
        spacing (float or tuple): Grid spacing, one for both axes or one per axis
        real (bool): The half-plane layout of :func:`scipy.fft.rfft2` instead of the
            full one of :func:`scipy.fft.fft2`

    Returns:
        tuple: arrays (k0, k1) of the spectrum's shape, the wave vector's components
        along axis 0 and axis 1 (angular wave numbers, 2 pi / wavelength)
    """
    d0, d1 = np.broadcast_to(np.asarray(spacing, dtype=float), (2,))
    k0 = 2 * np.pi * fft.fftfreq(shape[0], d0)
    k1 = 2 * np.pi * (fft.rfftfreq if real else fft.fftfreq)(shape[1], d1)
    return np.meshgrid(k0, k1, indexing="ij")


def wavenumbers_squared(
    shape: Sequence[int], spacing: float | Sequence[float], *, real: bool = True
) -> np.ndarray:
    """The squared wave number of each mode (default: :func:`~scipy.fft.rfft2` layout).

    Args:
        shape (tuple): Number of grid points (n0, n1)
        spacing (float or tuple): Grid spacing, one for both axes or one per axis
        real (bool): The half-plane layout of :func:`scipy.fft.rfft2` (default) or the
            full one of :func:`scipy.fft.fft2`

    Returns:
        :class:`~numpy.ndarray`: the squared wave numbers, of the spectrum's shape
    """
    k0, k1 = wavevectors(shape, spacing, real=real)
    return k0**2 + k1**2


__all__ = ["wavenumbers_squared", "wavevectors"]
