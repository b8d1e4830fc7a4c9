"""Kinks between f/2 stripe domains of opposite phase: drift, stay or annihilate?

Every point is the ``kink`` scene at another condition (alpha, eps): straight stripes
grown at that condition from a plane wave (200 collisions, 64^2, five wavelengths),
cut into two domains of opposite phase with two straight fronts across the stripes
(at x = 0 and 32), then run for ``--steps`` collisions at the same condition. The
kink tracker finds the fronts every ``--every`` collisions; each front is followed
across the periodic box, and its velocity is the slope of a linear fit of its
position over the records in which both fronts are found. A point's *speed* is the
mean of the two fronts' |velocity|; its *lifetime* the first record without two
fronts; its *fate* one of: stay (both fronts to the end, speed below 0.01 cells per
collision), drift (both to the end, faster), annihilate (met: the fronts were less
than a wavelength apart when lost; in place: farther), broke up (other fronts took
their place: more or fewer than two, or one that moved half a wavelength between
records), faded (the demodulated amplitude ended below half its first: the
pattern decayed or changed, into squares or bent stripes), or no stripes (the
plane wave decayed while the source grew: nothing to cut). Two noise seeds per
point.

``--pattern squares`` runs kinks between square domains the same way: the source is a
square lattice (cosines along both axes, ``--wavelengths`` across the box, 4 and 5)
grown for 200 collisions, cut by the same ``KinkOf``; the pattern is classified every
10 collisions, and two more fates apply: no squares (the source did not grow squares)
and turned into stripes (the squares became stripes while both kinks were followed;
the kinks' lifetime is then the time of the first look that found stripes). It
writes ``kinks_squares.csv``, ``kink_squares.png`` and ``kinks_squares.json``.

Every (alpha, eps, seed) is a task (``kink_points.py`` beside this script) run by
:func:`pdegran.sweeps.drive` and kept in its :class:`~pdegran.sweeps.TaskStore` in
``--work``, so an interrupted study continues with ``--resume``. Writes into
``--out``: ``kinks.csv`` (one row per point and seed), ``kink_velocity.png`` (speed
and lifetime against alpha for every eps) and ``kinks.json`` (settings, fates,
wall time).

Run: ``python studies/kinks/run.py --work kinks_work --workers 2``
(squares: ``--pattern squares --work kinks_squares_work``)
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

import matplotlib as mpl

mpl.use("Agg")
import kink_points as kp
import matplotlib.pyplot as plt
import numpy as np

from pdegran.core.io import csv_table, write_atomic
from pdegran.sweeps import Task, TaskStore, connect, drive, single

HERE = Path(__file__).resolve().parent
COLUMNS = ["alpha", "epsilon", "seed", "fate", "speed", "velocity_0", "velocity_32"]
COLUMNS += ["lifetime", "width", "start_kind", "final_kind"]
SQUARE_COLUMNS = ["wavelengths", *COLUMNS, "source_kind", "source_wavelength"]
SQUARE_COLUMNS += ["final_wavelength", "final_fronts", "final_gap"]
DEFAULTS = {  # alphas, epsilons: where each pattern forms (Fig. 4; squares at eps < 0)
    "stripes": ([2, 3, 4, 6, 8, 11, 15, 20], [-3, -2, -1, 0, 1, 2, 3]),
    "squares": ([1.5, 2, 3, 4, 6, 8], [-3, -2, -1, 0, 1]),
}
NAMES = {  # the files each pattern writes
    "stripes": ("kinks.csv", "kink_velocity.png", "kinks.json"),
    "squares": ("kinks_squares.csv", "kink_squares.png", "kinks_squares.json"),
}
MARKERS = {
    "stay": "o",
    "drift": ">",
    "annihilate (met)": "x",
    "annihilate (in place)": "s",
    "broke up": "*",
    "faded": "v",
    "turned into stripes": "D",
}


def measure(args) -> list[dict]:
    """Every (alpha, eps, seed) (and count of wavelengths, for squares): a task
    each, kept in the store ``--work``."""
    store = TaskStore(args.work)
    lattices = [None] if args.pattern == "stripes" else args.wavelengths
    keys, chains = [], []
    for squares in lattices:
        for eps in args.epsilons:
            for alpha in args.alphas:
                for seed in range(args.seeds):
                    key = f"a{alpha:g}e{eps:g}-s{seed}-t{args.steps}-every{args.every}"
                    fn_args = (alpha, eps, seed, args.steps, args.every)
                    if squares is not None:
                        key, fn_args = f"squares{squares}-{key}", (*fn_args, squares)
                    chains.append(single(Task(key, kp.run_point, fn_args)))
                    keys.append(key)
    with connect(workers=args.workers) as client:
        args.computed = drive(chains, store, client)
    return [kp.summarize(store.read(key)) for key in keys]


def table(records: list[dict], columns: list[str] = COLUMNS) -> bytes:
    """``kinks.csv`` (``kinks_squares.csv``): one row per point and seed."""
    rows = []
    for r in records:
        values = dict(zip(("velocity_0", "velocity_32"), r["velocities"], strict=True))
        rows.append([values[c] if c in values else r[c] for c in columns])
    return csv_table(columns, rows)


def lifetime(record: dict) -> float:
    """The kinks' lifetime, the run's length where they last (at least 1 for the
    logarithmic axis: lost at the first record)."""
    life = record["steps"] if record["lifetime"] is None else record["lifetime"]
    return max(life, 1.0)


def plot(records: list[dict], path: Path, note: str) -> None:
    """Speed and lifetime of the kinks against alpha, one line per eps (the medians
    over the seeds of the points whose source grew the pattern); for squares a row
    per count of wavelengths of the lattice."""
    rows = sorted({r.get("wavelengths") for r in records}, key=str)
    fig, axes = plt.subplots(len(rows), 2, figsize=(11, 4.2 * len(rows)), squeeze=False)
    for (left, right), row in zip(axes, rows, strict=True):
        mine = [r for r in records if r.get("wavelengths") == row]
        _plot_row(left, right, mine)
        if row is not None:
            left.set_title(f"square lattice of {row} wavelengths across 64", fontsize=9)
    fig.suptitle(note, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _plot_row(left, right, records: list[dict]) -> None:
    """Speed (left) and lifetime (right) of one figure's row."""
    epsilons = sorted({r["epsilon"] for r in records})
    colors = plt.cm.coolwarm(np.linspace(0, 1, len(epsilons)))
    steps = max(r["steps"] for r in records)
    for eps, color in zip(epsilons, colors, strict=True):
        mine = [r for r in records if r["epsilon"] == eps and r["fate"] in MARKERS]
        for r in mine:
            jitter = r["alpha"] * (1 + 0.03 * (r["seed"] - 0.5))
            mark = MARKERS[r["fate"]]
            if r["speed"] is not None:
                left.plot(jitter, max(r["speed"], 1e-4), mark, color=color, ms=5)
            right.plot(jitter, lifetime(r), mark, color=color, ms=5)
        formed = [r for r in mine if r["formed"]]
        alphas = sorted({r["alpha"] for r in formed})
        here = [[r for r in formed if r["alpha"] == a] for a in alphas]
        speeds = [np.median([r["speed"] or 0 for r in rs]) for rs in here]
        left.plot(alphas, np.maximum(speeds, 1e-4), "-", color=color,
                  label=f"eps {eps:+g}")  # fmt: skip
        right.plot(alphas, [np.median([lifetime(r) for r in rs]) for rs in here], "-",
                   color=color)  # fmt: skip
    left.axhline(kp.SPEED_LIMIT, color="gray", ls=":", lw=1)
    for ax in (left, right):
        ax.set(xscale="log", yscale="log", xlabel="alpha")
        ticks = sorted({r["alpha"] for r in records})
        ax.set_xticks(ticks, [f"{a:g}" for a in ticks])
        ax.xaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    left.set_ylabel("speed of the fronts (cells per collision; 1e-4: below)")
    right.set_ylabel(f"lifetime of the kinks (collisions; {steps}: to the end)")
    left.legend(fontsize=7, ncol=2)
    fates = {r["fate"] for r in records}
    new = "turned into stripes"  # a fate of squares only
    shown = {f: m for f, m in MARKERS.items() if f != new or f in fates}
    handles = [plt.Line2D([], [], marker=m, ls="", color="k") for m in shown.values()]
    right.legend(handles, list(shown), fontsize=7, loc="lower left")


