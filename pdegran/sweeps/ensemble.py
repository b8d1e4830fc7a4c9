"""Ensembles of noise realizations: the probability of each kind, with its interval.

A sweep of several realizations (``SweepSpec.realizations``) runs every ramp once per
realization. Here the records of all realizations are counted per (epsilon, alpha,
direction): how many realizations have a point there (``n``) and how many of them
found each kind, with the 95 % Wilson score interval of the probability, and for every
transition the alpha at which its probability crosses one half.

Two rules make the counts those of the phase diagram:

* **Up ramps:** every realization has an up point at every alpha, so ``n`` is the
  number of realizations; the flat points below the onset that a refined sweep's
  search skipped (assumed flat, and drawn flat) count as flat.
* **Down ramps** end at their first flat point, so below it a realization has no
  point: ``n`` counts the realizations whose down ramp reached the alpha. The
  probability that a down ramp is still patterned, used for the extinction's
  crossing of one half, is taken over all realizations instead (a ramp that ended
  above counts as flat there, as the phase diagram draws it).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .transitions import FLAT, find_transitions

if TYPE_CHECKING:
    from .spec import SweepSpec

Z95 = 1.959964
"""float: Phi^-1(0.975), the z of a two-sided 95 % interval"""


def wilson_interval(count: int, n: int, *, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a probability, without continuity correction.

    The interval of the probability p whose score ``(count/n - p) / sqrt(p (1 - p)
    / n)`` lies within ``±z``.

    Args:
        count (int): Successes (0 <= count <= n)
        n (int): Trials (>= 1)
        z (float): The normal quantile (default: 95 %, two-sided)

    Returns:
        tuple: the lower and upper bound, within [0, 1]
    """
    if n < 1 or not 0 <= count <= n:
        msg = f"a Wilson interval needs 0 <= count <= n and n >= 1, not {count}/{n}"
        raise ValueError(msg)
    p, z2 = count / n, z * z
    scale = 1 + z2 / n
    center = (p + z2 / (2 * n)) / scale
    half = z / scale * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    low = 0.0 if count == 0 else max(0.0, center - half)
    high = 1.0 if count == n else min(1.0, center + half)
    return low, high


@dataclass(frozen=True)
class EnsemblePoint:
    """The realizations at one (epsilon, alpha, direction) of a sweep."""

    epsilon: float
    """float: the point's epsilon"""
    alpha: float
    """float: the point's alpha"""
    direction: str
    """str: "up" or "down\""""
    n: int
    """int: the realizations with a point there"""
    counts: dict[str, int]
    """dict: the number of those realizations that found each kind"""
    realizations: int
    """int: the realizations of the sweep (n or more on a down ramp)"""

    def probability(self, kind: str) -> float:
        """The fraction of the realizations with a point here that found `kind`."""
        return self.counts.get(kind, 0) / self.n


def _realization(record: dict[str, Any]) -> int:
    """The realization of a record (a sweep of one realization records none)."""
    return record.get("realization", 0)


def ensemble_points(
    records: Iterable[dict[str, Any]], spec: SweepSpec
) -> list[EnsemblePoint]:
    """The points of a sweep's realizations counted per (epsilon, alpha, direction).

    Args:
        records (iterable of dict): The point records of all realizations
        spec (:class:`~pdegran.sweeps.SweepSpec`): The sweep's settings

    Returns:
        list of :class:`EnsemblePoint`: per epsilon, the up ramp by rising alpha and
        the down ramp by falling alpha, where at least one realization has a point
    """
    found: dict[tuple, str] = {}
    onsets: dict[tuple, float] = {}
    for record in records:
        eps, r, direction = record["epsilon"], _realization(record), record["direction"]
        found[eps, record["alpha"], direction, r] = record["kind"]
        if direction == "up" and record["kind"] != FLAT:
            onsets[eps, r] = min(onsets.get((eps, r), math.inf), record["alpha"])
    result = []
    for eps in spec.epsilons:
        for direction, alphas in (("up", spec.alphas), ("down", spec.alphas[::-1])):
            for alpha in alphas:
                counts: dict[str, int] = {}
                for r in range(spec.realizations):
                    kind = found.get((eps, alpha, direction, r))
                    if kind is None and direction == "up":
                        below = alpha < onsets.get((eps, r), math.inf)
                        kind = FLAT if below else None  # skipped by the search
                    if kind is not None:
                        counts[kind] = counts.get(kind, 0) + 1
                n = sum(counts.values())
                if n:
                    point = EnsemblePoint(
                        eps, alpha, direction, n, counts, spec.realizations
                    )
                    result.append(point)
    return result


def ensemble_kinds(points: Iterable[EnsemblePoint]) -> list[str]:
    """The kinds that occur: flat first, then the patterns alphabetically."""
    kinds = {kind for point in points for kind in point.counts}
    return sorted(kinds, key=lambda kind: (kind != FLAT, kind))


def ensemble_table(points: list[EnsemblePoint]) -> tuple[list[str], list[list]]:
    """The header and rows of ``ensemble.csv``: ``epsilon, alpha, direction, n``,
    then ``<kind>_count, <kind>_prob, <kind>_low, <kind>_high`` for every kind."""
    kinds = ensemble_kinds(points)
    header = ["epsilon", "alpha", "direction", "n"]
    header += [
        f"{kind}_{col}" for kind in kinds for col in ("count", "prob", "low", "high")
    ]
    rows = []
    for point in points:
        row = [point.epsilon, point.alpha, point.direction, point.n]
        for kind in kinds:
            count = point.counts.get(kind, 0)
            row += [count, count / point.n, *wilson_interval(count, point.n)]
        rows.append(row)
    return header, rows


