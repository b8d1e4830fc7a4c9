"""The temporal period of a sequence of consecutive states (1, 2 or 4, or others)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.validation import check_integer

STATIC_ATOL = 1e-9
"""float: A sequence is static (period 1) when its change per step is below this
fraction of its magnitude: six decades above double-precision round-off accumulated
over many steps, and far below any change a pattern makes."""


def period(
    states: Sequence, *, rtol: float = 0.1, periods: Sequence[int] = (1, 2, 4)
) -> int | None:
    r"""Temporal period of a sequence of consecutive states.

    With states :math:`s_0, \dots, s_{m-1}` at consecutive steps and
    :math:`\Delta_p(n) = \max|s_{n+p} - s_n|`, the period is the smallest
    :math:`p` among `periods` (1, 2 and 4 by default) for which
    :math:`\max_n \Delta_p(n) \le \mathrm{rtol} \max_n \Delta_1(n)`, both maxima
    taken over the last window :math:`n = m-2p, \dots, m-1-p` (p comparisons, one per
    phase of the cycle; fewer if the sequence is shorter). Since :math:`\Delta_1`
    cannot be small against itself, p = 1 is returned when the sequence is static: the
    change per step is below :data:`STATIC_ATOL` times the largest magnitude.

    Args:
        states (sequence of :class:`~pde.fields.ScalarField` or arrays):
            At least two states at consecutive steps
        rtol (float):
            Largest change over one period relative to the change per step
        periods (sequence of int):
            The periods to try, each >= 1 (a cycle of three conditions may give
            3 or 6)

    Returns:
        int or None: the period (one of `periods`), or None if none fits
    """
    candidates = sorted({check_integer(p, "a period", minimum=1) for p in periods})
    data = [np.asarray(getattr(s, "data", s), dtype=float) for s in states]
    if len(data) < 2:
        msg = f"Need at least two states, got {len(data)}"
        raise ValueError(msg)
    if any(d.shape != data[0].shape for d in data):
        msg = "All states must have the same shape"
        raise ValueError(msg)
    if not all(np.all(np.isfinite(d)) for d in data):
        msg = "States contain non-finite values"
        raise ValueError(msg)
    m = len(data)
    scale = max(float(np.abs(d).max()) for d in data[-2:])

    def change(p: int, window: range) -> float:
        return max(float(np.abs(data[n + p] - data[n]).max()) for n in window)

    static = change(1, range(m - 2, m - 1)) <= STATIC_ATOL * scale
    if static and 1 in candidates:
        return 1
    for p in candidates:
        if p == 1:
            continue
        if m < p + 1:
            break
        window = range(max(m - 2 * p, 0), m - p)
        if change(p, window) <= rtol * change(1, window):
            return p
    return None


__all__ = ["period"]