def parse_args(argv=None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pattern", choices=list(DEFAULTS), default="stripes")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--work", type=Path, help="kinks_work (kinks_squares_work)")
    parser.add_argument("--alphas", type=float, nargs="+", help="see DEFAULTS")
    parser.add_argument("--epsilons", type=float, nargs="+", help="see DEFAULTS")
    parser.add_argument(
        "--wavelengths", type=int, nargs="+", default=[4, 5], help="of squares' lattice"
    )
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--every", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--resume", action="store_true", help="continue --work")
    args = parser.parse_args(argv)
    alphas, epsilons = DEFAULTS[args.pattern]
    args.alphas = alphas if args.alphas is None else args.alphas
    args.epsilons = epsilons if args.epsilons is None else args.epsilons
    if args.work is None:
        work = "kinks_work" if args.pattern == "stripes" else "kinks_squares_work"
        args.work = Path(work)
    if min(args.wavelengths) < 1:
        parser.error(f"--wavelengths must be >= 1, not {args.wavelengths}")
    if not args.resume and args.work.is_dir() and any(args.work.iterdir()):
        parser.error(f"{args.work} holds points: pass --resume to continue them")
    return args


def main(argv=None) -> dict:
    """Run the kinks, write the table, the figure and ``kinks.json`` (for squares:
    ``kinks_squares.*``)."""
    args = parse_args(argv)
    start = time.perf_counter()
    records = measure(args)
    wall = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    csv_name, figure, summary_name = NAMES[args.pattern]
    columns = COLUMNS if args.pattern == "stripes" else SQUARE_COLUMNS
    write_atomic(args.out / csv_name, table(records, columns))
    scene = "kink scene" if args.pattern == "stripes" else "kinks of squares"
    note = (
        f"{scene} at (alpha, eps): 64^2, {args.steps} collisions, {args.seeds} "
        "seeds per point"
    )
    plot(records, args.out / figure, note)
    fates = collections.Counter(r["fate"] for r in records)
    where = ("out", "work", "resume", "computed")  # not what was computed
    settings = {k: v for k, v in vars(args).items() if k not in where}
    if args.pattern == "stripes":  # kinks.json as the stripe study wrote it
        del settings["pattern"], settings["wavelengths"]
    summary = {
        "settings": json.loads(json.dumps(settings, default=str)),
        "runs": len(records),
        "computed": args.computed,
        "fates": dict(sorted(fates.items())),
        "wall_time_s": wall,
    }
    write_atomic(args.out / summary_name, json.dumps(summary, indent=1).encode())
    return summary


if __name__ == "__main__":
    print(json.dumps(main()["fates"]))
