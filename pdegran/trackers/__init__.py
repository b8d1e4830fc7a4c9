"""py-pde trackers for granular patterns, registered by name on import.

========================= ======================= ====================================
class                     name                    what it does
========================= ======================= ====================================
PhaseSnapshotTracker      ``phases``              both phases of f/2 patterns
MassTracker               ``mass``                mass and its drift; stops past a bound
PatternTracker            ``pattern``             ``classify``'s kind over time
PeriodicStateTracker      ``periodic_state``      stops once periodic, with the period
MobilityTracker           ``mobility``            fraction of sites in Case 2
LocalizedStructureTracker ``localized_structure`` oscillons of a localized structure
KinkTracker               ``kink``                positions and widths of kinks
CheckpointTracker         ``checkpoint``          what a killed run needs to resume
========================= ======================= ====================================

Trackers that record a series of values derive from :class:`TrackedSeries`
(:mod:`~pdegran.trackers.base`) besides py-pde's
:class:`~pde.trackers.base.TrackerBase`: it gives them NumPy, dict and file access and
what a checkpoint saves of them.

They live inside the package because a top-level package named ``trackers`` would
clash with an unrelated library of that name on PyPI.
"""

from __future__ import annotations

from .base import TrackedSeries, read_tracker_data
from .checkpoint import Checkpoint, CheckpointTracker, read_checkpoint
from .interrupts import BurstInterrupts
from .kink import KinkTracker
from .localized import LocalizedStructureTracker
from .mass import MassTracker
from .mobility import MobilityTracker
from .pattern import PatternTracker
from .periodic import PeriodicStateTracker
from .phases import PhaseSnapshotTracker

__all__ = [
    "BurstInterrupts",
    "Checkpoint",
    "CheckpointTracker",
    "KinkTracker",
    "LocalizedStructureTracker",
    "MassTracker",
    "MobilityTracker",
    "PatternTracker",
    "PeriodicStateTracker",
    "PhaseSnapshotTracker",
    "TrackedSeries",
    "read_checkpoint",
    "read_tracker_data",
]
