"""Stop once the state repeats with period 1, 2 or 4."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from pde import FieldCollection
from pde.trackers.base import FinishedSimulation, TrackerBase

from ..analysis import is_flat, pattern_field, period
from ..core.validation import check_finite_values, container_of_run
from ..models.base import counts_collisions
from .base import TrackedSeries
from .interrupts import BurstInterrupts

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData

BURST = 8
"""int: consecutive states taken at each check, enough for period 4 (two cycles)."""


class PeriodicStateTracker(TrackedSeries, TrackerBase):
    """Stop once the state is periodic in time, and record the period.

    For map models (runs of the map solver) the tracker takes, at each interrupt t, the
    states at t, ..., t + 7 and applies :func:`~pdegran.analysis.period`: the smallest
    p in 1, 2, 4 with max|s_{n+p} - s_n| <= rtol max|s_{n+1} - s_n|. f/2 patterns give
    p = 2; the slow drift of defects keeps them from being exact, hence a loose default
    `rtol`.

    For continuous-time models (py-pde's solvers) the states at t, ..., t + 7 (in the
    model's time) are compared: once the largest change per unit of time is below
    `static_rtol` times the state's magnitude the state is stationary, and the period
    recorded is that of the layer's motion in periods of the drive: 2 for the amplitude
    of a subharmonic oscillation (a :class:`~pde.FieldCollection`, as of the
    order-parameter model, whose surface is +Re psi and -Re psi in turn), 1 for a flat
    layer and for a scalar pattern that does not oscillate (e.g. Swift-Hohenberg).

    A flat state (as :func:`~pdegran.analysis.is_flat` decides) is not taken to be
    periodic unless `skip_flat` is False: near the onset of a pattern the growing (or
    decaying) critical mode of the noisy flat start changes little over a period, so
    the test above would stop the run before any pattern formed. A run that stays flat
    runs to its end.
    """

    name = "periodic_state"

    def __init__(
        self,
        interrupts: InterruptData = 50,
        *,
        rtol: float = 0.1,
        static_rtol: float = 1e-3,
        skip_flat: bool = True,
        stop: bool = True,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to start a check, as for py-pde's trackers
            rtol (float): Change over a period relative to the change per step (maps)
            static_rtol (float): Largest change per unit of time, relative to the
                state's magnitude, of a stationary state (continuous-time models)
            skip_flat (bool): Whether a check that ends in a flat state is skipped
            stop (bool): Whether to stop the run once a period is found
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=BurstInterrupts(interrupts, BURST))
        self.rtol = rtol
        self.static_rtol = static_rtol
        self.skip_flat = skip_flat
        self.stop = stop
        self.filename = filename
        self.period: int | None = None

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Start a new series."""
        self._clear_series()
        self._burst: list = []
        self._collisions = counts_collisions(info)
        self.period = None
        self.inside = container_of_run(info, field.grid)  # flat inside a container
        return super().initialize(field, info)

    def checkpoint_state(self) -> dict[str, Any]:
        """The series, the states of the current burst and the period found."""
        return super().checkpoint_state() | {
            "burst": list(self._burst),
            "period": self.period,
        }

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue the series and the current burst."""
        super().restore_state(state)
        self._burst = [data.copy() for data in state["burst"]]
        self.period = state["period"]

    def handle(self, field: FieldBase, t: float) -> None:
        """Collect the burst, then decide on the period."""
        check_finite_values(field.data, f"The state at t={t:g}")  # now, not later
        self._burst.append(field.data.copy())
        if len(self._burst) < BURST:
            return
        inside = getattr(self, "inside", None)
        if self.skip_flat and is_flat(pattern_field(field), inside=inside):
            self.period = None
        elif self._collisions:
            self.period = period(self._burst, rtol=self.rtol)
        else:
            self.period = self._continuous_period(field)
        self._burst = []
        self._record(t, period=-1 if self.period is None else self.period)
        if self.stop and self.period is not None:
            msg = f"State is periodic with period {self.period}"
            raise FinishedSimulation(msg)

    def _continuous_period(self, field: FieldBase) -> int | None:
        """The drive periods after which the layer repeats, if it is stationary."""
        scale = max(float(np.abs(data).max()) for data in self._burst)
        change = max(
            float(np.abs(new - old).max())
            for old, new in zip(self._burst, self._burst[1:], strict=False)
        )
        if change > self.static_rtol * scale:
            return None
        if not isinstance(field, FieldCollection):
            return 1
        # +Re psi and -Re psi differ unless the layer is flat
        surface = np.abs(pattern_field(field).data).max()
        return 2 if surface > self.static_rtol * scale else 1
