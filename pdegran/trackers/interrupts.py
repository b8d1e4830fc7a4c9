"""Interrupts that follow each interrupt of another by consecutive steps."""

from __future__ import annotations

from pde.trackers.interrupts import InterruptData, InterruptsBase, parse_interrupt


class BurstInterrupts(InterruptsBase):
    """Each interrupt of `base` at t, followed by t + 1, ..., t + length - 1.

    Trackers that need consecutive states of a map (both phases of an f/2 pattern,
    or enough states to find a period) use it with any interval the user chose.
    """

    def __init__(self, base: InterruptData, length: int):
        """
        Args:
            base: Interrupts as py-pde accepts them (a number, a list of times, ...)
            length (int): Number of consecutive steps handled at each interrupt
        """
        if int(length) != length or length < 1:
            msg = f"length must be a positive integer, not {length!r}"
            raise ValueError(msg)
        self.base = parse_interrupt(base)
        self.length = int(length)
        self.dt = 1.0  # the spacing within a burst
        self.position = 0  # index within the current burst

    def __repr__(self) -> str:
        return f"{self.__class__.__name__}({self.base!r}, length={self.length})"

    def copy(self) -> BurstInterrupts:
        """A fresh copy, as py-pde copies interrupts for each run."""
        return self.__class__(self.base.copy(), self.length)

    def initialize(self, t: float) -> float:
        """The first time to handle."""
        self.position = 0
        return self.base.initialize(t)

    def next(self, t: float) -> float:
        """The time after `t`: the next step of the burst, or the next base time."""
        self.position += 1
        if self.position < self.length:
            return t + 1
        self.position = 0
        t_next = self.base.next(t)
        while t_next <= t:  # py-pde's interrupts may return t itself; bursts must not
            t_next = self.base.next(t)  # overlap, so skip to a later one
        return t_next
