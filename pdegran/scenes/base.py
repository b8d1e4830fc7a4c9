"""The base of scenes: named presets of simulations, declared as data.

A scene is declarative: grid, initial condition, the model and its parameters (for map
models the conditions applied in turn), number of steps, trackers, and the pattern it
is expected to show. :class:`SceneBase` holds what every model's scenes share (grid,
initial state, overrides, solving); each model's scene class adds its parameters and
builds its equation; the registry (:mod:`~pdegran.scenes.registry`) finds them by
name. Built-in scenes use the smallest grid and step count that still
shows their result (the description says what it shows and where the discretization
differs from the paper). Scenes with a `quick_size` still show it on that smaller
grid, which the tests use.

>>> state, eq = get_scene("squares").create(steps=100)  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import re
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import pde

from ..core.validation import check_finite_number, check_integer
from ..trackers import MassTracker
from .initial import FinalStateOf, GaussianBump, NoisyFlat, PatchOf  # noqa: F401
from .overrides import condition_key, unknown_parameter

# where pdegran 0.2 had them, for scenes written against it
from .registry import get_scene, register_scene, registered_scenes  # noqa: F401

if TYPE_CHECKING:
    from ..models.base import PatternModel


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
    """object: the initial condition, an object with ``make(grid, seed) -> field``"""
    expected: str = "flat"
    """str: the kind :func:`~pdegran.analysis.classify` gives for the final state"""
    grows: bool = False
    """bool: whether the pattern's covered area is expected to grow"""
    quick_size: int | None = None
    """int: a smaller grid that still shows the result (None: do not shrink)"""
    figure: str = ""
    """str: the paper's figure the scene reproduces"""
    shows: str = ""
    """str: what the scene shows, in a few words for the listing of the scenes (at most
    :data:`~pdegran.scenes.listing.SHOWS_WIDTH` characters); the description's first
    clause where empty"""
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
    model_title: ClassVar[str] = "other models"
    """str: the model, as the listing of the scenes heads its group"""
    discrete_time: ClassVar[bool] = True
    """bool: whether the model is a map, whose time counts collisions (False for a
    continuous-time model, whose phases are all present at one time)"""

    @abstractmethod
    def make_equation(self) -> PatternModel:
        """The model of the scene."""

    def check(self, state, eq: PatternModel) -> None:
        """Validate the state and the parameters before anything is written.

        Args:
            state: The initial state
            eq (:class:`~pdegran.models.base.PatternModel`): The scene's model, which
                checks grid, state and parameters
                (:meth:`~pdegran.models.base.PatternModel.check_state`)
        """
        eq.check_state(state)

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

    def create(self, **overrides: Any) -> tuple[Any, PatternModel]:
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
        """A copy with one parameter changed (keys as :mod:`.overrides` reads them)."""
        if key in self.settable:  # the scene's own, e.g. R for conditions without one
            return dataclasses.replace(self, **{key: self._check_field(key, value)})
        if key in self.condition_fields:  # every condition
            conditions = tuple(
                dataclasses.replace(cond, **{key: value}) for cond in self.conditions
            )
            return dataclasses.replace(self, conditions=conditions)
        target = condition_key(key, len(self.conditions)) if self.conditions else None
        if target is not None:
            index, name = target
            conditions = list(self.conditions)
            if name in {f.name for f in dataclasses.fields(conditions[index])}:
                conditions[index] = dataclasses.replace(
                    conditions[index], **{name: value}
                )
                return dataclasses.replace(self, conditions=tuple(conditions))
        known = self.settable | self.condition_fields
        raise unknown_parameter(key, known, conditions=bool(self.conditions))

    def _check_field(self, key: str, value: Any) -> Any:
        """Check a scene field's new value (the model checks its own parameters)."""
        if key not in self.integer_fields:
            return check_finite_number(value, key, **self.field_bounds.get(key, {}))
        return check_integer(value, key, minimum=0 if key == "seed" else 1)

    def summary(self) -> str:
        """What the scene shows, in a few words: :attr:`shows`, or where that is
        empty the description up to its first colon or semicolon."""
        if self.shows:
            return self.shows
        return re.split(r"[:;]", self.description, maxsplit=1)[0].strip()


__all__ = ["SceneBase"]
