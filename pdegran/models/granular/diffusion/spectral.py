"""Exact solutions of the heat equation over one map step, in Fourier space.

Both methods multiply the real FFT of the density by
:math:`e^{D t_d \\lambda(\\vec k)}`: ``"spectral"`` with the continuum symbol
:math:`\\lambda = -k^2` (the paper's Eq. 3, exact for the continuum equation on
band-limited fields), ``"spectral-fd"`` with the symbol of py-pde's finite-difference
Laplacian on this grid (the exact solution of the semi-discrete equation that py-pde's
solvers integrate, so that their error against it is their time-stepping error
alone). Both conserve the mean exactly in exact arithmetic and cost two FFTs, which
run compiled (``_spectral_kernel``, rocket-fft) in the density's type.

On a grid with walls no grain crosses a wall (zero flux): the modes of a wall axis are
those of the orthonormal DCT-II, :math:`\\cos(k (x - x_0))` with :math:`k = \\pi m / L`,
m = 0 ... N - 1, and the transform is the DCT-II on wall axes and the real FFT on
periodic ones (:func:`scipy.fft.dctn`, :func:`scipy.fft.rfftn`). ``"spectral"`` then
multiplies by :math:`e^{-D t_d k^2}`, ``"spectral-fd"`` by the exponential of the
5-point Neumann symbol :math:`2 (\\cos(\\pi m / N) - 1) / dx^2` per wall axis. Neither
can diffuse in a container (its modes are no cosines): they refuse one.
"""

from __future__ import annotations

from abc import abstractmethod

import numba as nb
import numpy as np

from ....core.fourier import wavenumbers_squared
from ._spectral_kernel import diffuse_spectral
from .base import DiffusionMethod
from .symbol import (
    forward_transform,
    inverse_transform,
    laplacian_symbol,
    walled_symbol,
)


class FourierDiffusion(DiffusionMethod):
    """Multiply the real FFT by :math:`e^{D t_d \\lambda(\\vec k)}` (base class).

    Subclasses give the symbol :math:`\\lambda(\\vec k) \\le 0` on the grid's
    frequencies; with walls, on the modes of the DCT-II and FFT
    (:func:`~pdegran.models.granular.diffusion.symbol.forward_transform`).
    """

    def __init__(self, shape, dx, diffusion, **kwargs):
        super().__init__(shape, dx, diffusion, **kwargs)
        symbol = self.walled_symbol() if self.walls else self.symbol()
        self._factor = np.exp(diffusion * symbol).astype(self.dtype, copy=False)
        self._axes = np.arange(2)

    @abstractmethod
    def symbol(self) -> np.ndarray:
        """The symbol in the layout of :func:`scipy.fft.rfft2`."""

    @abstractmethod
    def walled_symbol(self) -> np.ndarray:
        """The symbol on a grid with walls, in the layout of its transform."""

    def kernel_args(self) -> tuple[np.ndarray, ...] | None:
        """The arrays of the compiled transforms (factor, spectrum, axes) on a
        periodic grid; None with walls, whose transforms run in Python.

        The spectrum is a new work array for each caller: models share a method
        between runs on the same grid, which may run at the same time.
        """
        if self.walls:
            return None
        spectrum = np.empty(
            self._factor.shape, np.result_type(self.dtype, np.complex64)
        )
        return self._factor, spectrum, self._axes

    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place (in the density's type)."""
        if not self.walls:  # compiled transforms
            diffuse_spectral(density, *self.kernel_args(), nb.get_num_threads())
            return
        spectrum = forward_transform(density, self.periodic) * self._factor
        density[...] = inverse_transform(spectrum, self.periodic, self.shape)


class SpectralDiffusion(FourierDiffusion):
    """Exact spectral solution of the continuum diffusion equation over one step.

    Multiplies the Fourier transform by :math:`\\exp(-D t_d k^2)` (the paper's Eq. 3),
    which conserves the mean and keeps every step's accuracy at round-off.
    """

    name = "spectral"

    def symbol(self) -> np.ndarray:
        """The continuum symbol :math:`-k^2`."""
        return -wavenumbers_squared(self.shape, self.dx)

    def walled_symbol(self) -> np.ndarray:
        """:math:`-k^2` with :math:`k = \\pi m / L` on the wall axes."""
        return walled_symbol(self.shape, self.dx, self.periodic, stencil=False)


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

    def walled_symbol(self) -> np.ndarray:
        """The 5-point Neumann symbol, checked against py-pde's operator."""
        return walled_symbol(self.shape, self.dx, self.periodic, stencil=True)
