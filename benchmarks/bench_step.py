"""Cost of one step of the granular map, against pdegran 0.2.0's.

Prints, in one run, medians of timings taken in turn (so a slow phase of the shared
machine affects all candidates alike) and the medians of the per-round ratios:

1. float64, grids 64^2..512^2, R = 3, 6, 12: the first stage (grain transfer) and a
   full step, new against 0.2.0 (``_kernel_0_2_0.py``, kept as data), the new first
   stage's throughput in pair-visits per second (one pair-visit = one site-neighbour
   pair in one pass; a step visits 2 N K pairs) and nanoseconds per pair-visit
   (constant when the cost grows as N K). A full step is the solver loop's work for
   one step: 0.2.0's step (its kernel and compiled spectral diffusion on a copy of
   the state) and the finiteness check, against the model's compiled loop over
   steps (``eq.make_loop``, which checks each step); section 4 times the solver's
   stepper.
2. float32 against float64 (first stage and full step), now and in 0.2.0.
3. The area disc against the lattice disc (first stage, R = 6).
4. Single-threaded small grids (32^2, 64^2, R = 6), where sweeps run many grids on
   worker processes: the full step (now: the map solver's stepper, 200 steps in one
   call, as a run makes them between two trackers' calls), the two stages called
   alone, the rest (full step minus both: negative where one compiled call of many
   steps saves the stages' own call overhead), numba's allocations per step in that
   call (0.2.0: per step, as its loop was in Python), for 0.2.0 and now; and what one
   ``eq.solve`` call costs besides its steps (building the stages, py-pde's
   controller), which a sweep pays once per point.
5. The readable NumPy twin against the kernel (128^2, R = 6).
6. With ``--threads 2`` (and NUMBA_NUM_THREADS >= 2), a full step on 2 threads
   against 1 (``--thread-size``, 512^2 by default), each stage alone, and arithmetic
   alone (lines that stay in the L1 caches: how well the machine's cores run in
   parallel at all). The full step's transforms run in blocks of lines on numba's
   threads (``diffuse_lines``); the second stage alone is the stage's own call,
   whose transforms run on DUCC0's threads.
7. The vector width of the first stage's inner loops as numba compiles them, and the
   first stage with 512-bit vectors against it: the same code in processes run in
   turn, one with LLVM's preference for 256-bit vectors switched off
   (``NUMBA_CPU_FEATURES=<host features>,-prefer-256-bit``, process-wide).
8. Walls and containers (128^2, R = 6): the first stage and a full step in a box, a
   channel and a circular cell against the periodic grid (the box's full step
   diffuses by the DCT, the cell's by "container-exact" and by "container-explicit"
   with the fewest stable substeps).

On one numba thread the clock is the process's CPU time, which a shared machine's
other jobs do not inflate by descheduling it; on more, wall time.

Run: ``NUMBA_NUM_THREADS=1 python benchmarks/bench_step.py [--sizes 64 128]
[--radii 6] [--rounds 7] [--threads 2]``. The machine is shared: trust ratios, not
absolute times.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("NUMBA_NRT_STATS", "1")  # count numba's allocations

import numba as nb
import numpy as np
import pde
from _baseline import load_baseline
from numba.core.runtime import rtsys
from scipy import fft

import pdegran
from pdegran.models.granular import Condition, TransferStage
from pdegran.models.granular._transfer_numpy import transfer_numpy
from pdegran.models.granular.disc import make_disc

baseline_0_2_0 = load_baseline("_kernel_0_2_0")


def clock() -> float:
    """CPU time of the process on one numba thread, else wall time (seconds)."""
    return time.process_time() if nb.get_num_threads() == 1 else time.perf_counter()


class InTurn:
    """Timings of several candidates taken in turn, and ratios per round."""

    def __init__(
        self, candidates: dict, rounds: int, seconds: float = 0.03, clock=clock
    ):
        """Time each candidate once per round, over enough calls for `seconds`."""
        calls = {}
        for name, func in candidates.items():
            func()  # warm up
            start = clock()
            func()
            calls[name] = max(1, round(seconds / max(clock() - start, 1e-6)))
        self.samples = {name: [] for name in candidates}
        for _ in range(rounds):
            for name, func in candidates.items():
                start = clock()
                for _ in range(calls[name]):
                    func()
                self.samples[name].append((clock() - start) / calls[name])

    def median(self, name: str) -> float:
        """The median time per call of `name`."""
        return statistics.median(self.samples[name])

    def ratio(self, name: str, reference: str) -> float:
        """The median over rounds of the time of `name` over that of `reference`."""
        pairs = zip(self.samples[name], self.samples[reference], strict=True)
        return statistics.median(a / b for a, b in pairs)


def patterned_state(size: int, dtype=np.float64) -> pde.ScalarField:
    """A saturated squares pattern, so the timings see realistic data."""
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=6)
    state = eq.solve(pdegran.initial_state(grid, seed=0), t_range=60, tracker=None)
    return pde.ScalarField(grid, state.data, dtype=dtype)


class Baseline:
    """0.2.0's first stage and full step (its kernel and spectral diffusion)."""

    def __init__(self, shape, radius, diffusion=3.65, dtype=np.float64):
        disc = make_disc(radius, 1.0)
        pad = disc.reach
        padded = (shape[0] + 2 * pad, shape[1] + 2 * pad)
        sizes = (padded, padded, shape, shape, shape)
        self.work = tuple(np.empty(size, dtype) for size in sizes)
        self.disc = (disc.di, disc.dj, disc.weights.astype(dtype))
        status = np.arange(1, disc.size + 1) / disc.size
        table = np.concatenate([[0.0], 3.0 / disc.size * status**-3.0])
        self.scale_args = (table.astype(dtype),)
        self.c = dtype(0.7)
        k0 = 2 * np.pi * fft.fftfreq(shape[0])
        k1 = 2 * np.pi * fft.rfftfreq(shape[1])
        factor = np.exp(-diffusion * (k0[:, None] ** 2 + k1[None, :] ** 2))
        self.factor = factor.astype(dtype)
        self.step_work = np.empty(shape, dtype)

    def transfer(self, density, out):
        kernel = baseline_0_2_0.transfer_0_2_0
        return int(kernel(density, out, self.work, self.disc, self.c, self.scale_args))

    def diffuse(self, density):
        baseline_0_2_0.diffuse_0_2_0(density, self.factor)

    def step(self, data):
        """0.2.0's ``make_steps`` step: both stages on a contiguous copy."""
        work = self.step_work
        work[...] = data
        case2 = self.transfer(work, work)
        self.diffuse(work)
        data[...] = work
        return case2

    def steps(self, data, number):
        run_steps(self.step, data, number)


