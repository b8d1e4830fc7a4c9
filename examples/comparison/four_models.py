"""Four pattern-forming models side by side, measured by the same trackers.
========================================================================

The Ko-Jeong-Moon map (:class:`~pdegran.GranularPDE`), the continuum coupled map
(:class:`~pdegran.CoupledMapPDE`), the order-parameter model
(:class:`~pdegran.OrderParameterPDE`) and py-pde's :class:`~pde.SwiftHohenbergPDE`
each form their patterns while the same trackers watch: ``pattern`` (the kind, and the
time from which it stays), ``periodic_state`` (the period in drive periods), ``phases``
(both phases, classified: peaks or cells) and ``mass`` (the drift of the conserved
field). The primary transition is hysteretic when the developed pattern survives a run
at a parameter where the flat state is linearly stable (for the Ko-Jeong-Moon map, whose
threshold at eps = +3 is not derived here, where noise does not grow). The runs use
small grids (the scenes' quick grids; Swift-Hohenberg 32^2, six wavelengths) and the
shortest times that show the patterns; the cost is the solver's time (compilation
excluded) until the kind stays, the wall time includes py-pde's numba compilation.
Prints the table and writes ``comparison.png``.
"""

# sphinx_gallery_thumbnail_path = "gallery/comparison.png"

import time

import matplotlib.pyplot as plt
import numpy as np
import pde

import pdegran
from pdegran.analysis import classify, pattern_field
from pdegran.scenes import get_scene
from pdegran.trackers import (
    MassTracker,
    PatternTracker,
    PeriodicStateTracker,
    PhaseSnapshotTracker,
)


