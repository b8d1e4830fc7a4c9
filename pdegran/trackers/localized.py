"""Follow a localized structure: its oscillons, coverage and period over a run.

:class:`LocalizedStructureTracker` (name ``localized_structure``) takes a
:func:`~pdegran.analysis.census` of the oscillons of two consecutive steps at each
interrupt and stops a run whose structure decayed or invaded the domain;
:meth:`~LocalizedStructureTracker.outcome` then says what the seed became:

============= ====================================================================
outcome       meaning
============= ====================================================================
``decayed``   no excitation left above the floor of ``find_oscillons``
``invaded``   the pattern covers at least half the domain (``classify``'s coverage)
``unsettled`` localized at the end, but its number of oscillons or its arrangement
              changed over the second half of the run, or it is not of period 2
``drifted``   localized, steady and of period 2, but its centre moved by more than
              :data:`DRIFT_RADII` oscillon radii over the second half of the run
``localized`` localized, steady, of period 2 and in place: ``count`` oscillons in
              the ``arrangement`` of :attr:`~pdegran.analysis.Oscillons.arrangement`
============= ====================================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pde
from pde.trackers.base import FinishedSimulation, TrackerBase

from ..analysis import LOCALIZED_COVERAGE, census, classify, period, structure_centre
from ..core.validation import check_finite_values, container_of_run
from .base import TrackedSeries
from .interrupts import BurstInterrupts

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData

BURST = 4
"""int: consecutive states taken at each check: the census uses the first two, the
period (1, 2 or 4) all four"""

DRIFT_RADII = 1.0
"""float: a steady structure drifted when its centre moved by more than this many
mean equivalent radii of its oscillons over the second half of a run. Settled
structures jitter by about a tenth of a radius (the weighted centres shift with the
discretisation), while a drift at a rate v moves them by v times half the steps."""

PERIOD_RTOL = 0.25
"""float: tolerance of :func:`~pdegran.analysis.period`. Localized structures jitter
more than domain-filling patterns (0.1 to 4 %): the mobility depends on the ranks of
the densities, so a shift of a steep flank by a fraction of a cell changes values
there by a lot. A settled oscillon chain at epsilon = -3 changes over two steps by 5
to 19 % of its change per step (maximum norm) while its peak heights vary by 1 to
2 %; a quarter keeps it period 2 and is far below the change of a state that does not
repeat after two steps (about its change per step)."""

INVASION_CHECKS = 2
"""int: a run stops as invaded after this many consecutive censuses that found the
pattern covering half the domain: a broad transient (a seed that spreads before it
decays) may cover it once"""

OUTCOMES = ("decayed", "invaded", "unsettled", "drifted", "localized")
"""tuple: the outcomes of a trial, from the least to the most localized"""


@dataclass(frozen=True)
class Outcome:
    """What a seed became (see the module's table of outcomes)."""

    kind: str
    """str: one of :data:`OUTCOMES`"""
    count: int
    """int: number of oscillons at the last check"""
    arrangement: str
    """str: their arrangement (:attr:`~pdegran.analysis.Oscillons.arrangement`)"""
    period: int | None
    """int: temporal period at the last check (1, 2, 4 or None)"""
    coverage: float
    """float: area fraction the pattern covers at the last check"""
    drift: float
    """float: distance the centre moved over the second half, in mean radii"""
    time: float
    """float: time of the last check"""


class LocalizedStructureTracker(TrackedSeries, TrackerBase):
    """Follow a localized structure: its oscillons, coverage and period over time.

    At each interrupt t the tracker takes the states at t, ..., t + 3, counts the
    oscillons of t and t + 1 with :func:`census`, measures the coverage of the state
    at t (:func:`~pdegran.analysis.classify`) and the period of the four states
    (:func:`~pdegran.analysis.period`). With `stop` it ends the run once the
    structure decayed (no oscillon left) or invaded the domain (coverage at least
    :data:`~pdegran.analysis.LOCALIZED_COVERAGE` at :data:`INVASION_CHECKS`
    censuses in a row). :meth:`outcome` says what the seed became; ``states``
    keeps the two states of the last census. A seed is rarely a pattern (by the
    measure of ``classify`` a broad bump covers the whole domain), so start the
    interrupts after it, e.g. ``pde.ConstantInterrupts(100, t_start=100)``.
    """

    name = "localized_structure"

    def __init__(
        self,
        interrupts: InterruptData = 100,
        *,
        stop: bool = True,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts (:class:`~pde.trackers.interrupts.InterruptsBase` or float):
                When to take a census, as for py-pde's trackers
            stop (bool): Whether to stop the run once the structure decayed or
                invaded the domain
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=BurstInterrupts(interrupts, BURST))
        self.stop = stop
        self.filename = filename
        self.states: list[pde.ScalarField] = []

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Start a new series; in a container, look inside it."""
        self._clear_series()
        self._burst: list[pde.ScalarField] = []
        self.states = []
        self.inside = container_of_run(info, field.grid)
        return super().initialize(field, info)

    def handle(self, field: FieldBase, t: float) -> None:
        """Collect the burst, then take the census."""
        check_finite_values(field.data, f"The state at t={t:g}")  # now, not later
        if not self._burst:
            self._burst_time = t
        self._burst.append(field.copy())
        if len(self._burst) < BURST:
            return
        burst, self._burst = self._burst, []
        inside = getattr(self, "inside", None)
        found = census(burst[0], burst[1], inside=inside)
        self._box = found.box
        coverage = classify(burst[0], inside=inside).coverage if found.count else 0.0
        found_period = period(burst, rtol=PERIOD_RTOL)
        centre = structure_centre(found) if found.count else np.full(2, np.nan)
        self.states = burst[:2]
        self._record(
            self._burst_time,
            count=found.count,
            first=int(np.sum(found.phases > 0)),
            arrangement=found.arrangement,
            coverage=coverage,
            period=-1 if found_period is None else found_period,
            centre_x=float(centre[0]),
            centre_y=float(centre[1]),
            radius=float(found.radii.mean()) if found.count else math.nan,
            amplitude=float(np.ptp(burst[0].data)) / 2,
        )
        if not self.stop:
            return
        if found.count == 0:
            msg = "The structure decayed"
            raise FinishedSimulation(msg)
        recent = self._columns["coverage"][-INVASION_CHECKS:]
        if len(recent) == INVASION_CHECKS and min(recent) >= LOCALIZED_COVERAGE:
            msg = "The structure invaded the domain"
            raise FinishedSimulation(msg)

    def outcome(self) -> Outcome:
        """What the seed became, judged from the recorded censuses.

        The last check decides decay and invasion; otherwise the checks of the second
        half of the run (times at least half the last one) decide whether the
        structure is steady (the same number of oscillons and arrangement throughout,
        period 2 at the end) and in place (its centre moved by at most
        :data:`DRIFT_RADII` radii).

        Returns:
            :class:`Outcome`
        """
        data = self._columns
        if not data["time"]:
            msg = "No census was taken (run the tracker first)"
            raise RuntimeError(msg)
        last = len(data["time"]) - 1
        times = np.array(data["time"])
        late = np.flatnonzero(times >= times[-1] / 2)
        drift = 0.0
        if data["count"][last] == 0:
            kind = "decayed"
        elif data["coverage"][last] >= LOCALIZED_COVERAGE:
            kind = "invaded"
        else:
            steady = all(data["count"][i] == data["count"][last] for i in late) and all(
                data["arrangement"][i] == data["arrangement"][last] for i in late
            )
            drift = self._drift(late[0], last)
            if not steady or data["period"][last] != 2:
                kind = "unsettled"
            elif drift > DRIFT_RADII:
                kind = "drifted"
            else:
                kind = "localized"
        found_period = data["period"][last]
        return Outcome(
            kind=kind,
            count=int(data["count"][last]),
            arrangement=str(data["arrangement"][last]),
            period=None if found_period == -1 else int(found_period),
            coverage=float(data["coverage"][last]),
            drift=float(drift),
            time=float(times[-1]),
        )

    def _drift(self, start: int, end: int) -> float:
        """Distance between the centres of two checks, in mean radii at the end."""
        data = self._columns
        box = self._box
        a = np.array([data["centre_x"][start], data["centre_y"][start]])
        b = np.array([data["centre_x"][end], data["centre_y"][end]])
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            return math.inf
        d = b - a
        d -= box * np.round(d / box)
        return float(np.hypot(*d) / data["radius"][end])


__all__ = [
    "BURST",
    "DRIFT_RADII",
    "INVASION_CHECKS",
    "OUTCOMES",
    "PERIOD_RTOL",
    "LocalizedStructureTracker",
    "Outcome",
]