def run_steps(step, data, number):
    """The solver loop's work: `number` steps, each checked for non-finite values."""
    for _ in range(number):
        step(data)
        if not np.isfinite(data.sum()):
            raise FloatingPointError


def model_steps(eq, state):
    """The solver's work now: ``run(data, number)`` makes `number` steps through the
    model's compiled loop (``eq.make_loop``), which checks each for finiteness."""
    loop = eq.make_loop(state)

    def run(data, number):
        if loop(data, 0, number)[0] < number:
            raise FloatingPointError

    return run


def squares_model(radius: float) -> pdegran.GranularPDE:
    """The paper's squares condition with radius R."""
    return pdegran.GranularPDE(alpha=3, epsilon=-3, radius=radius)


def table_stage_and_step(sizes, radii, rounds):
    """Section 1: new against 0.2.0 in float64."""
    print("\n1. float64, new against 0.2.0 (ratios < 1: faster)")
    print(
        f"{'grid':>7} {'R':>3} {'K':>4} {'stage 1':>9} {'new/0.2.0':>9} "
        f"{'full step':>10} {'new/0.2.0':>9} {'pairs/s':>9} {'ns/pair':>7}"
    )
    for size in sizes:
        state = patterned_state(size)
        for radius in radii:
            if 2 * radius < size:
                print(row_stage_and_step(state, radius, rounds))


