"""Compare with another pattern-forming PDE: Swift-Hohenberg next to the granular map.

py-pde's :class:`~pde.SwiftHohenbergPDE` makes stripes for delta = 0 and hexagons for
delta > 0; the granular map makes stripes at low mobility and hexagons when high and
low mobility alternate. The same :class:`~pdegran.trackers.PatternTracker` classifies
all four runs. Small grids (about eight wavelengths) keep each run to seconds.
Writes ``comparison.png``.
"""

import numpy as np
import pde

import pdegran
from pdegran.plotting import shadowgraph

runs = {}

# Swift-Hohenberg: wavelength 2 pi / sqrt(kc2) = 2 pi; the box fits 8 wavelengths
# along x and 7 rows of hexagons along y
lengths = [16 * np.pi, 28 * np.pi / np.sqrt(3)]
sh_grid = pde.CartesianGrid([[0, length] for length in lengths], 48, periodic=True)
sh_state = pde.ScalarField.random_normal(sh_grid, std=0.1, rng=np.random.default_rng(0))
for delta, rate, t_end in [(0.0, 0.3, 100), (1.0, 0.1, 200)]:
    eq = pde.SwiftHohenbergPDE(rate=rate, kc2=1, delta=delta)
    tracker = pdegran.trackers.PatternTracker(interrupts=t_end / 4)
    # the numpy backend: compiling with numba would take longer than this short run
    result = eq.solve(
        sh_state,
        t_range=t_end,
        dt=0.05,
        solver="euler",
        adaptive=True,
        backend="numpy",
        tracker=tracker,
    )
    runs[f"Swift-Hohenberg, delta={delta:g}"] = (result, tracker.kinds[-1])

# granular map: stripes, and hexagons from alternating conditions
grid = pde.CartesianGrid([[0, 96], [0, 96]], 96, periodic=True)
state = pdegran.initial_state(grid, seed=0)
models = {
    "granular, (11, +3)": pdegran.GranularPDE(alpha=11, epsilon=3),
    "granular, (5, -3)/(5, +3)": pdegran.GranularPDE(
        conditions=[
            pdegran.Condition(alpha=5, epsilon=-3),
            pdegran.Condition(alpha=5, epsilon=3),
        ]
    ),
}
for name, eq in models.items():
    tracker = pdegran.trackers.PatternTracker(interrupts=100)
    result = eq.solve(state, t_range=301, tracker=tracker)
    runs[name] = (result, tracker.kinds[-1])

for name, (_, kind) in runs.items():
    print(f"{name:<30} {kind}")
titles = [f"{name}: {kind}" for name, (_, kind) in runs.items()]
shadowgraph(
    [field for field, _ in runs.values()], titles=titles, filename="comparison.png"
)
