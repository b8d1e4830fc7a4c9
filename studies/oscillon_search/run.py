"""Search for period-2 oscillons, dipoles and tetramers in the hysteresis band.

Every trial puts a localized seed on the paper's noisy flat layer (64^2, L = 64) and
runs the map; :class:`~pdegran.trackers.LocalizedStructureTracker` says what
the seed became (decayed, invaded the domain, unsettled, drifted, or localized with n
oscillons and their arrangement), from a census of the oscillons of two consecutive
steps every 100 steps. The search runs in four stages on Dask (trials are plain tasks,
:func:`oscillon_trials.run_trial` on plain dicts, run as chains by
:func:`pdegran.sweeps.drive` and kept in its :class:`~pdegran.sweeps.TaskStore`, the
sweeps' own; the client writes each record atomically, so an interrupted search
continues with ``--resume`` and recomputes nothing that was finished):

1. ``bands``: for each family of parameters (c, R, D t_d, alternating conditions) a
   Fig. 4 sweep (:func:`~pdegran.sweeps.run_sweep`, same grid as the trials) gives
   onset and extinction per epsilon; the trials sit at fractions f of the band above
   its lower edge, alpha = extinction + f (onset - extinction).
2. ``coarse``: every family, epsilon, fraction and seed, 1000 steps, noise seed 0.
3. ``refine``: where a seed decayed at one fraction and invaded at the next, with
   nothing localized between, bisection in alpha (``--bisect`` steps) looks for a
   localized state in the gap; a bisection stops at the first one.
4. ``confirm``: every localized or drifted outcome of a single oscillon, a dipole or a
   tetramer (and each arrangement's best other candidates) is rerun with five noise
   seeds for 3000 steps; its survival count is how many of them stay localized with
   the same number and arrangement of oscillons.

Writes into ``--out``: ``search.json`` (settings, trial counts, wall time per stage),
``bands/<family>/`` (the sweeps), ``trials/<key>.json`` (one record per trial, with
the two final states in ``<key>.npy`` for structures that stayed localized),
``trials.csv`` (one row per trial), ``bands.csv``, ``candidates.csv`` (the confirmed
candidates and their survival counts) and ``outcome_map.png`` (what each kind of seed
did over the searched parameters).

Run it under ``nice``, in the background, with a log::

    nice -n 10 python studies/oscillon_search/run.py --out oscillon-search --workers 2 \
        > oscillon-search.log 2>&1 &

The machine is shared: the wall time depends on what else runs.
"""

from __future__ import annotations

import argparse
import collections
import io
import itertools
import json
import logging
import time
from collections.abc import Generator
from pathlib import Path
from typing import Any

import numpy as np
from oscillon_trials import Trial, run_trial

from pdegran.core.io import csv_table, write_atomic
from pdegran.sweeps import Chain, SweepSpec, Task, TaskStore, drive, run_sweep
from pdegran.trackers.localized import OUTCOMES

_logger = logging.getLogger("oscillon_search")

FAMILIES: dict[str, dict[str, Any]] = {
    "paper": {"epsilons": (-3, -2, -1, 0, 1, 2, 3)},
    "c=0.5": {"c": 0.5},
    "c=1.0": {"c": 1.0},
    "c=1.5": {"c": 1.5},
    "R=5": {"radius": 5.0},
    "R=7": {"radius": 7.0},
    "Dtd=2.5": {"diffusion": 2.5},
    "Dtd=5.0": {"diffusion": 5.0},
    "alternating": {"epsilons": (-3, -2, -1), "conditions": ({}, {"epsilon": 3.0})},
}
"""The families of model parameters: the paper's (c = 0.7, R = 6, D t_d = 3.65) with
one of them changed, at epsilon -3, -1, 0, 1 and 3 unless stated; "alternating"
applies the swept condition and one at epsilon = +3 in turn (at epsilon = -3 the
hexagons' and localized hexagons' conditions)."""

DEFAULT_EPSILONS = (-3, -1, 0, 1, 3)