def row_stage_and_step(state, radius, rounds) -> str:
    """One row of section 1."""
    density = state.data.copy()
    out, old_data, new_data = np.empty_like(density), density.copy(), density.copy()
    baseline = Baseline(density.shape, radius)
    eq = squares_model(radius)
    stage = TransferStage(density.shape, 1.0, eq.conditions[0])
    run = model_steps(eq, state)
    steps = max(2, round(0.05 / step_estimate(stage, density)))
    result = InTurn(
        {
            "old first": lambda: baseline.transfer(density, out),
            "new first": lambda: stage(density, out),
            "old full": lambda: baseline.steps(old_data, steps),
            "new full": lambda: run(new_data, steps),
        },
        rounds,
    )
    first = result.median("new first")
    pairs = 2 * density.size * stage.disc_size
    return (
        f"{density.shape[0]:>5}^2 {radius:>3g} {stage.disc_size:>4} "
        f"{first * 1e3:>7.3f}ms {result.ratio('new first', 'old first'):>9.2f} "
        f"{result.median('new full') / steps * 1e3:>8.3f}ms "
        f"{result.ratio('new full', 'old full'):>9.2f} "
        f"{pairs / first:>9.2e} {first / pairs * 1e9:>7.3f}"
    )


def step_estimate(stage, density) -> float:
    """Rough seconds per step, to choose how many steps a sample runs."""
    out = np.empty_like(density)
    stage(density, out)
    start = time.perf_counter()
    stage(density, out)
    return (time.perf_counter() - start) * 1.3


def table_float32(sizes, rounds, radius=6.0):
    """Section 2: float32 against float64, now and in 0.2.0."""
    print("\n2. float32 against float64 (R = 6)")
    print(
        f"{'grid':>7} {'stage 1 f32/f64':>16} {'full step f32/f64':>18} "
        f"{'0.2.0: stage 1':>15} {'full step':>10}"
    )
    for size in sizes:
        print(row_float32(patterned_state(size), radius, rounds))


def row_float32(state64, radius, rounds) -> str:
    """One row of section 2."""
    state32 = pde.ScalarField(state64.grid, state64.data, dtype=np.float32)
    eq = squares_model(radius)
    shape, cond = state64.data.shape, eq.conditions[0]
    stage64 = TransferStage(shape, 1.0, cond)
    stage32 = TransferStage(shape, 1.0, cond, dtype=np.float32)
    d64, d32 = state64.data.copy(), state32.data.copy()
    o64, o32 = np.empty_like(d64), np.empty_like(d32)
    steps = max(2, round(0.05 / step_estimate(stage64, d64)))
    run64, run32 = (model_steps(eq, s) for s in (state64, state32))
    old64 = Baseline(shape, radius)
    old32 = Baseline(shape, radius, dtype=np.float32)
    result = InTurn(
        {
            "f64 first": lambda: stage64(d64, o64),
            "f32 first": lambda: stage32(d32, o32),
            "f64 full": lambda: run64(d64.copy(), steps),
            "f32 full": lambda: run32(d32.copy(), steps),
            "old f64 first": lambda: old64.transfer(d64, o64),
            "old f32 first": lambda: old32.transfer(d32, o32),
            "old f64 full": lambda: old64.steps(d64.copy(), steps),
            "old f32 full": lambda: old32.steps(d32.copy(), steps),
        },
        rounds,
    )
    return (
        f"{shape[0]:>5}^2 {result.ratio('f32 first', 'f64 first'):>16.2f} "
        f"{result.ratio('f32 full', 'f64 full'):>18.2f} "
        f"{result.ratio('old f32 first', 'old f64 first'):>15.2f} "
        f"{result.ratio('old f32 full', 'old f64 full'):>10.2f}"
    )


