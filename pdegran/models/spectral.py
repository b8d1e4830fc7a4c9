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

from ..core.fourier import wavenumbers_squared

if TYPE_CHECKING:
    from collections.abc import Callable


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
            shape (tuple): Number of grid points (n0, n1) along axes 0 and 1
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
