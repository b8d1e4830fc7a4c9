"""Scenes of the continuum coupled map of Venkataramani and Ott.

Parameters were found from the linear stability of the flat state
(:func:`~pdegran.models.coupled_map.period_doubling_onset`: r_c = 1.556 at beta = 2,
1.416 at beta = 4) and by running the model; the papers' values could not be read.
Lengths are in units of the filter's width; the grids use dx = 0.5, about 12 points
per wavelength. Squares did not appear with this form (README), so there is no
``ccm-squares`` scene.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from ..models.coupled_map import CoupledMapCondition, CoupledMapPDE, flat_state
from ..trackers import MassTracker
from .base import SceneBase
from .initial import FinalStateOf, GaussianBump, NoisyFlat
from .registry import register_scene


@dataclass(frozen=True)
class CoupledMapScene(SceneBase):
    """A scene of :class:`~pdegran.CoupledMapPDE`: conditions (r) and beta."""

    beta: float = 2.0
    """float: the filter's beta, for conditions without their own"""
    spacing: float = 0.5
    """float: grid spacing dx, in units of the filter's width"""
    initial: Any = field(default_factory=lambda: NoisyFlat(mean=2.0, noise=1e-3))
    """initial condition: by default noise of 1e-3 about xi = 2; the scenes start
    about the flat state 1 + sqrt(2 ln r) instead, since a mean away from it excites
    the uniform mode, which doubles its period first for r > e^(1/2)"""

    settable: ClassVar[frozenset[str]] = SceneBase.settable | {"beta"}
    field_bounds: ClassVar[dict[str, dict[str, Any]]] = SceneBase.field_bounds | {
        "beta": {"minimum": 0.0}
    }
    condition_fields: ClassVar[frozenset[str]] = frozenset({"r"})
    model_title: ClassVar[str] = "continuum coupled map"

    def make_equation(self) -> CoupledMapPDE:
        """The model of the scene."""
        return CoupledMapPDE(conditions=self.conditions, beta=self.beta)

    def mass_tracker(self, interrupts: Any) -> MassTracker:
        """The map conserves nothing: the integral of xi is recorded, not enforced."""
        return MassTracker(interrupts=interrupts, stop=False)


register_scene(
    CoupledMapScene(
        name="ccm-stripes",
        figure="VO98",
        shows="period-2 stripes just above onset",
        description=(
            "period-2 stripes just above onset (beta 2, r 1.6; the flat state is "
            "unstable for r > 1.556) from noise; 128^2 at dx 0.5 holds ten "
            "wavelengths 2 pi, 64^2 five"
        ),
        conditions=(CoupledMapCondition(r=1.6),),
        beta=2.0,
        initial=NoisyFlat(mean=flat_state(1.6), noise=1e-3),
        steps=500,
        size=128,
        quick_size=64,
        expected="stripes",
        trackers=("pattern",),
    )
)
OSCILLON_GAS = CoupledMapScene(
    name="ccm-oscillon-gas",
    description="the disordered large-amplitude state at beta 4, r 1.8 from noise",
    conditions=(CoupledMapCondition(r=1.8),),
    beta=4.0,
    initial=NoisyFlat(mean=flat_state(1.8), noise=1e-3),
    steps=300,
    expected="disordered",
)
"""The source of ``ccm-hexagons`` (not registered: it shows no pattern)."""
register_scene(
    CoupledMapScene(
        name="ccm-hexagons",
        figure="VO98",
        shows="a hexagonal lattice of period-2 oscillons",
        description=(
            "a hexagonal lattice of period-2 oscillons (cells) below onset (beta 4, "
            "r 1.3 < r_c = 1.416): the disordered state grown from noise at r 1.8 in "
            "300 collisions crystallizes when r is lowered (5 of 5 seeds by 4000 "
            "collisions on 128^2, 1 of 3 on 64^2); from noise at r 1.42-2 hexagons "
            "did not form"
        ),
        conditions=(CoupledMapCondition(r=1.3),),
        beta=4.0,
        steps=4000,
        size=128,
        expected="hexagons",
        trackers=("pattern",),
        initial=FinalStateOf(OSCILLON_GAS),
    )
)
register_scene(
    CoupledMapScene(
        name="ccm-oscillon",
        figure="VO98",
        shows="a single period-2 oscillon below onset",
        description=(
            "a single period-2 oscillon below onset (beta 4, r 1.38 < r_c = 1.416), "
            "grown from a Gaussian bump (height 1, width 1) on xi = 1.8; the flat "
            "state around it is linearly stable, so the oscillon stays"
        ),
        conditions=(CoupledMapCondition(r=1.38),),
        beta=4.0,
        steps=300,
        size=128,
        quick_size=64,
        expected="localized",
        trackers=("pattern",),
        initial=GaussianBump(amplitude=1.0, width=1.0, mean=1.8),
    )
)