def table_area(rounds, size=128, radius=6.0):
    """Section 3: the area disc against the lattice disc."""
    state = patterned_state(size)
    density, out = state.data.copy(), np.empty_like(state.data)
    stages = {
        disc: TransferStage(
            density.shape,
            1.0,
            Condition(alpha=3, epsilon=-3, radius=radius, c=0.7, disc=disc),
        )
        for disc in ("lattice", "area")
    }
    result = InTurn(
        {disc: (lambda s=stage: s(density, out)) for disc, stage in stages.items()},
        rounds,
    )
    k_lattice, k_area = stages["lattice"].disc_size, stages["area"].disc_size
    print(
        f"\n3. area disc against lattice disc, {size}^2, R = {radius:g}: first stage "
        f"{result.ratio('area', 'lattice'):.2f}x (K = {k_area} against {k_lattice}; "
        f"per pair-visit {result.ratio('area', 'lattice') * k_lattice / k_area:.2f}x)"
    )


def allocations_per_call(func, calls: int = 20) -> float:
    """Numba's allocations per call of `func` (NRT statistics)."""
    func()
    before = rtsys.get_allocation_stats().alloc
    for _ in range(calls):
        func()
    return (rtsys.get_allocation_stats().alloc - before) / calls


def table_small(rounds, sizes=(32, 64), radius=6.0):
    """Section 4: single-threaded small grids, 0.2.0 against now."""
    print(f"\n4. small grids, one thread (R = {radius:g}), times per step")
    print(
        f"{'grid':>7} {'':>6} {'full step':>10} {'stage 1':>9} {'stage 2':>9} "
        f"{'loop':>8} {'allocs':>7} {'new/0.2.0':>10}"
    )
    threads = nb.get_num_threads()
    nb.set_num_threads(1)
    try:
        for size in sizes:
            print(rows_small(patterned_state(size), radius, rounds))
        print(row_fixed_cost(rounds))
    finally:
        nb.set_num_threads(threads)


def row_fixed_cost(rounds, size=8, radius=1.5, steps=200) -> str:
    """What a step costs with almost no work: 8^2, R = 1.5 (K = 8)."""
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    eq = squares_model(radius)
    state = eq.initial_state(grid, seed=0)
    stepper = pdegran.MapSolver(eq).make_stepper(state)
    baseline, data = Baseline(state.data.shape, radius), state.data.copy()
    result = InTurn(
        {
            "old": lambda: baseline.steps(data, steps),
            "new": lambda: stepper(state, 0, steps),
        },
        rounds,
    )
    old, new = (result.median(key) / steps * 1e6 for key in ("old", "new"))
    return (
        f"{'':>14} fixed cost of a step ({size}^2, R = {radius:g}): {new:.1f} us, "
        f"0.2.0 {old:.1f} us ({result.ratio('new', 'old'):.2f}x)"
    )


