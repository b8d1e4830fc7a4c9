"""What every map model shares: conditions applied in turn, time in collisions.

A map model advances its state from one layer-plate collision to the next. Its
parameters for one step form a condition (a frozen dataclass derived from
:class:`MapCondition`); a model holds one or more and applies them in turn, so the step
from t = n to n + 1 applies ``conditions[n % len(conditions)]`` with n absolute. The
model builds, for a given state, one compiled step per condition
(:meth:`MapPDE.make_steps`), and may build a compiled loop over many steps
(:meth:`MapPDE.make_loop`); :class:`~pdegran.MapSolver` runs the loop, or else the
steps in turn.
"""

from __future__ import annotations

import dataclasses
import math
from abc import abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from pde import PDEBase
from pde.solvers import registered_solvers

from ..core.validation import check_finite_number

if TYPE_CHECKING:
    from collections.abc import Callable

    from pde import CartesianGrid
    from pde.fields.base import FieldBase


TIME_UNIT = "collision"
"""str: the unit of time of map models; the map solver puts it into its info
(``info["time_unit"]``), so trackers know that consecutive steps are consecutive
collisions (py-pde's solvers of continuous-time models leave the key out)"""


def counts_collisions(info: dict | None) -> bool:
    """Whether a run with this solver `info` advances a map, one collision per step.

    Args:
        info (dict): The simulation info that py-pde hands to trackers (with the key
            "solver"); without it the run is taken to be a map's

    Returns:
        bool: False for runs of py-pde's own solvers (continuous time)
    """
    solver = (info or {}).get("solver")
    return solver is None or solver.get("time_unit") == TIME_UNIT


class MapStepError(RuntimeError):
    """A step of a map model failed, e.g. a numerical method did not converge.

    The message names the method and the likely cause; the map solver adds which step
    (n -> n + 1) failed. The failing stage leaves the state as it found it.
    """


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


def check_time_step(dt: float | None) -> None:
    """Refuse a time step other than one collision."""
    if dt is not None and dt != 1:
        msg = (
            f"A map advances one collision per step, so dt must be 1 (or None), not "
            f"{dt!r}; choose the number of steps with t_range instead"
        )
        raise ValueError(msg)


def _advances_maps(solver: Any) -> bool:
    """Whether `solver` (a registered name or a solver class) advances map models.

    A map solver declares the unit of its time steps, :data:`TIME_UNIT`; the check
    looks it up in py-pde's public registry and needs no import of the solver.
    """
    if isinstance(solver, str):
        solver = registered_solvers().get(solver)
    return isinstance(solver, type) and getattr(solver, "time_unit", None) == TIME_UNIT


