"""Speed against accuracy: every way to compute the map, its cost and its errors.

For the paper's squares (alpha 3, eps -3) and stripes (alpha 11, eps +3), R = 6,
D t_d = 3.65, c = 0.7, on the box L = 128 with N = 64, 128, 256 (dx = 2, 1, 0.5) and a
reference at N = 512 (dx = 0.25), and for each choice (disc "lattice" or "area";
diffusion "spectral", "spectral-fd" or py-pde's time steppers; float64 or float32)
it measures the cost (median CPU seconds of one step, measured in the same run) and
the error of the observables:

- ``field``: the density after 10 steps from the same few cosines (the same initial
  condition at every dx), against dx = 0.25 with the area disc and spectral
  diffusion (the continuum), and against spectral-fd on the same grid (the error of
  the time stepping alone; for float32, against its float64 twin);
- ``saturated``: wavelength, peak density and Case-2 fraction after 150 steps from
  smooth random modes (wavelengths >= 8, rms 0.01: the same start at every dx),
  means over 2 seeds with their scatter, against dx = 0.25 (area, spectral);
- ``onset``: the onset alpha of flat -> pattern from the paper's grid noise (1e-3)
  by the sweeps' protocol (:func:`pdegran.sweeps.run_point`, 300 steps) at eps = 0
  (bisected to 0.1 %), with the linear theory's alpha_c and onset for the same noise,
  and at eps = -3 (bisected to 1 %) from grid noise and from smooth noise of the same
  rms (2 seeds).

What it leaves out, to fit about 40 minutes on two shared cores (model no more than
a scene needs): dx = 0.25 holds only the reference (and, for the field, the lattice
disc with spectral diffusion), since one step there costs 15x one at dx = 0.5; the
time steppers (on the lattice disc, float64) run 1, 2 and 4 times their smallest
admissible substep count on the coarsest grid, where their order shows, and one
count on the finer ones (each count compiles for 10-25 s); the saturated patterns
run the steppers only up to dx = 1; the onsets stop at dx = 0.5 (at dx = 0.25, 300
steps cost 2 minutes per evaluated alpha).

Every point is a task (``accuracy_points.py`` beside this script) run by
:func:`pdegran.sweeps.drive` on :func:`pdegran.sweeps.local_cluster` and kept in
its :class:`~pdegran.sweeps.TaskStore` in ``--out`` (the sweeps' store): its record
(and, for the field, its final density) is written atomically as it comes back, so an
interrupted study continues with ``--resume`` where it stopped. Then it writes the
CSV of every point, a summary CSV and the charts into ``--docs`` (by default
``results/`` beside this script).

Run (about 40 minutes on two shared cores)::

    nice -n 10 python studies/speed_accuracy/run.py --out speed_accuracy_work \\
        > speed_accuracy.log 2>&1 &

``--analyse`` only redraws from ``--out``; ``--sizes 64 128`` runs a small study
(the largest size is the reference), ``--sizes 32`` every choice on one grid.

``--walls box|channel|periodic`` and ``--container circle`` compute every point in
that domain (the walls at 0 and L, the circular cell of diameter L; a container
without ``--walls`` lies in a box), with the second-stage methods it admits: in a
container ``container-exact`` (the exact method, and the reference's) and
``container-explicit`` (its Euler substeps); in a box or a channel ``spectral`` (the
DCT on wall axes), ``spectral-fd`` and py-pde's steppers. Steppers the domain refuses
are left out of the plan. The reference is the area disc with the exact method on the
finest grid of the same domain; errors are measured inside the container only (the
field where a cell's four finer cells are inside too, the wavelength and kind in its
inscribed window). The files are named after the domain
(``speed_accuracy_circle.csv``, ...), and a folder of points is analysed only as the
domain it was computed in.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import statistics
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import accuracy_points as sa
import numpy as np

from pdegran.core.io import csv_table, write_atomic
from pdegran.core.validation import CONTAINER_SHAPES, WALLS
from pdegran.models.granular.diffusion import smallest_diffusion_steps
from pdegran.sweeps import Chain, Task, TaskResult, TaskStore, connect, drive

HERE = Path(__file__).resolve().parent

_logger = logging.getLogger("speed_accuracy")

SEEDS = (0, 1)
"""tuple: seeds of the saturated patterns and of the onset noise"""
STEPPERS = ("euler", "runge-kutta", "implicit", "crank-nicolson")
"""tuple: py-pde's time steppers charted (scipy's BDF is refused beyond 128^2 and
costs thousands of spectral steps, see the README)"""
ALL_STEPPERS = (*STEPPERS, "container-explicit")
"""tuple: the time steppers of every domain (a container admits only the last)"""
STEP_COST = {32: 3e-5, 64: 3e-4, 128: 3e-3, 256: 3e-2, 512: 0.45}
"""dict: rough seconds per step, to start the longest points first"""


# --- what to measure ---------------------------------------------------------------
def substeps(method: str, size: int, domain: sa.Domain = sa.PERIODIC) -> list[int]:
    """Substep counts of a time stepper on a grid: from the smallest admissible up.

    Euler, RK4, implicit Euler and the container's Euler: 1, 2 and 4 times the
    smallest (implicit Euler's smallest converges, but slowly); Crank-Nicolson admits
    1 (relaxed), then a quarter of and the full explicit Euler bound.
    """
    shape, dx = (size, size), sa.LENGTH / size
    grid = domain.grid(size)
    where = {"periodic": tuple(grid.periodic), "container": domain.inside(size)}
    if method == "crank-nicolson":
        euler = smallest_diffusion_steps("euler", shape, dx, sa.DIFFUSION, **where)
        return sorted({1, max(1, euler // 4), euler})
    smallest = smallest_diffusion_steps(method, shape, dx, sa.DIFFUSION, **where)
    return [smallest, 2 * smallest, 4 * smallest]


def spatial_choices(domain: sa.Domain = sa.PERIODIC) -> list[sa.Choice]:
    """The choices with exact diffusion: both discs, both precisions, and the
    5-point Laplacian applied exactly where that is another method (spectral-fd)."""
    choices = [
        sa.Choice(disc=disc, method=domain.exact, dtype=dtype)
        for disc in ("lattice", "area")
        for dtype in ("float64", "float32")
    ]
    if domain.stencil_exact != domain.exact:
        choices.append(sa.Choice(method=domain.stencil_exact))
    return choices


ONE_COUNT = {"crank-nicolson": -1, "implicit": 1, "container-explicit": 1}
"""dict: which of :func:`substeps` a stepper runs where it runs one count (default
the smallest)"""


def stepper_choices(
    size: int,
    steppers: tuple[str, ...],
    *,
    all_counts: bool,
    domain: sa.Domain = sa.PERIODIC,
) -> list[sa.Choice]:
    """The time steppers on the lattice in float64: all substep counts, or one
    (implicit Euler and the container's Euler: twice their smallest, away from the
    bound where the grid-scale modes are not damped; Crank-Nicolson: the explicit
    bound; the others: their smallest)."""
    choices = []
    for method in steppers:
        counts = substeps(method, size, domain)
        if not all_counts:
            counts = [counts[ONE_COUNT.get(method, 0)]]
        choices += [sa.Choice(method=method, steps=s) for s in counts]
    return choices


def admitted(steppers: tuple[str, ...], domain: sa.Domain) -> tuple[str, ...]:
    """The steppers the domain admits (the others are left out of its plan)."""
    refused = [m for m in steppers if m not in domain.steppers]
    if refused:
        _logger.info("left out (the %s domain refuses them): %s", domain.name, refused)
    return tuple(m for m in steppers if m in domain.steppers)


@dataclass
class Point:
    """One task: its file name, function, arguments and what it waits for."""

    key: str
    function: Any
    args: tuple
    cost: float
    after: list[str] = field(default_factory=list)
    data: bool = False


def slug(choice: sa.Choice) -> str:
    """The choice's part of a point's file name."""
    method = choice.method + ("" if choice.steps is None else str(choice.steps))
    return f"{choice.disc}-{method}-{choice.dtype}"


def plan(
    sizes: tuple[int, ...],
    *,
    observables: tuple[str, ...] = ("field", "saturated", "onset"),
    steppers: tuple[str, ...] = STEPPERS,
    domain: sa.Domain = sa.PERIODIC,
) -> list[Point]:
    """Every point of the study (see the module's description) in `domain`.

    The finest of several sizes holds only the reference (and, for the field, the
    lattice with exact diffusion); the steppers the domain admits run all their
    substep counts on the coarsest grid and one count elsewhere; onsets skip the
    finest grid. With a single size, every choice runs on it.
    """
    finest, coarsest = max(sizes), min(sizes)
    single = len(sizes) == 1
    steppers = admitted(steppers, domain)
    points = []
    for size in sizes:
        reference_only = size == finest and not single
        for pattern in sa.PATTERNS:
            if "field" in observables:
                if reference_only:
                    choices = [domain.reference, sa.Choice(method=domain.exact)]
                else:
                    choices = spatial_choices(domain) + stepper_choices(
                        size, steppers, all_counts=size == coarsest, domain=domain
                    )
                points += [_field(pattern, size, c, domain) for c in choices]
            if "saturated" in observables:
                if reference_only:
                    choices = [domain.reference]
                else:
                    choices = spatial_choices(domain)
                    if size <= 128:
                        choices += stepper_choices(
                            size, steppers, all_counts=False, domain=domain
                        )
                points += [
                    _saturated(pattern, size, choice, seed, domain)
                    for choice in choices
                    for seed in SEEDS
                ]
    if "onset" in observables:
        points += onset_plan([s for s in sizes if s < finest or single], domain)
    return points


def _field(pattern: str, size: int, choice: sa.Choice, domain: sa.Domain) -> Point:
    return Point(
        f"field-{pattern}-{size}-{slug(choice)}",
        sa.field_point,
        (pattern, size, choice.to_dict(), domain.to_dict()),
        sa.FIELD_STEPS * STEP_COST.get(size, 1.0) * _factor(choice, size),
        data=True,
    )


def _saturated(
    pattern: str, size: int, choice: sa.Choice, seed: int, domain: sa.Domain
) -> Point:
    return Point(
        f"saturated-{pattern}-{size}-{slug(choice)}-s{seed}",
        sa.saturated_point,
        (pattern, size, choice.to_dict(), seed, domain.to_dict()),
        sa.SATURATED_STEPS * STEP_COST.get(size, 1.0) * _factor(choice, size),
    )


def onset_plan(sizes: list[int], domain: sa.Domain = sa.PERIODIC) -> list[Point]:
    """The onset series: eps = 0 (both discs) and eps = -3 (both discs from grid
    noise, the lattice from smooth noise); at eps = -3 a grid's bracket starts from
    the coarser grids' onsets, so it waits for them."""
    series = [(0.0, disc, "grid") for disc in ("lattice", "area")]
    series += [(-3.0, "lattice", "grid"), (-3.0, "area", "grid")]
    series += [(-3.0, "lattice", "smooth")]
    points = []
    for epsilon, disc, noise in series:
        for seed in SEEDS:
            chain: list[str] = []
            for size in sizes:
                key = f"onset-e{epsilon:+g}-{size}-{disc}-{noise}-s{seed}"
                evaluations = 4 if epsilon == 0 else 7
                points.append(
                    Point(
                        key,
                        sa.onset_point,
                        (epsilon, size, disc, seed, noise, domain.to_dict()),
                        # a chain's later points wait: start its head early
                        1e4 + evaluations * sa.ONSET_STEPS * STEP_COST.get(size, 1.0),
                        after=list(chain) if epsilon != 0 else [],
                    )
                )
                chain.append(key)
    return points


def _factor(choice: sa.Choice, size: int) -> float:
    """Rough cost of a choice's step relative to the lattice in float64."""
    if choice.steps is None:
        return 1.0
    return 1.0 + choice.steps * size**2 * 3e-8 / STEP_COST.get(size, 1.0)


# --- running -----------------------------------------------------------------------
def task(point: Point, results: dict[str, TaskResult]) -> Task:
    """The task of a point, given the results of the points it waits for."""
    return Task(
        key=point.key,
        function=point.function,
        args=(*point.args, *(results[k] for k in point.after)),
        array="data" if point.data else None,
        priority=point.cost,
    )


def chain(points: list[Point]) -> Chain:
    """Points run one after the other, each given the results it waits for."""
    results: dict[str, TaskResult] = {}
    for point in points:
        results[point.key] = yield task(point, results)


def chains(points: list[Point]) -> list[Chain]:
    """One chain per point that waits for nothing, holding the points that wait for
    it (the plan lists them in order)."""
    heads: dict[str, list[Point]] = {}
    for point in points:
        heads.setdefault(point.after[0] if point.after else point.key, []).append(point)
    return [chain(group) for group in heads.values()]


def run(points: list[Point], out: Path, workers: int) -> None:
    """Compute the points not yet in `out` on a local Dask cluster."""
    store = TaskStore(out)
    todo = [p for p in points if not store.done(p.key)]
    _logger.info("%d points, %d to compute", len(points), len(todo))
    start = time.perf_counter()

    def log(task: Task, record: dict[str, Any]) -> None:
        _logger.info("%s (%.0f s)", task.key, time.perf_counter() - start)

    with connect(workers=workers) as client:
        computed = drive(chains(points), store, client, on_result=log)
    _logger.info("computed %d points in %.0f s", computed, time.perf_counter() - start)


# --- analysis ----------------------------------------------------------------------
CHOICE_FIELDS = ("disc", "method", "steps", "dtype")
OBSERVABLES = ("wavelength", "peak", "case2")


def choice_of(record: dict[str, Any]) -> sa.Choice:
    return sa.Choice(**{k: record[k] for k in CHOICE_FIELDS})


def read(out: Path) -> dict[str, dict[str, Any]]:
    """Every record in `out` by key."""
    return {p.stem: json.loads(p.read_text()) for p in sorted(out.glob("*.json"))}


def rms_error(
    data: np.ndarray, reference: np.ndarray, where: np.ndarray | None = None
) -> float:
    """Root-mean-square difference relative to the reference's fluctuation, over
    the cells `where` (all if None)."""
    if where is not None:
        data, reference = data[where], reference[where]
    return float(np.sqrt(np.mean((data - reference) ** 2)) / reference.std())


def same_grid_reference(
    choice: sa.Choice, domain: sa.Domain = sa.PERIODIC
) -> sa.Choice | None:
    """What a choice's time-stepping or precision error is measured against."""
    stencil = sa.Choice(disc=choice.disc, method=domain.stencil_exact)
    if choice.steps is not None:
        return stencil
    if choice == sa.Choice(method=domain.exact) and choice != stencil:
        return stencil  # the continuum's diffusion against the stencil's
    if choice.dtype == "float32":
        return sa.Choice(disc=choice.disc, method=choice.method)
    return None


def check_domain(records: dict, domain: sa.Domain) -> str | None:
    """Why the records in a study's folder are not of `domain` (None if they are;
    records without a domain are periodic)."""
    others = {
        (rec.get("walls", "periodic"), rec.get("container")) for rec in records.values()
    } - {(domain.walls, domain.container)}
    if not others:
        return None
    walls, container = sorted(others, key=str)[0]
    return (
        f"the points there were computed with walls={walls!r}, container="
        f"{container!r}, not walls={domain.walls!r}, container={domain.container!r}"
    )


def analyse_field(
    out: Path, records: dict, finest: int, domain: sa.Domain = sa.PERIODIC
) -> list[dict]:
    """Errors of the field after FIELD_STEPS steps (one row per point), inside the
    container only: against the finest grid where a cell's four finer cells are
    inside too, on the same grid over the cells inside."""
    rows = []
    reference = domain.reference
    for key, rec in records.items():
        if not key.startswith("field-"):
            continue
        choice, size, pattern = choice_of(rec), rec["size"], rec["pattern"]
        row = _row("field", rec, choice) | {"reference": "", "error": None}
        rows.append(row)
        if rec["status"] != "ok":
            continue
        data = np.load(out / f"{key}.npy").astype(float)
        ref_key = f"field-{pattern}-{finest}-{slug(reference)}"
        ref = domain.coarsen(np.load(out / f"{ref_key}.npy"), size)
        row |= {"reference": f"dx={sa.LENGTH / finest:g} {reference.label}"}
        where = domain.compared(size, finest)
        row["error"] = rms_error(data, ref, where) if ref_key != key else None
        twin = same_grid_reference(choice, domain)
        twin_file = out / f"field-{pattern}-{size}-{slug(twin)}.npy" if twin else None
        if twin_file is not None and twin_file.is_file():
            grid_row = _row("field-same-grid", rec, choice)
            inside = domain.inside(size)
            grid_row |= {
                "reference": f"dx={rec['dx']:g} {twin.label}",
                "error": rms_error(data, np.load(twin_file), inside),
            }
            rows.append(grid_row)
    return rows


def _row(observable: str, rec: dict, choice: sa.Choice) -> dict[str, Any]:
    return {
        "observable": observable,
        "pattern": rec.get("pattern", ""),
        "size": rec["size"],
        "dx": rec["dx"],
        "curve": choice.curve,
        "choice": choice.label,
        "steps": choice.steps,
        "status": rec.get("status", "ok"),
        "cost": rec.get("cost"),
    }


def analyse_saturated(
    records: dict, finest: int, domain: sa.Domain = sa.PERIODIC
) -> list[dict]:
    """Seed means, their scatter and their errors (one row per choice and grid)."""
    groups = defaultdict(list)
    for key, rec in records.items():
        if key.startswith("saturated-"):
            groups[rec["pattern"], rec["size"], choice_of(rec)].append(rec)
    summary = {}
    for (pattern, size, choice), recs in groups.items():
        ok = [r for r in recs if r["status"] == "ok"]
        entry = {"recs": recs, "ok": ok}
        if len(ok) == len(recs):
            entry["cost"] = statistics.median(r["cost"] for r in ok)
            for name in OBSERVABLES:
                values = [r[name] for r in ok]
                entry[name] = statistics.fmean(values)
                entry[name + "_se"] = statistics.stdev(values) / math.sqrt(len(values))
            entry["kinds"] = sorted({r["kind"] for r in ok})
        summary[pattern, size, choice] = entry
    rows = []
    for (pattern, size, choice), entry in summary.items():
        for name in OBSERVABLES:
            row = _row(name, entry["recs"][0], choice) | {"cost": entry.get("cost")}
            if "cost" not in entry:
                row["status"] = next(
                    r["status"] for r in entry["recs"] if r["status"] != "ok"
                )
                rows.append(row)
                continue
            row |= {
                "value": entry[name],
                "scatter": entry[name + "_se"],
                "kinds": " ".join(entry["kinds"]),
            }
            for label, ref_key in [
                ("error", (pattern, finest, domain.reference)),
                (
                    "error_same_grid",
                    (pattern, size, same_grid_reference(choice, domain)),
                ),
            ]:
                ref = summary.get(ref_key)
                if (
                    ref is None
                    or "cost" not in ref
                    or ref_key == (pattern, size, choice)
                ):
                    continue
                row[label] = abs(entry[name] / ref[name] - 1)
                row[label + "_scatter"] = (
                    math.hypot(entry[name + "_se"], ref[name + "_se"]) / ref[name]
                )
            rows.append(row)
    return rows


def analyse_onsets(
    records: dict, saturated: list[dict], domain: sa.Domain = sa.PERIODIC
) -> list[dict]:
    """Onsets per grid (seed means), their spread, the linear theory (periodic: its
    onsets; else the periodic grid's alpha_c), the changes."""
    exact = f"{domain.exact} float64"
    cost = {
        (r["size"], r["curve"]): r["cost"]
        for r in saturated
        if r["observable"] == "peak" and r["pattern"] == "squares"
    }
    groups = defaultdict(list)
    for key, rec in records.items():
        if key.startswith("onset-"):
            groups[rec["epsilon"], rec["noise"], rec["disc"], rec["size"]].append(rec)
    rows = []
    for (epsilon, noise, disc, size), recs in sorted(groups.items()):
        values = [r["onset"] for r in recs]
        row = {
            "observable": f"onset eps={epsilon:g} {noise} noise",
            "size": size,
            "dx": sa.LENGTH / size,
            "curve": f"{disc} {exact}",
            "cost": cost.get((size, f"{disc} {exact}")),
            "value": statistics.fmean(values),
            "scatter": (max(values) - min(values)) / 2,
            "seeds": len(values),
            "resolution": max(r["high"] / r["low"] - 1 for r in recs) / 2,
            "low": min(r["low"] for r in recs),
            "high": max(r["high"] for r in recs),
        }
        if "alpha_c" in recs[0]:
            row["alpha_c"] = recs[0]["alpha_c"]
            row["alpha_linear"] = statistics.fmean(r["alpha_linear"] for r in recs)
        if "alpha_c_periodic" in recs[0]:
            row["alpha_c_periodic"] = recs[0]["alpha_c_periodic"]
        rows.append(row)
    for row in rows:  # the change to the next finer grid of the same series
        finer = [
            r
            for r in rows
            if r["observable"] == row["observable"]
            and r["curve"] == row["curve"]
            and r["size"] == 2 * row["size"]
        ]
        if finer:
            row["change_to_finer"] = abs(row["value"] / finer[0]["value"] - 1)
    return rows


def write_csv(path: Path, rows: list[dict]) -> None:
    """The rows under the union of their keys, numbers to 6 digits."""
    columns = []
    for row in rows:
        columns += [k for k in row if k not in columns]
    cells = [[_cell(row.get(k)) for k in columns] for row in rows]
    write_atomic(path, csv_table(columns, cells))


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def points_table(records: dict) -> list[dict]:
    """Every measured point, one row each (the onset's evaluations flattened)."""
    rows = []
    for key, rec in records.items():
        row = {"key": key} | {k: v for k, v in rec.items() if k != "evaluations"}
        if "evaluations" in rec:
            row["evaluations"] = " ".join(
                f"{a:.4f}:{kind}" for a, kind, _ in rec["evaluations"]
            )
        rows.append(row)
    return rows


# --- charts ------------------------------------------------------------------------
COLOURS = {
    "lattice spectral float64": "C0",
    "area spectral float64": "C1",
    "lattice spectral float32": "C2",
    "area spectral float32": "C3",
    "lattice spectral-fd float64": "C4",
    "lattice euler float64": "C5",
    "lattice runge-kutta float64": "C6",
    "lattice implicit float64": "C7",
    "lattice crank-nicolson float64": "C8",
    "lattice container-exact float64": "C0",
    "area container-exact float64": "C1",
    "lattice container-exact float32": "C2",
    "area container-exact float32": "C3",
    "lattice container-explicit float64": "C5",
}
MARKERS = {64: "o", 128: "s", 256: "^", 512: "D"}


def reference_label(domain: sa.Domain, finest: int) -> str:
    """The continuum reference in the charts' titles."""
    method = "" if domain.periodic else f" {domain.exact}"
    return f"dx = {sa.LENGTH / finest:g} area{method}"


def _domain_title(fig, domain: sa.Domain) -> None:
    """Name the domain above a chart (the periodic box is the default)."""
    if not domain.periodic:
        fig.suptitle(f"walls: {domain.walls}, container: {domain.container}")


def _curves(rows: list[dict], *, per_size: bool = False) -> dict[tuple, list[dict]]:
    curves = defaultdict(list)
    for row in rows:
        if row.get("error") and row.get("cost"):
            curves[(row["curve"], row["size"]) if per_size else row["curve"]].append(
                row
            )
    return {k: sorted(v, key=lambda r: r["cost"]) for k, v in curves.items()}


def _failures(rows: list[dict]) -> str:
    failed = sorted(
        {(r["choice"], r["dx"]) for r in rows if r["status"] != "ok"},
        key=lambda f: (f[0], -f[1]),
    )
    return "\n".join(f"failed: {c.split()[1]} at dx={dx:g}" for c, dx in failed)


def plot_field(
    rows: list[dict], path: Path, *, domain: sa.Domain = sa.PERIODIC, finest: int = 512
) -> None:
    import matplotlib.pyplot as plt

    plt.rc("axes", titlesize=9)

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), layout="constrained")
    for i, pattern in enumerate(sa.PATTERNS):
        mine = [r for r in rows if r["pattern"] == pattern]
        ax = axes[i, 0]
        smallest = {}
        for r in mine:  # the steppers' curves join their fewest substeps per grid
            if r["steps"] is not None and r["status"] == "ok":
                k = (r["curve"], r["size"])
                smallest[k] = min(smallest.get(k, r["steps"]), r["steps"])
        continuum = [
            r
            for r in mine
            if r["observable"] == "field"
            and (
                r["steps"] is None
                or r["steps"] == smallest.get((r["curve"], r["size"]))
            )
        ]
        for curve, pts in _curves(continuum).items():
            pts = sorted(pts, key=lambda r: -r["dx"])
            ax.loglog(
                [r["cost"] for r in pts],
                [r["error"] for r in pts],
                "-",
                color=COLOURS[curve],
                label=curve,
            )
            for r in pts:
                ax.plot(
                    r["cost"],
                    r["error"],
                    MARKERS.get(r["size"], "x"),
                    color=COLOURS[curve],
                )
        ax.set_title(
            f"{pattern}: field after {sa.FIELD_STEPS} steps, against "
            + reference_label(domain, finest)
        )
        _legend(ax)
        ax = axes[i, 1]
        same = [r for r in mine if r["observable"] == "field-same-grid"]
        for (curve, size), pts in _curves(same, per_size=True).items():
            ax.loglog(
                [r["cost"] for r in pts],
                [r["error"] for r in pts],
                "-" + MARKERS.get(size, "x"),
                color=COLOURS[curve],
                label=curve if size == min(MARKERS) else None,
            )
        ax.text(
            0.98,
            0.02,
            _failures(mine),
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=7,
        )
        ax.set_title(
            f"{pattern}: against {domain.stencil_exact} (float32: float64) on the "
            "same grid"
        )
        _legend(ax)
    for ax in axes.flat:
        ax.set_xlabel("CPU seconds per step")
        ax.set_ylabel("rms error / rms fluctuation")
    _marker_note(axes[0, 0])
    _domain_title(fig, domain)
    fig.savefig(path, dpi=72)
    plt.close(fig)


