"""Where the map's long-time state has period 4: one condition, and cycles of them.

Every point is a cycle of conditions run from the paper's noisy flat layer (mean 10,
noise 1e-3, noise seed ``--seed``) on a periodic grid of ``--size`` cells (dx = 1)
for ``--steps`` collisions; the last 25 states give the period
(:func:`pdegran.analysis.period`, rtol 0.1, periods 1 to 12) and the last four the
pattern of each phase (:func:`~pdegran.analysis.classify`) and its temporal
signature (the sign of each state's correlation with the first of the four). A
point is *flat* (all four states flat), or has period *1*, *2*, *4*, or *other*
(3, 6, ..., or none within 12). Three families of cycles:

- ``single``: one condition (alpha, eps), alpha up to 100, far above Fig. 4;
- ``mobility``: two kinds of collision at one alpha, A = (alpha, eps) and
  B = (alpha, -eps) (Fig. 5's drive is AB), in the cycles AB, AAB, AABB and AAAB;
- ``strength``: two strengths at one eps, A = (alpha_A, eps), B = (alpha_B, eps),
  in the same cycles (an effective two-frequency drive: strong and weak collisions).

Every point is a task (``period4_points.py`` beside this script) run by
:func:`pdegran.sweeps.drive` and kept in its :class:`~pdegran.sweeps.TaskStore` in
``--work``, so an interrupted search continues with ``--resume``. Writes into
``--out``: ``points.csv`` (one row per point), ``period_map.png`` (the category of
every point, one panel per family, cycle and eps), ``period4_states.png`` (the four
phases of one point of each kind of period-4 state found), ``scenes.csv`` (each
registered ``f4-*`` scene with noise seeds 0 to 4, judged the same way) and
``search.json`` (settings, counts, wall time).

Run: ``python studies/period4/run.py --work period4_work --workers 2``
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import period4_points as pp

from pdegran.core.io import csv_table, write_atomic
from pdegran.scenes import get_scene, registered_scenes
from pdegran.sweeps import Task, TaskStore, connect, drive, single

HERE = Path(__file__).resolve().parent
CYCLES = ("AB", "AAB", "AABB", "AAAB")
"""tuple: the cycles of two kinds of collision A and B"""
COLORS = {
    "flat": "#dddddd",
    "1": "black",
    "2": "tab:blue",
    "4": "tab:red",
    "other": "tab:orange",
}
COLUMNS = ["family", "cycle", "panel_epsilon", "x", "y", "category", "period"]
COLUMNS += ["signature", "character", "beyond_2", "kinds", "std", "conditions", "key"]


def alphas(low: float, high: float, count: int) -> list[float]:
    """`count` values from low to high, geometrically spaced, 3 significant digits."""
    return [float(f"{a:.3g}") for a in np.geomspace(low, high, count)]


def panels(args) -> list[dict]:
    """The maps: per family, cycle and (strength) eps, its axes and points."""
    found = []
    if "single" in args.families:
        xs = alphas(1, 100, args.points + args.points // 3)
        axes = {"x": xs, "y": args.epsilons, "xlabel": "alpha", "ylabel": "eps"}
        found.append({"family": "single", "cycle": "A", "epsilon": None} | axes)
    if "mobility" in args.families:
        ys = [e for e in args.epsilons if e != 0]
        axes = {"x": alphas(1, 40, args.points), "y": ys, "xlabel": "alpha"}
        axes["ylabel"] = "eps of A (B: -eps)"
        for cycle in CYCLES:
            found.append({"family": "mobility", "cycle": cycle, "epsilon": None} | axes)
    if "strength" in args.families:
        values = alphas(0.1, 40, max(2, 3 * args.points // 4))
        axes = {"x": values, "y": values, "xlabel": "alpha_A", "ylabel": "alpha_B"}
        for eps in args.strength_epsilons:
            for cycle in CYCLES:
                found.append(
                    {"family": "strength", "cycle": cycle, "epsilon": eps} | axes
                )
    return found


def conditions(panel: dict, x: float, y: float) -> list[list[float]]:
    """The cycle of conditions of one point of a panel."""
    if panel["family"] == "single":
        return [[x, y]]
    if panel["family"] == "mobility":
        a, b = [x, y], [x, -y]
    else:
        a, b = [x, panel["epsilon"]], [y, panel["epsilon"]]
    return [a if kind == "A" else b for kind in panel["cycle"]]


def character(signature: str) -> str:
    """How a period-4 state changes sign over its four phases."""
    if signature == "+-+-":
        return "f/2"  # sign at every collision, the cycle's imprint on top
    if signature.count("-") == 2:
        return "f/4"  # sign every second collision
    if signature == "++++":
        return "no sign change"
    return "held"  # one or two weak collisions of four keep the sign


def unusual(record: dict) -> bool:
    """Whether a point's last states are kept: period 4 or other (for the figure)."""
    return record["category"] in ("4", "other")


