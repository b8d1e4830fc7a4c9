"""The map solver: advances a :class:`~pdegran.GranularPDE` one collision per step."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pde.solvers.base import SolverBase

from .model import GranularPDE, step_index

if TYPE_CHECKING:
    from collections.abc import Callable

    from pde import ScalarField


def check_time_step(dt: float | None) -> None:
    """Refuse a time step other than one collision."""
    if dt is not None and dt != 1:
        msg = (
            f"The granular map advances one collision per step, so dt must be 1 (or "
            f"None), not {dt!r}; choose the number of steps with t_range instead"
        )
        raise ValueError(msg)


class GranularMapSolver(SolverBase):
    """Apply the granular transfer map and exact diffusion once per unit of time.

    The solver builds its own stepper, a Python loop over two compiled stages (the
    numba transfer kernel and a real FFT), instead of py-pde's single-step closure:
    numba's nopython mode has no FFT without rocket-fft, and the loop's overhead is a
    few microseconds per step. Its :attr:`info` holds the model's parameters (JSON
    values, so storages save them), the number of steps and the fraction of sites in
    Case 2 at the last step.
    """

    name = "granular"
    dt_default = 1.0

    def __init__(self, pde: GranularPDE, *, backend: str = "numba"):
        """
        Args:
            pde (:class:`~pdegran.GranularPDE`): The model to advance
            backend (str): Only "numba" (or "auto") is supported
        """
        if not isinstance(pde, GranularPDE):
            msg = f"GranularMapSolver advances a pdegran.GranularPDE, not {pde!r}"
            raise ValueError(msg)
        if backend not in {"auto", "numba"}:
            msg = f"GranularMapSolver runs on numba only, not backend {backend!r}"
            raise ValueError(msg)
        super().__init__(pde, backend="numba")
        self.info["model"] = pde.parameters
        self.info["case2_fraction"] = None

    def make_stepper(
        self, state: ScalarField, dt: float | None = None
    ) -> Callable[[ScalarField, float, float], float]:
        """Create the function that advances `state` from t_start to t_end.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the density
            dt (float): Must be None or 1

        Returns:
            Function ``stepper(state, t_start, t_end) -> t`` that updates the state
            in place from collision n = step_index(t_start) to step_index(t_end) (at
            least one step) and returns the time reached
        """
        check_time_step(dt)
        stages = self.pde.make_stages(state)
        self.info.update(dt=1.0, steps=0, dt_adaptive=False, stochastic=False)
        self.info["backend"] = "numba"
        sites = state.data.size
        period = len(stages)
        info = self.info
        logger = self._logger

        def stepper(state: ScalarField, t_start: float, t_end: float) -> float:
            """Advance `state` by whole collisions."""
            data = state.data
            first = step_index(t_start)
            last = max(first + 1, step_index(t_end))
            for n in range(first, last):
                transfer, diffuse = stages[n % period]
                case2 = transfer(data)
                diffuse(data)
                if not math.isfinite(data.sum()):
                    msg = f"The density became non-finite in the step n={n} -> {n + 1}"
                    raise FloatingPointError(msg)
            info["steps"] += last - first
            info["case2_fraction"] = case2 / sites
            logger.debug("Advanced %d steps to t=%d", last - first, last)
            return float(last)

        return stepper


__all__ = ["GranularMapSolver"]
