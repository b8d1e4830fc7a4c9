"""Scenes of the order-parameter model of Tsimring and Aranson.

The model runs in continuous time: a scene's ``steps`` are units of the model's time,
which py-pde's explicit Euler solver (numba backend) advances in steps of ``dt``,
below the scheme's limit for the flat state
(:meth:`~pdegran.OrderParameterPDE.stable_dt`). Parameters were found from the linear
threshold of the flat state (:meth:`~pdegran.OrderParameterPDE.threshold`) and by
running the model; the papers' values could not be read. The mobility enters through
kappa = alpha rho0 / beta: the amplitude equations with rho slaved to |psi|^2 give
stripes for kappa < 1, squares for 1 < kappa < 1.8 and a subcritical onset (hysteresis,
oscillons) for kappa > 3 (README). Grids with dx = pi / 3 hold six points per
wavelength 2 pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from pde import FieldCollection

from ..models.order_parameter import FIELD_LABELS, OrderParameterPDE
from ..trackers import MassTracker
from .base import SceneBase
from .initial import AmplitudeBump, NoisyAmplitude
from .registry import register_scene

SCHEMES = {"euler": "euler", "explicit": "euler", "runge-kutta": "runge-kutta"}
"""dict: the py-pde solvers a scene may use, with the scheme of their dt limit"""


@dataclass(frozen=True)
class OrderParameterScene(SceneBase):
    """A scene of :class:`~pdegran.OrderParameterPDE`: parameters, rho0, solver."""

    gamma: float = 2.8
    """float: forcing"""
    omega: float = 3.0
    """float: detuning"""
    b: float = 2.0
    """float: dispersion"""
    alpha: float = 0.1
    """float: mobility of the grains"""
    beta: float = 0.1
    """float: mass diffusivity"""
    rho0: float = 0.5
    """float: mean mass of the layer"""
    dt: float = 0.05
    """float: time step of the solver"""
    solver: str = "euler"
    """str: py-pde's solver ("euler" or "runge-kutta", fixed steps)"""
    backend: str = "numba"
    """str: py-pde's backend"""
    spacing: float = math.pi / 3
    """float: grid spacing dx"""
    initial: Any = field(default_factory=NoisyAmplitude)
    """initial condition: an object with ``make(grid, seed, rho0=...) -> state``"""

    settable: ClassVar[frozenset[str]] = SceneBase.settable | {
        "gamma",
        "omega",
        "b",
        "alpha",
        "beta",
        "rho0",
        "dt",
    }
    field_bounds: ClassVar[dict[str, dict[str, Any]]] = SceneBase.field_bounds | {
        "gamma": {"minimum": 0.0},
        "alpha": {"minimum": 0.0},
        "beta": {"minimum": 0.0, "strict": True},
        "rho0": {"minimum": 0.0},
        "dt": {"minimum": 0.0, "strict": True},
    }
    discrete_time: ClassVar[bool] = False
    model_title: ClassVar[str] = "order-parameter model"

    def make_equation(self) -> OrderParameterPDE:
        """The model of the scene."""
        return OrderParameterPDE(
            gamma=self.gamma,
            omega=self.omega,
            b=self.b,
            alpha=self.alpha,
            beta=self.beta,
        )

    def initial_state(self) -> FieldCollection:
        """The initial (Re psi, Im psi, rho) with the scene's rho0."""
        return self.initial.make(self.make_grid(), self.seed, rho0=self.rho0)

    def solve_arguments(self) -> dict[str, Any]:
        """py-pde's fixed-step solver, backend and dt."""
        return {
            "dt": self.dt,
            "solver": self.solver,
            "backend": self.backend,
            "adaptive": False,
        }

    def check(self, state, eq: OrderParameterPDE) -> None:
        """Check the state, the solver and that dt is below the scheme's limit."""
        eq.check_state(state)
        if self.solver not in SCHEMES:
            msg = f"solver must be one of {', '.join(SCHEMES)}, not {self.solver!r}"
            raise ValueError(msg)
        rho0 = float(state[FIELD_LABELS.index("rho")].average)
        limit = eq.stable_dt(state.grid, rho0, scheme=SCHEMES[self.solver])
        if self.dt > limit:
            msg = (
                f"dt={self.dt:g} is above the stability limit {limit:.4g} of the "
                f"{self.solver} scheme for this grid and these parameters"
            )
            raise ValueError(msg)

    def mass_tracker(self, interrupts: Any) -> MassTracker:
        """The mass of rho, which the model conserves."""
        return MassTracker(interrupts=interrupts, component="rho")


def _gamma(factor: float, *, omega: float, rho0: float, b: float = 2.0) -> float:
    """`factor` times the threshold of the flat state, rounded to 4 digits."""
    threshold = OrderParameterPDE(gamma=0, omega=omega, b=b).threshold(rho0)
    return round(factor * threshold, 4)


register_scene(
    OrderParameterScene(
        name="ta-stripes",
        figure="TA97",
        shows="standing rolls 5 % above threshold",
        description=(
            "standing rolls (stripes of Re psi) 5 % above threshold (omega 3, rho0 "
            "0.5, kappa = alpha rho0 / beta = 0.5); 36^2 at dx pi/3 holds six "
            "wavelengths"
        ),
        gamma=_gamma(1.05, omega=3.0, rho0=0.5),
        omega=3.0,
        alpha=0.1,
        beta=0.1,
        rho0=0.5,
        steps=300,
        size=36,
        expected="stripes",
        trackers=("pattern",),
    )
)
register_scene(
    OrderParameterScene(
        name="ta-squares",
        figure="TA97",
        shows="squares 2 % above threshold at kappa 1.2",
        description=(
            "squares 2 % above threshold at kappa 1.2 (omega 3, rho0 0.5) from noise "
            "on 36^2, by t = 500; seeds 0, 2 and 3 give squares, 1 and 4 mixed states "
            "of several orientations, as larger grids do"
        ),
        gamma=_gamma(1.02, omega=3.0, rho0=0.5),
        omega=3.0,
        alpha=0.24,
        beta=0.1,
        rho0=0.5,
        steps=600,
        size=36,
        seed=2,
        expected="squares",
        trackers=("pattern",),
    )
)
register_scene(
    OrderParameterScene(
        name="ta-oscillon",
        figure="TA97",
        shows="a stationary oscillon 8 % below threshold",
        description=(
            "a stationary oscillon 8 % below threshold (omega 2, rho0 1, kappa 5: "
            "subcritical) grown from a bump of Re psi; the grains leave it and rho "
            "drops to about 0 under it; at beta 0.1 instead of 0.5 oscillons grow or "
            "decay; 48^2 at dx 1"
        ),
        gamma=_gamma(0.92, omega=2.0, rho0=1.0),
        omega=2.0,
        alpha=2.5,
        beta=0.5,
        rho0=1.0,
        steps=500,
        size=48,
        spacing=1.0,
        dt=0.04,
        expected="localized",
        trackers=("pattern",),
        initial=AmplitudeBump(amplitude=1.5, width=2.0),
    )
)
