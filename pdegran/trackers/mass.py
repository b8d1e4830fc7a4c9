"""Record the total mass and stop when it drifts."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from pde import FieldCollection
from pde.trackers.trackers import MaterialConservationTracker

from .base import TrackedSeries

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData

MASS_LABEL = "rho"
"""str: the label of the conserved field of a :class:`~pde.FieldCollection` (the mass of
:class:`~pdegran.OrderParameterPDE`), taken when no component is named"""


class MassTracker(TrackedSeries, MaterialConservationTracker):
    """Total mass and its relative drift over time; stops past a tolerance.

    Builds on py-pde's :class:`~pde.trackers.MaterialConservationTracker` (same test,
    tighter defaults suited to a map that conserves mass to round-off) and records
    ``mass`` (the integral of the density) and ``drift`` = (mass - mass_0) / mass_0.
    The density is the state itself or, of a :class:`~pde.FieldCollection`, one of its
    fields (by default the one labelled "rho"). Models that conserve nothing (the
    continuum coupled map) can be followed with ``stop=False``.
    """

    default_rtol: ClassVar[dict[np.dtype, float]] = {
        np.dtype(np.float64): 1e-10,
        np.dtype(np.float32): 1e-4,
    }
    """dict: the tolerance on the relative drift for each type of the density: a
    float32 map drifted by up to 3e-6 over 10^4 steps at the paper's settings"""

    name = "mass"

    def __init__(
        self,
        interrupts: InterruptData = 1,
        *,
        rtol: float | None = None,
        atol: float = 0.0,
        component: int | str | None = None,
        stop: bool = True,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to check, as for py-pde's trackers
            rtol (float, optional): Largest relative drift accepted; by default
                :attr:`default_rtol` of the density's type
            atol (float): Largest absolute drift accepted (in units of mass)
            component (int or str, optional): Index or label of the conserved field
                of a :class:`~pde.FieldCollection` (default: the field labelled "rho")
            stop (bool): Whether to stop the run past the tolerance, or only record
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=interrupts, atol=atol, rtol=rtol)
        self.component = component
        self.stop = stop
        self.filename = filename
        self._rtol = rtol

    def _density(self, field: FieldBase) -> FieldBase:
        """The conserved field of the state."""
        if not isinstance(field, FieldCollection):
            return field
        component = MASS_LABEL if self.component is None else self.component
        if isinstance(component, str) and component not in field.labels:
            msg = (
                f"MassTracker follows one field of a FieldCollection: pass component= "
                f"(an index or one of the labels {field.labels})"
            )
            raise ValueError(msg)
        return field[component]

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Remember the initial mass."""
        self._clear_series()
        density = self._density(field)
        self._initial_mass = density.integral
        if self._rtol is None:
            self.rtol = self.default_rtol.get(density.data.dtype, 1e-10)
        return super().initialize(density, info)

    def checkpoint_state(self) -> dict[str, Any]:
        """The series and the initial mass, which a resumed run keeps."""
        return super().checkpoint_state() | {
            "initial_mass": self._initial_mass,
            "reference": self._reference,
        }

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue the series, drift measured against the run's initial mass."""
        super().restore_state(state)
        self._initial_mass = state["initial_mass"]
        self._reference = state["reference"]

    def handle(self, field: FieldBase, t: float) -> None:
        """Record the mass and stop the run if it drifted too far."""
        density = self._density(field)
        mass = density.integral
        mass0 = self._initial_mass
        drift = (mass - mass0) / mass0 if mass0 else 0.0
        self._record(t, mass=mass, drift=drift)
        if not self.stop:
            return
        try:
            super().handle(density, t)
        except StopIteration:
            msg = (
                f"Mass is not conserved: relative drift {drift:.3g} at t={t:g} "
                f"(tolerance rtol={self.rtol:g}, atol={self.atol:g})"
            )
            raise StopIteration(msg) from None
