"""py-pde's implicit solvers as the second stage: implicit Euler and Crank-Nicolson.

py-pde 0.59 solves their equations per substep h = D t_d / diffusion_steps by
fixed-point iteration, not by a linear solve: implicit Euler iterates
:math:`x \\leftarrow s + h L x`, Crank-Nicolson :math:`x \\leftarrow \\alpha x +
(1 - \\alpha)[s + \\frac{h}{2}(L x + L s)]` with :math:`\\alpha` its
``explicit_fraction``. The iteration stops once the root-mean-square change between
two iterates falls below the absolute ``maxerror`` (default 1e-4) and fails after
``maxiter`` (default 100) iterations. On the Laplacian's mode of eigenvalue
:math:`\\lambda \\in [-\\Lambda, 0]` (:math:`\\Lambda = 8/dx^2` for the 5-point stencil)
the error shrinks per iteration by :math:`h\\lambda` or :math:`\\alpha + (1 -
\\alpha) h\\lambda/2`, so the iteration converges only if

- implicit Euler: :math:`\\rho = h\\Lambda < 1`, i.e. :math:`h < dx^2/8`;
- Crank-Nicolson: :math:`\\rho = \\max(\\alpha, (1 - \\alpha) m - \\alpha) < 1` with
  :math:`m = h\\Lambda/2`: for :math:`\\alpha = 0` (py-pde's default)
  :math:`h < dx^2/4`, the same bound as explicit Euler. Under-relaxing changes the
  iteration, not its fixed point: the smooth modes, which carry most of the density,
  then contract only by :math:`\\alpha`, the stiffest by
  :math:`|\\alpha - (1 - \\alpha) m|`. The default here (``explicit_fraction=None``,
  :func:`relaxation`) keeps py-pde's :math:`\\alpha = 0` while :math:`m \\le 1/2`,
  relaxes just enough for :math:`\\rho = 1/2` up to :math:`m = 2`, and beyond takes
  the :math:`\\alpha = m/(m + 2)` that minimizes :math:`\\rho` (< 1 for every h).
  (Always taking the minimizing :math:`\\alpha` left errors of 1e-3 at maxerror 1e-4
  on fine grids, where :math:`\\alpha = 0` reached 1e-6: the stiffest mode is not where
  the error lives.)

So neither method is unconditionally stable as py-pde implements it. Settings with
:math:`\\rho \\ge 1` are refused before anything compiles; an iteration that still does
not converge (too many iterations needed for ``maxiter``, or a ``maxerror`` below the
round-off of the state's values) stops the run with the likely cause. The iteration
keeps the mean exactly (every iterate adds multiples of L x, whose sum is zero), so mass
is conserved to round-off whatever ``maxerror``.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import Any, ClassVar

import numpy as np

from ....core.validation import fraction, positive_count, positive_number
from .solvers import SolverDiffusion, round_off

NUMPY_BACKEND_MAX_SITES = 32 * 32
"""int: the largest grid for the numpy backend: there py-pde's convergence test loops
over the sites in Python, about 10 microseconds per site and iteration"""

FAST_CONTRACTION = 0.5
"""float: the contraction per iteration that :func:`relaxation` aims for"""

PRECISION_FLOOR = 1.0
"""float: a ``maxerror`` below this many units of round-off (the data type's epsilon
times the root-mean-square density) is refused: round-off alone changes the iterates by
0.3 to 0.5 units (measured for float32 with both methods), so the iteration cannot reach
it"""


def relaxation(half: float) -> float:
    """The default explicit_fraction of Crank-Nicolson's iteration.

    Args:
        half (float): :math:`m = h \\max|\\lambda| / 2`, half the stiffest product

    Returns:
        float: 0 while the iteration contracts by :data:`FAST_CONTRACTION` anyway, then
        the least under-relaxation that does, then the one minimizing the contraction
    """
    rate = FAST_CONTRACTION
    if half <= rate:
        return 0.0
    if half <= 2 * rate / (1 - rate):  # where (m - r)/(1 + m) meets m/(m + 2)
        return (half - rate) / (1 + half)
    return half / (half + 2)


class FixedPointDiffusion(SolverDiffusion):
    """py-pde's solver that iterates to a fixed point every substep (base class)."""

    default_options: ClassVar[dict[str, Any]] = {
        **SolverDiffusion.default_options,
        "maxiter": 100,
        "maxerror": 1e-4,
    }
    option_checks: ClassVar[dict] = {
        **SolverDiffusion.option_checks,
        "maxiter": positive_count,
        "maxerror": positive_number,
    }

    @abstractmethod
    def contraction(self, steps: int | None = None) -> float:
        """The factor rho by which an iteration shrinks the error of the worst mode.

        Args:
            steps (int, optional): Number of substeps; the method's own by default
        """

    def limit_contraction(self) -> float:
        """The contraction factor that infinitely many substeps approach."""
        return 0.0

    def steps_for(self, rho: float) -> int | None:
        """The fewest substeps whose iteration contracts by less than `rho`, if any."""
        if self.limit_contraction() >= rho:
            return None
        steps = 1
        while self.contraction(steps) >= rho:
            steps *= 2
        low = steps // 2 + 1 if steps > 1 else 1
        while low < steps:  # bisect: contraction falls as the substeps grow
            mid = (low + steps) // 2
            if self.contraction(mid) >= rho:
                low = mid + 1
            else:
                steps = mid
        return steps

    def smallest_steps(self) -> int:
        """The fewest substeps for which the iteration converges at all."""
        return self.steps_for(1.0)

    def check_size(self) -> None:
        """Refuse the numpy backend's slow loops on large grids."""
        sites = math.prod(self.shape)
        if self.backend == "numpy" and sites > NUMPY_BACKEND_MAX_SITES:
            msg = (
                f"{self.label} on the numpy backend is refused beyond "
                f"{NUMPY_BACKEND_MAX_SITES} sites (this grid has {sites}): py-pde's "
                "iteration then tests convergence in a Python loop over the sites; "
                "use the numba backend (diffusion_options={'backend': 'numba'})"
            )
            raise ValueError(msg)

    def check_settings(self) -> None:
        """Refuse substeps whose iteration diverges."""
        super().check_settings()
        rho = self.contraction()
        if rho >= 1:
            msg = (
                f"{self.label} does not converge on this grid: py-pde solves each "
                f"substep by fixed-point iteration, which multiplies the error of the "
                f"stiffest mode by {rho:.4g} per iteration (it must be < 1); "
                f"{self.remedy()}"
            )
            raise ValueError(msg)

    def remedy(self) -> str:
        """What makes the iteration converge fast (rho <= 1/2)."""
        text = f"diffusion_steps >= {self.smallest_steps()} converge"
        fast = self.steps_for(0.5)
        if fast is not None:
            text += f", >= {fast} converge fast (rho <= 1/2)"
        return text

    def solver_options(self) -> dict[str, Any]:
        """The iteration's limits."""
        return {
            "maxiter": self.options["maxiter"],
            "maxerror": self.options["maxerror"],
        }

    def absolute_tolerance(self, density) -> tuple[str, float]:
        """maxerror, the root-mean-square change at which the iteration stops."""
        maxerror = self.options["maxerror"]
        return f"maxerror={maxerror:g}", maxerror

    def check_state(self, density: np.ndarray) -> None:
        """Refuse a ``maxerror`` below the round-off of values like `density`."""
        super().check_state(density)
        floor = PRECISION_FLOOR * round_off(density)
        if self.diffusion > 0 and self.options["maxerror"] < floor:
            msg = (
                f"{self.label}: maxerror={self.options['maxerror']:g} is below the "
                f"round-off of {self.dtype} densities of this size (about "
                f"{floor:.2g}), so py-pde's fixed-point iteration cannot reach it; "
                "raise maxerror or use float64"
            )
            raise ValueError(msg)

    def failure(self, density: np.ndarray, err: Exception) -> str:
        """Say why the iteration did not converge."""
        maxiter, maxerror = self.options["maxiter"], self.options["maxerror"]
        rho = self.contraction()
        text = (
            f"{self.label}: py-pde's fixed-point iteration did not reach "
            f"maxerror={maxerror:g} within maxiter={maxiter} iterations ({err}); "
            f"it shrinks the error of the stiffest mode by {rho:.3g} per iteration, "
            f"about {-math.log10(rho) * maxiter:.1f} digits in maxiter iterations. "
            "Likely cause: "
        )
        if maxerror < 10 * round_off(density):
            return text + (
                f"maxerror is close to the round-off of {self.dtype} densities of "
                f"this size (about {round_off(density):.2g}); raise maxerror"
            )
        return text + (
            f"the substep D t_d / diffusion_steps = {self.substep:.3g} is too large "
            f"for the iteration; {self.remedy()}, or raise maxiter"
        )

    def instability_cause(self) -> str:
        """The iteration stopped on a non-converged iterate."""
        return (
            f"maxerror={self.options['maxerror']:g} is too loose for this "
            "fluctuation: the iteration stopped far from its fixed point"
        )


