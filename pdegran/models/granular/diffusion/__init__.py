"""The second stage of the map: diffusion over the time t_d, by several methods.

========================  ==============================================================
diffusion_method          what it is
========================  ==============================================================
``"spectral"``            exact for the continuum: :math:`e^{-D t_d k^2}` (default)
``"spectral-fd"``         exact for py-pde's finite-difference Laplacian on this grid
``"euler"``               py-pde's explicit Euler, `diffusion_steps` substeps
``"runge-kutta"``         py-pde's classical RK4 (Runge-Kutta-Fehlberg when adaptive)
``"implicit"``            py-pde's implicit Euler (fixed-point iteration per substep)
``"crank-nicolson"``      py-pde's Crank-Nicolson (fixed-point iteration per substep)
``"scipy"``               py-pde's ScipySolver (:func:`scipy.integrate.solve_ivp`, BDF)
``"container-exact"``     a container's finite-volume Laplacian, exactly (its default)
``"container-explicit"``  explicit Euler substeps of the container's Laplacian
========================  ==============================================================

On a grid with walls (axes that are not periodic) no grain crosses a wall: the
spectral methods use the DCT-II on wall axes, py-pde's solvers its Neumann conditions.
In a container only the two ``container-`` methods run; the others refuse it.

================  =====================================================================
module            what it holds
================  =====================================================================
``stage``         :class:`DiffusionStage` (a method for one grid and condition),
                  :func:`diffuse`, :func:`smallest_diffusion_steps`
``base``          :class:`DiffusionMethod`, the registry of methods by name, options
``symbol``        the symbol of py-pde's Laplacian, read off its impulse response
``spectral``      the two exact methods (``"spectral"``, ``"spectral-fd"``)
``solvers``       py-pde's solvers over one map step (shared base)
``explicit``      Euler and Runge-Kutta, with their stability bounds
``fixed_point``   implicit Euler and Crank-Nicolson, with their iterations' bounds
``scipy_ivp``     py-pde's ScipySolver with the Laplacian's sparse Jacobian
``container``     the finite-volume Laplacian of a container and its two methods
================  =====================================================================
"""

from __future__ import annotations

from .base import (
    DiffusionMethod,
    check_method_options,
    method_class,
    registered_methods,
)
from .container import (
    ContainerExactDiffusion,
    ContainerExplicitDiffusion,
    finite_volume_laplacian,
)
from .explicit import EulerDiffusion, RungeKuttaDiffusion
from .fixed_point import CrankNicolsonDiffusion, ImplicitDiffusion
from .scipy_ivp import ScipyDiffusion
from .spectral import SpectralDiffusion, StencilSpectralDiffusion
from .stage import DiffusionStage, diffuse, smallest_diffusion_steps
from .symbol import laplacian_symbol

__all__ = [
    "ContainerExactDiffusion",
    "ContainerExplicitDiffusion",
    "CrankNicolsonDiffusion",
    "DiffusionMethod",
    "DiffusionStage",
    "EulerDiffusion",
    "ImplicitDiffusion",
    "RungeKuttaDiffusion",
    "ScipyDiffusion",
    "SpectralDiffusion",
    "StencilSpectralDiffusion",
    "check_method_options",
    "diffuse",
    "finite_volume_laplacian",
    "laplacian_symbol",
    "method_class",
    "registered_methods",
    "smallest_diffusion_steps",
]