PATCH_SETTINGS = {"disc": "lattice", "dtype": "float64"}
"""dict: how the patches' source scenes compute (the paper's lattice, float64), fixed
here so that the search does not follow later changes of the scenes' own choices"""
SEEDS: dict[str, dict[str, Any]] = {
    "bump-10-2": {"kind": "bump", "amplitude": 10.0, "width": 2.0},
    "bump-10-3.5": {"kind": "bump", "amplitude": 10.0, "width": 3.5},
    "bump-20-3.5": {"kind": "bump", "amplitude": 20.0, "width": 3.5},
    "ring-15-6": {"kind": "ring", "amplitude": 15.0, "width": 2.5, "ring_radius": 6.0},
    "ring-15-9": {"kind": "ring", "amplitude": 15.0, "width": 2.5, "ring_radius": 9.0},
    "squares-cell-4": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "squares",
        "width": 4.0,
        "center": "cell",
    },
    "squares-cell-6": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "squares",
        "width": 6.0,
        "center": "cell",
    },
    "stripes-peak-4": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "stripes",
        "width": 4.0,
    },
    "stripes-peak-6": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "stripes",
        "width": 6.0,
    },
    "hexagons-cell-6": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "hexagons",
        "width": 6.0,
        "center": "cell",
    },
    "hexagons-cell-8": {
        "kind": "patch",
        "settings": PATCH_SETTINGS,
        "source": "hexagons",
        "width": 8.0,
        "center": "cell",
    },
    "dipole-6": {"kind": "dipole", "amplitude": 15.0, "width": 2.5, "distance": 6.0},
    "dipole-9": {"kind": "dipole", "amplitude": 15.0, "width": 2.5, "distance": 9.0},
    "dipole-12": {"kind": "dipole", "amplitude": 15.0, "width": 2.5, "distance": 12.0},
    "tetramer-7": {
        "kind": "tetramer",
        "amplitude": 15.0,
        "width": 2.5,
        "distance": 7.0,
    },
    "tetramer-10": {
        "kind": "tetramer",
        "amplitude": 15.0,
        "width": 2.5,
        "distance": 10.0,
    },
}
"""The seeds, by label: Gaussian bumps (amplitude, width), a bump in a trough of the
same mass (trough radius), patches cut from the squares, stripes and hexagons scenes
(window width), a bump and a crater (distance) and one bump with three craters
around it (distance)."""

FRACTIONS = (0.05, 0.15, 0.25, 0.35, 0.5, 0.7)
"""Positions of the trials in the hysteresis band, from its lower edge (0) to the
onset from flat (1)."""

TARGETS = ("single", "dipole", "tetramer")
"""The arrangements the search looks for."""

SETTINGS_FILE = "settings.json"
"""The settings of the search in its directory (``--resume`` needs the same)."""


# --- running trials: each chain is a generator of trials ---------------------------
TrialChain = Generator[Trial, dict[str, Any], None]
"""A chain of trials: it yields a trial, receives its record, yields the next."""

KEPT = ("localized", "drifted", "unsettled")
"""The outcomes whose two final states are kept beside the record."""


def trial_task(trial: Trial, labels: dict[str, Any]) -> Task:
    """The task of a trial, keyed by the trial's settings; `labels` (stage, family,
    seed label, fraction) go into its record."""
    return Task(
        key=trial.key,
        function=run_trial,
        args=(trial.to_dict(),),
        array="states",
        keep=lambda record: record["outcome"] in KEPT,
        labels=labels,
    )


def as_tasks(chain: TrialChain, labels: dict[str, Any]) -> Chain:
    """A chain of trials as a chain of tasks for :func:`~pdegran.sweeps.drive`."""
    try:
        trial = next(chain)
        while True:
            result = yield trial_task(trial, labels)
            trial = chain.send(result.record)
    except StopIteration:
        return


def single(trial: Trial) -> TrialChain:
    """A chain of one trial."""
    yield trial


# --- stage 1: the bands ---------------------------------------------------------------
def family_model(name: str) -> dict[str, Any]:
    """The model settings of a family (c, radius, diffusion, conditions)."""
    settings = {k: v for k, v in FAMILIES[name].items() if k != "epsilons"}
    return {"conditions": ({},)} | settings


def band_spec(name: str, epsilons, args) -> SweepSpec:
    """The Fig. 4 sweep of a family, on the trials' grid: `--band-points` values of
    alpha spaced geometrically (the same relative resolution at every epsilon)."""
    start, stop = (float(v) for v in args.band_alpha.split(":"))
    alphas = np.unique(np.round(np.geomspace(start, stop, args.band_points), 4))
    return SweepSpec(
        epsilons=tuple(float(e) for e in epsilons),
        alphas=tuple(alphas),
        steps=args.band_steps,
        size=args.size,
        refine=False,  # the stored bands are dense scans, as every point resumes
        **family_model(name),
    )


