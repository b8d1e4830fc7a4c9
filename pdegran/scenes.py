"""Named presets that reproduce the paper's figures, and a registry for more.

A :class:`Scene` is declarative: grid, initial condition, conditions, R, D t_d, c,
number of steps, trackers, and the pattern it is expected to show. Each built-in scene
uses the smallest grid and step count that still shows its result (its description
says what it shows and where our discretization differs from the paper). Scenes with
a `quick_size` still show it on that smaller grid, which the tests use.

>>> state, eq = get_scene("squares").create(steps=100)  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pde

from .condition import Condition
from .initial import cut_patch, initial_state
from .model import GranularPDE
from .validation import check_finite_number

if TYPE_CHECKING:
    from pde import ScalarField

_logger = logging.getLogger(__name__)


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
class PatchOf:
    """A patch cut from the pattern that another scene grows, on a flat background.

    The source scene runs on the same grid with the same seed for `steps` steps; the
    patch is cut around its highest density peak (or its deepest cell) with a Gaussian
    window of standard deviation `width`, background = the pattern's mean.
    """

    source: str
    """str: name of the scene whose pattern is cut"""
    width: float
    """float: standard deviation of the Gaussian window, in length units"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""
    center: str = "peak"
    """str: "peak" centres the patch on the highest density, "cell" on the lowest"""
    alpha: float | None = None
    """float: alpha of the source run, if other than the source scene's"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        source = get_scene(self.source)
        if self.alpha is not None:
            source = source.with_overrides(alpha=self.alpha)
        steps = source.steps if self.steps is None else self.steps
        eq = source.make_equation()
        pattern = eq.solve(source.initial.make(grid, seed), t_range=steps, tracker=None)
        pick = np.argmax if self.center == "peak" else np.argmin
        index = np.unravel_index(pick(pattern.data), pattern.data.shape)
        return cut_patch(pattern, width=self.width, center=grid.cell_coords[index])


@dataclass(frozen=True)
class Scene:
    """A named simulation preset: everything needed to reproduce one result."""

    name: str
    """str: name in the registry"""
    description: str
    """str: what the scene shows, and where it deviates from the paper"""
    conditions: tuple[Condition, ...]
    """tuple: the conditions applied in turn"""
    steps: int
    """int: number of collisions to run"""
    size: int = 128
    """int: grid points per side"""
    spacing: float = 1.0
    """float: grid spacing dx (the side is size * spacing)"""
    radius: float = 6.0
    """float: radius R of the interaction region"""
    diffusion: float = 3.65
    """float: D t_d"""
    c: float = 0.7
    """float: quadratic coefficient of G"""
    seed: int = 0
    """int: seed of the initial noise"""
    initial: Any = field(default_factory=NoisyFlat)
    """initial condition: an object with ``make(grid, seed) -> ScalarField``"""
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

    def make_grid(self) -> pde.CartesianGrid:
        """The periodic square grid of the scene."""
        length = self.size * self.spacing
        return pde.CartesianGrid([[0, length], [0, length]], self.size, periodic=True)

    def make_equation(self) -> GranularPDE:
        """The model of the scene."""
        return GranularPDE(
            conditions=self.conditions,
            radius=self.radius,
            diffusion=self.diffusion,
            c=self.c,
        )

    def create(self, **overrides: Any) -> tuple[ScalarField, GranularPDE]:
        """The initial state and the equation, after applying `overrides`.

        Args:
            **overrides: Scene fields (``steps``, ``size``, ``seed``, ``radius``, ...),
                ``alpha`` or ``epsilon`` for every condition, or
                ``conditions.<i>.<field>`` for one (use ``**{"conditions.1.alpha": 5}``)

        Returns:
            tuple: the initial :class:`~pde.fields.ScalarField` and the
            :class:`~pdegran.GranularPDE`
        """
        scene = self.with_overrides(**overrides)
        eq = scene.make_equation()
        state = scene.initial.make(scene.make_grid(), scene.seed)
        return state, eq

    def with_overrides(self, **overrides: Any) -> Scene:
        """A copy with some parameters changed (see :meth:`create`)."""
        scene = self
        for key, value in overrides.items():
            scene = scene._override(key, value)
        return scene

    def _override(self, key: str, value: Any) -> Scene:
        """A copy with one parameter changed."""
        condition_fields = {f.name for f in dataclasses.fields(Condition)}
        if key in condition_fields:  # every condition
            conditions = tuple(
                dataclasses.replace(cond, **{key: value}) for cond in self.conditions
            )
            return dataclasses.replace(self, conditions=conditions)
        parts = key.split(".")
        if (
            len(parts) == 3
            and parts[0] == "conditions"
            and parts[2] in condition_fields
        ):
            index = _condition_index(parts[1], len(self.conditions))
            conditions = list(self.conditions)
            conditions[index] = dataclasses.replace(
                conditions[index], **{parts[2]: value}
            )
            return dataclasses.replace(self, conditions=tuple(conditions))
        if key in SETTABLE_FIELDS:
            return dataclasses.replace(self, **{key: _check_field(key, value)})
        known = [*sorted(SETTABLE_FIELDS | condition_fields), "conditions.<i>.<field>"]
        msg = f"Unknown parameter {key!r}; known: {', '.join(known)}"
        raise ValueError(msg)

    def summary(self) -> str:
        """One line for listings."""
        return f"{self.name:<20} {self.figure:<10} {self.description.splitlines()[0]}"


SETTABLE_FIELDS = {"steps", "size", "spacing", "radius", "diffusion", "c", "seed"}
"""set: scene fields that :meth:`Scene.with_overrides` may change"""
INTEGER_FIELDS = {"steps", "size", "seed"}


def _check_field(key: str, value: Any) -> Any:
    """Check a scene field's new value (the model checks its own parameters)."""
    if key not in INTEGER_FIELDS:
        return check_finite_number(value, key, minimum=0, strict=key == "spacing")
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


