"""One collision condition of the layer with the plate."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ...core.validation import positive_count
from ..base import MapCondition
from .diffusion.base import method_class
from .disc import check_disc_kind


@dataclass(frozen=True)
class GranularCondition(MapCondition):
    """Parameters of one step of the map: how hard and how mobile the collision is.

    Alternating two conditions gives the paper's hexagons (its Fig. 5 caption lists
    alpha, epsilon, R and D t_d per condition). Fields left at `None` are taken from the
    :class:`~pdegran.GranularPDE` the condition belongs to.
    """

    alpha: float
    """float: transfer strength, acting like the collision velocity (> 0)"""
    epsilon: float
    """float: mobility exponent; < 0 mobile (squares), > 0 immobile (stripes)"""
    radius: float | None = None
    """float: radius R of the interaction region, in the grid's length units"""
    diffusion: float | None = None
    """float: D t_d of the diffusion stage (>= 0)"""
    c: float | None = None
    """float: strength of the quadratic term of G(x) = x + c x^2 (>= 0)"""
    disc: str | None = None
    """str: discretization of the interaction disc, "lattice" or "area" (see
    :mod:`~pdegran.models.granular.disc`)"""
    diffusion_method: str | None = None
    """str: how the diffusion stage is solved (see :class:`~pdegran.GranularPDE`)"""
    diffusion_steps: int | None = None
    """int: substeps of the diffusion stage, for py-pde's solvers (>= 1)"""

    bounds: ClassVar[dict[str, dict[str, Any]]] = {
        "alpha": {"minimum": 0.0, "strict": True},
        "epsilon": {},
        "radius": {"minimum": 0.0, "strict": True},
        "diffusion": {"minimum": 0.0},
        "c": {"minimum": 0.0},
    }

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.disc is not None:
            check_disc_kind(self.disc)
        if self.diffusion_method is not None:
            method_class(self.diffusion_method)
        if self.diffusion_steps is not None:
            steps = positive_count(self.diffusion_steps, "diffusion_steps")
            object.__setattr__(self, "diffusion_steps", steps)


Condition = GranularCondition
"""The name of :class:`GranularCondition` in pdegran 0.1 and 0.2."""