def bands(client, out: Path, plan: dict[str, tuple], args) -> dict:
    """Onset and extinction per (family, epsilon), from a sweep per family.

    Returns:
        dict: ``{(family, epsilon): (extinction, onset)}``, each the middle of the
        sweep's bracket (the alpha step); the lowest alpha of the sweep where the
        pattern survives to it, and None where the flat state is stable up to the
        highest alpha (no band to search)
    """
    result = {}
    for name, epsilons in plan.items():
        spec = band_spec(name, epsilons, args)
        sweep = run_sweep(
            spec, out / "bands" / name, client=client, resume=True, progress=False
        )
        for epsilon in spec.epsilons:
            edges = {
                t.transition: (t.alpha_low, t.alpha_high)
                for t in sweep.transitions
                if t.epsilon == epsilon
            }
            (last_flat, onset), (extinct, survives) = (
                edges["onset"],
                edges["extinction"],
            )
            if onset is None:
                result[name, epsilon] = None
            else:
                low = survives if extinct is None else (extinct + survives) / 2
                result[name, epsilon] = (
                    round(low, 6),
                    round((last_flat + onset) / 2, 6),
                )
            _logger.info("band %s eps=%g: %s", name, epsilon, result[name, epsilon])
    return result


def band_alpha(band: tuple[float, float], fraction: float) -> float:
    """alpha at a fraction of the band above its lower edge (4 decimals)."""
    extinction, onset = band
    return round(extinction + fraction * (onset - extinction), 4)


def make_trial(name: str, epsilon: float, alpha: float, label: str, args, **kw):
    """A trial of a family with a seed."""
    return Trial(
        epsilon=epsilon,
        alpha=alpha,
        seed=SEEDS[label],
        size=args.size,
        steps=kw.pop("steps", args.steps),
        **family_model(name),
        **kw,
    )


# --- stage 3: bisection ---------------------------------------------------------------
def is_target(record: dict[str, Any]) -> bool:
    """Whether a trial ended as a steady single oscillon, dipole or tetramer."""
    return (
        record["outcome"] in ("localized", "drifted")
        and record["arrangement"] in TARGETS
    )


def bisection(
    name: str, epsilon: float, label: str, low: float, high: float, args
) -> TrialChain:
    """Bisect in alpha towards the lowest alpha at which a seed survives.

    `low` decayed and `high` did not. Each midpoint that decays raises `low`, any
    other outcome lowers `high`, until a target turns up (then the chain ends) or
    ``--bisect`` steps are done. If the seed's outcomes are monotonic in alpha
    (decayed, then a structure, then invaded), a window of localized targets of
    width w in a gap of width g is found within log2(g / w) steps.
    """
    for _ in range(args.bisect):
        alpha = round((low + high) / 2, 6)
        record = yield make_trial(name, epsilon, alpha, label, args)
        if is_target(record):
            return
        if record["outcome"] == "decayed":
            low = alpha
        else:
            high = alpha


def gaps(records: list[dict[str, Any]]) -> list[tuple]:
    """(family, epsilon, seed, alpha_low, alpha_high) of each seed's lower edge:
    the last coarse alpha at which it decayed below the first at which it did
    not, unless a target was found there already."""
    by_seed = collections.defaultdict(list)
    for r in records:
        by_seed[r["family"], r["epsilon"], r["seed_label"]].append(r)
    result = []
    for (name, epsilon, label), rows in sorted(by_seed.items()):
        rows.sort(key=lambda r: r["alpha"])
        for a, b in itertools.pairwise(rows):
            if a["outcome"] == "decayed" and b["outcome"] != "decayed":
                if not is_target(b):
                    result.append((name, epsilon, label, a["alpha"], b["alpha"]))
                break
    return result


