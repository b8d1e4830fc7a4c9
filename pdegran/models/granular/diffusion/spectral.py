"""Exact solutions of the heat equation over one map step, in Fourier space.

Both methods multiply the real FFT of the density by
:math:`e^{D t_d \\lambda(\\vec k)}`: ``"spectral"`` with the continuum symbol
:math:`\\lambda = -k^2` (the paper's Eq. 3, exact for the continuum equation on
band-limited fields), ``"spectral-fd"`` with the symbol of py-pde's finite-difference
Laplacian on this grid (the exact solution of the semi-discrete equation that py-pde's
solvers integrate, so that their error against it is their time-stepping error
alone). Both conserve the mean exactly in exact arithmetic and cost two FFTs, which
run compiled (``_spectral_kernel``, rocket-fft) in the density's type.
"""

from __future__ import annotations

from abc import abstractmethod

import numba as nb
import numpy as np

from ....core.fourier import wavenumbers_squared
from ._spectral_kernel import diffuse_spectral
from .base import DiffusionMethod
from .symbol import laplacian_symbol


class FourierDiffusion(DiffusionMethod):
    """Multiply the real FFT by :math:`e^{D t_d \\lambda(\\vec k)}` (base class).

    Subclasses give the symbol :math:`\\lambda(\\vec k) \\le 0` on the grid's
    frequencies.
    """

    def __init__(self, shape, dx, diffusion, **kwargs):
        super().__init__(shape, dx, diffusion, **kwargs)
        factor = np.exp(diffusion * self.symbol())
        self._factor = factor.astype(self.dtype, copy=False)

    @abstractmethod
    def symbol(self) -> np.ndarray:
        """The symbol in the layout of :func:`scipy.fft.rfft2`."""

    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place (compiled transforms, in the density's type)."""
        diffuse_spectral(density, self._factor, nb.get_num_threads())


class SpectralDiffusion(FourierDiffusion):
    """Exact spectral solution of the continuum diffusion equation over one step.

    Multiplies the Fourier transform by :math:`\\exp(-D t_d k^2)` (the paper's Eq. 3),
    which conserves the mean and keeps every step's accuracy at round-off.
    """

    name = "spectral"

    def symbol(self) -> np.ndarray:
        """The continuum symbol :math:`-k^2`."""
        return -wavenumbers_squared(self.shape, self.dx)


class StencilSpectralDiffusion(FourierDiffusion):
    """Exact solution of the finite-difference heat equation over one step.

    Multiplies the Fourier transform by :math:`\\exp(D t_d \\lambda(\\vec k))`, where
    :math:`\\lambda` is the symbol of py-pde's own Laplacian on this grid, read off
    the operator's response to a unit impulse
    (:func:`~pdegran.models.granular.diffusion.symbol.laplacian_symbol`). It is the
    limit to which py-pde's time steppers converge as their substeps shrink.
    """

    name = "spectral-fd"

    def symbol(self) -> np.ndarray:
        """The symbol of py-pde's Laplacian."""
        return laplacian_symbol(self.shape, self.dx)
