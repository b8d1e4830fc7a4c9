"""Where py-pde's time steppers fail on the diffusion stage: a map of the (h, dx) plane.

One map step diffuses over D t_d = 3.65 (the paper's value) in n substeps of
h = D t_d / n. For each time-stepping method, grid spacing dx (on a fixed box of side
L = 32) and n, this script runs py-pde's own solver on ``DiffusionPDE`` directly (not
through pdegran's stage, which refuses the unstable settings before running) and
classifies the point:

- **unstable**: one map step amplifies the stiffest Fourier mode of py-pde's Laplacian
  (the checkerboard for its 5-point stencil): its root-mean-square amplitude grows by
  more than 1e-9 relative, or becomes non-finite;
- **not converged**: py-pde's fixed-point iteration (implicit Euler, Crank-Nicolson)
  raised its ConvergenceError (``maxiter`` = 100 iterations without the root-mean-square
  change falling below ``maxerror`` = 1e-4), on that mode or on the pattern below;
- **inaccurate**: stable and converged, but one map step applied to the density that a
  saturated squares pattern (alpha 3, eps -3, R 6, after 40 steps) hands to the second
  stage differs from the exact solution of the same finite-difference equation
  (``diffusion_method="spectral-fd"``) by more than 2 % (root-mean-square error relative
  to the fluctuation of the exact result);
- **stable and accurate**: otherwise.

Lines mark the bounds beyond which pdegran's stage refuses a method before running
(from the symbol of py-pde's Laplacian, max|lambda| = 8 / dx^2): explicit Euler
h <= dx^2/4, RK4 h <= 2.785 dx^2/8, implicit Euler's iteration h < dx^2/8,
Crank-Nicolson's with explicit_fraction = 0 h < dx^2/4; with pdegran's default
under-relaxation (``explicit_fraction=None``: none up to h = dx^2/8, then as much as
needed) Crank-Nicolson's iteration contracts for every h. Euler and RK4 run on
py-pde's numpy backend (the same py-pde code, no compilation), implicit Euler and
Crank-Nicolson on numba (numba compiles every point anew, seconds each: the run takes
tens of minutes). Writes a PNG and the CSV of every point.

Every (dx, method) is a task (``stability_points.py`` beside this script) run by
:func:`pdegran.sweeps.drive` and kept in its :class:`~pdegran.sweeps.TaskStore` in
``--work`` (the sweeps' store), so an interrupted map continues with ``--resume``.

Run: ``python studies/stability_map/run.py [--out results/stability_map.png]``
(``--replot`` redraws the PNG from the CSV)
"""

from __future__ import annotations

import argparse
import csv
import math
import re
from pathlib import Path

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import stability_points as sp

from pdegran.sweeps import Task, TaskStore, connect, drive, single

HERE = Path(__file__).resolve().parent
CLASSES = sp.CLASSES
DIFFUSION, ACCURACY, PANELS = sp.DIFFUSION, sp.ACCURACY, sp.PANELS


def slug(title: str) -> str:
    """A panel's title as part of a file name."""
    return re.sub(r"[^a-z0-9.=-]+", "_", title.lower()).strip("_")


def measure(args) -> list[dict]:
    """Classify every point of the map: one task per dx and method, kept in the
    task store ``--work`` (so that ``--resume`` recomputes nothing finished)."""
    store = TaskStore(args.work)
    keys = []
    chains = []
    titles = [t for t in PANELS if not args.numpy_only or PANELS[t][2] == "numpy"]
    for dx in args.spacings:
        for title in titles:
            key = f"dx{dx:g}-{slug(title)}-w{args.window}-L{args.length:g}"
            fn_args = (args.length, dx, title, args.window)
            chains.append(single(Task(key, sp.measure_panel, fn_args)))
            keys.append(key)
    with connect(workers=args.workers) as client:
        drive(chains, store, client)
    rows = [row for key in keys for row in store.read(key)["rows"]]
    return [{k: math.nan if v is None else v for k, v in row.items()} for row in rows]


def plot(rows: list[dict], path: Path) -> None:
    """One panel per method in the (h, dx) plane, with pdegran's refusal bounds."""
    fig, grid = plt.subplots(2, 3, figsize=(12, 7.5), sharex=True, sharey=True)
    axes = grid.ravel()
    spacings = sorted({row["dx"] for row in rows})
    dx_line = np.geomspace(min(spacings) / 1.3, max(spacings) * 1.3)
    for ax, (title, (*_, bound)) in zip(axes, PANELS.items(), strict=False):
        for label, (marker, color) in CLASSES.items():
            points = [r for r in rows if r["method"] == title and r["class"] == label]
            ax.scatter(
                [r["h"] for r in points],
                [r["dx"] for r in points],
                marker=marker,
                color=color,
                label=label,
            )
        if bound is not None:  # h max|lambda| = bound with max|lambda| = 8 / dx^2
            label = "pdegran refuses beyond"
            ax.plot(bound * dx_line**2 / 8, dx_line, "k--", lw=1, label=label)
        ax.set(xscale="log", yscale="log", title=title)
        ax.title.set_fontsize(10)
    for ax in grid[1]:
        ax.set_xlabel("h = D t_d / diffusion_steps")
    for ax in grid[:, 0]:
        ax.set_ylabel("dx")
    axes[0].set_yticks(spacings, [f"{dx:g}" for dx in spacings])
    axes[0].yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    handles, labels = axes[0].get_legend_handles_labels()
    axes[-1].axis("off")
    axes[-1].legend(handles, labels, loc="center", frameon=False)
    fig.suptitle(
        f"py-pde's time steppers over one map step of D t_d = {DIFFUSION} on a box "
        f"of side 32 (inaccurate: > {ACCURACY:.0%} error against spectral-fd)",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(path, dpi=100)


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, classify the points (or replot), write CSV and PNG."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=32.0)
    parser.add_argument("--spacings", type=float, nargs="+", default=[2, 1, 0.5, 0.25])
    parser.add_argument("--window", type=int, default=3)
    parser.add_argument(
        "--out", type=Path, default=HERE / "results" / "stability_map.png"
    )
    parser.add_argument(
        "--work",
        type=Path,
        default=Path("stability_map_work"),
        help="the task store of the points (resumable)",
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--resume", action="store_true", help="continue --work")
    parser.add_argument(
        "--numpy-only",
        action="store_true",
        help="only the methods on py-pde's numpy backend (Euler, RK4: no compiling)",
    )
    parser.add_argument(
        "--replot", action="store_true", help="only plot the CSV written before"
    )
    args = parser.parse_args(argv)
    table = args.out.with_suffix(".csv")
    if args.replot:
        with open(table, newline="") as file:
            rows = list(csv.DictReader(file))
        for row in rows:
            row["h"], row["dx"] = float(row["h"]), float(row["dx"])
        plot(rows, args.out)
        return
    if not args.resume and args.work.is_dir() and any(args.work.iterdir()):
        parser.error(f"{args.work} holds points: pass --resume to continue them")
    rows = measure(args)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(table, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, args.out)


if __name__ == "__main__":
    main()
