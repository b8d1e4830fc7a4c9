"""One trial of the oscillon search: a model, a seed on the layer, a number of steps.

:class:`Trial` describes one run as plain values, :func:`make_seed` builds the seed it
names, and :func:`run_trial` runs it with a
:class:`~pdegran.trackers.LocalizedStructureTracker`, which says what the seed became:
a plain module-level function on a dict, the Dask task of the oscillon search
(``run.py`` beside this module, which imports it by name: Dask workers that the
script starts inherit its path; workers started elsewhere need this folder on
theirs).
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

from pdegran.core.validation import check_finite_number, check_integer
from pdegran.scenes import PatchOf, get_scene
from pdegran.scenes.initial import Excitations, RingedBump
from pdegran.sweeps.spec import check_templates, templated_model
from pdegran.trackers.localized import BURST, LocalizedStructureTracker

if TYPE_CHECKING:
    from pdegran.models.granular import GranularPDE

SEED_KINDS = ("bump", "ring", "patch", "dipole", "tetramer")
"""tuple: the kinds of seeds a trial can start from (see :func:`make_seed`)"""


def make_seed(seed: dict[str, Any]):
    """The initial condition that a seed's plain description names.

    ============ =============================================================
    ``kind``     further keys, and what the seed is
    ============ =============================================================
    ``bump``     ``amplitude``, ``width``: one Gaussian bump
                 (:meth:`~pdegran.scenes.initial.Excitations.single`)
    ``ring``     ``amplitude``, ``width``, ``ring_radius``: a bump in a trough of
                 the same mass (:class:`~pdegran.scenes.initial.RingedBump`)
    ``patch``    ``source`` (a scene), ``width``, optionally ``center`` ("peak"
                 or "cell"), ``steps`` and ``settings`` (overrides of the source
                 scene, e.g. ``{"disc": "lattice"}``, so that a record does not
                 depend on later changes of the scene's defaults): a patch cut
                 from the source's pattern (:class:`~pdegran.scenes.PatchOf`)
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
    if kind == "patch" and isinstance(params.get("source"), str):
        # an unknown scene or setting fails here, not on a worker
        source = get_scene(params["source"])
        params["source"] = source.with_overrides(**params.pop("settings", {}))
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
            value = check_integer(getattr(self, name), name, minimum=lowest)
            object.__setattr__(self, name, value)
        if self.steps < self.check_every:
            msg = (
                f"steps ({self.steps}) must be at least check_every "
                f"({self.check_every}): the outcome needs one census"
            )
            raise ValueError(msg)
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
        settings, its key, the fields of
        :class:`~pdegran.trackers.localized.Outcome` (``outcome`` for its kind),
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