# --- stage 4: confirmation ------------------------------------------------------------
def candidates(records: list[dict[str, Any]], per_kind: int) -> list[dict]:
    """The structures worth confirming: for each family, epsilon and arrangement
    of the steady (localized or drifted) outcomes, up to `per_kind` of them, from
    different seeds where possible, fewest oscillons and least drift first."""
    groups = collections.defaultdict(list)
    for r in records:
        if r["outcome"] in ("localized", "drifted"):
            groups[r["family"], r["epsilon"], r["arrangement"]].append(r)
    chosen = []
    for _, rows in sorted(groups.items()):
        rows.sort(key=lambda r: (r["count"], r["drift"] or 0, r["alpha"]))
        labels = set()
        for r in rows:  # one per seed first, then the rest
            if r["seed_label"] not in labels and len(labels) < per_kind:
                labels.add(r["seed_label"])
                chosen.append(r)
        chosen += [r for r in rows if r not in chosen][: per_kind - len(labels)]
    return chosen


def confirm_chain(record: dict[str, Any], args) -> TrialChain:
    """The candidate's trial again for five noise seeds, longer."""
    for noise_seed in range(args.confirm_seeds):
        yield make_trial(
            record["family"],
            record["epsilon"],
            record["alpha"],
            record["seed_label"],
            args,
            steps=args.confirm_steps,
            noise_seed=noise_seed,
        )


def survives(record: dict[str, Any], candidate: dict[str, Any]) -> bool:
    """Whether a confirmation run kept the candidate's structure."""
    return (
        record["outcome"] in ("localized", "drifted")
        and record["count"] == candidate["count"]
        and record["arrangement"] == candidate["arrangement"]
    )


# --- tables and the figure ---------------------------------------------------------
TRIAL_COLUMNS = [
    "stage",
    "family",
    "epsilon",
    "alpha",
    "fraction",
    "seed_label",
    "noise_seed",
    "steps",
    "outcome",
    "count",
    "arrangement",
    "period",
    "coverage",
    "drift",
    "time",
    "key",
]


def write_tables(out: Path, records, band, confirmed) -> None:
    """``trials.csv``, ``bands.csv`` and ``candidates.csv``."""
    rows = sorted(
        ([r.get(c) for c in TRIAL_COLUMNS] for r in records),
        key=lambda row: tuple(str(v) for v in row[:7]),
    )
    write_atomic(out / "trials.csv", csv_table(TRIAL_COLUMNS, rows))
    rows = [[f, e, *(edges or (None, None))] for (f, e), edges in sorted(band.items())]
    header = ["family", "epsilon", "extinction", "onset"]
    write_atomic(out / "bands.csv", csv_table(header, rows))
    header = [
        "family",
        "epsilon",
        "alpha",
        "seed_label",
        "count",
        "arrangement",
        "survived",
        "of",
        "outcomes",
    ]
    write_atomic(out / "candidates.csv", csv_table(header, confirmed))


OUTCOME_COLOURS = {
    "decayed": "#d9d9d9",
    "invaded": "#404040",
    "unsettled": "#fdb863",
    "drifted": "#b2abd2",
    "localized": "#e66101",
}


MARKERS = {"single": "*", "dipole": "D", "tetramer": "^"}
"""Markers of the steady targets in the outcome map (others are squares)."""


