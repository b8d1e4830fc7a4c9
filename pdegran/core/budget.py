"""A time budget for writes that make a run durable (frames, checkpoints).

A write that keeps a killed run's results costs about the same however much the run
computed since the last one; on a small grid it can cost more than the steps between
two frames. :class:`WriteBudget` lets such writes wait until the run has spent enough
time since the last one that the write takes at most a given share of the time, so a
kill loses at most about ``cost / share`` seconds of computing (which a resumed run
redoes), and a large grid, where steps take longer than writes, still writes at every
chance.
"""

from __future__ import annotations

import contextlib
import time
from typing import TYPE_CHECKING

from .validation import check_finite_number

if TYPE_CHECKING:
    from collections.abc import Iterator


class WriteBudget:
    """When a durable write is due, so that writes take at most `share` of the time.

    Example:
        .. code-block:: python

            budget = WriteBudget(0.1)
            if budget.due():
                with budget.spending():
                    write()
    """

    def __init__(self, share: float | None = None):
        """
        Args:
            share (float): Largest share of the time spent writing, in (0, 1]; None
                writes at every chance
        """
        if share is not None:
            share = check_finite_number(share, "The share of time spent writing")
            if not 0 < share <= 1:
                msg = f"The share of time spent writing must be in (0, 1], not {share}"
                raise ValueError(msg)
        self.share = share
        self._cost = 0.0  # of the last write
        self._last: float | None = None  # when the last write ended

    def due(self) -> bool:
        """bool: whether enough time has passed since the last write"""
        if self.share is None or self._last is None:
            return True
        return time.perf_counter() - self._last >= self._cost / self.share

    @contextlib.contextmanager
    def spending(self) -> Iterator[None]:
        """Measure a write, which the next :meth:`due` accounts for."""
        start = time.perf_counter()
        yield
        self._last = time.perf_counter()
        self._cost = self._last - start


__all__ = ["WriteBudget"]
