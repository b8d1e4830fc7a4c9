"""Numba kernel of the second stage: exact spectral diffusion; arrays only.

rocket-fft makes DUCC0's transforms (those of :mod:`scipy.fft`) available in numba's
nopython mode (py-pde uses it for its spectral operators). The kernel calls its
low-level ``r2c`` and ``c2r`` with SciPy's default scaling (none forward, 1 / n back),
which gives the values of ``scipy.fft.rfft2`` and ``irfft2`` with no Python overhead
per transform; unlike those overloads they take seconds, not tens of seconds, to
compile on a cold cache. Loops replace array expressions for the same reason.
"""

from __future__ import annotations

import numba as nb
import rocket_fft


@nb.njit(cache=True)
def diffuse_spectral(density, factor, spectrum, axes, threads):
    """Multiply the real FFT of `density` by `factor` and transform back, in place.

    Args:
        density: Periodic 2-D density (float64 or float32), of shape (n0, n1),
            overwritten
        factor: exp(-D t_d k^2) on the real-FFT grid, of shape (n0, n1 // 2 + 1) and
            the density's type
        spectrum: Work array of the shape of `factor`, complex128 for a float64
            density and complex64 for float32
        axes: The array [0, 1] (int64); with `spectrum`, given so that the map's
            loop over steps allocates nothing
        threads: Number of threads of the transforms (DUCC0 shares the lines out,
            so the result is the same for any number)
    """
    n0, n1 = density.shape
    rocket_fft.r2c(density, spectrum, axes, True, 1.0, threads)
    for i in range(factor.shape[0]):
        for j in range(factor.shape[1]):
            spectrum[i, j] *= factor[i, j]
    rocket_fft.c2r(spectrum, density, axes, False, 1.0 / (n0 * n1), threads)
