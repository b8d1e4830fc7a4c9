"""Follow the kinks of an f/2 pattern: the fronts between domains of opposite phase."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from pde import ScalarField
from pde.trackers.base import TrackerBase

from ..analysis import find_fronts, pattern_field
from ..core.validation import check_finite_values
from ..models.base import counts_collisions
from .base import TrackedSeries
from .interrupts import BurstInterrupts

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData


class KinkTracker(TrackedSeries, TrackerBase):
    """Record where the kinks of an f/2 pattern are, and how wide, over time.

    At each interrupt t the tracker takes the states at t and t + 1 (two consecutive
    collisions) and finds the fronts between domains of opposite phase that cross the
    box perpendicular to `axis` (:func:`~pdegran.analysis.find_fronts`). It records, at
    time t, the number of fronts, their positions and widths (lists, in increasing
    order of position) and the pattern's amplitude. A front's velocity is the change
    of its position between records over the time between them.
    """

    name = "kink"

    def __init__(
        self,
        interrupts: InterruptData = 10,
        *,
        axis: int = 0,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to look, as for py-pde's trackers (each look takes the
                state then and one collision later)
            axis (int): The axis the fronts cross (they are lines of constant
                coordinate along it)
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        if axis not in (0, 1):
            msg = f"axis must be 0 or 1, not {axis!r}"
            raise ValueError(msg)
        super().__init__(interrupts=BurstInterrupts(interrupts, 2))
        self.axis = axis
        self.filename = filename
        self._first: np.ndarray | None = None  # the data of a pair's first state
        self._t_first = 0.0

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Start a new series (map models only: the phases are consecutive steps)."""
        if not counts_collisions(info):
            msg = "The kink tracker follows map models, whose steps are collisions"
            raise ValueError(msg)
        self._clear_series()
        self._first = None
        return super().initialize(field, info)

    def checkpoint_state(self) -> dict[str, Any]:
        """The series and the first state of a pair still waiting for its second."""
        return super().checkpoint_state() | {
            "first": self._first,
            "t_first": self._t_first,
        }

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue the series (and a pair half taken)."""
        super().restore_state(state)
        self._t_first = state["t_first"]
        self._first = None if state["first"] is None else np.array(state["first"])

    def handle(self, field: FieldBase, t: float) -> None:
        """Keep the first state of a pair; find the fronts at the second."""
        check_finite_values(field.data, f"The state at t={t:g}")  # now, not later
        state = pattern_field(field)
        if self._first is None:
            self._first, self._t_first = state.data.copy(), float(t)
            return
        first = ScalarField(state.grid, self._first)
        self._first = None
        fronts = find_fronts(first, state, axis=self.axis)
        self._record(
            self._t_first,
            count=fronts.count,
            positions=fronts.positions.tolist(),
            widths=fronts.widths.tolist(),
            amplitude=fronts.amplitude,
        )


__all__ = ["KinkTracker"]
