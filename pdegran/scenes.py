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
class FinalStateOf:
    """The final state of another scene, run on the same grid with the same seed.

    A scene that starts from it continues the source's condition cycle when the
    source runs an even number of steps (both start with ``conditions[0]``).
    """

    source: str
    """str: name of the scene to run"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        source = get_scene(self.source)
        steps = source.steps if self.steps is None else self.steps
        state = source.initial.make(grid, seed)
        return source.make_equation().solve(state, t_range=steps, tracker=None)


@dataclass(frozen=True)
class PatchOf:
    """A patch cut from the pattern of another scene, on a flat background.

    The source scene runs on the same grid with the same seed; the patch is cut with a
    Gaussian window of standard deviation `width` around the source's highest density
    (``center="peak"``) or its lowest (``center="cell"``), on the pattern's mean.
    """

    source: str
    """str: name of the scene whose pattern is cut"""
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
        if key in SETTABLE_FIELDS:  # the scene's own, e.g. R for conditions without one
            return dataclasses.replace(self, **{key: _check_field(key, value)})
        if key in CONDITION_FIELDS:  # every condition
            conditions = tuple(
                dataclasses.replace(cond, **{key: value}) for cond in self.conditions
            )
            return dataclasses.replace(self, conditions=conditions)
        parts = key.split(".")
        per_condition = {field.name for field in dataclasses.fields(Condition)}
        if len(parts) == 3 and parts[0] == "conditions" and parts[2] in per_condition:
            index = _condition_index(parts[1], len(self.conditions))
            conditions = list(self.conditions)
            conditions[index] = dataclasses.replace(
                conditions[index], **{parts[2]: value}
            )
            return dataclasses.replace(self, conditions=tuple(conditions))
        known = [*sorted(SETTABLE_FIELDS | CONDITION_FIELDS), "conditions.<i>.<field>"]
        msg = f"Unknown parameter {key!r}; known: {', '.join(known)}"
        raise ValueError(msg)

    def summary(self) -> str:
        """One line for listings."""
        return f"{self.name:<20} {self.figure:<10} {self.description.splitlines()[0]}"


SETTABLE_FIELDS = {"steps", "size", "spacing", "radius", "diffusion", "c", "seed"}
"""set: scene fields that :meth:`Scene.with_overrides` may change"""
INTEGER_FIELDS = {"steps", "size", "seed"}
CONDITION_FIELDS = {"alpha", "epsilon"}
"""set: condition fields that overrides set on every condition (or on one with
``conditions.<i>.<field>``, which also reaches radius, diffusion and c)"""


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
        description=(
            "f/2 squares from a flat layer at high mobility (alpha 3, eps -3); 64^2 "
            "holds four wavelengths, enough for 10 of 10 seeds to give squares by step "
            "100 (the paper: 128^2)"
        ),
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=100,
        size=64,
        expected="squares",
        trackers=("mobility",),
    )
)
register_scene(
    Scene(
        name="stripes",
        figure="Fig. 2b/3b",
        description=(
            "f/2 labyrinthine stripes at low mobility (alpha 11, eps +3); 96^2 is the "
            "smallest grid where they are labyrinthine, on 48^2 they are straight but "
            "still stripes"
        ),
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=96,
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
            "hexagons from alternating high (5, -3) and low (5, +3) mobility: the peak "
            "phase after the eps = -3 step, the cellular phase after eps = +3; 56^2 "
            "fits the lattice (10 of 10 seeds), 48^2 and 64^2 sometimes freeze "
            "disordered"
        ),
        conditions=(HIGH_MOBILITY, LOW_MOBILITY),
        steps=200,
        size=56,
        expected="hexagons",
        trackers=("pattern",),
    )
)
register_scene(
    Scene(
        name="localized-hexagons",
        figure="Fig. 7",
        description=(
            "a localized hexagonal structure (a peak with a ring of about six) that "
            "stays, at alpha 1.1 alternating eps -3/+3 as in the paper, cut from a "
            "400-step hexagon run with a Gaussian window (sigma 10) around a cell of "
            "the cellular phase; narrower windows (sigma <= 7) decay, much wider ones "
            "invade; 64^2 is the smallest grid that isolates it"
        ),
        conditions=(Condition(alpha=1.1, epsilon=-3), Condition(alpha=1.1, epsilon=3)),
        steps=500,
        size=64,
        seed=0,
        expected="localized",
        trackers=("pattern",),
        initial=PatchOf("hexagons", width=10.0, steps=400, center="cell"),
    )
)
register_scene(
    Scene(
        name="nucleation",
        figure="Fig. 8",
        description=(
            "growth of the localized hexagonal structure of 'localized-hexagons' with "
            "alpha raised from 1.1 to 1.5: new oscillons of the same phase nucleate on "
            "the hexagonal lattice, shell by shell, until hexagons fill the 64^2 "
            "domain"
        ),
        conditions=(Condition(alpha=1.5, epsilon=-3), Condition(alpha=1.5, epsilon=3)),
        steps=30,
        size=64,
        expected="hexagons",
        grows=True,
        trackers=("pattern",),
        initial=FinalStateOf("localized-hexagons"),
    )
)
register_scene(
    Scene(
        name="oscillon-chain",
        figure="Sec. III",
        description=(
            "a localized chain of period-2 oscillons in the hysteresis band of a "
            "single high-mobility condition (alpha 0.40, eps -3), cut from squares "
            "with a narrow window (sigma 4) around a cell; it stays for seeds 0, 1 and "
            "3, decays for 2 and 4; single oscillons and dipoles were not found"
        ),
        conditions=(Condition(alpha=0.40, epsilon=-3),),
        steps=1000,
        size=64,
        expected="localized",
        trackers=("pattern",),
        initial=PatchOf("squares", width=4.0, steps=200, center="cell"),
    )
)
