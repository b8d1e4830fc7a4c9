"""Named presets of simulations, and the registry that finds them by name.

A scene is declarative: grid, initial condition, the model and its parameters (for map
models the conditions applied in turn), number of steps, trackers, and the pattern it
is expected to show. :class:`SceneBase` holds what every model's scenes share (grid,
initial state, overrides, registry); each model's scene class adds its parameters and
builds its equation. Built-in scenes use the smallest grid and step count that still
shows their result (the description says what it shows and where the discretization
differs from the paper). Scenes with a `quick_size` still show it on that smaller
grid, which the tests use.

>>> state, eq = get_scene("squares").create(steps=100)  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pde

from ..core.validation import check_finite_number
from ..initial import cut_patch, gaussian_bump, initial_state
from ..trackers import MassTracker

if TYPE_CHECKING:
    from pde import ScalarField
    from pde.pdes.base import PDEBase


@dataclass(frozen=True)
class NoisyFlat:
    """The paper's initial condition: flat with uniform noise in [-noise, noise]."""

    mean: float = 10.0
    """float: mean density sigma_0"""
    noise: float = 1e-3
    """float: half-width of the uniform deviations"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        return initial_state(grid, mean=self.mean, noise=self.noise, seed=seed)


@dataclass(frozen=True)
class GaussianBump:
    """A flat layer with a Gaussian bump in the middle (as :func:`gaussian_bump`)."""

    amplitude: float
    """float: height of the bump above the mean"""
    width: float
    """float: standard deviation of the Gaussian, in length units"""
    mean: float = 10.0
    """float: value far from the bump"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The field on `grid` (the seed is not used)."""
        return gaussian_bump(
            grid, amplitude=self.amplitude, width=self.width, mean=self.mean
        )


@dataclass(frozen=True)
class FinalStateOf:
    """The final state of another scene, run on the same grid with the same seed.

    A scene that starts from it continues the source's condition cycle when the
    source runs an even number of steps (both start with ``conditions[0]``).
    """

    source: str | SceneBase
    """str or :class:`SceneBase`: the scene to run, or the name of a registered one"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        source = self.source
        if isinstance(source, str):
            source = get_scene(source)
        steps = source.steps if self.steps is None else self.steps
        return source.solve(source.prepare(source.initial.make(grid, seed)), steps)


@dataclass(frozen=True)
class PatchOf:
    """A patch cut from the pattern of another scene, on a flat background.

    The source scene runs on the same grid with the same seed; the patch is cut with a
    Gaussian window of standard deviation `width` around the source's highest density
    (``center="peak"``) or its lowest (``center="cell"``), on the pattern's mean.
    """

    source: str | SceneBase
    """str or :class:`SceneBase`: the scene whose pattern is cut, or its name"""
    width: float
    """float: standard deviation of the Gaussian window, in length units"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""
    center: str = "peak"
    """str: "peak" centres the patch on the highest density, "cell" on the lowest"""

    def __post_init__(self) -> None:
        if self.center not in {"peak", "cell"}:
            msg = f"center must be 'peak' or 'cell', not {self.center!r}"
            raise ValueError(msg)

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        pattern = FinalStateOf(self.source, self.steps).make(grid, seed)
        pick = np.argmax if self.center == "peak" else np.argmin
        index = np.unravel_index(pick(pattern.data), pattern.data.shape)
        return cut_patch(pattern, width=self.width, center=grid.cell_coords[index])


