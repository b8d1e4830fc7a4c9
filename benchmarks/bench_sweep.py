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
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
import time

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
    args = parser.parse_args()
    e0, e1, count = (float(v) for v in args.eps.split(":"))
    spec = SweepSpec(
        epsilons=epsilon_range(e0, e1, int(count)),
        alphas=alpha_range(*(float(v) for v in args.alpha.split(":"))),
        steps=args.steps,
        size=args.size,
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