def rows_small(state, radius, rounds, steps=200) -> str:
    """The two rows (0.2.0 and now) of section 4 for one grid."""
    data = state.data.copy()
    out = np.empty_like(data)
    baseline = Baseline(data.shape, radius)
    eq = squares_model(radius)
    ((transfer, diffusion),) = eq.make_stages(state)
    stepper = pdegran.MapSolver(eq).make_stepper(state)
    running = state.copy()

    result = InTurn(
        {
            "old full": lambda: baseline.steps(data, steps),
            "new full": lambda: stepper(running, 0, steps),
            "old first": lambda: baseline.transfer(data, out),
            "new first": lambda: transfer(data, out),
            "old second": lambda: baseline.diffuse(out),
            "new second": lambda: diffusion(out),
        },
        rounds,
    )
    allocs = {
        "old": allocations_per_call(lambda: baseline.steps(data, 1)),
        "new": allocations_per_call(lambda: stepper(running, 0, steps), 3) / steps,
    }
    rows = []
    for label, key in (("0.2.0", "old"), ("now", "new")):
        full = result.median(f"{key} full") / steps
        first = result.median(f"{key} first")
        second = result.median(f"{key} second")
        ratio = result.ratio("new full", "old full") if key == "new" else 1
        rows.append(
            f"{data.shape[0]:>5}^2 {label:>6} {full * 1e6:>8.1f}us "
            f"{first * 1e6:>7.1f}us {second * 1e6:>7.1f}us "
            f"{(full - first - second) * 1e6:>6.1f}us {allocs[key]:>7.2f} "
            f"{ratio:>10.2f}"
        )
    setup = InTurn(
        {
            "solve": lambda: eq.solve(state, t_range=1, tracker=None),
            "step": lambda: stepper(running, 0, 1),
        },
        rounds,
    )
    extra = (setup.median("solve") - setup.median("step")) * 1e3
    rows.append(f"{'':>14} eq.solve costs {extra:.2f} ms besides its steps")
    return "\n".join(rows)


