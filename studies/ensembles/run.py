"""Ensembles of noise realizations: the hysteresis and stripes -> squares against c.

Three parts, each a set of resumable sweeps (:func:`pdegran.sweeps.run_sweep`) into
``--out/<part>-...`` on one Dask cluster, summarised into ``results/``:

``grid``        c = 0.7, one realization, the defaults of Fig. 4 on the grids of
                ``--sizes``: onset and extinction brackets against the 128^2 sweep of
                studies/phase_diagram (``results/grid_check.csv``)
``hysteresis``  for each c of ``--cs``, ``--realizations`` realizations: the band
                width (onset from noise minus extinction on the carried down ramp)
                from the crossings of one half (``results/hysteresis.csv``,
                ``results/hysteresis.png``)
``stripes``     every up point from noise (``carry_up=0``): where the probability of
                squares crosses one half, per c and epsilon (``results/stripes.csv``),
                and the Case-2 fraction of every square and stripe point from noise
                (``results/case2.csv``)

Each sweep's ``sweep.json``, ``transitions.csv``, ``ensemble.csv`` and
``phase_diagram.png`` are copied into ``results/<sweep>/``.

Run: ``python studies/ensembles/run.py hysteresis --out ensembles --size 32``
"""

from __future__ import annotations

import argparse
import csv
import logging
import shutil
import time
from pathlib import Path

from pdegran.core.io import csv_table, write_atomic
from pdegran.sweeps import (
    SweepSpec,
    alpha_range,
    ensemble_points,
    run_sweep,
)
from pdegran.sweeps.ensemble import half_crossing

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
FIG4 = HERE.parent / "phase_diagram" / "results" / "fig4" / "transitions.csv"
KEPT = ("sweep.json", "transitions.csv", "ensemble.csv", "phase_diagram.png")

_logger = logging.getLogger("ensembles")


def _sweep(spec: SweepSpec, name: str, args) -> list[dict]:
    """Run (or resume) one sweep, keep its tables; its records."""
    start = time.perf_counter()
    result = run_sweep(  # a cluster of its own, started only if a point is missing
        spec, args.out / name, workers=args.workers, resume=True, progress=False
    )
    _logger.info(
        "%s: %d points computed, %d in all, %.1f s",
        name,
        result.computed,
        len(result.records),
        time.perf_counter() - start,
    )
    (args.results / name).mkdir(parents=True, exist_ok=True)
    for file in KEPT:
        if (args.out / name / file).is_file():
            shutil.copyfile(args.out / name / file, args.results / name / file)
    return result.records


def _spec(args, c: float, *, realizations: int, **changes) -> SweepSpec:
    return SweepSpec(
        epsilons=tuple(args.eps),
        alphas=alpha_range(*args.alpha),
        steps=args.steps,
        size=args.size,
        c=c,
        realizations=realizations,
        **changes,
    )


def grid(args) -> None:
    """The brackets of onset and extinction at c = 0.7 against 128^2."""
    with open(FIG4) as f:
        reference = {(r["epsilon"], r["transition"]): r for r in csv.DictReader(f)}
    rows = []
    for size in args.sizes:
        args.size = size
        spec = _spec(args, 0.7, realizations=1)
        _sweep(spec, f"grid-{size}", args)
        with open(args.out / f"grid-{size}" / "transitions.csv") as f:
            for t in csv.DictReader(f):
                ref = reference.get((t["epsilon"], t["transition"]))
                if t["transition"] not in ("onset", "extinction") or ref is None:
                    continue
                low, high = t["alpha_low"], t["alpha_high"]
                agree = (low, high) == (ref["alpha_low"], ref["alpha_high"])
                rows.append(
                    [
                        size,
                        t["epsilon"],
                        t["transition"],
                        low,
                        high,
                        ref["alpha_low"],
                        ref["alpha_high"],
                        agree,
                    ]
                )
        header = [
            "size",
            "epsilon",
            "transition",
            "alpha_low",
            "alpha_high",
            "alpha_low_128",
            "alpha_high_128",
            "same",
        ]
        write_atomic(args.results / "grid_check.csv", csv_table(header, rows))


def _crossing(records, spec, eps, direction, transition):
    points = [
        p
        for p in ensemble_points(records, spec)
        if p.epsilon == eps and p.direction == direction
    ]
    return half_crossing(points, transition)


def hysteresis(args) -> None:
    """The band width against c from the crossings of one half."""
    rows = []
    for c in args.cs:
        spec = _spec(args, c, realizations=args.realizations)
        records = _sweep(spec, f"hysteresis-c{c:g}-{args.size}", args)
        for eps in spec.epsilons:
            on = _crossing(records, spec, eps, "up", "onset")
            off = _crossing(records, spec, eps, "down", "extinction")
            width = low = high = None
            if on[0] is not None and off[0] is not None:
                width = on[0] - off[0]
            if None not in (on[1], off[2]):
                low = on[1] - off[2]
            if None not in (on[2], off[1]):
                high = on[2] - off[1]
            rows.append([c, eps, *on, *off, width, low, high])
    header = [
        "c",
        "epsilon",
        "onset_half",
        "onset_low",
        "onset_high",
        "extinction_half",
        "extinction_low",
        "extinction_high",
        "band",
        "band_low",
        "band_high",
    ]
    write_atomic(args.results / "hysteresis.csv", csv_table(header, rows))
    _plot_bands(rows, args.results / "hysteresis.png", args)


