"""What a sweep computes: the grids of epsilon and alpha, the model, the protocol."""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pde

from ..core.validation import (
    WALLS,
    check_container_spec,
    check_finite_number,
    check_integer,
    check_walls,
)
from ..models.granular import Condition, GranularPDE

DECIMALS = 10
"""int: alpha and epsilon values are rounded to this many decimals, so that the values
(and the seeds derived from them) do not depend on how the range was summed up"""

RANGE_ATOL = 1e-9
"""float: `stop` belongs to an alpha range when it lies within this of the grid"""

CONDITION_FIELDS = frozenset(f.name for f in dataclasses.fields(Condition))
"""frozenset: the fields a condition template may fix"""


DOMAIN_WALLS = {
    "periodic": (True, True),
    "box": (False, False),
    "channel": (True, False),
}
"""dict: the walls a sweep's grid may have, as the periodicity of its two axes"""


def _rounded(value: float) -> float:
    """`value` rounded to :data:`DECIMALS` decimals, without a negative zero."""
    return round(float(value), DECIMALS) + 0.0


def alpha_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """The values ``start + i * step`` up to `stop` (included when on the grid).

    Args:
        start (float): First value (> 0)
        stop (float): Last value (>= start); included if within 1e-9 of the grid
        step (float): Spacing (> 0)

    Returns:
        tuple: the values, rounded to :data:`DECIMALS` decimals
    """
    start = check_finite_number(start, "alpha start", minimum=0, strict=True)
    stop = check_finite_number(stop, "alpha stop", minimum=start)
    step = check_finite_number(step, "alpha step", minimum=0, strict=True)
    count = math.floor((stop - start + RANGE_ATOL) / step) + 1
    return tuple(_rounded(start + i * step) for i in range(count))


def epsilon_range(start: float, stop: float, count: int) -> tuple[float, ...]:
    """`count` values from `start` to `stop`, both included.

    Args:
        start (float): First value
        stop (float): Last value (equal to `start` when `count` is 1)
        count (int): Number of values (>= 1)

    Returns:
        tuple: the values, rounded to :data:`DECIMALS` decimals
    """
    start = check_finite_number(start, "epsilon start")
    stop = check_finite_number(stop, "epsilon stop")
    if isinstance(count, bool) or int(count) != count or count < 1:
        msg = f"the number of epsilon values must be a positive integer, not {count!r}"
        raise ValueError(msg)
    if count == 1 and stop != start:
        msg = f"one epsilon value needs start = stop, not {start:g} and {stop:g}"
        raise ValueError(msg)
    return tuple(_rounded(v) for v in np.linspace(start, stop, int(count)))


def check_templates(templates) -> tuple[dict[str, float], ...]:
    """The condition templates as a tuple of dicts, after checking their fields."""
    templates = tuple(dict(t) for t in templates)
    if not templates:
        msg = "A sweep needs at least one condition"
        raise ValueError(msg)
    for template in templates:
        unknown = set(template) - CONDITION_FIELDS
        if unknown:
            msg = (
                f"Unknown condition field {sorted(unknown)[0]!r}; known: "
                f"{', '.join(sorted(CONDITION_FIELDS))}"
            )
            raise ValueError(msg)
    return templates


def templated_model(
    templates: tuple[dict[str, float], ...],
    epsilon: float,
    alpha: float,
    *,
    radius: float,
    diffusion: float,
    c: float,
    container: str | None = None,
) -> GranularPDE:
    """The map whose conditions are `templates` with unset alpha and epsilon filled in.

    Args:
        templates (tuple): One dict of :class:`~pdegran.Condition` fields per
            condition applied in turn (``({},)`` is a single condition)
        epsilon (float): The epsilon of conditions that set none
        alpha (float): The alpha of conditions that set none
        radius (float): R of conditions that set none
        diffusion (float): D t_d of conditions that set none
        c (float): c of conditions that set none
        container (str, optional): The model's container ("circle")

    Returns:
        :class:`~pdegran.GranularPDE`
    """
    conditions = [
        Condition(**({"alpha": alpha, "epsilon": epsilon} | template))
        for template in templates
    ]
    return GranularPDE(
        conditions=conditions,
        radius=radius,
        diffusion=diffusion,
        c=c,
        container=container,
    )