def _legend(ax) -> None:
    """A legend of the curves drawn (none on an empty panel)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)


def _marker_note(ax) -> None:
    text = "  ".join(f"{MARKERS[n]} dx={sa.LENGTH / n:g}" for n in MARKERS)
    ax.annotate(text, (0.01, 1.08), xycoords="axes fraction", fontsize=8)


def plot_saturated(
    rows: list[dict], path: Path, *, domain: sa.Domain = sa.PERIODIC
) -> None:
    import matplotlib.pyplot as plt

    plt.rc("axes", titlesize=9)

    names = {
        "wavelength": "wavelength",
        "peak": "peak density",
        "case2": "Case-2 fraction",
    }
    fig, axes = plt.subplots(2, 3, figsize=(12, 7), layout="constrained")
    for i, pattern in enumerate(sa.PATTERNS):
        for j, name in enumerate(OBSERVABLES):
            ax = axes[i, j]
            mine = [
                r for r in rows if r["observable"] == name and r["pattern"] == pattern
            ]
            for curve, pts in _curves(mine).items():
                pts = sorted(pts, key=lambda r: -r["dx"])
                x, y = [r["cost"] for r in pts], [r["error"] for r in pts]
                ax.errorbar(
                    x,
                    y,
                    yerr=[min(r["error_scatter"], 0.99 * r["error"]) for r in pts],
                    color=COLOURS[curve],
                    label=curve,
                    lw=1,
                )
                for r in pts:  # hollow: not resolved by the seeds' scatter
                    hollow = r["error"] < 2 * r["error_scatter"]
                    ax.plot(
                        r["cost"],
                        r["error"],
                        MARKERS.get(r["size"], "x"),
                        color=COLOURS[curve],
                        mfc="none" if hollow else COLOURS[curve],
                    )
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.axhline(0.02, ls=":", color="grey")
            ax.set_title(f"{pattern}: {names[name]}")
            ax.set_xlabel("CPU seconds per step")
            ax.set_ylabel("|mean / reference - 1|")
    _legend(axes[0, 0])
    _marker_note(axes[0, 0])
    _domain_title(fig, domain)
    fig.savefig(path, dpi=72)
    plt.close(fig)


def plot_onset(
    rows: list[dict], path: Path, *, domain: sa.Domain = sa.PERIODIC
) -> None:
    import matplotlib.pyplot as plt

    plt.rc("axes", titlesize=9)

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
    series = defaultdict(list)
    for r in rows:
        series[r["observable"], r["curve"]].append(r)
    styles = {"grid": "-", "smooth": "--"}
    for (observable, curve), pts in sorted(series.items()):
        pts = sorted(pts, key=lambda r: -r["dx"])
        noise = observable.split()[2]
        eps0 = "eps=0" in observable
        label = f"{observable.removeprefix('onset ')}, {curve.split()[0]}"
        ax = axes[0]
        ax.errorbar(
            [r["dx"] for r in pts],
            [r["value"] for r in pts],
            yerr=[r["scatter"] for r in pts],
            ls=styles[noise],
            marker="o",
            color=COLOURS[curve],
            label=label,
        )
        theory = "alpha_c" if domain.periodic else "alpha_c_periodic"
        if eps0 and theory in pts[0]:
            ax.plot(
                [r["dx"] for r in pts],
                [r[theory] for r in pts],
                ":",
                color=COLOURS[curve],
                label=f"{theory} (linear), {curve.split()[0]}",
            )
        ax = axes[1] if eps0 else axes[2]
        if eps0:
            ref = next(
                r
                for r in rows
                if r["observable"] == observable
                and r["curve"].startswith("area")
                and r["dx"] == min(p["dx"] for p in pts)
            )
            for r in pts:
                r["error"] = (
                    abs(r["value"] / ref["value"] - 1) if r is not ref else None
                )
        y = "error" if eps0 else "change_to_finer"
        good = [r for r in pts if r.get(y) and r["cost"]]
        ax.loglog(
            [r["cost"] for r in good],
            [r[y] for r in good],
            styles[noise],
            color=COLOURS[curve],
            label=label,
        )
        for r in good:
            ax.plot(r["cost"], r[y], MARKERS.get(r["size"], "x"), color=COLOURS[curve])
    axes[0].set_xscale("log", base=2)
    axes[0].set_xlabel("dx")
    axes[0].set_ylabel("onset alpha")
    axes[0].set_title("onset alpha (mean over seeds; bars: half their range)")
    finest = min((r["dx"] for r in rows), default=0)
    axes[1].set_title(f"eps = 0: against dx = {finest:g} area")
    axes[1].set_ylabel("|onset / reference - 1|")
    axes[2].set_title("eps = -3: change to the next finer grid")
    axes[2].set_ylabel("|onset(dx) / onset(dx/2) - 1|")
    for ax in axes[1:]:
        ax.set_xlabel("CPU seconds per step")
        ax.axhline(0.02, ls=":", color="grey")
    for ax in axes:
        _legend(ax)
    _marker_note(axes[1])
    _domain_title(fig, domain)
    fig.savefig(path, dpi=72)
    plt.close(fig)


# --- report ------------------------------------------------------------------------
def rate(pts: list[dict], x: str, y: str) -> float | None:
    """Least-squares slope of log y against log x."""
    pts = [p for p in pts if p.get(y) and p.get(x)]
    if len(pts) < 2:
        return None
    return float(
        np.polyfit(np.log([p[x] for p in pts]), np.log([p[y] for p in pts]), 1)[0]
    )


def report(
    field_rows: list[dict],
    sat_rows: list[dict],
    onset_rows: list[dict],
    *,
    domain: sa.Domain = sa.PERIODIC,
    finest: int = 512,
) -> None:
    """Print the tables the README quotes."""
    print(
        "\nfield after", sa.FIELD_STEPS, "steps: error against the continuum reference"
    )
    for pattern in sa.PATTERNS:
        for curve in COLOURS:
            pts = [
                r
                for r in field_rows
                if r["observable"] == "field"
                and r["pattern"] == pattern
                and r["curve"] == curve
                and r["steps"] is None
                and r["status"] == "ok"
            ]
            if pts:
                pts.sort(key=lambda r: -r["dx"])
                cells = " ".join(
                    f"{r['dx']:g}:{r['error']:.2e}"
                    if r["error"]
                    else f"{r['dx']:g}:ref"
                    for r in pts
                )
                costs = " ".join(f"{r['cost'] * 1e3:.3g}" for r in pts)
                order = rate(pts, "dx", "error") or 0
                print(f"  {pattern:8s} {curve:30s} {cells}  rate {order:.2f}")
                print(f"  {'':8s} {'':30s} ms/step {costs}")
    print(
        f"\nfield: error against {domain.stencil_exact} on the same grid (float32: "
        "float64)"
    )
    for pattern in sa.PATTERNS:
        groups = defaultdict(list)
        for r in field_rows:
            if r["pattern"] == pattern and r["observable"] == "field-same-grid":
                groups[r["curve"], r["size"]].append(r)
        for (curve, size), pts in sorted(groups.items()):
            pts.sort(key=lambda r: r["steps"] or 0)
            cells = " ".join(
                f"{r['steps'] or '-'}:{r['error']:.2e}/{r['cost'] * 1e3:.3g}ms"
                for r in pts
            )
            order = rate(pts, "steps", "error")
            print(
                f"  {pattern:8s} {curve:30s} N={size:3d} {cells}"
                + (f" order {-order:.2f}" if order else "")
            )
        failed = [
            r for r in field_rows if r["pattern"] == pattern and r["status"] != "ok"
        ]
        for r in failed:
            print(
                f"  {pattern:8s} {r['choice']:30s} N={r['size']:3d} {r['status'][:150]}"
            )
    print(
        "\nsaturated pattern: mean (se) and error against",
        reference_label(domain, finest),
    )
    for pattern in sa.PATTERNS:
        for name in OBSERVABLES:
            for curve in COLOURS:
                pts = sorted(
                    (
                        r
                        for r in sat_rows
                        if r["pattern"] == pattern
                        and r["observable"] == name
                        and r["curve"] == curve
                        and "value" in r
                    ),
                    key=lambda r: (-r["dx"], r["steps"] or 0),
                )
                if pts:
                    cells = " ".join(
                        f"{r['dx']:g}:{r['value']:.4g}({r['scatter']:.2g})"
                        + (f"={r['error']:.1%}" if r.get("error") is not None else "")
                        for r in pts
                    )
                    print(f"  {pattern:8s} {name:10s} {curve:30s} {cells}")
    print("\nonsets (mean over seeds, half range; linear theory at eps = 0)")
    for r in onset_rows:
        extra = (
            f" alpha_c {r['alpha_c']:.4f} linear(300 steps) {r['alpha_linear']:.4f}"
            if "alpha_c" in r
            else ""
        )
        if "alpha_c_periodic" in r:
            extra = f" alpha_c of the periodic grid {r['alpha_c_periodic']:.4f}"
        change = (
            f" change to dx/2 {r['change_to_finer']:.1%}"
            if r.get("change_to_finer")
            else ""
        )
        print(
            f"  {r['observable']:28s} {r['curve'].split()[0]:8s} dx={r['dx']:<5g}"
            f" {r['value']:.4f} +- {r['scatter']:.4f}"
            f" (bisection +- {r['resolution']:.2%}, {r['seeds']} seeds){extra}{change}"
        )


def main(argv: list[str] | None = None) -> None:
    """Run the study (`argv`: the command line's arguments)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("speed_accuracy_work"),
        help="where the points are kept (resumable)",
    )
    parser.add_argument(
        "--docs",
        type=Path,
        default=HERE / "results",
        help="where the CSV files and charts go",
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=list(sa.SIZES))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--observables",
        nargs="+",
        default=["field", "saturated", "onset"],
        choices=["field", "saturated", "onset"],
    )
    parser.add_argument(
        "--steppers",
        nargs="*",
        default=None,
        choices=ALL_STEPPERS,
        help="the time steppers to chart (none: exact diffusion only; by default "
        "py-pde's, or in a container its explicit substeps); those the domain refuses "
        "are left out",
    )
    parser.add_argument(
        "--walls",
        choices=list(WALLS),
        default=None,
        help="the grid's walls (default: periodic, or a box around a container)",
    )
    parser.add_argument(
        "--container",
        choices=list(CONTAINER_SHAPES),
        default=None,
        help="a container: every point in a circular cell, errors inside it only",
    )
    parser.add_argument("--analyse", action="store_true", help="only analyse --out")
    parser.add_argument(
        "--resume", action="store_true", help="continue the points in --out"
    )
    parser.add_argument("--no-charts", action="store_true", help="only the CSV files")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    sizes = tuple(sorted(args.sizes))
    walls = args.walls or ("periodic" if args.container is None else "box")
    domain = sa.Domain(walls=walls, container=args.container)
    start = time.perf_counter()
    if not args.analyse:
        if not args.resume and args.out.is_dir() and any(args.out.iterdir()):
            parser.error(f"{args.out} holds points: pass --resume to continue them")
        steppers = domain.steppers if args.steppers is None else args.steppers
        points = plan(
            sizes,
            observables=tuple(args.observables),
            steppers=tuple(steppers),
            domain=domain,
        )
        if args.resume and (mismatch := check_domain(read(args.out), domain)):
            parser.error(f"{args.out}: {mismatch}")
        run(points, args.out, args.workers)
    records = read(args.out)
    if mismatch := check_domain(records, domain):
        parser.error(f"{args.out}: {mismatch}")
    finest = max(sizes)
    field_rows = analyse_field(args.out, records, finest, domain)
    sat_rows = analyse_saturated(records, finest, domain)
    onset_rows = analyse_onsets(records, sat_rows, domain)
    args.docs.mkdir(parents=True, exist_ok=True)
    name = "speed_accuracy" if domain.periodic else f"speed_accuracy_{domain.name}"
    write_csv(args.docs / f"{name}_points.csv", points_table(records))
    write_csv(args.docs / f"{name}.csv", field_rows + sat_rows + onset_rows)
    if not args.no_charts:
        charts = {"domain": domain}
        plot_field(field_rows, args.docs / f"{name}_field.png", finest=finest, **charts)
        plot_saturated(sat_rows, args.docs / f"{name}_saturated.png", **charts)
        plot_onset(onset_rows, args.docs / f"{name}_onset.png", **charts)
    report(field_rows, sat_rows, onset_rows, domain=domain, finest=finest)
    _logger.info("done in %.0f s", time.perf_counter() - start)


if __name__ == "__main__":
    main()
