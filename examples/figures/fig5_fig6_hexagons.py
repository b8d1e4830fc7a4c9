"""Figs. 5 and 6: hexagons from alternating high and low mobility.
===============================================================

The step from t = n to n + 1 applies conditions[n % 2]: (alpha, eps) = (5, -3) at even
n, (5, +3) at odd n. The state after the eps = -3 step is the peak phase (isolated
maxima on a triangular lattice), after the eps = +3 step the cellular phase. A
:class:`~pdegran.trackers.PhaseSnapshotTracker` keeps the two phases apart. 56 x 56 grid
(the hexagon lattice fits it; on 48^2 or 64^2 some seeds freeze disordered), 200
steps.
Writes ``fig5_shadowgraph.png`` and ``fig6_perspective.png``.
"""

import pde

import pdegran
from pdegran.analysis import classify
from pdegran.plotting import perspective, shadowgraph

grid = pde.CartesianGrid([[0, 56], [0, 56]], [56, 56], periodic=True)
state = pdegran.initial_state(grid, mean=10, noise=1e-3, seed=0)
high = pdegran.Condition(alpha=5, epsilon=-3)
low = pdegran.Condition(alpha=5, epsilon=3)
eq = pdegran.GranularPDE(conditions=[high, low], radius=6, diffusion=3.65)

phases = pdegran.trackers.PhaseSnapshotTracker(interrupts=50)
eq.solve(state, t_range=201, tracker=["progress", phases])
cellular, peak = phases.storages[0][-1], phases.storages[1][-1]  # even t, odd t
for name, field in [("peak", peak), ("cellular", cellular)]:
    result = classify(field)
    print(f"{name} phase: {result.kind}, spots are {result.phase}")

titles = ["(a) peak phase (after eps=-3)", "(b) cellular phase (after eps=+3)"]
shadowgraph([peak, cellular], titles=titles, filename="fig5_shadowgraph.png")
perspective([peak, cellular], titles=titles, filename="fig6_perspective.png")
