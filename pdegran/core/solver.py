"""The map solver: advances any map model (:class:`~pdegran.models.MapPDE`) one
collision per step.

:class:`MapSolver` (py-pde name ``"map"``) serves every map model;
:class:`GranularMapSolver` (``"granular"``) is the same solver under the name that
pdegran 0.1 and 0.2 used, kept so that ``solver="granular"`` goes on working.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numba as nb
import numpy as np
from pde.solvers.base import SolverBase

from ..models.base import TIME_UNIT, MapPDE, MapStepError, check_time_step, step_index

if TYPE_CHECKING:
    from collections.abc import Callable

    from pde.fields.base import FieldBase


@nb.njit(cache=True)
def all_finite(data) -> bool:
    """Whether every value of `data` is finite (x - x is 0 for finite x, else NaN).

    Compiled, since numpy's ``isfinite(data.sum())`` on py-pde's data (a view that
    skips the ghost cells) costs several microseconds per step on small grids.
    """
    nonfinite = data.dtype.type(0)
    for value in data.flat:
        nonfinite += value - value
    return nonfinite == 0


class MapSolver(SolverBase):
    """Apply a map model once per unit of time: one step per layer-plate collision.

    The solver builds its own stepper instead of py-pde's single-step closure: the
    model's compiled loop over whole steps where it has one
    (:meth:`~pdegran.models.MapPDE.make_loop`; :class:`~pdegran.GranularPDE` with
    the spectral diffusion on a periodic grid), which makes all the steps between two
    trackers' calls in one call; otherwise a Python loop over the model's compiled
    steps (:meth:`~pdegran.models.MapPDE.make_steps`), which checks every step for
    non-finite values. The step from t = n applies ``conditions[n % m]``. Its
    :attr:`info` holds the model's parameters (JSON values, so storages save them), the
    unit of time (``"collision"``), the number of steps and what the model reports of
    the last step (for :class:`~pdegran.GranularPDE`, the fraction of sites in Case 2).
    """

    name = "map"
    dt_default = 1.0
    time_unit = TIME_UNIT
    """str: one step advances one collision (trackers read it from :attr:`info`)"""

    def __init__(self, pde: MapPDE, *, backend: str = "numba"):
        """
        Args:
            pde (:class:`~pdegran.models.MapPDE`): The map model to advance, e.g.
                :class:`~pdegran.GranularPDE`
            backend (str): Only "numba" (or "auto") is supported
        """
        if not isinstance(pde, MapPDE):
            name = self.__class__.__name__
            msg = (
                f"{name} advances a map model (pdegran.models.MapPDE, e.g. "
                f"pdegran.GranularPDE), not {pde!r}"
            )
            raise ValueError(msg)
        if backend not in {"auto", "numba"}:
            name = self.__class__.__name__
            msg = f"{name} runs on numba only, not backend {backend!r}"
            raise ValueError(msg)
        super().__init__(pde, backend="numba")
        self.info["model"] = pde.parameters
        self.info["time_unit"] = self.time_unit  # trackers: consecutive steps

    def make_stepper(
        self, state: FieldBase, dt: float | None = None
    ) -> Callable[[FieldBase, float, float], float]:
        """Create the function that advances `state` from t_start to t_end.

        Args:
            state (:class:`~pde.fields.base.FieldBase`): An example of the state
            dt (float): Must be None or 1

        Returns:
            Function ``stepper(state, t_start, t_end) -> t`` that updates the state
            in place from collision n = step_index(t_start) to step_index(t_end) (at
            least one step) and returns the time reached
        """
        check_time_step(dt)
        loop = self.pde.make_loop(state)
        if loop is None:  # no compiled loop: the model's steps in turn
            loop = self._python_loop(self.pde.make_steps(state))
        self.info.update(dt=1.0, steps=0, dt_adaptive=False, stochastic=False)
        self.info["backend"] = "numba"
        self.info.update(dict.fromkeys(self.pde.step_info(0, state)))
        info = self.info
        step_info = self.pde.step_info
        logger = self._logger

        def stepper(state: FieldBase, t_start: float, t_end: float) -> float:
            """Advance `state` by whole collisions."""
            data = state.data
            first = step_index(t_start)
            last = max(first + 1, step_index(t_end))
            with np.errstate(over="raise", invalid="raise"):  # an overflow stops
                made, result = loop(data, first, last)
            if made < last - first:
                n = first + made
                msg = f"In the step n={n} -> {n + 1}: The state became non-finite"
                raise FloatingPointError(msg)
            info["steps"] += last - first
            info.update(step_info(result, state))
            logger.debug("Advanced %d steps to t=%d", last - first, last)
            return float(last)

        return stepper

    @staticmethod
    def _python_loop(steps: list[Callable]) -> Callable:
        """A loop over the model's steps in Python, as ``MapPDE.make_loop`` gives."""
        period = len(steps)

        def loop(data: np.ndarray, first: int, last: int) -> tuple[int, Any]:
            for n in range(first, last):
                try:
                    result = steps[n % period](data)
                except (MapStepError, FloatingPointError) as err:
                    msg = f"In the step n={n} -> {n + 1}: {err}"
                    raise type(err)(msg) from err
                if not all_finite(data):
                    return n - first, result
            return last - first, result

        return loop


class GranularMapSolver(MapSolver):
    """:class:`MapSolver` under its name of pdegran 0.1 and 0.2, ``"granular"``."""

    name = "granular"


__all__ = ["GranularMapSolver", "MapSolver"]