class MapCondition:
    """Base of the parameter sets of one step of a map model (frozen dataclasses).

    Subclasses list the bounds of their numeric fields in :attr:`bounds`; fields left
    at None are taken from the model (:meth:`resolve`).
    """

    bounds: ClassVar[dict[str, dict[str, Any]]] = {}
    """dict: keyword arguments of
    :func:`~pdegran.core.validation.check_finite_number` for each numeric field"""

    def __post_init__(self) -> None:
        for name, bounds in self.bounds.items():
            value = getattr(self, name)
            if value is not None:
                value = check_finite_number(value, name, **bounds)
                object.__setattr__(self, name, value)

    def resolve(self, **defaults: Any):
        """This condition with its unset fields taken from `defaults`."""
        missing = {
            name: value
            for name, value in defaults.items()
            if getattr(self, name) is None
        }
        return dataclasses.replace(self, **missing)

    def to_dict(self) -> dict[str, Any]:
        """The fields as JSON-native values."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Onset:
    """Where the flat state of a model first becomes unstable, as its parameter grows.

    The critical mode is one of the wave vectors at which the growth (factor or rate,
    see :meth:`PatternModel.linear_growth`) first crosses the stability limit.
    """

    parameter: str
    """str: the name of the control parameter (e.g. "alpha", "r", "gamma")"""
    value: float
    """float: its critical value"""
    wavevector: tuple[float, float]
    """tuple: one critical wave vector (k along axis 0, k along axis 1)"""

    @property
    def wavenumber(self) -> float:
        """float: ``|k|`` of the critical mode"""
        return float(np.hypot(*self.wavevector))

    @property
    def wavelength(self) -> float:
        """float: ``2 pi / |k|`` of the critical mode (inf for the uniform mode)"""
        k = self.wavenumber
        return 2 * np.pi / k if k > 0 else math.inf


class PatternModel:
    """The interface every model of pdegran offers, whatever its kind of time.

    A model checks a state before anything runs (:meth:`check_state`), builds its
    noisy flat state (:meth:`initial_state`) and states the linear stability of that
    flat state: the growth of every Fourier mode of a grid (:meth:`linear_growth`), the
    parameter value at which the flat state first becomes unstable
    (:meth:`flat_onset`) and the wave number that then grows
    (:meth:`critical_wavenumber`). Arrays and wave vectors are in py-pde's axis order
    (axis 0 is x; :func:`~pdegran.core.fourier.wavevectors`). For a map,
    :attr:`growth_kind` is ``"factor"``: each step multiplies a mode by the returned
    value, and the flat state is unstable where its modulus exceeds 1 (a factor
    below -1 gives a period-2 pattern). A continuous-time model returns the growth
    ``"rate"``: unstable where it is positive.
    """

    growth_kind: ClassVar[str] = "factor"
    """str: "factor" (per step, maps) or "rate" (per unit time, continuous models)"""

    def inside(self, grid: CartesianGrid) -> np.ndarray | None:
        """The mask of the model's container on `grid` (True = inside), or None: the
        whole grid (a model without containers).

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): The grid of the state
        """
        return None

    @abstractmethod
    def check_state(self, state: FieldBase) -> None:
        """Check that the model can advance `state`; raise :class:`ValueError` if not.

        Args:
            state (:class:`~pde.fields.base.FieldBase`): The state to check
        """

    @abstractmethod
    def initial_state(
        self,
        grid: CartesianGrid,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        **kwargs: Any,
    ) -> FieldBase:
        """The model's flat state with small random deviations on `grid`.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            seed (int, optional): Seed of a new random generator
            rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
            **kwargs: The model's flat state and noise (see the subclass)

        Returns:
            :class:`~pde.fields.base.FieldBase`: the state
        """

    @abstractmethod
    def linear_growth(self, grid: CartesianGrid, **flat: float) -> np.ndarray:
        """The growth of each Fourier mode of `grid` about the flat state.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            **flat: What fixes the flat state, where the model needs it

        Returns:
            :class:`~numpy.ndarray`: the factor per step (maps) or the rate
            (continuous time) of every mode of :func:`numpy.fft.fft2`, shape
            ``grid.shape``
        """

    @abstractmethod
    def flat_onset(self, grid: CartesianGrid | None = None, **flat: float) -> Onset:
        """The critical parameter above which the flat state is linearly unstable.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the modes of this
                grid; without one, all wave vectors of the plane (the continuum)
            **flat: What fixes the flat state, where the model needs it

        Returns:
            :class:`Onset`: the parameter, its critical value and a critical mode
        """

    def critical_wavenumber(
        self, grid: CartesianGrid | None = None, **flat: float
    ) -> float:
        """``|k|`` of the mode that grows first (that of :meth:`flat_onset`)."""
        return self.flat_onset(grid, **flat).wavenumber


class MapPDE(PatternModel, PDEBase):
    """Base of models that map the state from one plate collision to the next.

    Subclasses set :attr:`condition_class` and implement :attr:`parameters`,
    :meth:`make_steps` and the :class:`PatternModel` interface; solving, the condition
    cycle and the refusal of py-pde's integrators are shared. Time counts collisions:
    one step per unit of t.
    """

    condition_class: ClassVar[type[MapCondition]]
    """type: the dataclass of one step's parameters"""

    def __init__(self, conditions: Sequence[MapCondition], *, defaults: dict[str, Any]):
        """
        Args:
            conditions (sequence): Conditions applied in turn, instances of
                :attr:`condition_class`
            defaults (dict): Model-level values for the fields a condition leaves
                at None
        """
        super().__init__()
        conditions = list(conditions)
        if not conditions:
            msg = "The list of conditions must not be empty"
            raise ValueError(msg)
        kind = self.condition_class
        if not all(isinstance(cond, kind) for cond in conditions):
            msg = f"conditions must be a sequence of pdegran.{kind.__name__}"
            raise ValueError(msg)
        self.conditions = tuple(cond.resolve(**defaults) for cond in conditions)

    def condition_at(self, t: float) -> MapCondition:
        """The condition of the step that starts at time `t`."""
        return self.conditions[step_index(t) % len(self.conditions)]

    @property
    @abstractmethod
    def parameters(self) -> dict[str, Any]:
        """dict: the model's parameters as JSON-native values"""

    @abstractmethod
    def make_steps(self, state: FieldBase) -> list[Callable[[np.ndarray], Any]]:
        """Check `state` (:meth:`check_state`) and build one step per condition.

        Args:
            state (:class:`~pde.fields.base.FieldBase`): An example of the state

        Returns:
            list: for each condition a function ``step(data) -> result`` that advances
            the data by one collision in place; `result` goes to :meth:`step_info`
        """

    def make_loop(
        self, state: FieldBase
    ) -> Callable[[np.ndarray, int, int], tuple[int, Any]] | None:
        """Many steps in one compiled call, or None (the default).

        The solver prefers it to calling the steps of :meth:`make_steps` in turn,
        whose results it must equal bit for bit.

        Args:
            state (:class:`~pde.fields.base.FieldBase`): An example of the state

        Returns:
            callable or None: ``loop(data, first, last) -> (steps, result)`` that
            makes the steps n = first .. last - 1 on the data in place and returns the
            number of steps that kept the data finite and the `result` of the last
            step made (for :meth:`step_info`); a step that makes the data non-finite
            (n = first + steps) ends the loop
        """
        return None

    def step_info(self, result: Any, state: FieldBase) -> dict[str, Any]:
        """What the solver's info records of the last step's `result`."""
        return {}

    @property
    def map_only_message(self) -> str:
        """str: why py-pde's integrators cannot advance this model"""
        name = self.__class__.__name__
        return (
            f"{name} is a map from one layer-plate collision to the next, not a "
            "differential equation: it has no evolution rate, so py-pde's generic "
            "solvers cannot integrate it. Use eq.solve(state, t_range) "
            "(solver='map', dt=1) or "
            "pde.Controller(pdegran.MapSolver(eq), t_range, tracker)."
        )

    def solve(self, state, t_range, dt=None, tracker="auto", *, solver="map", **kwargs):
        """Run the map from `state` over `t_range` (in collisions).

        Like :meth:`pde.PDEBase.solve`, but the map advances in whole steps (dt = 1)
        and only with the map solver.

        Args:
            state (:class:`~pde.fields.base.FieldBase`): The initial state
            t_range (float or tuple): Time range; one unit is one collision
            dt (float): Must be None or 1
            tracker: py-pde trackers, as for :meth:`pde.PDEBase.solve`
            solver (str or class): "map" (or its older name "granular"), or a
                subclass of :class:`~pdegran.MapSolver`
            **kwargs: Passed on to :meth:`pde.PDEBase.solve` (e.g. `ret_info`)

        Returns:
            The final state, as :meth:`pde.PDEBase.solve` returns it
        """
        check_time_step(dt)
        check_time_range(t_range)
        if not _advances_maps(solver):
            msg = (
                f"{self.__class__.__name__} cannot use solver {solver!r}. "
                f"{self.map_only_message}"
            )
            raise ValueError(msg)
        # check before py-pde's trackers start (a storage would create its file)
        self.check_state(state)
        return super().solve(state, t_range, 1, tracker, solver=solver, **kwargs)

    def evolution_rate(self, state, t=0):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(self.map_only_message)

    def make_pde_rhs(self, state, backend="auto"):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(self.map_only_message)

    def make_evolution_rate(self, state, backend):
        """Not defined: the model is a map, see :meth:`solve`."""
        raise ValueError(self.map_only_message)