def _float_words(value: float) -> int:
    """The bits of a float as an unsigned integer (an entropy word for seeds)."""
    return int(np.float64(value).view(np.uint64))


@dataclass(frozen=True)
class SweepSpec:
    """A phase-diagram sweep: ramps in alpha up and down, for each epsilon.

    Each point runs the map :class:`~pdegran.GranularPDE` with the conditions of
    :attr:`conditions`: a template per condition, whose unset ``alpha`` and
    ``epsilon`` are the point's values (one empty template, the default, is a single
    condition; ``({}, {"epsilon": 3})`` alternates the swept condition with one at
    epsilon = 3). The model's R, D t_d and c apply where a template sets none.
    """

    epsilons: tuple[float, ...]
    """tuple: the epsilon of each pair of ramps"""
    alphas: tuple[float, ...]
    """tuple: the alpha values of the ramps, increasing"""
    steps: int = 300
    """int: step cap per point (collisions)"""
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
    conditions: tuple[dict[str, float], ...] = field(default_factory=lambda: ({},))
    """tuple: one template per condition applied in turn (see the class docstring)"""
    mean: float = 10.0
    """float: mean density of the initial noise"""
    noise: float = 1e-3
    """float: half-width of the uniform initial noise"""
    seed: int = 0
    """int: seed of the sweep, from which each point's noise seed is derived"""
    settle_rtol: float = 1e-3
    """float: a patterned point stops once its change over a period (1, 2 or 4 steps)
    is below this fraction of its change per step"""
    check_every: int = 20
    """int: steps between the periodicity checks of a point"""
    carry_up: bool = True
    """bool: whether the up ramp carries a pattern on to the next alpha (the paper's
    protocol); False starts every up point from fresh noise, so that each kind is the
    one selected from the flat state"""
    realizations: int = 1
    """int: independent noise realizations of the sweep (each with its own ramps:
    see :meth:`point_seed`); realization 0 is the sweep of one realization"""
    refine: bool = True
    """bool: find each onset from fresh noise by a coarse scan and a bisection on the
    alpha grid instead of running every flat point (docs/guide/sweeps.md says what it
    assumes); False is the dense scan. A ``sweep.json`` without this setting (those
    of pdegran 0.2) holds a dense scan"""
    walls: str = "periodic"
    """str: the grid's walls: "periodic", "box" (both axes) or "channel" (the ends of
    the second axis)"""
    container: str | None = None
    """str: the model's container, "circle" or None (the docs' page on walls)"""

    def __post_init__(self) -> None:
        epsilons = tuple(
            _rounded(check_finite_number(e, "epsilon")) for e in self.epsilons
        )
        alphas = tuple(
            _rounded(check_finite_number(a, "alpha", minimum=0, strict=True))
            for a in self.alphas
        )
        if not epsilons or not alphas:
            msg = "A sweep needs at least one epsilon and one alpha value"
            raise ValueError(msg)
        if any(b <= a for a, b in itertools.pairwise(alphas)):
            msg = "The alpha values must increase"
            raise ValueError(msg)
        if len(set(epsilons)) != len(epsilons):
            msg = "The epsilon values must differ"
            raise ValueError(msg)
        object.__setattr__(self, "epsilons", epsilons)
        object.__setattr__(self, "alphas", alphas)
        for name in ("steps", "size", "check_every", "seed", "realizations"):
            lowest = 0 if name == "seed" else 1
            value = check_integer(getattr(self, name), name, minimum=lowest)
            object.__setattr__(self, name, value)
        for name, minimum, strict in [
            ("spacing", 0, True),
            ("mean", 0, True),
            ("noise", 0, False),
            ("settle_rtol", 0, True),
        ]:
            value = check_finite_number(
                getattr(self, name), name, minimum=minimum, strict=strict
            )
            object.__setattr__(self, name, value)
        for name in ("carry_up", "refine"):
            value = getattr(self, name)
            if value not in (True, False):  # 0 and 1 are fine
                msg = f"{name} must be true or false (1 or 0), not {value!r}"
                raise ValueError(msg)
            object.__setattr__(self, name, bool(value))
        check_walls(self.walls)
        object.__setattr__(self, "container", check_container_spec(self.container))
        templates = check_templates(self.conditions)
        object.__setattr__(self, "conditions", templates)
        if self.steps % len(templates):
            msg = (
                f"steps ({self.steps}) must be a multiple of the number of conditions "
                f"({len(templates)}), so that every point ends after the same one"
            )
            raise ValueError(msg)

    # --- the model of one point -------------------------------------------------
    def model(self, epsilon: float, alpha: float) -> GranularPDE:
        """The map at one point of the sweep."""
        return templated_model(
            self.conditions,
            epsilon,
            alpha,
            radius=self.radius,
            diffusion=self.diffusion,
            c=self.c,
            container=self.container,
        )

    def grid(self) -> pde.CartesianGrid:
        """The square grid of every point, periodic or with walls."""
        length = self.size * self.spacing
        periodic = list(WALLS[self.walls])
        return pde.CartesianGrid(
            [[0, length], [0, length]], self.size, periodic=periodic
        )

    def point_seed(self, epsilon: float, alpha: float, realization: int = 0) -> int:
        """The seed of the fresh noise at (epsilon, alpha), derived from :attr:`seed`.

        The words ``(seed, epsilon, alpha)`` (the bits of the rounded values), and
        for a realization r > 0 the word r after them, enter a
        :class:`numpy.random.SeedSequence`, so seeds differ between points and
        realizations and repeat between runs; realization 0 has the seed of a
        sweep of one realization.
        """
        words = [
            self.seed,
            _float_words(_rounded(epsilon)),
            _float_words(_rounded(alpha)),
        ]
        if realization:
            words.append(check_integer(realization, "realization", minimum=0))
        return int(np.random.SeedSequence(words).generate_state(1, np.uint64)[0])

    def noise_state(
        self, epsilon: float, alpha: float, realization: int = 0
    ) -> pde.ScalarField:
        """Fresh paper noise for the point (epsilon, alpha) of a realization."""
        seed = self.point_seed(epsilon, alpha, realization)
        model = self.model(epsilon, alpha)  # no grains outside a container
        return model.initial_state(
            self.grid(), mean=self.mean, noise=self.noise, seed=seed
        )

    @property
    def period(self) -> int:
        """int: number of conditions applied in turn"""
        return len(self.conditions)

    def check(self) -> None:
        """Validate the model at every epsilon and the extreme alphas, before any
        output: grid, disc, and mobility (a too negative epsilon overflows)."""
        state = self.noise_state(self.epsilons[0], self.alphas[0])
        for epsilon in self.epsilons:
            for alpha in {self.alphas[0], self.alphas[-1]}:
                self.model(epsilon, alpha).make_stages(state)

    # --- files -----------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-native values; a dense scan leaves ``refine`` out, and
        a periodic grid without a container ``walls`` and ``container``, so that its
        ``sweep.json`` is the one pdegran 0.2 wrote; a sweep of one realization
        leaves ``realizations`` out."""
        values = dataclasses.asdict(self)
        values["epsilons"] = list(self.epsilons)
        values["alphas"] = list(self.alphas)
        values["conditions"] = [dict(t) for t in self.conditions]
        defaults = (("refine", False), ("walls", "periodic"), ("realizations", 1))
        for name, value_of_0_2 in defaults:
            if values[name] == value_of_0_2:
                del values[name]
        if self.container is None:
            del values["container"]
        return values

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> SweepSpec:
        """The sweep described by :meth:`to_dict`'s output (without ``refine``: a
        dense scan; without ``realizations``: one)."""
        values = {"refine": False, "realizations": 1} | dict(values)
        for key in ("epsilons", "alphas", "conditions"):
            values[key] = tuple(values[key])
        return cls(**values)
