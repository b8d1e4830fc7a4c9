"""Wall time of a phase-diagram sweep on 1 and 2 Dask workers, and the speed-up.

Each repeat runs the same sweep on a fresh :func:`~pdegran.sweeps.local_cluster` of
each worker count in turn (so a slow phase of the shared machine affects both alike),
into a fresh directory. The cluster's start (seconds) and the workers' first loading
of the numba kernel are excluded: the workers are warmed with one step before timing,
and the start is reported separately. Prints the median wall time per worker count,
the workers' CPU time per point and the cores they got (CPU time over wall time: on
a machine busy with other work, two workers get less than two cores), the CPU time of
the rest of the sweep (this process: the client, the scheduler, the nannies and the
writing of each point) and its share of all the CPU time the sweep took ("rest/CPU"),
which on two cores competes with two workers, the ratio of
1 worker over N per repeat and its median, and the load average.

The default is a reduced Fig. 4 (64^2, alpha step 1, 100 steps per point); the full
default sweep is ``--alpha=0.1:12:0.1 --steps 300 --size 128`` (tens of minutes per
run). The machine is shared: trust ratios, not absolute times.

Run: ``python benchmarks/bench_sweep.py [--workers 1 2] [--repeats 3] [--size 64]``

``--compare`` times whole ``pdegran sweep`` commands instead, start-up included (the
process, the cluster, the writing of every file): the refined sweep (the default),
the dense scan (``--no-refine``) and, with ``--v020 DIR`` (a checkout of pdegran
0.2.0, commit 3233699), 0.2.0's dense scan, in turn in each repeat, each a fresh
process started from a script file as the installed ``pdegran`` command is (its
spawned workers import it), with ``PYTHONPATH`` set to the tree it runs. A tiny sweep
per tree first fills numba's cache, so no timed run compiles. It prints the median
wall time of each, the ratios measured within each repeat, the CPU time of the
processes, the load average, and whether each sweep's ``transitions.csv`` has the
dense scan's transitions (every side of every bracket within one alpha step, an open
side open)::

    python benchmarks/bench_sweep.py --compare --v020 /work/v020 --eps=-3:3:3 \
        --alpha=0.1:11:0.1 --size 64 --steps 300 --workers 2 --repeats 1
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# imported here as the pdegran command imports it: the workers import this main
# module before Dask sets their environment
import numba  # noqa: F401


def _warm() -> int:
    """Import the sweep's modules and load the compiled kernel in a worker (a point
    of a tiny sweep, classified)."""
    from pdegran.sweeps import SweepSpec, ramp_point

    tiny = SweepSpec(epsilons=(-3,), alphas=(3,), steps=10, size=16, radius=3)
    ramp_point(tiny.to_dict(), -3.0, 3.0, "up", None)
    return os.getpid()


def _cpu_seconds() -> float:
    """CPU time (user + system) of the calling process so far."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def timed_sweep(spec, workers: int) -> dict[str, float]:
    """Start a cluster of `workers`, warm it, run the sweep; return the start time,
    the sweep's wall time, the CPU time of the workers and of this process (the
    client, the scheduler, the nannies and the writing of the results), and the
    number of points."""
    from distributed import Client

    from pdegran.sweeps import local_cluster, run_sweep

    start = time.perf_counter()
    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.run(_warm)
        cpu = sum(client.run(_cpu_seconds).values())
        own = _cpu_seconds()
        ready = time.perf_counter()
        with tempfile.TemporaryDirectory() as out:
            result = run_sweep(spec, out, client=client, progress=False)
        done = time.perf_counter()
        own = _cpu_seconds() - own
        cpu = sum(client.run(_cpu_seconds).values()) - cpu
    return {
        "start": ready - start,
        "wall": done - ready,
        "cpu": cpu,
        "client": own,
        "points": result.computed,
    }


# --- whole commands: refined, dense, 0.2.0 -------------------------------------------
LAUNCHER = """import sys
from pdegran.cli import main
if __name__ == "__main__":
    sys.exit(main())
"""
"""str: the ``pdegran`` command as a script file (0.2.0's has no ``console``)"""

