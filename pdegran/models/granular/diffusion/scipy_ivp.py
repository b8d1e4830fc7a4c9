"""py-pde's :class:`~pde.solvers.ScipySolver` as the second stage.

py-pde hands the whole map step to :func:`scipy.integrate.solve_ivp`, which chooses
its own steps: `diffusion_steps`, if given, only sets the first one (``first_step =
1 / diffusion_steps``). Its error control is ``rtol`` and ``atol`` (SciPy's defaults
1e-3 and 1e-6); the relative tolerance applies to the density itself (about 10 here),
not to its fluctuation, so fluctuations far below ``rtol`` times the mean are not
resolved: tighten both for the growth of small perturbations. The stiff methods
("BDF", the default, and "Radau") need the Jacobian; left to itself SciPy estimates a
dense one over all N^2 pairs of sites (gigabytes at 128^2), so this method hands them
py-pde's Laplacian times D t_d as a sparse matrix (the exact Jacobian; it also spares
the finite differences). They refactorize the sparse LU of that matrix whenever their
step changes, which fills in as the grid grows: one map step of BDF took 0.18 s at
32^2, 0.65 s at 64^2, 7 s at 128^2 and 34 s at 256^2 (Radau 6 s at 32^2, 25 s at
64^2), so they are refused beyond :data:`SPARSE_LU_MAX_SITES`. "LSODA" takes no
sparse Jacobian and is refused. SciPy integrates in float64; a float32 state is
converted on the way in and out.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from ....core.validation import one_of, positive_number
from .container import finite_volume_laplacian
from .solvers import SolverDiffusion
from .symbol import laplacian_matrix

SPARSE_LU_MAX_SITES = {"BDF": 128 * 128, "Radau": 32 * 32}
"""dict: the largest grid for each stiff method (the ones that use the Jacobian), whose
sparse LU factorizations of the 2-D Laplacian fill in (time and memory grow faster
than the number of sites)"""


def scipy_method(value: Any, name: str) -> str:
    """Check the name of a method of :func:`scipy.integrate.solve_ivp`."""
    if value == "LSODA":
        msg = (
            "method 'LSODA' estimates a dense Jacobian over all pairs of sites, as "
            "SciPy gives it no sparse one: use 'BDF' or 'Radau', which get py-pde's "
            "Laplacian as a sparse Jacobian"
        )
        raise ValueError(msg)
    return one_of("BDF", "Radau", "RK45", "RK23", "DOP853")(value, name)


class ScipyDiffusion(SolverDiffusion):
    """:func:`scipy.integrate.solve_ivp` on the diffusion equation, through py-pde."""

    name = "scipy"
    steps_required = False
    default_options: ClassVar[dict[str, Any]] = {
        **SolverDiffusion.default_options,
        "method": "BDF",
        "rtol": 1e-3,
        "atol": 1e-6,
    }
    option_checks: ClassVar[dict] = {
        **SolverDiffusion.option_checks,
        "method": scipy_method,
        "rtol": positive_number,
        "atol": positive_number,
    }

    @property
    def label(self) -> str:
        """str: the method and its SciPy integrator, for messages"""
        return f"{super().label} (solve_ivp method {self.options['method']!r})"

    def check_size(self) -> None:
        """Refuse the stiff methods on grids whose factorization is too large."""
        sites = math.prod(self.shape)
        limit = SPARSE_LU_MAX_SITES.get(self.options["method"], sites)
        if sites > limit:
            msg = (
                f"{self.label} is refused beyond {limit} sites (this grid has "
                f"{sites}): its sparse LU factorizations of the Laplacian fill in "
                "(seconds per map step); use method 'RK45' or another "
                "diffusion_method"
            )
            raise ValueError(msg)

    def solver_options(self) -> dict[str, Any]:
        """solve_ivp's method, tolerances and, for stiff methods, the Jacobian."""
        options = {key: self.options[key] for key in ("method", "rtol", "atol")}
        if options["method"] in SPARSE_LU_MAX_SITES:
            if self.walls:  # py-pde's Neumann 5-point Laplacian, checked in tests
                matrix = finite_volume_laplacian(self.shape, self.dx, self.periodic)
            else:
                matrix = laplacian_matrix(self.shape, self.dx)
            options["jac"] = self.diffusion * matrix
        return options

    def absolute_tolerance(self, density) -> tuple[str, float]:
        """atol + rtol times the root-mean-square density."""
        rtol, atol = self.options["rtol"], self.options["atol"]
        scale = float(np.sqrt(np.mean(np.square(density, dtype=np.float64))))
        return f"atol + rtol * density = {atol:g} + {rtol:g} * {scale:.3g}", (
            atol + rtol * scale
        )

    def instability_cause(self) -> str:
        """Loose tolerances let an explicit method take unstable steps."""
        return (
            "rtol and atol are too loose: solve_ivp's steps went unstable, or their "
            "error exceeds the fluctuation"
        )

    def failure(self, density: np.ndarray, err: Exception) -> str:
        """solve_ivp's own message."""
        return f"{self.label}: solve_ivp failed ({err})"
