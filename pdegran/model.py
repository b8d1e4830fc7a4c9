"""The Ko-Jeong-Moon model of vertically vibrated granular layers as a py-pde PDE."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from pde import PDEBase

from .condition import Condition
from .functions import paper_mobility, paper_slope, python_function
from .stages import DiffusionStage, TransferStage
from .validation import check_density, check_grid

if TYPE_CHECKING:
    from collections.abc import Callable

    from pde import ScalarField


def step_index(t: float) -> int:
    """The collision number n of time `t` (rounding halves up, unlike :func:`round`).

    Args:
        t (float): Time in collisions

    Returns:
        int: n, so that the step from t starts with ``conditions[n % len(conditions)]``
    """
    return math.floor(t + 0.5)


def check_time_range(t_range) -> None:
    """Refuse a time range that does not start and end at whole collisions."""
    bounds = t_range if isinstance(t_range, (tuple, list)) else (0, t_range)
    for t in bounds:
        if not math.isfinite(t) or t != step_index(t):
            msg = (
                f"t_range must hold whole numbers of collisions, not {t_range!r}: "
                "time counts layer-plate collisions, one step per unit"
            )
            raise ValueError(msg)


MAP_ONLY_MESSAGE = (
    "GranularPDE is a map from one layer-plate collision to the next, not a "
    "differential equation: it has no evolution rate, so py-pde's generic solvers "
    "cannot integrate it. Use eq.solve(state, t_range) (solver='granular', dt=1) or "
    "pde.Controller(pdegran.GranularMapSolver(eq), t_range, tracker)."
)


class GranularPDE(PDEBase):
    """Pattern formation in vertically vibrated granular layers (Ko, Jeong, Moon).

    The density :math:`\\sigma_n(\\vec r)` at the n-th layer-plate collision maps to the
    next in two stages: a nonlocal, mass-conserving grain transfer within a disc of
    radius R, and diffusion over the time :math:`t_d`,

    .. math::
        \\sigma'_{n+1} = \\sigma_n + \\Delta\\sigma, \\qquad
        \\bar\\sigma_{n+1}(\\vec k) = e^{-D t_d k^2} \\bar\\sigma'_{n+1}(\\vec k).

    Time counts collisions: the step from t = n to n + 1 applies
    ``conditions[n % len(conditions)]``, with n absolute, so a continued run keeps the
    phase of an alternating cycle. See :class:`~pdegran.stages.TransferStage` for the
    transfer rule.
    """

    def __init__(
        self,
        *,
        alpha: float | None = None,
        epsilon: float | None = None,
        conditions: Sequence[Condition] | None = None,
        radius: float = 6.0,
        diffusion: float = 3.65,
        c: float = 0.7,
        slope: Callable = paper_slope,
        mobility: Callable = paper_mobility,
    ):
        """
        Args:
            alpha (float): Transfer strength of a single condition (> 0)
            epsilon (float): Mobility exponent of a single condition
            conditions (sequence of :class:`~pdegran.Condition`): Conditions applied in
                turn, instead of `alpha` and `epsilon`
            radius (float): Radius R of the interaction region (grid length units)
            diffusion (float): The product D t_d of the diffusion stage (>= 0)
            c (float): Quadratic coefficient of the slope function (>= 0)
            slope (callable): Slope function ``slope(x, c)``, by default
                :func:`~pdegran.functions.paper_slope`
            mobility (callable): Mobility function ``mobility(status, epsilon)``, by
                default :func:`~pdegran.functions.paper_mobility`
        """
        super().__init__()
        if conditions is None:
            if alpha is None or epsilon is None:
                msg = "Give alpha and epsilon, or a list of conditions"
                raise ValueError(msg)
            conditions = [Condition(alpha=alpha, epsilon=epsilon)]
        elif alpha is not None or epsilon is not None:
            msg = "Give either alpha and epsilon or conditions, not both"
            raise ValueError(msg)
        conditions = list(conditions)
        if not conditions:
            msg = "The list of conditions must not be empty"
            raise ValueError(msg)
        if not all(isinstance(cond, Condition) for cond in conditions):
            msg = "conditions must be a sequence of pdegran.Condition"
            raise ValueError(msg)
        # the model's values go through Condition's checks, too
        defaults = Condition(
            alpha=1, epsilon=0, radius=radius, diffusion=diffusion, c=c
        )
        self.radius, self.diffusion = defaults.radius, defaults.diffusion
        self.c = defaults.c
        self.conditions = tuple(
            cond.resolve(radius=self.radius, diffusion=self.diffusion, c=self.c)
            for cond in conditions
        )
        self.slope, self.mobility = slope, mobility

    def condition_at(self, t: float) -> Condition:
        """The condition of the step that starts at time `t`."""
        return self.conditions[step_index(t) % len(self.conditions)]

    @property
    def parameters(self) -> dict[str, Any]:
        """dict: the model's parameters as JSON-native values"""
        return {
            "conditions": [cond.to_dict() for cond in self.conditions],
            "radius": self.radius,
            "diffusion": self.diffusion,
            "c": self.c,
            "slope": _function_name(self.slope),
            "mobility": _function_name(self.mobility),
        }

    def __repr__(self) -> str:
        if len(self.conditions) == 1:
            cond = self.conditions[0]
            head = f"alpha={cond.alpha:g}, epsilon={cond.epsilon:g}"
        else:
            items = ", ".join(_condition_repr(cond, self) for cond in self.conditions)
            head = f"conditions=[{items}]"
        args = [head, f"radius={self.radius:g}", f"diffusion={self.diffusion:g}"]
        args.append(f"c={self.c:g}")
        for name, default in [("slope", paper_slope), ("mobility", paper_mobility)]:
            func = getattr(self, name)
            if func is not default:
                args.append(f"{name}={_function_name(func)}")
        return f"{self.__class__.__name__}({', '.join(args)})"

    def make_stages(
        self, state: ScalarField
    ) -> list[tuple[TransferStage, DiffusionStage]]:
        """Check `state` and build both stages of every condition for its grid.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the density

        Returns:
            list: a (transfer, diffusion) pair per condition
        """
        dx = check_grid(state.grid)
        check_density(state.data)
        shape = state.grid.shape
        return [
            (
                TransferStage(
                    shape, dx, cond, slope=self.slope, mobility=self.mobility
                ),
                DiffusionStage(shape, dx, cond.diffusion),
            )
            for cond in self.conditions
        ]

    def solve(
        self, state, t_range, dt=None, tracker="auto", *, solver="granular", **kwargs
    ):
        """Run the map from `state` over `t_range` (in collisions).

        Like :meth:`pde.PDEBase.solve`, but the map advances in whole steps (dt = 1)
        and only with the map solver.

        Args:
            state (:class:`~pde.fields.ScalarField`): The initial density
            t_range (float or tuple): Time range; one unit is one collision
            dt (float): Must be None or 1
            tracker: py-pde trackers, as for :meth:`pde.PDEBase.solve`
            solver (str or class): "granular" or a subclass of
                :class:`~pdegran.GranularMapSolver`
            **kwargs: Passed on to :meth:`pde.PDEBase.solve` (e.g. `ret_info`)

        Returns:
            The final state, as :meth:`pde.PDEBase.solve` returns it
        """
        from .solver import GranularMapSolver, check_time_step

        check_time_step(dt)
        check_time_range(t_range)
        solver_class = solver
        if isinstance(solver, str):
            solver_class = GranularMapSolver._subclasses.get(solver)
        if not (
            isinstance(solver_class, type)
            and issubclass(solver_class, GranularMapSolver)
        ):
            msg = f"GranularPDE cannot use solver {solver!r}. {MAP_ONLY_MESSAGE}"
            raise ValueError(msg)
        # check before py-pde's trackers start (a storage would create its file)
        self.make_stages(state)
        return super().solve(state, t_range, 1, tracker, solver=solver, **kwargs)

    def evolution_rate(self, state, t=0):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(MAP_ONLY_MESSAGE)

    def make_pde_rhs(self, state, backend="auto"):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(MAP_ONLY_MESSAGE)

    def make_evolution_rate(self, state, backend):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(MAP_ONLY_MESSAGE)


def _function_name(func: Callable) -> str:
    """A readable name of a slope or mobility function."""
    func = python_function(func)
    return f"{func.__module__}.{func.__qualname__}"


def _condition_repr(cond: Condition, eq: GranularPDE) -> str:
    """Condition(...) listing only the fields that differ from the model's."""
    args = [f"alpha={cond.alpha:g}", f"epsilon={cond.epsilon:g}"]
    args += [
        f"{name}={getattr(cond, name):g}"
        for name in ("radius", "diffusion", "c")
        if getattr(cond, name) != getattr(eq, name)
    ]
    return f"Condition({', '.join(args)})"