def _condition_index(text: str, count: int) -> int:
    """The condition index in ``conditions.<i>.<field>``."""
    if not text.isdigit() or int(text) >= count:
        msg = f"conditions.{text}: the scene has conditions 0..{count - 1}"
        raise ValueError(msg)
    return int(text)


_SCENES: dict[str, Scene] = {}


def register_scene(scene: Scene, *, replace: bool = False) -> Scene:
    """Add `scene` to the registry, so :func:`get_scene` and the CLI find it.

    Args:
        scene (:class:`Scene`): The preset
        replace (bool): Whether an existing scene of that name may be replaced

    Returns:
        :class:`Scene`: the scene
    """
    if scene.name in _SCENES and not replace:
        msg = f"A scene named {scene.name!r} exists; pass replace=True to replace it"
        raise ValueError(msg)
    _SCENES[scene.name] = scene
    return scene


def get_scene(name: str) -> Scene:
    """The registered scene called `name`."""
    try:
        return _SCENES[name]
    except KeyError:
        msg = f"Unknown scene {name!r}; registered scenes: {', '.join(sorted(_SCENES))}"
        raise ValueError(msg) from None


def registered_scenes() -> dict[str, Scene]:
    """All registered scenes by name."""
    return dict(_SCENES)


HIGH_MOBILITY = Condition(alpha=5, epsilon=-3)
LOW_MOBILITY = Condition(alpha=5, epsilon=3)

register_scene(
    Scene(
        name="squares",
        figure="Fig. 2a/3a",
        description="f/2 squares from a flat layer at high mobility (alpha 3, eps -3)",
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=100,
        size=64,
        quick_size=48,
        expected="squares",
        trackers=("mobility",),
    )
)
register_scene(
    Scene(
        name="stripes",
        figure="Fig. 2b/3b",
        description="f/2 labyrinthine stripes at low mobility (alpha 11, eps +3)",
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=64,
        quick_size=48,
        expected="stripes",
        trackers=("mobility",),
    )
)
register_scene(
    Scene(
        name="hexagons",
        figure="Figs. 5-6",
        description=(
            "hexagons from alternating high (5, -3) and low (5, +3) mobility: peak phase "
            "after the eps = -3 step, cellular phase after the eps = +3 step"
        ),
        conditions=(HIGH_MOBILITY, LOW_MOBILITY),
        steps=200,
        size=64,
        quick_size=48,
        expected="hexagons",
        trackers=("phases",),
    )
)
