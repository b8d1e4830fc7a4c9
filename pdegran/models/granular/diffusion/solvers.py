"""py-pde's solvers as methods of the second stage (shared base).

A map step diffuses over D t_d; only that product matters, so py-pde's
:class:`~pde.DiffusionPDE` with diffusivity D t_d runs over unit time, in
`diffusion_steps` substeps of 1 / diffusion_steps. The py-pde stepper
(:meth:`~pde.solvers.base.SolverBase.make_stepper`) is built once per grid and
condition and called every map step, so numba compiles it once (seconds per method,
grid and substep). Every call checks what comes out: a solver error, non-finite values
or growth of the density's fluctuation (its root-mean-square deviation from the mean,
which diffusion never increases: every stable method multiplies each Fourier mode by at
most 1 in magnitude) stop the run with a :class:`~pdegran.models.base.MapStepError`
that names the method and the likely cause, and leave the density as it was. A method
whose tolerance lets its error exceed the fluctuation itself is stopped that way too.
"""

from __future__ import annotations

import functools
import logging
import math
from typing import Any, ClassVar

import numpy as np
from pde import DiffusionPDE, ScalarField
from pde.solvers.base import SolverBase

from ....core.validation import one_of
from ...base import MapStepError
from .base import DiffusionMethod
from .symbol import boundary_conditions, domain_grid, stiffest_eigenvalue

_logger = logging.getLogger(__name__)

LOOSE_TOLERANCE = 0.01
"""float: an absolute tolerance above this fraction of the density's fluctuation gets a
warning: the solver may stop while its error is a sizeable part of the fluctuation"""

GROWTH_RTOL = 1e-9
"""float: relative growth of the fluctuation over one step taken as round-off, not as a
blow-up"""

GROWTH_ROUND_OFF = 8.0
"""float: absolute growth of the fluctuation taken as round-off, in units of the data
type's epsilon times the root-mean-square density"""


def fluctuation(density: np.ndarray) -> float:
    """The root-mean-square deviation of `density` from its mean, in float64."""
    return float(np.std(density, dtype=np.float64))


def round_off(density: np.ndarray) -> float:
    """The data type's epsilon times the root-mean-square of `density`."""
    rms = float(np.sqrt(np.mean(np.square(density, dtype=np.float64))))
    return float(np.finfo(density.dtype).eps) * rms