def table_numpy(rounds):
    """Section 5: the NumPy twin against the compiled kernel."""
    density = patterned_state(128).data
    params = {"alpha": 3, "epsilon": -3, "radius": 6}
    stage = TransferStage(density.shape, 1.0, Condition(c=0.7, **params))
    out = np.empty_like(density)
    result = InTurn(
        {
            "kernel": lambda: stage(density, out),
            "numpy": lambda: transfer_numpy(density, **params),
        },
        max(3, rounds // 2),
    )
    print(
        f"\n5. 128^2, R = 6: the NumPy twin (np.roll over the disc) takes "
        f"{result.ratio('numpy', 'kernel'):.0f}x the kernel's time"
    )


@nb.njit(parallel=True)
def _arithmetic(rows, repeats):
    """Arithmetic on lines of 256 values that stay in each core's L1 cache: what the
    machine's cores give in parallel, without memory traffic."""
    for k in nb.prange(rows.shape[0]):
        row = rows[k]
        for _ in range(repeats):
            for j in range(row.shape[0]):
                row[j] = row[j] * 0.999999 + 1e-7


def table_threads(threads: int, rounds: int, size: int = 512):
    """Section 6: a full step on several threads against one (wall time)."""
    available = nb.config.NUMBA_NUM_THREADS
    if threads > available:
        print(f"\n6. threads: skipped, NUMBA_NUM_THREADS={available} < {threads}")
        return
    state = patterned_state(size)
    eq = squares_model(6.0)
    steps_of_model = model_steps(eq, state)
    ((transfer, diffuse),) = eq.make_stages(state)
    data = state.data.copy()
    out = np.empty_like(data)
    steps = max(2, round(2e6 / size**2))
    work = {
        "full step": lambda: steps_of_model(data, steps),
        "first stage": lambda: [transfer(state.data, out) for _ in range(steps)],
        "second stage": lambda: [diffuse(data) for _ in range(steps)],
        "arithmetic alone": lambda: _arithmetic(np.ones((64, 256)), 2000),
    }

    def run(number, what):
        nb.set_num_threads(number)
        work[what]()

    try:
        candidates = {
            f"{number} {what}": functools.partial(run, number, what)
            for what in work
            for number in (1, threads)
        }
        result = InTurn(candidates, rounds, clock=time.perf_counter)
    finally:
        nb.set_num_threads(available)
    ratios = ", ".join(
        f"{what} {result.ratio(f'{threads} {what}', f'1 {what}'):.2f}" for what in work
    )
    print(
        f"\n6. {size}^2, R = 6: on {threads} threads, the time of one thread times: "
        f"{ratios}"
    )


VECTOR_PROBE = """
import json, statistics, sys, time
import numpy as np
from pdegran.models.granular import Condition, TransferStage
size, radius, rounds = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
density = 10 + np.random.default_rng(0).uniform(-5, 5, (size, size))
result = {}
for dtype in ("float64", "float32"):
    data = density.astype(dtype)
    cond = Condition(alpha=3, epsilon=-3, radius=radius, c=0.7)
    stage, out = TransferStage(data.shape, 1.0, cond, dtype=dtype), np.empty_like(data)
    stage(data, out)
    samples = []
    for _ in range(rounds):
        start = time.process_time()
        stage(data, out)
        samples.append(time.process_time() - start)
    result[dtype] = statistics.median(samples) / (2 * data.size * stage.disc_size)
print(json.dumps(result))
"""


def loop_registers() -> dict:
    """The vector registers of each first-stage sweep's innermost vector loop."""
    from pdegran.models.granular import _transfer_kernel as kernel

    cond = Condition(alpha=3, epsilon=-3, radius=6, c=0.7)
    stage = TransferStage((64, 64), 1.0, cond)
    padded, weight, lower, demand, result, _ = stage._work
    di, dj, weights = stage._disc
    args = {
        "_sum_lower": (padded, 6, 0, di, dj, weights, 0.7, lower[0], demand[0]),
        "_gather_higher": (padded, weight, 6, 0, di, dj, weights, 0.7, result[0]),
    }
    found = {}
    for name, call in args.items():
        helper = getattr(kernel, name)
        options = {k: v for k, v in helper.targetoptions.items() if k != "nopython"}
        fresh = nb.njit(**options)(helper.py_func)  # compiled here, not from the cache
        fresh(*call)
        asm = next(iter(fresh.inspect_asm().values()))
        # the loops (backward jumps); the sweep is the one of most vector density
        lines = asm.splitlines()
        labels = {line[:-1]: n for n, line in enumerate(lines) if line.endswith(":")}
        best = (0, 0, 0, "")  # share of vector instructions, them, all, width
        for n, line in enumerate(lines):
            jump = re.match(r"\s+j\w+\s+(\S+)$", line)
            if jump and labels.get(jump.group(1), n) < n:
                body = lines[labels[jump.group(1)] : n + 1]
                vector = [b for b in body if re.search(r"%[yz]mm", b)]
                width = "zmm" if any("zmm" in b for b in vector) else "ymm"
                if len(vector) >= 8:  # the vectorised sweep, not a scalar remainder
                    share = len(vector) / (len(body) - 1)
                    best = max(best, (share, len(vector), len(body) - 1, width))
        found[name] = best
    return found


def table_vector_width(rounds, size=128, radius=6.0, turns=3):
    """Section 7: the inner loops' vector width, and 512-bit vectors against it."""
    registers = loop_registers()
    print("\n7. vector width (float64 kernel, R = 6)")
    for name, (_, vector, instructions, width) in registers.items():
        lanes = {"ymm": 4, "zmm": 8}[width]
        print(
            f"   {name}: innermost loop of {instructions} instructions, {vector} on "
            f"{width} registers; an iteration visits 4 offsets x {lanes} sites, "
            f"{instructions / (4 * lanes):.2f} instructions per pair-visit"
        )
    import llvmlite.binding as llvm

    llvm.initialize_native_target()
    features = llvm.get_host_cpu_features().flatten()
    wide = {
        "NUMBA_CPU_NAME": llvm.get_host_cpu_name(),
        "NUMBA_CPU_FEATURES": f"{features},-prefer-256-bit",
    }
    samples = {"default": [], "512-bit": []}
    with tempfile.TemporaryDirectory() as cache:
        wide["NUMBA_CACHE_DIR"] = cache  # its own compiled code
        for _ in range(turns):
            for label, extra in (("default", {}), ("512-bit", wide)):
                env = dict(os.environ, NUMBA_NUM_THREADS="1", **extra)
                command = [sys.executable, "-c", VECTOR_PROBE, str(size), str(radius)]
                output = subprocess.run(
                    [*command, str(rounds * 3)],
                    env=env,
                    capture_output=True,
                    text=True,
                    check=True,
                ).stdout
                samples[label].append(json.loads(output.splitlines()[-1]))
    for dtype in ("float64", "float32"):
        default = statistics.median(s[dtype] for s in samples["default"])
        wide_time = statistics.median(s[dtype] for s in samples["512-bit"])
        print(
            f"   {dtype}, {size}^2: {default * 1e9:.3f} ns per pair-visit by default, "
            f"{wide_time * 1e9:.3f} with 512-bit vectors ({wide_time / default:.2f}x; "
            f"medians of {turns} processes each, in turn)"
        )


def table_walls(rounds, size=128, radius=6.0):
    """Section 8: walls and containers against the periodic grid."""
    print(
        f"\n8. walls and containers against the periodic grid, {size}^2, R = {radius:g}"
    )
    periodic = patterned_state(size)
    domains = {
        "periodic": ([True, True], None, None),
        "box": ([False, False], None, None),
        "channel": ([True, False], None, None),
        "circle, container-exact": ([False, False], "circle", None),
        "circle, container-explicit": ([False, False], "circle", "container-explicit"),
    }
    stages, steps = {}, {}
    for name, (walls, container, method) in domains.items():
        grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=walls)
        options = {"diffusion_method": method} if method else {}
        if method == "container-explicit":
            options["diffusion_steps"] = 15  # the fewest stable at D t_d = 3.65
        eq = pdegran.GranularPDE(
            alpha=3, epsilon=-3, radius=radius, container=container, **options
        )
        data = periodic.data.copy()
        inside = eq.inside(grid)
        if inside is not None:
            data[~inside] = 0
        state = pde.ScalarField(grid, data)
        transfer, _ = eq.make_stages(state)[0]
        step = eq.make_steps(state)[0]
        out = np.empty_like(data)
        stages[name] = lambda t=transfer, d=data, o=out: t(d, o)
        steps[name] = lambda s=step, d=data: run_steps(s, d.copy(), 2)
    first = InTurn(stages, rounds)
    full = InTurn(steps, rounds)
    print(
        f"   {'domain':<28} {'stage 1':>9} {'/periodic':>9} {'full step':>10} "
        f"{'/periodic':>9}"
    )
    for name in domains:
        print(
            f"   {name:<28} {first.median(name) * 1e3:>7.3f}ms "
            f"{first.ratio(name, 'periodic'):>9.2f} "
            f"{full.median(name) / 2 * 1e3:>8.3f}ms "
            f"{full.ratio(name, 'periodic'):>9.2f}"
        )


def main() -> None:
    """Print all tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 128, 256, 512])
    parser.add_argument("--radii", type=float, nargs="+", default=[3, 6, 12])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--thread-size", type=int, default=512)
    parser.add_argument(
        "--sections", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6, 7, 8]
    )
    args = parser.parse_args()
    start = time.perf_counter()
    patterned_state(64)
    print(
        f"numba threads: {nb.get_num_threads()}; first call (compilation or the numba "
        f"cache): {time.perf_counter() - start:.2f} s"
    )
    tables = {
        1: lambda: table_stage_and_step(args.sizes, args.radii, args.rounds),
        2: lambda: table_float32(args.sizes, args.rounds),
        3: lambda: table_area(args.rounds),
        4: lambda: table_small(args.rounds),
        5: lambda: table_numpy(args.rounds),
        6: lambda: table_threads(args.threads, args.rounds, args.thread_size),
        7: lambda: table_vector_width(args.rounds),
        8: lambda: table_walls(args.rounds),
    }
    for section in args.sections:
        if section != 6 or args.threads > 1:
            tables[section]()


if __name__ == "__main__":
    main()
