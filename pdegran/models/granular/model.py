"""The Ko-Jeong-Moon model of vertically vibrated granular layers as a py-pde PDE."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numba as nb
import numpy as np

from ... import paper
from ...core.validation import (
    check_container,
    check_container_spec,
    check_density,
    check_grid,
    check_outside_empty,
)
from ...initial import initial_state
from ..base import MapPDE
from .condition import Condition
from .diffusion import DiffusionStage, check_method_options
from .diffusion.base import options_for
from .diffusion.symbol import config_key
from .functions import paper_mobility, paper_slope, python_function
from .stability import FlatOnset, continuum_onset, flat_growth_factors, flat_onset
from .transfer import TransferStage

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from numpy.typing import DTypeLike
    from pde import CartesianGrid, ScalarField


class GranularPDE(MapPDE):
    """Pattern formation in vertically vibrated granular layers (Ko, Jeong, Moon).

    The density :math:`\\sigma_n(\\vec r)` at the n-th layer-plate collision maps to the
    next in two stages: a nonlocal, mass-conserving grain transfer within a disc of
    radius R, and diffusion over the time :math:`t_d`,

    .. math::
        \\sigma'_{n+1} = \\sigma_n + \\Delta\\sigma, \\qquad
        \\bar\\sigma_{n+1}(\\vec k) = e^{-D t_d k^2} \\bar\\sigma'_{n+1}(\\vec k).

    Time counts collisions: the step from t = n to n + 1 applies
    ``conditions[n % len(conditions)]``, with n absolute, so a continued run keeps the
    phase of an alternating cycle. See
    :class:`~pdegran.models.granular.transfer.TransferStage` for the transfer rule.

    The grid may have walls (an axis that is not periodic: a box, a channel) and the
    model a container (a mask of the cells inside, or a circular cell): the
    interaction region of a site holds only the cells inside, normalized per site;
    cells outside hold no grains, and no grain crosses a wall or the container's
    boundary in either stage (see the docs' page on walls and containers).
    """

    condition_class = Condition

    def __init__(
        self,
        *,
        alpha: float | None = None,
        epsilon: float | None = None,
        conditions: Sequence[Condition] | None = None,
        radius: float = paper.RADIUS,
        diffusion: float = paper.DIFFUSION,
        c: float = paper.C,
        slope: Callable = paper_slope,
        mobility: Callable = paper_mobility,
        disc: str = "lattice",
        diffusion_method: str | None = None,
        diffusion_steps: int | None = None,
        diffusion_options: dict[str, Any] | None = None,
        container: str | np.ndarray | None = None,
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
            disc (str): Discretization of the interaction disc: "lattice" (the
                paper's grid points) or "area" (cells weighted by their fraction
                inside the circle), see :mod:`~pdegran.models.granular.disc`
            diffusion_method (str): How the diffusion stage is solved, for the
                conditions that do not choose: ``"spectral"`` (exact for the
                continuum equation, the paper's Eq. 3; the default without a
                container), ``"spectral-fd"`` (exact for py-pde's finite-difference
                Laplacian on the grid), or py-pde's solvers on
                :class:`~pde.DiffusionPDE` over one step: ``"euler"``,
                ``"runge-kutta"`` (classical RK4), ``"implicit"``,
                ``"crank-nicolson"`` (both iterate to a fixed point per substep) and
                ``"scipy"`` (:func:`scipy.integrate.solve_ivp`, BDF by default); in a
                container ``"container-exact"`` (the default there) or
                ``"container-explicit"``. See
                :mod:`pdegran.models.granular.diffusion` for their stability bounds.
            diffusion_steps (int, optional): Substeps per map step for py-pde's
                solvers (needed by "euler", "runge-kutta", "implicit" and
                "crank-nicolson"; "scipy" takes it as its first step). Too few for
                the grid are refused with the smallest admissible number, e.g.
                explicit Euler needs D t_d / diffusion_steps <= dx^2 / 4.
            diffusion_options (dict, optional): Options of the methods in use:
                ``backend`` ("auto" = "numba", or "numpy") for py-pde's solvers;
                ``adaptive`` and ``tolerance`` for "euler" and "runge-kutta";
                ``maxiter`` (100) and ``maxerror`` (1e-4, absolute root-mean-square
                change between iterates) for "implicit" and "crank-nicolson";
                ``explicit_fraction`` for "crank-nicolson" (None: none where its
                iteration converges fast, else the least that makes it converge);
                ``method`` ("BDF"), ``rtol`` (1e-3) and ``atol`` (1e-6) for "scipy"
            container (str or :class:`~numpy.ndarray`, optional): The cells that
                hold grains: a boolean array of the grid's shape (True = inside,
                indexed like ``field.data``) or ``"circle"``, the cells whose centres
                lie within half the grid's shorter side of its centre
        """
        if conditions is None:
            if alpha is None or epsilon is None:
                msg = "Give alpha and epsilon, or a list of conditions"
                raise ValueError(msg)
            conditions = [Condition(alpha=alpha, epsilon=epsilon)]
        elif alpha is not None or epsilon is not None:
            msg = "Give either alpha and epsilon or conditions, not both"
            raise ValueError(msg)
        self.container = check_container_spec(container)
        if diffusion_method is None:
            diffusion_method = self.default_diffusion_method
        # the model's values go through Condition's checks, too
        defaults = Condition(
            alpha=1,
            epsilon=0,
            radius=radius,
            diffusion=diffusion,
            c=c,
            disc=disc,
            diffusion_method=diffusion_method,
            diffusion_steps=diffusion_steps,
        )
        self.radius, self.diffusion = defaults.radius, defaults.diffusion
        self.c, self.disc = defaults.c, defaults.disc
        self.diffusion_method = defaults.diffusion_method
        self.diffusion_steps = defaults.diffusion_steps
        super().__init__(
            conditions,
            defaults={
                "radius": self.radius,
                "diffusion": self.diffusion,
                "c": self.c,
                "disc": self.disc,
                "diffusion_method": self.diffusion_method,
                "diffusion_steps": self.diffusion_steps,
            },
        )
        self.slope, self.mobility = slope, mobility
        methods = [cond.diffusion_method for cond in self.conditions]
        self.diffusion_options = check_method_options(diffusion_options, methods)

    @property
    def default_diffusion_method(self) -> str:
        """str: "spectral", or "container-exact" in a container"""
        return "spectral" if self.container is None else "container-exact"

    @property
    def parameters(self) -> dict[str, Any]:
        """dict: the model's parameters as JSON-native values"""
        return {
            "conditions": [cond.to_dict() for cond in self.conditions],
            "radius": self.radius,
            "diffusion": self.diffusion,
            "c": self.c,
            "disc": self.disc,
            "slope": function_name(self.slope),
            "mobility": function_name(self.mobility),
            "diffusion_method": self.diffusion_method,
            "diffusion_steps": self.diffusion_steps,
            "diffusion_options": dict(self.diffusion_options),
            "container": container_value(self.container),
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
        if self.disc != "lattice":
            args.append(f"disc={self.disc!r}")
        for name, default in [("slope", paper_slope), ("mobility", paper_mobility)]:
            func = getattr(self, name)
            if func is not default:
                args.append(f"{name}={function_name(func)}")
        if self.diffusion_method != self.default_diffusion_method:
            args.append(f"diffusion_method={self.diffusion_method!r}")
        if self.diffusion_steps is not None:
            args.append(f"diffusion_steps={self.diffusion_steps}")
        if self.diffusion_options:
            args.append(f"diffusion_options={self.diffusion_options!r}")
        if isinstance(self.container, str):
            args.append(f"container={self.container!r}")
        elif self.container is not None:
            args.append(f"container=<mask of {int(self.container.sum())} cells>")
        return f"{self.__class__.__name__}({', '.join(args)})"

    def check_state(self, state: ScalarField) -> None:
        """Check that the map can advance `state` with these conditions.

        The grid (2-D, periodic or with walls, square cells), the container (its
        mask fits the grid and is not empty, no grains outside), the density (finite,
        non-negative, float64 or float32) and the parameters that depend on the grid
        (the disc fits it, enough substeps for the second stage's method, a method
        that can diffuse in this domain) are checked; nothing is compiled.

        Args:
            state (:class:`~pde.fields.ScalarField`): The density
        """
        self.make_stages(state)

    def initial_state(
        self,
        grid: CartesianGrid,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        mean: float = paper.MEAN_DENSITY,
        noise: float = paper.NOISE,
        dtype: DTypeLike = np.float64,
    ) -> ScalarField:
        """The paper's initial state: a flat layer with uniform noise.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): 2-D grid (periodic or with
                walls)
            seed (int, optional): Seed of a new random generator
            rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
            mean (float): Mean density sigma_0
            noise (float): Deviations are uniform in [-noise, noise]
            dtype: float64 or float32, the precision the map then runs in

        Returns:
            :class:`~pde.fields.ScalarField`: the density (as
            :func:`~pdegran.initial_state`), zero outside the container
        """
        state = initial_state(
            grid, mean=mean, noise=noise, seed=seed, rng=rng, dtype=dtype
        )
        inside = self.inside(grid)
        if inside is not None:
            state.data[~inside] = 0
        return state

    def inside(self, grid: CartesianGrid) -> np.ndarray | None:
        """The container's mask on `grid` (True = inside), None without a container.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): The grid of the density

        Returns:
            :class:`~numpy.ndarray`: read-only boolean mask indexed like the data
        """
        check_grid(grid, walls=True)
        return check_container(self.container, grid)

    def linear_growth(self, grid: CartesianGrid) -> np.ndarray:
        """The factor by which one cycle of the conditions multiplies each mode.

        Exact for small perturbations of a flat layer at epsilon = 0, where the
        mobility is 1 for every status
        (:mod:`~pdegran.models.granular.stability`); for epsilon != 0 the mobility
        depends on the ranks of the noise, which no linearization captures. With
        several conditions, the product of their factors (one cycle).

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid

        Returns:
            :class:`~numpy.ndarray`: lambda of every mode of :func:`numpy.fft.fft2`
        """
        dx = check_grid(grid)
        factor = np.ones(grid.shape)
        for cond in self.conditions:
            factor = factor * flat_growth_factors(
                grid.shape,
                dx,
                alpha=cond.alpha,
                radius=cond.radius,
                diffusion=cond.diffusion,
                disc=cond.disc,
                real=False,
            )
        return factor

    def flat_onset(self, grid: CartesianGrid | None = None) -> FlatOnset:
        """The alpha above which the flat layer at epsilon = 0 is unstable.

        It does not depend on the conditions' alpha and epsilon, only on R, D t_d and
        the disc, which all conditions must share.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the modes of this
                grid (:func:`~pdegran.flat_onset`); without one, the continuum value
                (:func:`~pdegran.models.granular.stability.continuum_onset`)

        Returns:
            :class:`~pdegran.models.granular.FlatOnset`: alpha_c and a critical mode
        """
        settings = {(c.radius, c.diffusion, c.disc) for c in self.conditions}
        if len(settings) > 1:
            msg = "The onset is defined for conditions with the same R, D t_d and disc"
            raise ValueError(msg)
        radius, diffusion, disc = settings.pop()
        if grid is None:
            return continuum_onset(radius=radius, diffusion=diffusion)
        dx = check_grid(grid)
        return flat_onset(grid.shape, dx, radius=radius, diffusion=diffusion, disc=disc)

    def make_stages(
        self, state: ScalarField
    ) -> list[tuple[TransferStage, DiffusionStage]]:
        """Check `state` and build both stages of every condition for its grid.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the density

        Returns:
            list: a (transfer, diffusion) pair per condition
        """
        dx = check_grid(state.grid, walls=True)
        inside = self.inside(state.grid)
        dtype = check_density(state.data).dtype
        if state.data.dtype != dtype:
            msg = f"The state's data must be float64 or float32, not {state.dtype}"
            raise ValueError(msg)
        check_outside_empty(state.data, inside)
        shape, periodic = state.grid.shape, tuple(state.grid.periodic)
        options = {"slope": self.slope, "mobility": self.mobility, "dtype": dtype}
        options |= {"periodic": periodic, "inside": inside}
        stages = []
        for cond in self.conditions:
            transfer = TransferStage(shape, dx, cond, **options)
            transfer.check_range(state.data)
            stages.append((transfer, self.diffusion_stage(state, dx, cond)))
        return stages

    def diffusion_stage(
        self, state: ScalarField, dx: float, cond: Condition
    ) -> DiffusionStage:
        """The diffusion stage of `cond` for the grid and data type of `state`.

        Stages are kept for the next call: py-pde's solvers compile for each grid and
        condition, and ``solve`` builds the steps twice (to check, then to run).
        Conditions with the same diffusion share a stage.
        """
        shape, dtype = state.grid.shape, state.data.dtype
        settings = (cond.diffusion, cond.diffusion_method, cond.diffusion_steps)
        periodic = tuple(state.grid.periodic)
        inside = self.inside(state.grid)
        where = (periodic, None if inside is None else inside.tobytes())
        key = ("diffusion_stage", shape, dx, dtype.str, settings, where, config_key())
        stage = self._cache.get(key)
        if stage is None:
            stage = DiffusionStage(
                shape,
                dx,
                cond.diffusion,
                method=cond.diffusion_method,
                steps=cond.diffusion_steps,
                options=options_for(cond.diffusion_method, self.diffusion_options),
                dtype=dtype,
                periodic=periodic,
                inside=inside,
            )
            self._cache[key] = stage
        stage.check_state(state.data)
        return stage

    def make_steps(self, state: ScalarField) -> list[Callable[[np.ndarray], int]]:
        """One step per condition: transfer, then diffusion, in place.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the density

        Returns:
            list: functions ``step(data) -> int`` returning the number of Case-2 sites
        """
        # the stages run on a contiguous copy: py-pde's data is a view that skips the
        # ghost cells, and so one compiled kernel serves the solver and the functions
        work = np.empty(state.data.shape, state.data.dtype)

        def make_step(transfer: TransferStage, diffuse: DiffusionStage) -> Callable:
            def step(data: np.ndarray) -> int:
                work[...] = data
                case2 = transfer(work)
                diffuse(work)
                data[...] = work
                return case2

            return step

        return [make_step(*stages) for stages in self.make_stages(state)]

    def make_loop(self, state: ScalarField) -> Callable | None:
        """Many steps in one compiled call, where the kernel can make them.

        That is where the second stage of every condition is a spectral diffusion
        on a periodic grid, one or two conditions alternate and they share the disc
        kind. The loop's steps are those of :meth:`make_steps`, bit for bit.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the density

        Returns:
            callable or None: ``loop(data, first, last) -> (steps, case2)``, see
            :meth:`~pdegran.models.MapPDE.make_loop`
        """
        stages = self.make_stages(state)
        diffusion = [diffuse.kernel_args() for _, diffuse in stages]
        kernels = {transfer.kernel for transfer, _ in stages}
        if len(stages) > 2 or None in diffusion or len(kernels) > 1:
            return None
        conditions = tuple(
            (transfer.kernel_args(), args)
            for (transfer, _), args in zip(stages, diffusion, strict=True)
        )
        period, (kernel,) = len(conditions), kernels
        pair = conditions * (2 // period)  # the kernel takes two
        work = np.empty(state.data.shape, state.data.dtype)  # contiguous

        def loop(data: np.ndarray, first: int, last: int) -> tuple[int, int]:
            work[...] = data
            threads = nb.get_num_threads()
            steps, case2, _ = kernel(work, first, last, period, pair, True, threads)
            data[...] = work
            return steps, case2

        return loop

    def step_info(self, result: int, state: ScalarField) -> dict[str, Any]:
        """The fraction of the sites inside that are in Case 2 at the last step."""
        if self.container is None:
            return {"case2_fraction": result / state.data.size}
        key = ("sites inside", state.grid.shape, tuple(state.grid.axes_bounds))
        if key not in self._cache:
            self._cache[key] = int(self.inside(state.grid).sum())
        return {"case2_fraction": result / self._cache[key]}


def container_value(container: str | np.ndarray | None) -> str | list | None:
    """The container as a JSON-native value: its name, or the mask's rows as strings
    of 0 and 1 (None without a container)."""
    if container is None or isinstance(container, str):
        return container
    return ["".join("1" if cell else "0" for cell in row) for row in container]


def function_name(func: Callable) -> str:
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
    args += [
        f"{name}={getattr(cond, name)!r}"
        for name in ("disc", "diffusion_method", "diffusion_steps")
        if getattr(cond, name) != getattr(eq, name)
    ]
    return f"Condition({', '.join(args)})"
