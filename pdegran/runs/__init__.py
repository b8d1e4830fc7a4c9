"""Scene runs: an output directory with data, figures and a summary, resumable.

:func:`run_scene` (what ``pdegran run`` calls) runs a scene with durable frames
(:class:`~pdegran.DurableFileStorage`) and checkpoints
(:class:`~pdegran.trackers.CheckpointTracker`), so that a killed run continues exactly
where it stopped; :class:`RunDirectory` holds the rules of its output directory.
"""

from __future__ import annotations

from .directory import RunDirectory
from .runner import run_scene

__all__ = ["RunDirectory", "run_scene"]
