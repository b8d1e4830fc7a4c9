"""The fraction of sites whose grains all leave (Case 2) over time."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import ConstantInterrupts

from ..core.validation import check_grid
from ..models.base import step_index
from ..models.granular import Condition, GranularPDE, TransferStage
from ..models.granular.functions import paper_mobility, paper_slope
from ..models.granular.model import function_name
from .base import TrackedSeries

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData

PAPER_FUNCTIONS = (function_name(paper_slope), function_name(paper_mobility))


class MobilityTracker(TrackedSeries, TrackerBase):
    """Fraction of sites in Case 2 in the step that starts at each interrupt.

    The paper reports more than 85% for squares and less than 80% for stripes. The
    model comes from `eq`, or, when the tracker is created by name (``"mobility"``),
    from the parameters the map solver puts in its info. Measured at every collision
    with the model of the run (no `eq`), the fraction is the one the map solver
    reports for the step it takes next, so the step's first stage is not computed a
    second time; otherwise the tracker applies the first stage itself.
    """

    name = "mobility"

    def __init__(
        self,
        interrupts: InterruptData = 1,
        *,
        eq: GranularPDE | None = None,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to measure, as for py-pde's trackers
            eq (:class:`~pdegran.GranularPDE`, optional): The model; taken from the
                solver's info if omitted
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=interrupts)
        self.eq = eq
        self.filename = filename

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Build the transfer stage of each condition for the field's grid."""
        self._clear_series()
        dx = check_grid(field.grid)
        conditions, slope, mobility = self._model(info)
        shape, dtype = field.grid.shape, field.data.dtype
        functions = {"slope": slope, "mobility": mobility}
        self._stages = [
            TransferStage(shape, dx, cond, dtype=dtype, **functions)
            for cond in conditions
        ]
        self._out = np.empty(shape, dtype)
        # reuse the solver's count where its next step is the one measured
        every_step = _every_collision(self.interrupt)
        self._solver = (
            (info or {}).get("solver") if self.eq is None and every_step else None
        )
        self._t_end = (info or {}).get("controller", {}).get("t_end")
        self._waiting: tuple[float, int] | None = None  # (time, solver steps then)
        return super().initialize(field, info)

    def _model(self, info: dict | None) -> tuple[list[Condition], object, object]:
        """The conditions and functions, from `eq` or from the solver's info."""
        if self.eq is not None:
            if not isinstance(self.eq, GranularPDE):
                msg = (
                    "MobilityTracker measures the Case-2 fraction of the Ko-Jeong-Moon "
                    f"map (GranularPDE); it has no meaning for {self.eq!r}"
                )
                raise ValueError(msg)
            return list(self.eq.conditions), self.eq.slope, self.eq.mobility
        solver = (info or {}).get("solver", {})
        model = solver.get("model")
        if model is None or "mobility" not in model:
            name = solver.get("pde_class", "this run's model")
            msg = (
                "MobilityTracker needs the model of the Ko-Jeong-Moon map: the Case-2 "
                f"fraction has no meaning for {name}; run GranularPDE with the "
                "'granular' solver or pass eq=GranularPDE(...)"
            )
            raise ValueError(msg)
        if (model["slope"], model["mobility"]) != PAPER_FUNCTIONS:
            msg = "The model uses custom functions: pass eq= to MobilityTracker"
            raise ValueError(msg)
        conditions = [Condition(**cond) for cond in model["conditions"]]
        return conditions, paper_slope, paper_mobility

    def handle(self, field: FieldBase, t: float) -> None:
        """Record the Case-2 fraction of the next step."""
        self._record_waiting()
        if self._solver is not None and self._t_end is not None and t < self._t_end:
            self._waiting = (t, self._solver.get("steps", 0))  # the solver will say
            self._field = field  # measured if the run ends before the step
        else:
            self._measure(field, t)

    def _measure(self, field: FieldBase, t: float) -> None:
        """Apply the first stage to `field` and record its Case-2 fraction at `t`."""
        stage = self._stages[step_index(t) % len(self._stages)]
        fraction = stage(field.data, self._out) / field.data.size
        self._record(t, case2_fraction=fraction)

    def _record_waiting(self) -> None:
        """Record the fraction of the step waited for: the solver's, if it took just
        that step since, or measured on the state, if it took none (the run ended)."""
        if self._waiting is None:
            return
        t, steps = self._waiting
        self._waiting = None
        taken = self._solver.get("steps", 0) - steps
        if taken == 1:
            self._record(t, case2_fraction=self._solver["case2_fraction"])
        elif taken == 0:
            self._measure(self._field, t)

    def checkpoint_state(self) -> dict[str, Any]:
        """The series, and the time whose fraction the solver reports next."""
        return super().checkpoint_state() | {"waiting": self._waiting}

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue the series (the solver's counters are restored with it)."""
        super().restore_state(state)
        waiting = state.get("waiting")
        self._waiting = None if waiting is None else (waiting[0], int(waiting[1]))

    def finalize(self, info: dict | None = None) -> None:
        """Record what is still waited for, then write the file, if any."""
        self._record_waiting()
        super().finalize(info)


def _every_collision(interrupt) -> bool:
    """Whether `interrupt` (possibly recorded by a checkpoint) comes at every step."""
    interrupt = getattr(interrupt, "interrupts", interrupt)  # RecordedInterrupts
    return isinstance(interrupt, ConstantInterrupts) and interrupt.dt == 1