def measure(eq, state, t_end, *, discrete=True, **solve_args):
    """Run with the common trackers; return what they measured."""
    every = max(1, t_end // 10) if discrete else t_end / 10
    pattern = PatternTracker(interrupts=every)
    periodic = PeriodicStateTracker(interrupts=every, stop=False)
    phases = PhaseSnapshotTracker(
        pde.FixedInterrupts([t_end - 1 if discrete else t_end])
    )
    mass = MassTracker(interrupts=every, stop=False)
    trackers = [pattern, periodic, phases, mass]
    wall = time.perf_counter()
    final, info = eq.solve(state, t_end, tracker=trackers, ret_info=True, **solve_args)
    wall = time.perf_counter() - wall
    kinds, times = pattern.kinds, pattern.times
    formed = next(  # the first check from which the kind stays the final one
        t for i, t in enumerate(times) if all(k == kinds[-1] for k in kinds[i:])
    )
    solver_time = info["controller"]["profiler"]["solver"]
    conserved = np.abs(mass.data["drift"]).max() < 1e-10
    periods = periodic.data.get("period", np.array([]))
    found = [(t, int(p)) for t, p in zip(periodic.times, periods, strict=True) if p > 0]
    return {
        "final": final,
        "kind": kinds[-1],
        "formed": formed,
        "cost": solver_time * formed / t_end,  # seconds of stepping until formed
        "period": found[-1][1] if found else None,
        "periodic_from": found[0][0] if found else None,
        "wall": wall,
        "phases": [classify(s[-1]) for s in phases.storages if len(s)],
        "drift": float(np.abs(mass.data["drift"]).max()) if conserved else None,
    }


def scene_run(name, **overrides):
    """Run a scene with the common trackers."""
    scene = get_scene(name).with_overrides(**overrides)
    state, eq = scene.create()
    return measure(
        eq, state, scene.steps, discrete=scene.discrete_time, **scene.solve_arguments()
    )


def survives(eq, pattern, t_end, **solve_args):
    """The kind the developed pattern keeps below onset."""
    return classify(eq.solve(pattern, t_end, tracker=None, **solve_args)).kind


rows, hysteresis = {}, {}
start = time.perf_counter()

# Ko-Jeong-Moon map (the paper's figures)
rows["Ko-Jeong-Moon, stripes (11, +3)"] = scene_run("stripes", size=48)
rows["Ko-Jeong-Moon, squares (3, -3)"] = scene_run("squares")
rows["Ko-Jeong-Moon, hexagons (5, -3)/(5, +3)"] = scene_run("hexagons")
stripes = rows["Ko-Jeong-Moon, stripes (11, +3)"]["final"]
eq = pdegran.GranularPDE(alpha=6, epsilon=3)
noise = classify(
    eq.solve(pdegran.initial_state(stripes.grid, seed=1), 300, tracker=None)
)
assert noise.kind == "flat"  # noise does not grow at alpha = 6
hysteresis["Ko-Jeong-Moon, eps = +3, alpha = 6 (noise stays flat)"] = survives(
    eq, stripes, 300
)

# continuum coupled map
rows["coupled map, stripes (beta 2, r 1.6)"] = scene_run("ccm-stripes", size=64)
rows["coupled map, hexagons (beta 4, r 1.3)"] = scene_run("ccm-hexagons", size=64)
rows["coupled map, oscillon (beta 4, r 1.38)"] = scene_run("ccm-oscillon", size=64)
hexagons = rows["coupled map, hexagons (beta 4, r 1.3)"]["final"]
hysteresis["coupled map, beta 4, r = 1.38 (r_c = 1.416)"] = survives(
    pdegran.CoupledMapPDE(r=1.38, beta=4), hexagons, 300
)

# order-parameter model (numba backend; each run compiles for a few seconds)
rows["order parameter, stripes (kappa 0.5)"] = scene_run("ta-stripes", steps=150)
rows["order parameter, squares (kappa 1.2)"] = scene_run("ta-squares", steps=500)
rows["order parameter, oscillon (kappa 5)"] = scene_run("ta-oscillon", steps=200)
for name, scene_name, factor in [
    ("stripes (kappa 0.5)", "ta-stripes", 0.97),
    ("oscillon (kappa 5)", "ta-oscillon", 0.92),
]:
    scene = get_scene(scene_name)
    gamma = factor * scene.make_equation().threshold(scene.rho0)
    eq = scene.with_overrides(gamma=gamma).make_equation()
    developed = rows[f"order parameter, {name}"]["final"]
    hysteresis[f"order parameter, {name}, gamma = {factor} gamma_c"] = survives(
        eq, developed, 100, **scene.solve_arguments()
    )

# Swift-Hohenberg (py-pde): six wavelengths 2 pi along x, five rows of hexagons
lengths = [12 * np.pi, 20 * np.pi / np.sqrt(3)]
grid = pde.CartesianGrid([[0, length] for length in lengths], 32, periodic=True)
noise = pde.ScalarField.random_normal(grid, std=0.1, rng=np.random.default_rng(0))
sh = {"dt": 0.05, "solver": "euler", "adaptive": True, "backend": "numpy"}
for delta, rate, t_end in [(0.0, 0.3, 100), (1.0, 0.1, 200)]:
    eq = pde.SwiftHohenbergPDE(rate=rate, kc2=1, delta=delta)
    name = f"Swift-Hohenberg, delta {delta:g}, eps {rate:g}"
    rows[name] = measure(eq, noise, t_end, discrete=False, **sh)
    hysteresis[f"Swift-Hohenberg, delta {delta:g}, eps = -0.03"] = survives(
        pde.SwiftHohenbergPDE(rate=-0.03, kc2=1, delta=delta),
        rows[name]["final"],
        100,
        **sh,
    )

print(
    f"{'model, pattern':<42} {'kind':<10} {'formed':>6} {'cost/s':>6} "
    f"{'period':>6} {'from':>5} {'phases':<17} {'mass drift':>10} {'wall/s':>6}"
)
for name, row in rows.items():
    phases = "/".join(p.phase or p.kind for p in row["phases"])
    drift = "not kept" if row["drift"] is None else f"{row['drift']:.0e}"
    start_periodic = (
        "-" if row["periodic_from"] is None else f"{row['periodic_from']:g}"
    )
    print(
        f"{name:<42} {row['kind']:<10} {row['formed']:>6g} {row['cost']:>6.2f} "
        f"{row['period'] or '-':>6} {start_periodic:>5} {phases:<17} {drift:>10} "
        f"{row['wall']:>6.1f}"
    )
print("\nthe developed pattern below onset (the flat state linearly stable)")
for name, kind in hysteresis.items():
    verdict = "not hysteretic" if kind == "flat" else "hysteretic"
    print(f"{name:<56} {kind}: {verdict}")
print(f"\ntotal {time.perf_counter() - start:.0f} s")

fig, axes = plt.subplots(3, 4, figsize=(12, 9), layout="constrained")
for ax, (name, row) in zip(axes.T.ravel(), rows.items(), strict=False):
    field = pattern_field(row["final"])
    (x0, x1), (y0, y1) = field.grid.axes_bounds
    ax.imshow(field.data.T, cmap="gray", origin="lower", extent=[x0, x1, y0, y1])
    ax.set_title(f"{name}\n{row['kind']}", fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
for ax in axes.T.ravel()[len(rows) :]:
    ax.set_axis_off()
fig.savefig("comparison.png", dpi=80)
