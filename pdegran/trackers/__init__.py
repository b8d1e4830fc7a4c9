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
========================= ======================= ====================================

They live inside the package because a top-level package named ``trackers`` would
clash with an unrelated library of that name on PyPI.
"""

from __future__ import annotations

from ._series import read_tracker_data
from .interrupts import BurstInterrupts
from .localized import LocalizedStructureTracker
from .mass import MassTracker
from .mobility import MobilityTracker
from .pattern import PatternTracker
from .periodic import PeriodicStateTracker
from .phases import PhaseSnapshotTracker

__all__ = [
    "BurstInterrupts",
    "LocalizedStructureTracker",
    "MassTracker",
    "MobilityTracker",
    "PatternTracker",
    "PeriodicStateTracker",
    "PhaseSnapshotTracker",
    "read_tracker_data",
]
