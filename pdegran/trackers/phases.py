"""Keep the phases of a periodic pattern in separate storages."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from pde import FieldCollection, MemoryStorage
from pde.trackers.base import TrackerBase

from ..analysis import pattern_field
from ..models.base import counts_collisions, step_index
from .interrupts import BurstInterrupts

if TYPE_CHECKING:
    from collections.abc import Sequence

    from pde.fields.base import FieldBase
    from pde.storage.base import StorageBase
    from pde.trackers.interrupts import InterruptData


def subharmonic_phases(state: FieldBase, period: int = 2) -> list[FieldBase]:
    """The layer's surface in each phase of the drive, for a continuous-time state.

    A :class:`~pde.FieldCollection` is the amplitude of a subharmonic oscillation whose
    first field is the real part (as for :class:`~pdegran.OrderParameterPDE`): the
    surface is +Re psi at even periods of the drive and -Re psi at odd ones. A scalar
    field is a pattern that does not oscillate with the drive (e.g. py-pde's
    :class:`~pde.SwiftHohenbergPDE`): every phase shows it.

    Args:
        state (:class:`~pde.fields.base.FieldBase`): The state at one time
        period (int): Number of phases

    Returns:
        list: one scalar field per phase
    """
    if not isinstance(state, FieldCollection):
        return [state] * period
    if period != 2:
        msg = f"A subharmonic amplitude has two phases (+Re psi, -Re psi), not {period}"
        raise ValueError(msg)
    surface = pattern_field(state)
    label = surface.label or "Re psi"
    return [surface.copy(label=f"+{label}"), (-surface).copy(label=f"-{label}")]


class PhaseSnapshotTracker(TrackerBase):
    """Store each phase of a periodic pattern in its own storage.

    A map model's f/2 pattern alternates between two configurations (for hexagons: the
    peak phase after the high-mobility step and the cellular phase after the
    low-mobility one). In runs of the map solver the tracker keeps, at each interrupt
    t, the states at t, t + 1, ..., t + period - 1, and files the state at step n into
    ``storages[n % period]``, so a movie of one storage shows one phase and does not
    flicker. A run that ends within a burst leaves the later phases one frame short.

    In runs of py-pde's own solvers (continuous time) one state holds every phase
    (:func:`subharmonic_phases`): at each interrupt t, +Re psi goes to ``storages[0]``
    and -Re psi to ``storages[1]`` for the order-parameter model, and a scalar pattern
    that does not oscillate goes to every storage.
    """

    name = "phases"

    def __init__(
        self,
        interrupts: InterruptData = 1,
        *,
        storages: Sequence[StorageBase] | None = None,
        period: int = 2,
    ):
        """
        Args:
            interrupts: When to take snapshots, as for py-pde's trackers
            storages (sequence of :class:`~pde.storage.base.StorageBase`): One storage
                per phase (any py-pde storage, e.g. two :class:`~pde.FileStorage`);
                new :class:`~pde.MemoryStorage` objects by default
            period (int): Number of phases (2 for f/2 patterns)
        """
        if int(period) != period or period < 1:
            msg = f"period must be a positive integer, not {period!r}"
            raise ValueError(msg)
        self._bursts = BurstInterrupts(interrupts, period)
        super().__init__(interrupts=self._bursts)
        if storages is None:
            storages = [MemoryStorage() for _ in range(period)]
        if len(storages) != period:
            msg = f"Give one storage per phase ({period}), not {len(storages)}"
            raise ValueError(msg)
        self.period = period
        self.storages = list(storages)
        self._collisions = True

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Open the storages for writing; bursts of steps only for map models."""
        self._collisions = counts_collisions(info)
        # set on the interrupts in use (a checkpoint may have wrapped them)
        self._bursts.length = self.period if self._collisions else 1
        examples = [field] * self.period if self._collisions else self._phases(field)
        for storage, example in zip(self.storages, examples, strict=True):
            storage.start_writing(example, info)
        return super().initialize(field, info)

    def _phases(self, field: FieldBase) -> list[FieldBase]:
        """The phases of a continuous-time state."""
        return subharmonic_phases(field, self.period)

    def checkpoint_state(self) -> dict[str, Any]:
        """Nothing beyond the storages, which a checkpoint saves itself."""
        return {}

    def restore_state(self, state: dict[str, Any]) -> None:
        """Nothing to restore beyond the storages."""

    def handle(self, field: FieldBase, t: float) -> None:
        """File the state by the phase of its step, or each phase of the state."""
        if self._collisions:
            self.storages[step_index(t) % self.period].append(field, t)
            return
        for storage, phase in zip(self.storages, self._phases(field), strict=True):
            storage.append(phase, t)

    def finalize(self, info: dict | None = None) -> None:
        """Close the storages."""
        super().finalize(info)
        for storage in self.storages:
            storage.end_writing()