@dataclass(frozen=True)
class SceneBase(ABC):
    """A named simulation preset: everything needed to reproduce one result.

    Subclasses add the parameters of their model and implement
    :meth:`make_equation`; they name the numeric fields that overrides may change in
    :attr:`settable` (with bounds in :attr:`field_bounds`) and, for map models, the
    condition fields an override sets on every condition in :attr:`condition_fields`.
    """

    name: str
    """str: name in the registry"""
    description: str
    """str: what the scene shows, and where it deviates from the paper"""
    steps: int
    """int: how long to run: collisions of a map model, units of time of a
    continuous-time model (which its solver advances in steps of dt)"""
    conditions: tuple = ()
    """tuple: the conditions a map model applies in turn (empty for other models)"""
    size: int = 128
    """int: grid points per side"""
    spacing: float = 1.0
    """float: grid spacing dx (the side is size * spacing)"""
    seed: int = 0
    """int: seed of the initial noise"""
    initial: Any = field(default_factory=NoisyFlat)
    """initial condition: an object with ``make(grid, seed) -> field``"""
    expected: str = "flat"
    """str: the kind :func:`~pdegran.analysis.classify` gives for the final state"""
    grows: bool = False
    """bool: whether the pattern's covered area is expected to grow"""
    quick_size: int | None = None
    """int: a smaller grid that still shows the result (None: do not shrink)"""
    figure: str = ""
    """str: the paper's figure the scene reproduces"""
    trackers: tuple[str, ...] = ()
    """tuple: names of further trackers the scene's runs use"""

    settable: ClassVar[frozenset[str]] = frozenset({"steps", "size", "spacing", "seed"})
    """frozenset: scene fields that :meth:`with_overrides` may change"""
    integer_fields: ClassVar[frozenset[str]] = frozenset({"steps", "size", "seed"})
    """frozenset: the settable fields that hold integers"""
    field_bounds: ClassVar[dict[str, dict[str, Any]]] = {
        "spacing": {"minimum": 0.0, "strict": True}
    }
    """dict: bounds of settable float fields (as for
    :func:`~pdegran.core.validation.check_finite_number`); others need only be finite"""
    condition_fields: ClassVar[frozenset[str]] = frozenset()
    """frozenset: condition fields that an override sets on every condition (all
    fields of one condition are reached with ``conditions.<i>.<field>``)"""
    discrete_time: ClassVar[bool] = True
    """bool: whether the model is a map, whose time counts collisions (False for a
    continuous-time model, whose phases are all present at one time)"""

    @abstractmethod
    def make_equation(self) -> PDEBase:
        """The model of the scene."""

    def check(self, state, eq: PDEBase) -> None:
        """Validate the state and the parameters before anything is written.

        Map models build their steps, which checks grid, state and parameters.
        """
        make_steps = getattr(eq, "make_steps", None)
        if make_steps is not None:
            make_steps(state)

    def solve_arguments(self) -> dict[str, Any]:
        """Further arguments of the model's ``solve`` (e.g. dt and solver)."""
        return {}

    def mass_tracker(self, interrupts: Any) -> MassTracker:
        """The tracker of the mass the model conserves, for runs of the scene.

        Args:
            interrupts: When to record, as for py-pde's trackers

        Returns:
            :class:`~pdegran.trackers.MassTracker`: by default one that stops the run
            once the state's integral drifts
        """
        return MassTracker(interrupts=interrupts)

    def prepare(self, state):
        """`state` as the scene's model runs it (e.g. in the scene's precision)."""
        return state

    def initial_state(self):
        """The initial state on the scene's grid (from :attr:`initial`)."""
        return self.prepare(self.initial.make(self.make_grid(), self.seed))

    def solve(self, state, steps: int | None = None, tracker=None, **kwargs):
        """Run the scene's model from `state` for `steps` (the scene's by default).

        Args:
            state: The initial state
            steps (int, optional): Number of steps; the scene's own by default
            tracker: py-pde trackers
            **kwargs: Passed on to the model's ``solve`` (e.g. ``ret_info``)

        Returns:
            What the model's ``solve`` returns
        """
        steps = self.steps if steps is None else steps
        arguments = self.solve_arguments() | kwargs
        return self.make_equation().solve(
            state, t_range=steps, tracker=tracker, **arguments
        )

    def make_grid(self) -> pde.CartesianGrid:
        """The periodic square grid of the scene."""
        length = self.size * self.spacing
        return pde.CartesianGrid([[0, length], [0, length]], self.size, periodic=True)

    def create(self, **overrides: Any) -> tuple[Any, PDEBase]:
        """The initial state and the equation, after applying `overrides`.

        Args:
            **overrides: Scene fields (``steps``, ``size``, ``seed``, model
                parameters such as ``radius``), a condition field for every condition
                (e.g. ``alpha``), or ``conditions.<i>.<field>`` for one (use
                ``**{"conditions.1.alpha": 5}``)

        Returns:
            tuple: the initial state and the equation
        """
        scene = self.with_overrides(**overrides)
        eq = scene.make_equation()
        return scene.initial_state(), eq

    def with_overrides(self, **overrides: Any) -> SceneBase:
        """A copy with some parameters changed (see :meth:`create`)."""
        scene = self
        for key, value in overrides.items():
            scene = scene._override(key, value)
        return scene

    def _override(self, key: str, value: Any) -> SceneBase:
        """A copy with one parameter changed."""
        if key in self.settable:  # the scene's own, e.g. R for conditions without one
            return dataclasses.replace(self, **{key: self._check_field(key, value)})
        if key in self.condition_fields:  # every condition
            conditions = tuple(
                dataclasses.replace(cond, **{key: value}) for cond in self.conditions
            )
            return dataclasses.replace(self, conditions=conditions)
        parts = key.split(".")
        if len(parts) == 3 and parts[0] == "conditions" and self.conditions:
            index = _condition_index(parts[1], len(self.conditions))
            conditions = list(self.conditions)
            per_condition = {f.name for f in dataclasses.fields(conditions[index])}
            if parts[2] in per_condition:
                conditions[index] = dataclasses.replace(
                    conditions[index], **{parts[2]: value}
                )
                return dataclasses.replace(self, conditions=tuple(conditions))
        known = sorted(self.settable | self.condition_fields)
        if self.conditions:
            known.append("conditions.<i>.<field>")
        msg = f"Unknown parameter {key!r}; known: {', '.join(known)}"
        raise ValueError(msg)

    def _check_field(self, key: str, value: Any) -> Any:
        """Check a scene field's new value (the model checks its own parameters)."""
        if key not in self.integer_fields:
            return check_finite_number(value, key, **self.field_bounds.get(key, {}))
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
            msg = f"{key} must be an integer, not {value!r}"
            raise ValueError(msg)
        lowest = 0 if key == "seed" else 1
        if value < lowest:
            msg = f"{key} must be >= {lowest}, not {value}"
            raise ValueError(msg)
        return int(value)

    def summary(self) -> str:
        """One line for listings."""
        return f"{self.name:<20} {self.figure:<10} {self.description.splitlines()[0]}"


