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

# Swift-Hohenberg: wavelength 2 pi / sqrt(kc2) = 2 pi
sh_grid = pde.CartesianGrid([[0, 16 * np.pi], [0, 16 * np.pi]], 64, periodic=True)
sh_state = pde.ScalarField.random_uniform(
    sh_grid, -0.1, 0.1, rng=np.random.default_rng(0)
)
for delta in (0.0, 1.0):
    eq = pde.SwiftHohenbergPDE(rate=0.3, kc2=1, delta=delta)
    tracker = pdegran.trackers.PatternTracker(interrupts=50)
    result = eq.solve(sh_state, t_range=200, dt=0.05, tracker=tracker)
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