class SolverDiffusion(DiffusionMethod):
    """py-pde's solver of the same name on :class:`~pde.DiffusionPDE` (base class).

    Subclasses say which substeps the solver admits on this grid
    (:meth:`check_settings`), which options its constructor takes
    (:meth:`solver_options`) and what a failure most likely means (:meth:`failure`).
    """

    uses_steps = True
    steps_required: ClassVar[bool] = True
    """bool: whether the method cannot run without `diffusion_steps`"""
    default_options: ClassVar[dict[str, Any]] = {"backend": "auto"}
    option_checks: ClassVar[dict] = {"backend": one_of("auto", "numba", "numpy")}

    def __init__(self, shape, dx, diffusion, *, build: bool = True, **kwargs):
        """
        Args:
            shape (tuple): Number of grid points (ny, nx)
            dx (float): Grid spacing (the same on both axes)
            diffusion (float): The product D t_d (>= 0)
            build (bool): Whether to check the settings and build py-pde's solver;
                without, the method only answers questions such as
                :meth:`smallest_steps`
            **kwargs: `steps`, `options` and `dtype` of
                :class:`~pdegran.models.granular.diffusion.base.DiffusionMethod`
        """
        super().__init__(shape, dx, diffusion, **kwargs)
        # py-pde's automatic choice for DiffusionPDE is numba, a dependency of ours
        backend = self.options["backend"]
        self.backend = "numba" if backend == "auto" else backend
        """str: the py-pde backend that runs the solver"""
        self._warned = False
        self.solver: SolverBase | None = None
        """:class:`~pde.solvers.base.SolverBase`: py-pde's solver (None if D t_d = 0)"""
        if build and diffusion > 0:
            self.check_settings()
            self._build()

    @functools.cached_property
    def stiffest(self) -> float:
        """float: ``max |lambda|`` of py-pde's Laplacian on this grid"""
        return stiffest_eigenvalue(self.shape, self.dx, self.periodic)

    @property
    def label(self) -> str:
        """str: the method and its substeps, for messages"""
        text = f"diffusion_method={self.name!r}"
        if self.steps is not None:
            text += f" with diffusion_steps={self.steps}"
        return text

    @property
    def substep(self) -> float | None:
        """float: D t_d of one substep, D t_d / diffusion_steps"""
        return None if self.steps is None else self.diffusion / self.steps

    def smallest_steps(self) -> int:
        """The fewest substeps this method admits for this grid and D t_d."""
        return 1

    def check_size(self) -> None:
        """Refuse grids too large for the method (before reading the symbol)."""

    def check_settings(self) -> None:
        """Refuse, before anything compiles, settings known to fail on this grid."""
        self.check_size()
        if self.steps is None and self.steps_required:
            msg = (
                f"diffusion_method={self.name!r} integrates one map step in "
                f"diffusion_steps substeps: give diffusion_steps (at least "
                f"{self.smallest_steps()} for D t_d = {self.diffusion:g} on this grid)"
            )
            raise ValueError(msg)

    def solver_options(self) -> dict[str, Any]:
        """Keyword arguments of py-pde's solver besides the backend."""
        return {}

    def absolute_tolerance(self, density: np.ndarray) -> tuple[str, float] | None:
        """The solver's tolerance in units of the density, and what sets it."""
        return None

    def check_state(self, density: np.ndarray) -> None:
        """Warn if the solver's tolerance is loose against the density's fluctuation.

        While the layer is nearly flat (the paper's noise of 1e-3) an absolute
        tolerance, meant for densities of about 10, can exceed the fluctuation itself.
        """
        tolerance = self.absolute_tolerance(density)
        spread = fluctuation(density)
        loose = tolerance is not None and tolerance[1] > LOOSE_TOLERANCE * spread
        if loose and self.diffusion > 0 and not self._warned:
            self._warned = True  # once per stage, not at every solve
            _logger.warning(
                "%s: %s is not small against the density's fluctuation (%.2g, "
                "root-mean-square): the solver may stop while its error is a sizeable "
                "part of it; a tolerance below %.2g keeps that part to about 1%%",
                self.label,
                tolerance[0],
                spread,
                LOOSE_TOLERANCE * spread,
            )

    def initial_dt(self) -> float | None:
        """The time step handed to py-pde's stepper (unit time is one map step)."""
        return None if self.steps is None else 1 / self.steps

    def _build(self) -> None:
        """Create py-pde's solver and its stepper (numba compiles it here)."""
        grid = domain_grid(self.shape, self.dx, self.periodic)
        self._field = ScalarField(grid, dtype=self.dtype)
        bc = boundary_conditions(self.periodic)  # no flux through walls
        eq = DiffusionPDE(diffusivity=self.diffusion, bc=bc)
        self.solver = SolverBase.from_name(
            self.name, eq, backend=self.backend, **self.solver_options()
        )
        self._stepper = self.solver.make_stepper(self._field, dt=self.initial_dt())

    def before_call(self) -> None:
        """Reset what py-pde's solver carries from one call to the next."""

    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place over one map step."""
        field = self._field
        field.data[...] = density
        spread = fluctuation(density)
        self.before_call()
        try:
            self._stepper(field, 0.0, 1.0)
        except NotImplementedError:
            raise
        except RuntimeError as err:  # py-pde's ConvergenceError, ScipySolverError, ...
            raise MapStepError(self.failure(density, err)) from err
        result = field.data
        if not math.isfinite(result.sum()):
            msg = (
                f"{self.label}: py-pde's solver produced non-finite densities; "
                f"likely cause: {self.instability_cause()}"
            )
            raise MapStepError(msg)
        grown = fluctuation(result)
        limit = spread * (1 + GROWTH_RTOL) + GROWTH_ROUND_OFF * round_off(density)
        if grown > limit:
            msg = (
                f"{self.label}: the density's fluctuation grew from {spread:.3g} to "
                f"{grown:.3g} (root-mean-square) in one diffusion step, which "
                f"diffusion never does; likely cause: {self.instability_cause()}"
            )
            raise MapStepError(msg)
        density[...] = result

    def instability_cause(self) -> str:
        """What most likely made the solver blow up."""
        return "the method is unstable at these settings"

    def failure(self, density: np.ndarray, err: Exception) -> str:
        """The message when py-pde's solver raised `err`."""
        return f"{self.label}: py-pde's solver failed ({err})"