def measure(args) -> list[dict]:
    """Every point of every panel: a task each, kept in the store ``--work``."""
    store = TaskStore(args.work)
    rows, chains, seen = [], [], set()
    for panel in panels(args):
        for y in panel["y"]:
            for x in panel["x"]:
                cycle = conditions(panel, x, y)
                key = pp.key(cycle, args.size, args.steps, args.seed)
                fn_args = (cycle, args.size, args.steps, args.seed)
                if key not in seen:
                    seen.add(key)
                    task = Task(
                        key, pp.run_point, fn_args, array="states", keep=unusual
                    )
                    chains.append(single(task))
                rows.append({"panel": panel, "x": x, "y": y, "key": key})
    with connect(workers=args.workers) as client:
        computed = drive(chains, store, client)
    for row in rows:
        row["record"] = store.read(row["key"])
    args.computed, args.tasks = computed, len(chains)
    return rows


def scene_names() -> list[str]:
    """The registered period-4 scenes (``f4-*``)."""
    return sorted(name for name in registered_scenes() if name.startswith("f4-"))


def measure_scenes(args) -> list[dict]:
    """Every ``f4-*`` scene with noise seeds 0 to ``--scene-seeds`` - 1."""
    store = TaskStore(args.work)
    keys, chains = [], []
    for name in scene_names():
        scene = get_scene(name)
        cycle = [[c.alpha, c.epsilon] for c in scene.conditions]
        for seed in range(args.scene_seeds):
            key = f"scene-{name}-" + pp.key(cycle, scene.size, scene.steps, seed)
            chains.append(single(Task(key, pp.run_scene, (name, seed))))
            keys.append(key)
    with connect(workers=args.workers) as client:
        args.computed += drive(chains, store, client)
    return [store.read(key) for key in keys]


def scene_table(records: list[dict]) -> bytes:
    """``scenes.csv``: one row per scene and seed."""
    header = ["scene", "seed", "category", "period", "signature", "kinds", "std"]
    rows = [
        [r["scene"], r["seed"], r["category"], r["period"], r["signature"],
         "/".join(r["kinds"]), "/".join(f"{s:.3g}" for s in r["std"])]
        for r in records
    ]  # fmt: skip
    return csv_table(header, rows)


def table(rows: list[dict]) -> bytes:
    """``points.csv``: one row per point of every panel."""
    lines = []
    for row in rows:
        panel, record = row["panel"], row["record"]
        lines.append([
            panel["family"], panel["cycle"], panel["epsilon"], row["x"], row["y"],
            record["category"], record["period"], record["signature"],
            character(record["signature"]) if record["category"] == "4" else None,
            round(record["beyond_2"], 4), "/".join(record["kinds"]),
            "/".join(f"{s:.3g}" for s in record["std"]),
            " ".join(f"({a:g},{e:g})" for a, e in record["conditions"]), row["key"],
        ])  # fmt: skip
    return csv_table(COLUMNS, lines)


def title(panel: dict) -> str:
    """A panel's title: its family, cycle and eps."""
    if panel["family"] == "single":
        return "one condition (alpha, eps)"
    if panel["family"] == "mobility":
        return f"{panel['cycle']}: A = (alpha, eps), B = (alpha, -eps)"
    return f"{panel['cycle']}: A = (alpha_A, {panel['epsilon']:g}), B = (alpha_B, ...)"


