"""Fourier multipliers on periodic two-dimensional grids.

A map model that couples sites through a function of the wave number (the spatial
filter of the continuum coupled map, the exact diffusion of the Ko-Jeong-Moon map)
applies it as a :class:`SpectralFilter`: the factor is evaluated once for a grid and
multiplies the real FFT of the data in each step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy import fft

if TYPE_CHECKING:
    from collections.abc import Callable


def wavenumbers_squared(shape: tuple[int, int], dx: float) -> np.ndarray:
    """|k|^2 of the modes of :func:`scipy.fft.rfft2` on a periodic grid.

    Args:
        shape (tuple): Number of grid points along both axes
        dx (float): Grid spacing (the same on both axes)

    Returns:
        :class:`~numpy.ndarray`: array of the shape of the half-plane spectrum
    """
    kx = 2 * np.pi * fft.fftfreq(shape[0], dx)
    ky = 2 * np.pi * fft.rfftfreq(shape[1], dx)
    return kx[:, None] ** 2 + ky[None, :] ** 2


class SpectralFilter:
    """Multiply the Fourier transform of periodic 2-D data by f(|k|^2).

    The factor is real and depends on |k| only, so the filter is isotropic and maps
    real data to real data; it conserves the mean when f(0) = 1.
    """

    def __init__(
        self,
        shape: tuple[int, int],
        dx: float,
        factor: Callable[[np.ndarray], np.ndarray],
    ):
        """
        Args:
            shape (tuple): Number of grid points along both axes
            dx (float): Grid spacing
            factor (callable): f(k2), evaluated on an array of |k|^2
        """
        self.shape = tuple(shape)
        self.factor = np.asarray(factor(wavenumbers_squared(self.shape, dx)), float)

    def __call__(self, data: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The filtered `data`, written into `out` (which may be `data`)."""
        spectrum = fft.rfft2(data)
        spectrum *= self.factor
        result = fft.irfft2(spectrum, s=self.shape)
        if out is None:
            return result
        out[...] = result
        return out