HERE = Path(__file__).resolve().parent.parent


def _children_cpu() -> float:
    """CPU time (user + system) of the finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_command(launcher: Path, tree: Path, argv: list[str]) -> dict[str, float]:
    """Run ``pdegran sweep ARGV`` of the pdegran in `tree` as a new process; return
    its wall time and the CPU time of it and its children (the cluster)."""
    env = os.environ | {"PYTHONPATH": str(tree)}
    env.pop("NUMBA_NUM_THREADS", None)  # as a user runs it
    cpu, start = _children_cpu(), time.perf_counter()
    subprocess.run(
        [sys.executable, str(launcher), "sweep", *argv],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return {"wall": time.perf_counter() - start, "cpu": _children_cpu() - cpu}


def _transitions(out: Path) -> list[dict[str, str]]:
    with open(out / "transitions.csv") as f:
        return list(csv.DictReader(f))


def same_transitions(out: Path, dense: Path, step: float) -> bool:
    """Whether the sweep in `out` has the transitions of the one in `dense`: the
    same rows, each side of every bracket within one alpha step, open sides open."""
    ours, theirs = _transitions(out), _transitions(dense)
    if [(t["epsilon"], t["transition"]) for t in ours] != [
        (t["epsilon"], t["transition"]) for t in theirs
    ]:
        return False
    for a, b in zip(ours, theirs, strict=True):
        for side in ("alpha_low", "alpha_high"):
            if (a[side] == "") != (b[side] == ""):
                return False
            if a[side] and abs(float(a[side]) - float(b[side])) > step * (1 + 1e-9):
                return False
    return True


def compare(args) -> None:
    """Time the refined sweep, the dense scan and 0.2.0's, side by side."""
    argv = [
        f"--eps={args.eps}",
        f"--alpha={args.alpha}",
        f"--steps={args.steps}",
        f"--size={args.size}",
        f"--workers={args.workers[-1]}",
        "--no-progress",
    ]
    variants = {"refined": (HERE, ["--refine"]), "dense": (HERE, ["--no-refine"])}
    if args.v020:
        variants["0.2.0"] = (Path(args.v020).resolve(), [])
    step = float(args.alpha.split(":")[2])
    if args.keep:
        Path(args.keep).mkdir(parents=True, exist_ok=True)
    folder = (
        contextlib.nullcontext(tempfile.mkdtemp(dir=args.keep))
        if args.keep
        else tempfile.TemporaryDirectory()
    )
    with folder as tmp:
        if args.keep:
            print(f"the sweeps go to {tmp} (kept)")
        launcher = Path(tmp) / "pdegran_command.py"
        launcher.write_text(LAUNCHER)
        tiny = ["--eps=-3:3:2", "--alpha=1:3:1", "--steps=10", "--size=32"]
        for name, (tree, options) in variants.items():  # fill numba's cache
            out = ["--out", f"{tmp}/warm-{name}", *options, "--workers=1"]
            timed_command(launcher, tree, [*tiny, *out])
        print(
            f"sweep {' '.join(argv)}; load average {os.getloadavg()[0]:.2f} at the "
            "start"
        )
        runs: dict[str, list[dict[str, float]]] = {name: [] for name in variants}
        for repeat in range(args.repeats):
            outs = {}
            for name, (tree, options) in variants.items():
                outs[name] = Path(tmp) / f"{name}-{repeat}"
                run = timed_command(
                    launcher, tree, [*argv, *options, "--out", str(outs[name])]
                )
                with open(outs[name] / "points.csv") as f:
                    run["points"] = sum(1 for _ in f) - 1
                runs[name].append(run)
            for name, out in outs.items():
                run = runs[name][-1]
                print(
                    f"repeat {repeat}: {name:>7}: {run['wall']:7.1f} s wall, "
                    f"{run['cpu']:7.1f} s CPU, {run['points']} rows in points.csv, "
                    "transitions as dense: "
                    f"{same_transitions(out, outs['dense'], step)} (load "
                    f"{os.getloadavg()[0]:.2f})"
                )
    print(f"\n{'variant':>8} {'median wall [s]':>16} {'median CPU [s]':>15}")
    for name, timed in runs.items():
        wall = statistics.median(r["wall"] for r in timed)
        cpu = statistics.median(r["cpu"] for r in timed)
        print(f"{name:>8} {wall:>16.1f} {cpu:>15.1f}")
    for base in ("dense", "0.2.0"):
        if base not in runs:
            continue
        for name in runs:
            if name == base or (base == "dense" and name == "0.2.0"):
                continue
            pairs = zip(runs[name], runs[base], strict=True)
            ratios = [r["wall"] / b["wall"] for r, b in pairs]
            per = ", ".join(f"{r:.3f}" for r in ratios)
            print(
                f"wall of {name} / {base}: median {statistics.median(ratios):.3f} "
                f"({per})"
            )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