@dataclass(frozen=True)
class EnsembleTransition:
    """A transition of an ensemble: where its realizations found it, and the alpha
    at which its probability crosses one half.

    The probability is, along the transition's ramp: for the ``onset``, that the up
    point is patterned; for the ``extinction``, that the down ramp is flat or has
    ended (over all realizations); for a change of kind ``ramp:A->B``, that the
    ramp's point is of kind B (changes into one kind share it). :attr:`alpha_half`
    interpolates linearly between the first two neighbouring points of the ramp (in
    the order it runs) where the probability goes from below one half to one half
    or more; the interval runs from the last point before them whose Wilson
    interval lies wholly below one half to the first point after them whose
    interval lies wholly above (a side is None
    where no such point lies within the range).
    """

    epsilon: float
    """float: the ramp's epsilon"""
    transition: str
    """str: as in :class:`~pdegran.sweeps.Transition`"""
    count: int
    """int: the realizations in which it was found within the range (both sides of
    its bracket known)"""
    alpha_low: float | None
    """float: the lowest lower side of the realizations' brackets (None: some
    realization's is open)"""
    alpha_high: float | None
    """float: the highest upper side of the realizations' brackets (None: some
    realization's is open)"""
    alpha_half: float | None
    """float: where the probability crosses one half (None: not within the range)"""
    alpha_half_low: float | None
    """float: the lower end of its interval"""
    alpha_half_high: float | None
    """float: the upper end of its interval"""


TRANSITION_FIELDS = (
    "epsilon",
    "transition",
    "count",
    "alpha_low",
    "alpha_high",
    "alpha_half",
    "alpha_half_low",
    "alpha_half_high",
)
"""tuple: the columns of ``transitions.csv`` for several realizations"""


def _ramp_name(transition: str) -> str:
    """The ramp a transition lies on."""
    if ":" in transition:
        return transition.split(":")[0]
    return "up" if transition == "onset" else "down"


def _success(point: EnsemblePoint, transition: str) -> tuple[int, int]:
    """The count and the trials of the probability that `transition` happened."""
    if transition == "onset":
        return point.n - point.counts.get(FLAT, 0), point.n
    if transition == "extinction":
        patterned = point.n - point.counts.get(FLAT, 0)
        return point.realizations - patterned, point.realizations
    return point.counts.get(transition.split("->")[1], 0), point.n


def half_crossing(
    points: list[EnsemblePoint], transition: str
) -> tuple[float | None, float | None, float | None]:
    """Where the probability of `transition` crosses one half along its ramp.

    Args:
        points (list of :class:`EnsemblePoint`): One epsilon's points of the ramp,
            in the order it runs
        transition (str): The transition (see :class:`EnsembleTransition`)

    Returns:
        tuple: ``alpha_half`` and its interval (low, high), None where missing
    """
    counts = [_success(point, transition) for point in points]
    probs = [count / n for count, n in counts]
    cross = next(
        (k for k in range(1, len(probs)) if probs[k - 1] < 0.5 <= probs[k]), None
    )
    if cross is None:
        return None, None, None
    a, b = points[cross - 1].alpha, points[cross].alpha
    pa, pb = probs[cross - 1], probs[cross]
    half = a + (0.5 - pa) / (pb - pa) * (b - a)
    bounds = [wilson_interval(count, n) for count, n in counts]
    before = next(
        (points[k].alpha for k in range(cross - 1, -1, -1) if bounds[k][1] < 0.5), None
    )
    after = next(
        (points[k].alpha for k in range(cross, len(points)) if bounds[k][0] > 0.5),
        None,
    )
    if _ramp_name(transition) == "down":
        before, after = after, before
    return half, before, after


def _span(values: list[float | None], pick) -> float | None:
    """`pick` (min or max) of the values, or None if any is None."""
    return None if any(v is None for v in values) else pick(values)


def ensemble_transitions(
    records: list[dict[str, Any]], spec: SweepSpec
) -> list[EnsembleTransition]:
    """The transitions of an ensemble: those of each realization
    (:func:`~pdegran.sweeps.find_transitions`), brought together per epsilon and
    transition in the order they first occur, with their crossing of one half.

    Args:
        records (list of dict): The point records of all realizations
        spec (:class:`~pdegran.sweeps.SweepSpec`): The sweep's settings

    Returns:
        list of :class:`EnsembleTransition`
    """
    found: dict[tuple[float, str], list] = {}
    for r in range(spec.realizations):
        mine = [record for record in records if _realization(record) == r]
        for t in find_transitions(mine):
            found.setdefault((t.epsilon, t.transition), []).append(t)
    points = ensemble_points(records, spec)
    result = []
    for eps in spec.epsilons:
        for (epsilon, name), brackets in found.items():
            if epsilon != eps:
                continue
            ramp = [
                p
                for p in points
                if p.epsilon == eps and p.direction == _ramp_name(name)
            ]
            low = _span([t.alpha_low for t in brackets], min)
            high = _span([t.alpha_high for t in brackets], max)
            complete = sum(None not in (t.alpha_low, t.alpha_high) for t in brackets)
            result.append(
                EnsembleTransition(
                    eps, name, complete, low, high, *half_crossing(ramp, name)
                )
            )
    return result
