"""py-pde's explicit solvers as the second stage: Euler and Runge-Kutta.

With a fixed substep h = D t_d / diffusion_steps, a substep multiplies the mode of
the Laplacian's eigenvalue :math:`\\lambda \\le 0` by :math:`R(h\\lambda)`, with
:math:`R(z) = 1 + z` for explicit Euler and :math:`R(z) = 1 + z + z^2/2 + z^3/6 +
z^4/24` for py-pde's fixed-step Runge-Kutta (the classical fourth-order method). A
method is stable when :math:`|R| \\le 1` on every eigenvalue, i.e. for
:math:`h \\max|\\lambda| \\le z_*`: :math:`z_* = 2` for Euler,
:math:`z_* \\approx 2.785` for RK4. py-pde's default 5-point stencil has
:math:`\\max|\\lambda| = 8/dx^2`, so Euler needs :math:`h \\le dx^2/4` (15 substeps at
the paper's D t_d = 3.65, dx = 1). At the bound itself :math:`R = -1` on the
checkerboard mode, which then flips sign every substep without decaying. Both are
refused beyond the bound, before anything compiles.
With ``adaptive=True`` py-pde chooses the substeps itself (Euler by step doubling,
Runge-Kutta-Fehlberg 4(5)) to keep its error estimate below ``tolerance``;
`diffusion_steps` then only sets the first substep.
"""

from __future__ import annotations

from typing import Any, ClassVar

from ....core.validation import flag, positive_number
from .base import smallest_count
from .solvers import SolverDiffusion

RK4_STABILITY_LIMIT = 2.785293563405282
"""float: :math:`z_*`, the real root of :math:`z^3 - 4 z^2 + 12 z - 24 = 0`, where the
classical Runge-Kutta factor :math:`R(-z)` returns to 1: the end of its stability
interval on the negative real axis"""


class ExplicitDiffusion(SolverDiffusion):
    """py-pde's explicit solver on the diffusion equation (base class).

    Subclasses give the end :attr:`stability_limit` of the stability interval on the
    negative real axis.
    """

    stability_limit: ClassVar[float]
    """float: :math:`z_*`, the largest stable :math:`h \\max|\\lambda|`"""
    default_options: ClassVar[dict[str, Any]] = {
        **SolverDiffusion.default_options,
        "adaptive": False,
        "tolerance": 1e-4,
    }
    option_checks: ClassVar[dict] = {
        **SolverDiffusion.option_checks,
        "adaptive": flag,
        "tolerance": positive_number,
    }

    @property
    def steps_required(self) -> bool:
        """bool: fixed substeps need a count; adaptive ones choose their own"""
        return not self.options["adaptive"]

    def smallest_steps(self) -> int:
        """The fewest substeps inside the stability bound."""
        return smallest_count(self.stability_limit, self.diffusion * self.stiffest)

    def check_settings(self) -> None:
        """Refuse fixed substeps beyond the stability bound."""
        super().check_settings()
        if self.options["adaptive"]:
            return
        product = self.substep * self.stiffest
        if product > self.stability_limit * (1 + 1e-12):
            msg = (
                f"{self.label} is unstable on this grid: it needs D t_d / "
                f"diffusion_steps * max|lambda| <= {self.stability_limit:.4g}, where "
                f"max|lambda| = {self.stiffest:.6g} for py-pde's Laplacian (8/dx^2 "
                f"for its default 5-point stencil), but it is {product:.4g}; "
                f"D t_d = {self.diffusion:g} needs diffusion_steps >= "
                f"{self.smallest_steps()}"
            )
            raise ValueError(msg)

    def solver_options(self) -> dict[str, Any]:
        """Adaptive stepping and its tolerance."""
        return {
            "adaptive": self.options["adaptive"],
            "tolerance": self.options["tolerance"],
        }

    def initial_dt(self) -> float:
        """The fixed substep, or the first adaptive one (the stable one by default)."""
        return 1 / (self.steps or self.smallest_steps())

    def absolute_tolerance(self, density) -> tuple[str, float] | None:
        """The adaptive steps' tolerance (an absolute maximum error per substep)."""
        if not self.options["adaptive"]:
            return None
        tolerance = self.options["tolerance"]
        return f"tolerance={tolerance:g}", tolerance

    def before_call(self) -> None:
        """Start every map step from the same first substep, so steps are alike."""
        if self.options["adaptive"]:
            self.solver.info["dt"] = self.initial_dt()

    def instability_cause(self) -> str:
        """Adaptive steps with a loose tolerance may be unstable."""
        if self.options["adaptive"]:
            return (
                f"tolerance={self.options['tolerance']:g} is too loose: the adaptive "
                "substeps went unstable, or their error exceeds the fluctuation"
            )
        return super().instability_cause()


class EulerDiffusion(ExplicitDiffusion):
    """py-pde's explicit Euler solver (first order), stable for h max|lambda| <= 2."""

    name = "euler"
    stability_limit = 2.0


class RungeKuttaDiffusion(ExplicitDiffusion):
    """py-pde's Runge-Kutta solver: classical RK4 with fixed substeps (fourth order),
    stable for h max|lambda| <= 2.785; Runge-Kutta-Fehlberg when adaptive."""

    name = "runge-kutta"
    stability_limit = RK4_STABILITY_LIMIT