def _plot_bands(rows, path: Path, args) -> None:
    import matplotlib as mpl

    mpl.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    for eps in args.eps:
        mine = [r for r in rows if r[1] == eps and r[8] is not None]
        x = [r[0] for r in mine]
        y = [r[8] for r in mine]
        lo = [r[8] - r[9] if r[9] is not None else 0 for r in mine]
        hi = [r[10] - r[8] if r[10] is not None else 0 for r in mine]
        ax.errorbar(x, y, yerr=[lo, hi], marker="o", capsize=3, label=f"ε = {eps:g}")
    ax.set_xlabel("c")
    ax.set_ylabel("band width in α (onset − extinction)")  # noqa: RUF001
    ax.set_title(f"{args.size}², {args.realizations} realizations, {args.steps} steps")
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def stripes(args) -> None:
    """Where squares from noise cross a probability of one half; the Case-2
    fractions of the squares and stripes from noise."""
    rows, fractions = [], []
    for c in args.cs:
        spec = _spec(args, c, realizations=args.realizations, carry_up=False)
        records = _sweep(spec, f"stripes-c{c:g}-{args.size}", args)
        for eps in spec.epsilons:
            half = _crossing(records, spec, eps, "up", "up:stripes->squares")
            rows.append([c, eps, *half])
        fractions += [
            [
                c,
                r["epsilon"],
                r["alpha"],
                r["realization"],
                r["kind"],
                r["case2_fraction"],
            ]
            for r in records
            if r["direction"] == "up" and r["kind"] in ("squares", "stripes")
        ]
    header = ["c", "epsilon", "squares_half", "squares_low", "squares_high"]
    write_atomic(args.results / "stripes.csv", csv_table(header, rows))
    header = ["c", "epsilon", "alpha", "realization", "kind", "case2_fraction"]
    write_atomic(args.results / "case2.csv", csv_table(header, fractions))
    _plot_case2(fractions, args.results / "case2.png", args)


CASE2_BOUNDS = {"squares": (0.85, "above"), "stripes": (0.80, "below")}
"""dict: the paper's Case-2 fractions: squares above 85 %, stripes below 80 %"""


def _plot_case2(fractions: list[list], path: Path, args) -> None:
    """Histograms of the Case-2 fraction of every square and stripe point from noise,
    one per c, with the paper's bound."""
    import matplotlib as mpl

    mpl.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), layout="constrained")
    low = min([0.5, *(f[5] for f in fractions)])  # every point in a bin
    bins = [low + (1 - low) * n / 50 for n in range(51)]
    for ax, (kind, (bound, side)) in zip(axes, CASE2_BOUNDS.items(), strict=True):
        for c in args.cs:
            values = [f[5] for f in fractions if f[0] == c and f[4] == kind]
            if values:
                ax.hist(values, bins=bins, histtype="step", label=f"c = {c:g}")
        ax.axvline(bound, color="k", linestyle="--", label=f"paper: {side} {bound:g}")
        ax.set_xlabel("Case-2 fraction")
        ax.set_title(f"{kind} from noise, every point and realization")
        ax.legend(fontsize="small")
    axes[0].set_ylabel("points")
    fig.savefig(path, dpi=110)
    plt.close(fig)


PARTS = {"grid": grid, "hysteresis": hysteresis, "stripes": stripes}


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments and run a part."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("part", choices=PARTS)
    parser.add_argument("--out", type=Path, default=Path("ensembles"))
    parser.add_argument("--results", type=Path, default=RESULTS)
    parser.add_argument(
        "--cs", type=float, nargs="+", default=[0.3, 0.5, 0.7, 1.0, 1.5]
    )
    parser.add_argument(
        "--eps", type=float, nargs="+", default=[-3, -2, -1, 0, 1, 2, 3]
    )
    parser.add_argument(
        "--alpha",
        type=float,
        nargs=3,
        default=[0.1, 12, 0.1],
        metavar=("START", "STOP", "STEP"),
    )
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--size", type=int, default=32)
    parser.add_argument("--sizes", type=int, nargs="+", default=[32])
    parser.add_argument("--realizations", type=int, default=4)
    parser.add_argument("--workers", type=int, help="local workers (default: cores)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    args.results.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    PARTS[args.part](args)
    _logger.info("%s took %.1f s", args.part, time.perf_counter() - start)


if __name__ == "__main__":
    main()