def main() -> None:
    """Parse the arguments, run the repeats, print the table."""
    from pdegran.sweeps import SweepSpec, alpha_range, epsilon_range

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--eps", default="-3:3:7", help="START:STOP:COUNT")
    parser.add_argument("--alpha", default="1:12:1", help="START:STOP:STEP")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--compare", action="store_true", help="refined, dense (and 0.2.0) commands"
    )
    parser.add_argument("--v020", metavar="DIR", help="a checkout of pdegran 0.2.0")
    parser.add_argument("--keep", metavar="DIR", help="--compare: keep the sweeps here")
    args = parser.parse_args()
    if args.compare:
        compare(args)
        return
    e0, e1, count = (float(v) for v in args.eps.split(":"))
    spec = SweepSpec(
        epsilons=epsilon_range(e0, e1, int(count)),
        alphas=alpha_range(*(float(v) for v in args.alpha.split(":"))),
        steps=args.steps,
        size=args.size,
        refine=False,  # every point, the same work in each repeat
    )
    print(
        f"sweep: {len(spec.epsilons)} eps x {len(spec.alphas)} alphas, "
        f"{spec.size}^2, {spec.steps} steps per point; "
        f"load average {os.getloadavg()[0]:.2f} at the start"
    )
    runs: dict[int, list[dict[str, float]]] = {n: [] for n in args.workers}
    for repeat in range(args.repeats):
        for n in args.workers:
            run = timed_sweep(spec, n)
            runs[n].append(run)
            print(
                f"repeat {repeat}: {n} worker(s): {run['wall']:6.1f} s wall, "
                f"{run['cpu']:6.1f} s CPU for {run['points']} points, the rest "
                f"{run['client']:.1f} s CPU (cluster start {run['start']:.1f} s, load "
                f"{os.getloadavg()[0]:.2f})"
            )
    base = args.workers[0]
    walls = {n: [run["wall"] for run in runs[n]] for n in args.workers}
    print(
        f"\n{'workers':>8} {'median wall [s]':>16} {'CPU s/point':>12} "
        f"{'cores used':>11} {'rest/CPU':>9} {'cluster start [s]':>18}"
    )
    for n, timed in runs.items():
        wall = statistics.median(walls[n])
        per_point = statistics.median(r["cpu"] / r["points"] for r in timed)
        cores = statistics.median(r["cpu"] / r["wall"] for r in timed)
        start = statistics.median(r["start"] for r in timed)
        rest = statistics.median(r["client"] / (r["client"] + r["cpu"]) for r in timed)
        print(
            f"{n:>8} {wall:>16.1f} {per_point:>12.3f} {cores:>11.2f} {rest:>9.1%} "
            f"{start:>18.1f}"
        )
    for n in args.workers[1:]:
        ratios = [a / b for a, b in zip(walls[base], walls[n], strict=True)]
        per = ", ".join(f"{r:.2f}" for r in ratios)
        median = statistics.median(ratios)
        print(f"speed-up of {n} over {base} worker(s): median {median:.2f} ({per})")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
