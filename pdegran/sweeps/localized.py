"""What a localized seed becomes: oscillons over a cycle, a tracker, one trial.

A period-2 oscillon is a peak in one phase of the cycle and a crater in the other, so
:func:`census` counts oscillons over two consecutive steps: the peaks that
:func:`~pdegran.analysis.find_oscillons` finds in each. The tracker
:class:`LocalizedStructureTracker` takes such a census at each interrupt and stops a
run whose structure decayed or invaded the domain; :meth:`~LocalizedStructureTracker.
outcome` then says what the seed became:

============= ====================================================================
outcome       meaning
============= ====================================================================
``decayed``   no excitation left above the floor of ``find_oscillons``
``invaded``   the pattern covers at least half the domain (``classify``'s coverage)
``unsettled`` localized at the end, but its number of oscillons or its arrangement
              changed over the second half of the run, or it is not of period 2
``drifted``   localized, steady and of period 2, but its centre moved by more than
              :data:`DRIFT_RADII` oscillon radii over the second half of the run
``localized`` localized, steady, of period 2 and in place: ``count`` oscillons in
              the ``arrangement`` of :attr:`~pdegran.analysis.Oscillons.arrangement`
============= ====================================================================

:class:`Trial` describes one run (model, seed, steps) as plain values, and
:func:`run_trial` runs it: a plain module-level function on a dict, the Dask task of
the oscillon search (``benchmarks/oscillon_search.py``).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pde
from pde.trackers.base import FinishedSimulation, TrackerBase

from ..analysis import LOCALIZED_COVERAGE, Oscillons, classify, find_oscillons, period
from ..scenes import PatchOf
from ..scenes.seeds import Excitations, RingedBump
from ..trackers._series import TrackedSeries
from ..trackers.interrupts import BurstInterrupts
from ..validation import check_finite_number
from .spec import check_templates, templated_model

if TYPE_CHECKING:
    from pathlib import Path

    from pde.fields.base import FieldBase
    from pde.trackers.interrupts import InterruptData

    from ..models.granular import GranularPDE

BURST = 4
"""int: consecutive states taken at each check: the census uses the first two, the
period (1, 2 or 4) all four"""

DRIFT_RADII = 1.0
"""float: a steady structure drifted when its centre moved by more than this many
mean equivalent radii of its oscillons over the second half of a run. Settled
structures jitter by about a tenth of a radius (the weighted centres shift with the
discretisation), while a drift at a rate v moves them by v times half the steps."""

PERIOD_RTOL = 0.25
"""float: tolerance of :func:`~pdegran.analysis.period`. Localized structures jitter
more than domain-filling patterns (0.1 to 4 %): the mobility depends on the ranks of
the densities, so a shift of a steep flank by a fraction of a cell changes values
there by a lot. A settled oscillon chain at epsilon = -3 changes over two steps by 5
to 19 % of its change per step (maximum norm) while its peak heights vary by 1 to
2 %; a quarter keeps it period 2 and is far below the change of a state that does not
repeat after two steps (about its change per step)."""

INVASION_CHECKS = 2
"""int: a run stops as invaded after this many consecutive censuses that found the
pattern covering half the domain: a broad transient (a seed that spreads before it
decays) may cover it once"""

OUTCOMES = ("decayed", "invaded", "unsettled", "drifted", "localized")
"""tuple: the outcomes of a trial, from the least to the most localized"""


def census(first, second) -> Oscillons:
    """The oscillons of a period-2 cycle, from two consecutive states.

    Each oscillon peaks in one of the two states: the excitations above the
    background that :func:`~pdegran.analysis.find_oscillons` finds in `first` get
    phase +1, those in `second` phase -1. Craters are not counted: a crater is
    bounded by the emptied state, so it reaches about half the height of a peak and
    may lie below the detection level, while its peak in the other phase does not.
    Nor are rings: the crater phase of an oscillon is often surrounded by a ring
    above the level, an excitation whose centre lies in the crater; only
    excitations that are higher than the background at their centre count.

    Args:
        first: A state (:class:`~pde.fields.ScalarField` or 2-D array with unit
            spacing, as for ``find_oscillons``)
        second: The state one step later

    Returns:
        :class:`~pdegran.analysis.Oscillons`: positions, phases and radii of both
        states' peaks, whose ``arrangement`` is that of the whole structure
    """
    positions, phases, radii = [], [], []
    for sign, state in ((1, first), (-1, second)):
        found = find_oscillons(state)
        peaks = (found.phases > 0) & _raised_at(state, found.positions)
        positions.append(found.positions[peaks])
        phases.append(np.full(peaks.sum(), sign))
        radii.append(found.radii[peaks])
    return Oscillons(
        positions=np.concatenate(positions),
        phases=np.concatenate(phases),
        radii=np.concatenate(radii),
        box=found.box,
    )


def _raised_at(state, positions: np.ndarray) -> np.ndarray:
    """Whether the density at each position (its nearest cell) exceeds the median."""
    data = np.asarray(getattr(state, "data", state), dtype=float)
    grid = getattr(state, "grid", None)
    if grid is None:
        origin, spacing = np.zeros(2), np.ones(2)
    else:
        spacing = np.asarray(grid.discretization, dtype=float)
        origin = np.array([b[0] for b in grid.axes_bounds]) + spacing / 2
    cells = np.round((positions - origin) / spacing).astype(int) % data.shape
    return data[cells[:, 0], cells[:, 1]] > np.median(data)


def structure_centre(oscillons: Oscillons) -> np.ndarray:
    """The centre of a structure on the periodic box: the circular mean per axis.

    Args:
        oscillons (:class:`~pdegran.analysis.Oscillons`): At least one oscillon

    Returns:
        :class:`~numpy.ndarray`: (2,) the centre, in the box's coordinates
    """
    angle = 2 * np.pi * oscillons.positions / oscillons.box
    mean = np.arctan2(np.sin(angle).mean(axis=0), np.cos(angle).mean(axis=0))
    return np.mod(mean, 2 * np.pi) * oscillons.box / (2 * np.pi)


@dataclass(frozen=True)
class Outcome:
    """What a seed became (see the module's table of outcomes)."""

    kind: str
    """str: one of :data:`OUTCOMES`"""
    count: int
    """int: number of oscillons at the last check"""
    arrangement: str
    """str: their arrangement (:attr:`~pdegran.analysis.Oscillons.arrangement`)"""
    period: int | None
    """int: temporal period at the last check (1, 2, 4 or None)"""
    coverage: float
    """float: area fraction the pattern covers at the last check"""
    drift: float
    """float: distance the centre moved over the second half, in mean radii"""
    time: float
    """float: time of the last check"""


class LocalizedStructureTracker(TrackedSeries, TrackerBase):
    """Follow a localized structure: its oscillons, coverage and period over time.

    At each interrupt t the tracker takes the states at t, ..., t + 3, counts the
    oscillons of t and t + 1 with :func:`census`, measures the coverage of the state
    at t (:func:`~pdegran.analysis.classify`) and the period of the four states
    (:func:`~pdegran.analysis.period`). With `stop` it ends the run once the
    structure decayed (no oscillon left) or invaded the domain (coverage at least
    :data:`~pdegran.analysis.LOCALIZED_COVERAGE` at :data:`INVASION_CHECKS`
    censuses in a row). :meth:`outcome` says what the seed became; :attr:`states`
    keeps the two states of the last census. A seed is rarely a pattern (by the
    measure of ``classify`` a broad bump covers the whole domain), so start the
    interrupts after it, e.g. ``pde.ConstantInterrupts(100, t_start=100)``.
    """

    name = "localized_structure"

    def __init__(
        self,
        interrupts: InterruptData = 100,
        *,
        stop: bool = True,
        filename: str | Path | None = None,
    ):
        """
        Args:
            interrupts: When to take a census, as for py-pde's trackers
            stop (bool): Whether to stop the run once the structure decayed or
                invaded the domain
            filename (str or :class:`~pathlib.Path`, optional): ``.json`` or ``.npz``
                file the series is written to when the run ends
        """
        super().__init__(interrupts=BurstInterrupts(interrupts, BURST))
        self.stop = stop
        self.filename = filename
        self.states: list[pde.ScalarField] = []

    def initialize(self, field: FieldBase, info: dict | None = None) -> float:
        """Start a new series."""
        self._clear_series()
        self._burst: list[pde.ScalarField] = []
        self.states = []
        return super().initialize(field, info)

    def handle(self, field: FieldBase, t: float) -> None:
        """Collect the burst, then take the census."""
        if not self._burst:
            self._burst_time = t
        self._burst.append(field.copy())
        if len(self._burst) < BURST:
            return
        burst, self._burst = self._burst, []
        found = census(burst[0], burst[1])
        self._box = found.box
        coverage = classify(burst[0]).coverage if found.count else 0.0
        found_period = period(burst, rtol=PERIOD_RTOL)
        centre = structure_centre(found) if found.count else np.full(2, np.nan)
        self.states = burst[:2]
        self._record(
            self._burst_time,
            count=found.count,
            first=int(np.sum(found.phases > 0)),
            arrangement=found.arrangement,
            coverage=coverage,
            period=-1 if found_period is None else found_period,
            centre_x=float(centre[0]),
            centre_y=float(centre[1]),
            radius=float(found.radii.mean()) if found.count else math.nan,
            amplitude=float(np.ptp(burst[0].data)) / 2,
        )
        if not self.stop:
            return
        if found.count == 0:
            msg = "The structure decayed"
            raise FinishedSimulation(msg)
        recent = self._columns["coverage"][-INVASION_CHECKS:]
        if len(recent) == INVASION_CHECKS and min(recent) >= LOCALIZED_COVERAGE:
            msg = "The structure invaded the domain"
            raise FinishedSimulation(msg)

    def outcome(self) -> Outcome:
        """What the seed became, judged from the recorded censuses.

        The last check decides decay and invasion; otherwise the checks of the second
        half of the run (times at least half the last one) decide whether the
        structure is steady (the same number of oscillons and arrangement throughout,
        period 2 at the end) and in place (its centre moved by at most
        :data:`DRIFT_RADII` radii).

        Returns:
            :class:`Outcome`
        """
        data = self._columns
        if not data["time"]:
            msg = "No census was taken (run the tracker first)"
            raise RuntimeError(msg)
        last = len(data["time"]) - 1
        times = np.array(data["time"])
        late = np.flatnonzero(times >= times[-1] / 2)
        drift = 0.0
        if data["count"][last] == 0:
            kind = "decayed"
        elif data["coverage"][last] >= LOCALIZED_COVERAGE:
            kind = "invaded"
        else:
            steady = all(data["count"][i] == data["count"][last] for i in late) and all(
                data["arrangement"][i] == data["arrangement"][last] for i in late
            )
            drift = self._drift(late[0], last)
            if not steady or data["period"][last] != 2:
                kind = "unsettled"
            elif drift > DRIFT_RADII:
                kind = "drifted"
            else:
                kind = "localized"
        found_period = data["period"][last]
        return Outcome(
            kind=kind,
            count=int(data["count"][last]),
            arrangement=str(data["arrangement"][last]),
            period=None if found_period == -1 else int(found_period),
            coverage=float(data["coverage"][last]),
            drift=float(drift),
            time=float(times[-1]),
        )

    def _drift(self, start: int, end: int) -> float:
        """Distance between the centres of two checks, in mean radii at the end."""
        data = self._columns
        box = self._box
        a = np.array([data["centre_x"][start], data["centre_y"][start]])
        b = np.array([data["centre_x"][end], data["centre_y"][end]])
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            return math.inf
        d = b - a
        d -= box * np.round(d / box)
        return float(np.hypot(*d) / data["radius"][end])


# --- one trial ----------------------------------------------------------------------
SEED_KINDS = ("bump", "ring", "patch", "dipole", "tetramer")
"""tuple: the kinds of seeds a trial can start from (see :func:`make_seed`)"""


def make_seed(seed: dict[str, Any]):
    """The initial condition that a seed's plain description names.

    ============ =============================================================
    ``kind``     further keys, and what the seed is
    ============ =============================================================
    ``bump``     ``amplitude``, ``width``: one Gaussian bump
                 (:meth:`~pdegran.scenes.seeds.Excitations.single`)
    ``ring``     ``amplitude``, ``width``, ``ring_radius``: a bump in a trough of
                 the same mass (:class:`~pdegran.scenes.seeds.RingedBump`)
    ``patch``    ``source`` (a scene), ``width``, optionally ``center`` ("peak"
                 or "cell") and ``steps``: a patch cut from the source's pattern
                 (:class:`~pdegran.scenes.PatchOf`)
    ``dipole``   ``amplitude``, ``width``, ``distance``: a bump and a crater
    ``tetramer`` ``amplitude``, ``width``, ``distance``, optionally
                 ``centre_phase``: one excitation and three of the other phase
                 around it
    ============ =============================================================

    Args:
        seed (dict): ``{"kind": ..., ...}``

    Returns:
        an object with ``make(grid, seed) -> ScalarField``
    """
    params = dict(seed)
    kind = params.pop("kind", None)
    builders = {
        "bump": Excitations.single,
        "ring": RingedBump,
        "patch": PatchOf,
        "dipole": Excitations.dipole,
        "tetramer": Excitations.tetramer,
    }
    if kind not in builders:
        msg = f"Unknown seed kind {kind!r}; known: {', '.join(SEED_KINDS)}"
        raise ValueError(msg)
    try:
        return builders[kind](**params)
    except TypeError as err:  # missing or unknown keys
        msg = f"Bad {kind} seed {seed}: {err}"
        raise ValueError(msg) from None


@dataclass(frozen=True)
class Trial:
    """One run of the oscillon search: a model, a seed on the layer, a number of steps.

    The model is :class:`~pdegran.GranularPDE` with the conditions of
    :attr:`conditions` (templates whose unset alpha and epsilon are the trial's, as
    in :class:`~pdegran.sweeps.SweepSpec`: ``({}, {"epsilon": 3})`` alternates with
    a condition at epsilon = 3).
    """

    epsilon: float
    """float: epsilon of the conditions that set none"""
    alpha: float
    """float: alpha of the conditions that set none"""
    seed: dict[str, Any]
    """dict: the seed (see :func:`make_seed`)"""
    noise_seed: int = 0
    """int: seed of the layer's noise (and of the source run of a patch)"""
    steps: int = 1000
    """int: collisions to run (the last census is taken at this time)"""
    size: int = 64
    """int: grid points per side (spacing 1)"""
    radius: float = 6.0
    """float: R of the conditions that set none"""
    diffusion: float = 3.65
    """float: D t_d of the conditions that set none"""
    c: float = 0.7
    """float: c of the conditions that set none"""
    conditions: tuple[dict[str, float], ...] = field(default_factory=lambda: ({},))
    """tuple: one template per condition applied in turn"""
    check_every: int = 100
    """int: steps between censuses"""

    def __post_init__(self) -> None:
        for name in ("epsilon", "alpha", "radius", "diffusion", "c"):
            object.__setattr__(
                self, name, check_finite_number(getattr(self, name), name)
            )
        for name, lowest in (
            ("noise_seed", 0),
            ("steps", 1),
            ("size", 8),
            ("check_every", 1),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or value < lowest:
                msg = f"{name} must be an integer >= {lowest}, not {value!r}"
                raise ValueError(msg)
            object.__setattr__(self, name, int(value))
        object.__setattr__(self, "seed", dict(self.seed))
        object.__setattr__(self, "conditions", check_templates(self.conditions))
        make_seed(self.seed)  # a bad seed fails here, not on a worker

    def model(self) -> GranularPDE:
        """The map of the trial."""
        return templated_model(
            self.conditions,
            self.epsilon,
            self.alpha,
            radius=self.radius,
            diffusion=self.diffusion,
            c=self.c,
        )

    def grid(self) -> pde.CartesianGrid:
        """The periodic square grid of the trial."""
        return pde.CartesianGrid([[0, self.size]] * 2, self.size, periodic=True)

    def initial_state(self) -> pde.ScalarField:
        """The seed on the layer (a patch's source run is cached per process)."""
        data = _seed_data(
            json.dumps(self.seed, sort_keys=True), self.size, self.noise_seed
        )
        return pde.ScalarField(self.grid(), data.copy(), label="density")

    def to_dict(self) -> dict[str, Any]:
        """The trial as JSON-native values."""
        values = dataclasses.asdict(self)
        values["conditions"] = [dict(t) for t in self.conditions]
        return values

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> Trial:
        """The trial described by :meth:`to_dict`'s output."""
        values = dict(values)
        values["conditions"] = tuple(values.get("conditions", ({},)))
        return cls(**values)

    @property
    def key(self) -> str:
        """str: a name for the trial's files, the same for the same settings"""
        text = json.dumps(self.to_dict(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@functools.lru_cache(maxsize=64)
def _seed_data(seed: str, size: int, noise_seed: int) -> np.ndarray:
    """The initial density of a seed (cached: a patch runs its source scene)."""
    grid = pde.CartesianGrid([[0, size]] * 2, size, periodic=True)
    return make_seed(json.loads(seed)).make(grid, noise_seed).data


def run_trial(trial: dict[str, Any]) -> dict[str, Any]:
    """Run one trial and say what its seed became (the task of the search).

    Args:
        trial (dict): The trial (:meth:`Trial.to_dict`)

    Returns:
        dict: ``{"record": ..., "states": ...}``: the record holds the trial's
        settings, its key, the fields of :class:`Outcome` (``outcome`` for its kind),
        ``first`` (oscillons peaking at the first state of the last census), the
        series of counts and their times; ``states`` is a (2, size, size) array of
        the two states of the last census
    """
    spec = Trial.from_dict(trial)
    every = spec.check_every
    tracker = LocalizedStructureTracker(pde.ConstantInterrupts(every, t_start=every))
    spec.model().solve(
        spec.initial_state(), t_range=spec.steps + BURST - 1, tracker=[tracker]
    )
    outcome = tracker.outcome()
    series = tracker.to_dict()
    record = spec.to_dict() | {"key": spec.key}
    record |= {"outcome": outcome.kind} | {
        k: v for k, v in dataclasses.asdict(outcome).items() if k != "kind"
    }
    record |= {
        "drift": outcome.drift if math.isfinite(outcome.drift) else None,
        "first": series["first"][-1],
        "times": series["time"],
        "counts": series["count"],
    }
    states = np.stack([s.data for s in tracker.states])
    return {"record": record, "states": states}
