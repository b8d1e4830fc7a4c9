"""Reading back what a scene run wrote, for the run tests."""

from __future__ import annotations

import json

import numpy as np
import pde

from pdegran.runs.directory import SUMMARY


def results(out) -> tuple[np.ndarray, np.ndarray, dict]:
    """The stored times and frames, and the summary without what depends on the
    clock (its run time and py-pde's split of it)."""
    with pde.FileStorage(out / "trajectory.h5", write_mode="read_only") as stored:
        times, data = np.array(stored.times), np.array(stored.data)
    summary = json.loads((out / SUMMARY).read_text())
    summary.pop("runtime_s")
    summary.pop("profiler")
    return times, data, summary