class ImplicitDiffusion(FixedPointDiffusion):
    """py-pde's implicit (backward) Euler solver: first order; its fixed-point
    iteration converges for h max|lambda| < 1 (h < dx^2/8 for the 5-point stencil)."""

    name = "implicit"

    def contraction(self, steps: int | None = None) -> float:
        """rho = h max|lambda|."""
        return self.diffusion / (steps or self.steps) * self.stiffest


class CrankNicolsonDiffusion(FixedPointDiffusion):
    """py-pde's Crank-Nicolson solver: second order; with the default under-relaxation
    its iteration converges for every substep, ever more slowly as the substep grows."""

    name = "crank-nicolson"
    default_options: ClassVar[dict[str, Any]] = {
        **FixedPointDiffusion.default_options,
        "explicit_fraction": None,
    }
    option_checks: ClassVar[dict] = {
        **FixedPointDiffusion.option_checks,
        "explicit_fraction": fraction,
    }

    def explicit_fraction(self, steps: int | None = None) -> float:
        """alpha: the option's value, or :func:`relaxation` of m = h max|lambda| / 2."""
        value = self.options["explicit_fraction"]
        if value is not None:
            return value
        return relaxation(self.diffusion / (steps or self.steps) * self.stiffest / 2)

    def limit_contraction(self) -> float:
        """alpha, for a fixed explicit_fraction."""
        return self.options["explicit_fraction"] or 0.0

    def contraction(self, steps: int | None = None) -> float:
        """rho = max(alpha, (1 - alpha) m - alpha)."""
        alpha = self.explicit_fraction(steps)
        half = self.diffusion / (steps or self.steps) * self.stiffest / 2
        return max(alpha, (1 - alpha) * half - alpha)

    def remedy(self) -> str:
        """Relax the iteration, or take more substeps."""
        if self.options["explicit_fraction"] is None:
            return super().remedy()
        return super().remedy() + (
            "; explicit_fraction=None (pdegran's under-relaxation) converges for "
            "every substep"
        )

    def solver_options(self) -> dict[str, Any]:
        """The iteration's limits and its under-relaxation."""
        options = super().solver_options()
        return options | {"explicit_fraction": self.explicit_fraction()}
