"""Classify the pattern over time."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

from pde.trackers.base import FinishedSimulation, TrackerBase

from ..analysis import PatternClass, classify
from ..core.validation import container_of_run
from .base import TrackedSeries

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData


class PatternTracker(TrackedSeries, TrackerBase):
    """A time series of :func:`~pdegran.analysis.classify` results.

    Records the kind and the numbers behind it (wavelength, amplitude, psi4, psi6,
    stripe coherence, coverage, spot sign) at each interrupt; optionally stops the run
    once the kind has been the same for `stop_after` checks in a row.
    """

    name = "pattern"

    def __init__(
        self,
        interrupts: InterruptData = 10,
        *,
        stop_after: int | None = None,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to classify, as for py-pde's trackers
            stop_after (int, optional): Stop once this many consecutive checks gave
                the same kind (other than "flat")
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=interrupts)
        if stop_after is not None and (int(stop_after) != stop_after or stop_after < 1):
            msg = f"stop_after must be a positive integer, not {stop_after!r}"
            raise ValueError(msg)
        self.stop_after = stop_after
        self.filename = filename
        self.results: list[PatternClass] = []

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Start a new series; in a container, classify inside it."""
        self._clear_series()
        self.results = []
        self.inside = container_of_run(info, field.grid)
        return super().initialize(field, info)

    @property
    def kinds(self) -> list[str]:
        """list: the kind found at each check"""
        return [result.kind for result in self.results]

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue a saved series; the results are rebuilt from it."""
        super().restore_state(state)
        names = [f.name for f in dataclasses.fields(PatternClass)]
        columns = self._columns
        self.results = [
            PatternClass(**{name: columns[name][i] for name in names})
            for i in range(len(columns["time"]))
        ]

    def handle(self, field: FieldBase, t: float) -> None:
        """Classify the state and stop once the kind is stable, if asked to."""
        result = classify(field, inside=getattr(self, "inside", None))
        self.results.append(result)
        self._record(t, **dataclasses.asdict(result))
        if self.stop_after and len(self.results) >= self.stop_after:
            recent = set(self.kinds[-self.stop_after :])
            if len(recent) == 1 and result.kind != "flat":
                msg = f"Pattern '{result.kind}' stable for {self.stop_after} checks"
                raise FinishedSimulation(msg)
