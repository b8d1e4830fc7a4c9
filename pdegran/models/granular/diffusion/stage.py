"""The second stage of the map: diffusion over the time t_d.

:class:`DiffusionStage` holds the chosen method for one grid and one condition, ready
to run; :func:`diffuse` applies it once to a plain 2-D array (periodic, with walls or in
a container).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ....core.validation import (
    check_density,
    check_dtype,
    check_finite_number,
    check_mask,
    check_outside_empty,
    check_periodic,
    positive_count,
)
from .base import DiffusionMethod, method_class


class DiffusionStage:
    """The second stage for one condition on one grid, ready to run.

    It solves :math:`\\partial_t \\sigma = D \\nabla^2 \\sigma` over the time
    :math:`t_d` with the chosen method (see :mod:`pdegran.models.granular.diffusion`):
    by default exactly, multiplying the Fourier transform by
    :math:`\\exp(-D t_d k^2)` (the paper's Eq. 3).
    """

    def __init__(
        self,
        shape: tuple[int, int],
        dx: float,
        diffusion: float,
        *,
        method: str = "spectral",
        steps: int | None = None,
        options: dict[str, Any] | None = None,
        dtype: Any = np.float64,
        periodic: tuple[bool, bool] = (True, True),
        inside: np.ndarray | None = None,
    ):
        """
        Args:
            shape (tuple): Number of grid points (ny, nx)
            dx (float): Grid spacing
            diffusion (float): The product D t_d (>= 0)
            method (str): The diffusion method (``"spectral"``, ``"spectral-fd"``,
                ``"euler"``, ``"runge-kutta"``, ``"implicit"``,
                ``"crank-nicolson"``, ``"scipy"``; in a container
                ``"container-exact"`` or ``"container-explicit"``)
            steps (int, optional): Substeps per map step, for py-pde's solvers
            options (dict, optional): Options of the method (only its own)
            dtype: Data type of the densities, float64 or float32
            periodic (tuple): Whether each axis is periodic (else walls at its ends)
            inside (:class:`~numpy.ndarray`, optional): The container's mask
        """
        self.shape = tuple(shape)
        self.diffusion = diffusion
        if steps is not None:
            steps = positive_count(steps, "diffusion_steps")
        self.method: DiffusionMethod = method_class(method)(
            self.shape,
            dx,
            diffusion,
            steps=steps,
            options=options,
            dtype=check_dtype(dtype),
            periodic=periodic,
            inside=inside,
        )
        """:class:`~pdegran.models.granular.diffusion.base.DiffusionMethod`: the
        method"""

    def check_state(self, density: np.ndarray) -> None:
        """Refuse, before running, a state that the method is known to fail on."""
        self.method.check_state(density)

    def kernel_args(self) -> tuple | None:
        """The method's arrays for the map's compiled loop over steps; None where
        the stage does not run there (a method in Python, or no diffusion)."""
        return self.method.kernel_args() if self.diffusion > 0 else None

    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place."""
        if self.diffusion > 0:
            self.method(density)

    def __repr__(self) -> str:
        return f"{self.__class__.__name__}({self.method!r})"


def smallest_diffusion_steps(
    method: str,
    shape: tuple[int, int],
    dx: float,
    diffusion: float,
    *,
    options: dict[str, Any] | None = None,
    periodic: bool | tuple[bool, bool] = True,
    container: np.ndarray | None = None,
) -> int:
    """The fewest `diffusion_steps` that `method` admits on this grid.

    For explicit Euler and Runge-Kutta that is their stability bound, for implicit
    Euler and Crank-Nicolson the fewest substeps whose fixed-point iteration converges
    at all; methods without substeps (or with adaptive ones) admit 1. Nothing is
    compiled.

    Args:
        method (str): The diffusion method
        shape (tuple): Number of grid points (ny, nx)
        dx (float): Grid spacing
        diffusion (float): The product D t_d (> 0)
        options (dict, optional): Options of the method
        periodic (bool or tuple): Whether each axis is periodic (else walls)
        container (:class:`~numpy.ndarray`, optional): The container's mask

    Returns:
        int: the smallest admissible number of substeps
    """
    cls = method_class(method)
    if not cls.uses_steps:
        return 1
    domain = {"periodic": check_periodic(periodic)}
    domain["inside"] = check_mask(container, tuple(shape))
    probe = cls(tuple(shape), dx, diffusion, options=options, build=False, **domain)
    return probe.smallest_steps() if probe.steps_required else 1


def diffuse(
    density: np.ndarray,
    *,
    diffusion: float,
    dx: float = 1.0,
    method: str = "spectral",
    steps: int | None = None,
    options: dict[str, Any] | None = None,
    periodic: bool | tuple[bool, bool] = True,
    container: np.ndarray | None = None,
) -> np.ndarray:
    """The density after the second stage.

    Args:
        density (:class:`~numpy.ndarray`): 2-D density (float64 or float32, which the
            result keeps; other types become float64)
        diffusion (float): The product D t_d (>= 0)
        dx (float): Grid spacing
        method (str): The diffusion method, by default the exact spectral solution
        steps (int, optional): Substeps per map step, for py-pde's solvers
        options (dict, optional): Options of the method
        periodic (bool or tuple): Whether each axis is periodic (one value for
            both); an axis that is not has walls at both ends (no flux)
        container (:class:`~numpy.ndarray`, optional): Boolean mask of the cells
            inside (True); no flux to those outside, which must be empty

    Returns:
        :class:`~numpy.ndarray`: the diffused density
    """
    check_density(density)
    periodic = check_periodic(periodic)
    inside = check_mask(container, np.shape(density))
    check_outside_empty(density, inside)
    dtype = np.float32 if np.asarray(density).dtype == np.float32 else np.float64
    data = np.array(density, dtype=dtype)
    dx = check_finite_number(dx, "dx", minimum=0, strict=True)
    diffusion = check_finite_number(diffusion, "diffusion", minimum=0)
    stage = DiffusionStage(
        data.shape,
        dx,
        diffusion,
        method=method,
        steps=steps,
        options=options,
        dtype=dtype,
        periodic=periodic,
        inside=inside,
    )
    stage.check_state(data)
    stage(data)
    return data