def _condition_index(text: str, count: int) -> int:
    """The condition index in ``conditions.<i>.<field>``."""
    if not text.isdigit() or int(text) >= count:
        msg = f"conditions.{text}: the scene has conditions 0..{count - 1}"
        raise ValueError(msg)
    return int(text)


_SCENES: dict[str, SceneBase] = {}


def register_scene(scene: SceneBase, *, replace: bool = False) -> SceneBase:
    """Add `scene` to the registry, so :func:`get_scene` and the CLI find it.

    Args:
        scene (:class:`SceneBase`): The preset
        replace (bool): Whether an existing scene of that name may be replaced

    Returns:
        :class:`SceneBase`: the scene
    """
    if scene.name in _SCENES and not replace:
        msg = f"A scene named {scene.name!r} exists; pass replace=True to replace it"
        raise ValueError(msg)
    _SCENES[scene.name] = scene
    return scene


def get_scene(name: str) -> SceneBase:
    """The registered scene called `name`."""
    try:
        return _SCENES[name]
    except KeyError:
        msg = f"Unknown scene {name!r}; registered scenes: {', '.join(sorted(_SCENES))}"
        raise ValueError(msg) from None


def registered_scenes() -> dict[str, SceneBase]:
    """All registered scenes by name."""
    return dict(_SCENES)
