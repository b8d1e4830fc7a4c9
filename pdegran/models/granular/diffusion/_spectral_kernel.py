"""Numba kernel of the second stage: exact spectral diffusion; arrays only.

rocket-fft makes DUCC0's transforms (those of :mod:`scipy.fft`) available in numba's
nopython mode (py-pde uses it for its spectral operators). The kernel calls its
low-level ``r2c`` and ``c2r`` with SciPy's default scaling (none forward, 1 / n back),
which gives the values of ``scipy.fft.rfft2`` and ``irfft2`` with no Python overhead
per transform; unlike those overloads they take seconds, not tens of seconds, to
compile on a cold cache. Loops replace array expressions for the same reason.

On several threads the map's loop over steps diffuses with :func:`diffuse_lines`,
which shares the lines of each axis out among numba's threads itself: on two cores
a 512^2 transform pair ran 1.3 times as fast as on one thread on DUCC0's own threads,
and 2.2 times as fast in blocks on numba's threads, which the first stage has just
used. A 1-D transform of a line does not depend on which lines are transformed with
it, so both give the same result, bit for bit.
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


@nb.njit(inline="always")
def diffuse_lines(density, factor, spectrum, axes, threads):
    """:func:`diffuse_spectral`, in `threads` blocks of lines on numba's threads.

    Inlined into a parallel caller (the map's loop over steps), whose parallel
    loops its loops become: the rows' real transforms in blocks of rows, then per
    block of columns their transform, the factor and the inverse transform, then the
    rows' inverse real transforms, as DUCC0 orders them. On one thread it is
    :func:`diffuse_spectral`.
    """
    if threads == 1:
        diffuse_spectral(density, factor, spectrum, axes, 1)
    else:
        _diffuse_blocks(density, factor, spectrum, axes, threads)


@nb.njit(inline="always")
def _diffuse_blocks(density, factor, spectrum, axes, blocks):
    """The transforms of :func:`diffuse_lines` in `blocks` blocks of lines."""
    n0, n1 = density.shape
    m1 = spectrum.shape[1]
    rows, cols = axes[1:2], axes[0:1]
    for b in nb.prange(blocks):
        i0, i1 = b * n0 // blocks, (b + 1) * n0 // blocks
        rocket_fft.r2c(density[i0:i1], spectrum[i0:i1], rows, True, 1.0, 1)
    for b in nb.prange(blocks):
        j0, j1 = b * m1 // blocks, (b + 1) * m1 // blocks
        block = spectrum[:, j0:j1]
        rocket_fft.c2c(block, block, cols, True, 1.0, 1)
        for i in range(n0):
            for j in range(j0, j1):
                spectrum[i, j] *= factor[i, j]
        rocket_fft.c2c(block, block, cols, False, 1.0, 1)
    scale = 1.0 / (n0 * n1)
    for b in nb.prange(blocks):
        i0, i1 = b * n0 // blocks, (b + 1) * n0 // blocks
        rocket_fft.c2r(spectrum[i0:i1], density[i0:i1], rows, False, scale, 1)
