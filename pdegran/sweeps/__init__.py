"""Phase diagrams from ramps in alpha, up and down, for each epsilon (Fig. 4).

========================= ==============================================================
module                    what it holds
========================= ==============================================================
``spec``                  :class:`SweepSpec` (grids, model, protocol), the ranges
``point``                 :func:`run_point` (one point from a state) and the ramp task
``transitions``           :func:`find_transitions` on point records
``ensemble``              the kinds' probabilities over noise realizations
                          (:func:`ensemble_points`, :func:`wilson_interval`,
                          :func:`ensemble_transitions`)
``store``                 the output directory (atomic files, resume, CSV tables)
``plot``                  :func:`phase_diagram` in the style of Fig. 4
``sweep``                 :func:`run_sweep` on Dask, dense or refined (the onset
                          from noise by bisection)
``tasks``                 the resumable task store and driver of the sweeps and the
                          studies (:class:`TaskStore`, :func:`drive`), the cluster
                          (:func:`local_cluster`, :func:`connect`)
========================= ==============================================================

The sweeps sit on the public API (:class:`~pdegran.GranularPDE`,
:func:`~pdegran.initial_state`, the trackers, :mod:`pdegran.analysis`); nothing below
imports them.
"""

from __future__ import annotations

from .ensemble import (
    EnsemblePoint,
    EnsembleTransition,
    ensemble_points,
    ensemble_transitions,
    wilson_interval,
)
from .plot import phase_diagram
from .point import ramp_point, run_point
from .spec import SweepSpec, alpha_range, epsilon_range
from .store import SweepDirectoryError, SweepStore
from .sweep import SweepResult, run_sweep
from .tasks import (
    PREVIOUS,
    Chain,
    ClusterError,
    Run,
    Task,
    TaskResult,
    TaskStore,
    connect,
    drive,
    local_cluster,
    run_task,
    single,
)
from .transitions import Transition, find_transitions

__all__ = [
    "PREVIOUS",
    "Chain",
    "ClusterError",
    "EnsemblePoint",
    "EnsembleTransition",
    "Run",
    "SweepDirectoryError",
    "SweepResult",
    "SweepSpec",
    "SweepStore",
    "Task",
    "TaskResult",
    "TaskStore",
    "Transition",
    "alpha_range",
    "connect",
    "drive",
    "ensemble_points",
    "ensemble_transitions",
    "epsilon_range",
    "find_transitions",
    "local_cluster",
    "phase_diagram",
    "ramp_point",
    "run_point",
    "run_sweep",
    "run_task",
    "single",
    "wilson_interval",
]