def plot_map(rows: list[dict], path: Path, note: str) -> None:
    """One panel per family, cycle and eps: the category of every point."""
    grouped = collections.defaultdict(list)
    for row in rows:
        grouped[id(row["panel"])].append(row)
    groups = list(grouped.values())
    columns = 4
    lines = -(-len(groups) // columns)
    fig, axes = plt.subplots(
        lines, columns, figsize=(4 * columns, 3.4 * lines), squeeze=False
    )
    for ax, group in zip(axes.ravel(), groups, strict=False):
        panel = group[0]["panel"]
        xs, ys = panel["x"], panel["y"]
        for row in group:
            i, j = xs.index(row["x"]), ys.index(row["y"])
            color = COLORS[row["record"]["category"]]
            ax.add_patch(plt.Rectangle((i - 0.5, j - 0.5), 1, 1, color=color))
            if row["record"]["category"] == "4":
                mark = {"f/4": "*", "f/2": "."}.get(
                    character(row["record"]["signature"]), "x"
                )
                ax.plot(i, j, mark, color="white", ms=5)
            elif row["record"]["category"] == "other" and row["record"]["period"]:
                ax.text(i, j, row["record"]["period"], ha="center", va="center",
                        fontsize=6)  # fmt: skip
        ax.set(xlim=(-0.5, len(xs) - 0.5), ylim=(-0.5, len(ys) - 0.5))
        every = max(1, len(xs) // 5)
        ax.set_xticks(range(0, len(xs), every), [f"{v:g}" for v in xs[::every]])
        every = max(1, len(ys) // 6)
        ax.set_yticks(range(0, len(ys), every), [f"{v:g}" for v in ys[::every]])
        ax.set(xlabel=panel["xlabel"], ylabel=panel["ylabel"])
        ax.set_title(title(panel), fontsize=8)
    for ax in axes.ravel()[len(groups) :]:
        ax.axis("off")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLORS.values()]
    labels = ["flat", "period 1", "period 2", "period 4", "other (its period, or none)"]
    for mark, label in (
        ("*", "f/4"),
        (".", "f/2"),
        ("x", "some collisions keep the sign"),
    ):
        handles.append(plt.Line2D([], [], marker=mark, ls="", color="k"))
        labels.append(f"period 4: {label}")
    fig.legend(handles, labels, loc="upper center", ncol=8, fontsize=8, frameon=False)
    fig.suptitle(note, y=0.005, va="bottom", fontsize=8)
    fig.tight_layout(rect=(0, 0.02, 1, 0.97))
    fig.savefig(path, dpi=80)
    plt.close(fig)


def examples(rows: list[dict]) -> list[dict]:
    """One point of each kind of period-4 or other state: kinds, signature."""
    chosen = {}
    for row in rows:
        record = row["record"]
        if record["category"] not in ("4", "other"):
            continue
        kind = (record["category"], tuple(sorted(set(record["kinds"]))))
        kind += (record["signature"] if record["category"] == "4" else "",)
        chosen.setdefault(kind, row)
    return list(chosen.values())


def plot_states(rows: list[dict], store: TaskStore, path: Path, limit: int) -> None:
    """The last four states of one point of each kind of period-4 (and other) state."""
    picked = examples(rows)
    picked.sort(key=lambda row: row["record"]["category"] != "4")
    picked = picked[:limit] or []
    if not picked:
        fig, ax = plt.subplots(figsize=(6, 1))
        ax.text(0.5, 0.5, "no period-4 or other state found", ha="center")
        ax.axis("off")
        fig.savefig(path, dpi=80)
        plt.close(fig)
        return
    fig, axes = plt.subplots(
        len(picked), 4, figsize=(8, 2.2 * len(picked)), squeeze=False
    )
    for line, row in zip(axes, picked, strict=True):
        record = row["record"]
        states = store.read_array(row["key"])
        steps = record["steps"]
        for n, (ax, state) in enumerate(zip(line, states, strict=True)):
            ax.imshow(state.T, origin="lower", cmap="gray", interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"t={steps - 3 + n}: {record['kinds'][n]}", fontsize=7)
        cycle = " ".join(f"({a:g},{e:g})" for a, e in record["conditions"])
        label = f"period {record['period']}, {record['signature']}"
        line[0].set_ylabel(f"{cycle}\n{label}", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def parse_args(argv=None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--work", type=Path, default=Path("period4_work"))
    families = ["single", "mobility", "strength"]
    parser.add_argument("--families", nargs="+", default=families, choices=families)
    parser.add_argument("--points", type=int, default=12, help="alphas per axis")
    parser.add_argument(
        "--epsilons", type=float, nargs="+", default=[-3, -2, -1, 0, 1, 2, 3]
    )
    parser.add_argument("--strength-epsilons", type=float, nargs="+", default=[-3, 0])
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--steps", type=int, default=360)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--resume", action="store_true", help="continue --work")
    parser.add_argument("--examples", type=int, default=10, help="rows of states")
    parser.add_argument(
        "--scene-seeds", type=int, default=5, help="seeds of each f4-* scene (0: none)"
    )
    args = parser.parse_args(argv)
    if args.steps < pp.WINDOW:
        parser.error(f"--steps must be at least {pp.WINDOW}")
    if not args.resume and args.work.is_dir() and any(args.work.iterdir()):
        parser.error(f"{args.work} holds points: pass --resume to continue them")
    return args


def main(argv=None) -> dict:
    """Run the search, write the table, the figures and ``search.json``."""
    args = parse_args(argv)
    start = time.perf_counter()
    rows = measure(args)
    wall = time.perf_counter() - start
    counts = collections.Counter(row["record"]["category"] for row in rows)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.scene_seeds:
        scenes = measure_scenes(args)
        write_atomic(args.out / "scenes.csv", scene_table(scenes))
    scenes_wall = time.perf_counter() - start - wall
    write_atomic(args.out / "points.csv", table(rows))
    note = (
        f"{args.size}^2 grid, from noise (seed {args.seed}), "
        f"{args.tasks} runs of {args.steps} collisions"
    )
    plot_map(rows, args.out / "period_map.png", note)
    plot_states(rows, TaskStore(args.work), args.out / "period4_states.png",
                args.examples)  # fmt: skip
    where = ("out", "work", "resume", "computed", "tasks")  # not what was computed
    settings = {k: v for k, v in vars(args).items() if k not in where}
    summary = {
        "settings": json.loads(json.dumps(settings, default=str)),
        "points": len(rows),
        "runs": args.tasks,
        "computed": args.computed,
        "categories": dict(sorted(counts.items())),
        "wall_time_s": wall,
        "scenes_wall_time_s": scenes_wall,
    }
    write_atomic(args.out / "search.json", json.dumps(summary, indent=1).encode())
    return summary


if __name__ == "__main__":
    print(json.dumps(main()["categories"]))
