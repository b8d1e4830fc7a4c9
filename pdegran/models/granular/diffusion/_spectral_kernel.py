"""Numba kernel of the second stage: exact spectral diffusion; arrays only.

rocket-fft makes :mod:`scipy.fft` available in numba's nopython mode (py-pde uses it
for its spectral operators); it wraps the same pocketfft as SciPy, so the result is
the one SciPy gives, with no Python overhead per transform.
"""

from __future__ import annotations

import numba as nb
import rocket_fft  # noqa: F401 (registers scipy.fft with numba)
import scipy.fft


@nb.njit(cache=True)
def diffuse_spectral(density, factor):
    """Multiply the real FFT of `density` by `factor` and transform back, in place.

    Args:
        density: Periodic 2-D density (float64 or float32), overwritten
        factor: exp(-D t_d k^2) on the real-FFT grid, of the density's type
    """
    spectrum = scipy.fft.rfft2(density)
    spectrum *= factor
    density[...] = scipy.fft.irfft2(spectrum, s=density.shape)