def outcome_map(records, plan: dict[str, tuple], band: dict) -> Any:
    """What each kind of seed did: one panel per family (row) and kind of seed
    (column). Each trial of noise seed 0 (coarse grid and bisection) is a mark at
    its fraction of the band (x) and its epsilon (y; the seeds of a kind side by
    side within the row), coloured by outcome; steady single oscillons, dipoles and
    tetramers are larger marks of their own shape."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    kinds = list(dict.fromkeys(s["kind"] for s in SEEDS.values()))
    labels = {k: [n for n, s in SEEDS.items() if s["kind"] == k] for k in kinds}
    families = list(plan)
    fig, axes = plt.subplots(
        len(families),
        len(kinds),
        figsize=(
            2.6 * len(kinds),
            1.2 + sum(0.32 * len(plan[f]) + 0.5 for f in families),
        ),
        squeeze=False,
        layout="constrained",
        gridspec_kw={"height_ratios": [len(plan[f]) + 1.5 for f in families]},
    )
    for i, family in enumerate(families):
        epsilons = list(plan[family])
        for j, kind in enumerate(kinds):
            ax = axes[i, j]
            names = labels[kind]
            for r in records:
                if (
                    r["family"] != family
                    or r["seed_label"] not in names
                    or r["stage"] == "confirm"
                    or r["epsilon"] not in epsilons
                ):
                    continue
                ext, onset = band[family, r["epsilon"]]
                x = (r["alpha"] - ext) / (onset - ext)
                k = names.index(r["seed_label"])
                y = epsilons.index(r["epsilon"]) + 0.7 * ((k + 0.5) / len(names) - 0.5)
                target = is_target(r)
                ax.scatter(
                    x,
                    y,
                    s=40 if target else 7,
                    marker=MARKERS[r["arrangement"]] if target else "s",
                    c=OUTCOME_COLOURS[r["outcome"]],
                    edgecolors="black" if target else "none",
                    linewidths=0.5,
                    zorder=3 if target else 2,
                )
            ax.set_xlim(-0.02, 0.75)
            ax.set_ylim(-0.6, len(epsilons) - 0.4)
            ax.set_yticks(range(len(epsilons)), [f"{e:g}" for e in epsilons])
            ax.tick_params(labelsize=6)
            if j == 0:
                ax.set_ylabel(f"{family}\nε", fontsize=7)
            if i == 0:
                ax.set_title(f"{kind} ({len(names)} seeds)", fontsize=8)
            if i == len(families) - 1:
                ax.set_xlabel("fraction of the band above extinction", fontsize=7)
    handles = [
        Line2D([], [], ls="", marker="s", color=OUTCOME_COLOURS[o], label=o)
        for o in OUTCOMES
    ] + [
        Line2D(
            [],
            [],
            ls="",
            marker=m,
            mfc=OUTCOME_COLOURS["localized"],
            mec="black",
            label=f"steady {a}",
        )
        for a, m in MARKERS.items()
    ]
    fig.legend(
        handles=handles, loc="outside lower center", ncol=len(handles), fontsize=7
    )
    return fig


# --- the search ---------------------------------------------------------------------
def parse_args(argv=None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("oscillon-search"))
    parser.add_argument("--resume", action="store_true", help="continue a search")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--families", nargs="+", default=list(FAMILIES))
    parser.add_argument(
        "--epsilons",
        type=float,
        nargs="+",
        help="restrict every family to these epsilons",
    )
    parser.add_argument("--fractions", type=float, nargs="+", default=FRACTIONS)
    parser.add_argument("--seeds", nargs="+", default=list(SEEDS))
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--bisect", type=int, default=5)
    parser.add_argument("--confirm-seeds", type=int, default=5)
    parser.add_argument("--confirm-steps", type=int, default=3000)
    parser.add_argument(
        "--confirm-per",
        type=int,
        default=3,
        help="candidates per family, epsilon and arrangement",
    )
    parser.add_argument(
        "--band-alpha", default="0.05:20", help="START:STOP of the bands' sweeps"
    )
    parser.add_argument("--band-points", type=int, default=88)
    parser.add_argument("--band-steps", type=int, default=200)
    args = parser.parse_args(argv)
    for name in args.families:
        if name not in FAMILIES:
            parser.error(f"unknown family {name!r}; known: {', '.join(FAMILIES)}")
    for label in args.seeds:
        if label not in SEEDS:
            parser.error(f"unknown seed {label!r}; known: {', '.join(SEEDS)}")
    return args


def plan_of(args) -> dict[str, tuple]:
    """The epsilons of each family that the search covers."""
    plan = {}
    for name in args.families:
        epsilons = FAMILIES[name].get("epsilons", DEFAULT_EPSILONS)
        if args.epsilons is not None:
            epsilons = [e for e in epsilons if e in args.epsilons]
        if epsilons:
            plan[name] = tuple(float(e) for e in epsilons)
    return plan


def search(args, client) -> dict[str, Any]:
    """Run the four stages; return the summary written to ``search.json``."""
    out: Path = args.out
    store = TaskStore(out / "trials")
    plan = plan_of(args)
    fractions = tuple(float(f) for f in args.fractions)
    timing, computed = {}, {}

    start = time.perf_counter()
    band = bands(client, out, plan, args)
    timing["bands"] = time.perf_counter() - start

    def stage(name: str, chains) -> list[dict[str, Any]]:
        t0 = time.perf_counter()
        computed[name] = drive(
            [as_tasks(chain, labels) for chain, labels in chains], store, client
        )
        timing[name] = time.perf_counter() - t0
        _logger.info(
            "stage %s: %d trials in %.0f s", name, computed[name], timing[name]
        )
        return [r for r in store.records() if r["stage"] == name]

    grid = {}  # trial key -> (trial, labels); a narrow band may repeat an alpha
    for (f, e), edges in band.items():
        for x in fractions if edges is not None else ():
            for s in args.seeds:
                trial = make_trial(f, e, band_alpha(edges, x), s, args)
                labels = {"stage": "coarse", "family": f, "seed_label": s}
                grid.setdefault(trial.key, (trial, labels | {"fraction": x}))
    coarse = stage("coarse", [(single(t), labels) for t, labels in grid.values()])
    refined = stage(
        "refine",
        [
            (
                bisection(f, e, s, low, high, args),
                {"stage": "refine", "family": f, "seed_label": s, "fraction": None},
            )
            for f, e, s, low, high in gaps(coarse)
        ],
    )
    chosen = candidates(coarse + refined, args.confirm_per)
    confirm = stage(
        "confirm",
        [
            (
                confirm_chain(r, args),
                {
                    "stage": "confirm",
                    "family": r["family"],
                    "seed_label": r["seed_label"],
                    "fraction": r["fraction"],
                    "candidate": r["key"],
                },
            )
            for r in chosen
        ],
    )
    confirmed = []
    for r in chosen:
        runs = sorted(
            (c for c in confirm if c["candidate"] == r["key"]),
            key=lambda c: c["noise_seed"],
        )
        confirmed.append(
            [
                r["family"],
                r["epsilon"],
                r["alpha"],
                r["seed_label"],
                r["count"],
                r["arrangement"],
                sum(survives(c, r) for c in runs),
                len(runs),
                " ".join(
                    f"{c['outcome']}:{c['count']}:{c['arrangement']}" for c in runs
                ),
            ]
        )
    records = store.records()
    write_tables(out, records, band, confirmed)
    figure = outcome_map(records, plan, band)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=130)
    write_atomic(out / "outcome_map.png", buffer.getvalue())
    counts = collections.Counter(r["stage"] for r in records)
    return {
        "settings": settings_of(args),
        "families": {name: FAMILIES[name] for name in plan},
        "seeds": {label: SEEDS[label] for label in args.seeds},
        "trials": dict(counts),
        "simulated": computed,
        "wall_time_s": timing,
        "outcomes": dict(collections.Counter(r["outcome"] for r in records)),
    }


def settings_of(args) -> dict[str, Any]:
    """The settings that decide the trials (not where and how they run)."""
    skip = {"out", "workers", "scheduler", "resume"}
    return {k: v for k, v in vars(args).items() if k not in skip}


def open_directory(args) -> None:
    """Start the search in an empty directory, or continue one with the same
    settings (``--resume``); anything else stops with a message, before any work."""
    path = args.out / SETTINGS_FILE
    wanted = json.loads(json.dumps(settings_of(args)))
    if path.is_file():
        stored = json.loads(path.read_text())
        if not args.resume:
            raise SystemExit(f"{args.out} holds a search: pass --resume to continue it")
        if stored != wanted:
            differ = sorted(k for k in wanted if stored.get(k) != wanted[k])
            raise SystemExit(
                f"{args.out} holds a search with other settings ({', '.join(differ)})"
            )
        return
    if args.out.is_dir() and any(args.out.iterdir()):
        raise SystemExit(f"{args.out} is not empty and holds no search")
    args.out.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(wanted, indent=1).encode())


def main(argv=None) -> dict[str, Any]:
    """Parse the arguments, run the search, write ``search.json``."""
    from distributed import Client

    from pdegran.sweeps import local_cluster

    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    open_directory(args)
    start = time.perf_counter()
    cluster = None if args.scheduler else local_cluster(args.workers)
    try:
        with Client(args.scheduler or cluster) as client:
            summary = search(args, client)
    finally:
        if cluster is not None:
            cluster.close()
    summary["wall_time_s"]["total"] = time.perf_counter() - start
    text = json.dumps(summary, indent=1, default=list)
    write_atomic(args.out / "search.json", text.encode())
    _logger.info("search done: %s", json.dumps(summary["trials"]))
    return summary


if __name__ == "__main__":
    main()
