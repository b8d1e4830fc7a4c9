"""Figs. 7 and 8: a localized hexagonal structure, and its growth by nucleation.

In the hysteresis band of the alternating conditions (alpha = 1.1 for eps = -3 and
eps = +3) flat and hexagons coexist. A patch cut from a hexagon pattern with a Gaussian
window (standard deviation 10) around one cell settles into a stable localized
structure: a peak with a ring of about six (Fig. 7). Raising alpha to 1.5 makes it grow
by nucleating oscillons of the same phase on the hexagonal lattice (Fig. 8). 64 x 64
grid; the hexagon source runs 400 steps, an even number, so the patch continues its
condition cycle from t = 0.
Writes ``fig7_localized.png`` and ``fig8_nucleation.png``.
"""

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify
from pdegran.initial import cut_patch
from pdegran.plotting import shadowgraph


def alternating(alpha):
    """Alternating high- and low-mobility conditions at the same alpha."""
    return pdegran.GranularPDE(
        conditions=[
            pdegran.Condition(alpha=alpha, epsilon=-3),
            pdegran.Condition(alpha=alpha, epsilon=3),
        ]
    )


grid = pde.CartesianGrid([[0, 64], [0, 64]], [64, 64], periodic=True)
hexagons = alternating(5).solve(
    pdegran.initial_state(grid, seed=0), t_range=400, tracker=None
)
cell = np.unravel_index(np.argmin(hexagons.data), grid.shape)
patch = cut_patch(hexagons, width=10, center=grid.cell_coords[cell])

# Fig. 7: the structure stays localized at alpha = 1.1
localized = alternating(1.1).solve(patch, t_range=500, tracker="progress")
result = classify(localized)
print(f"alpha=1.1 after 500 steps: {result.kind}, covering {result.coverage:.0%}")
shadowgraph(
    [patch, localized],
    titles=["patch at t=0", "alpha=1.1, t=500"],
    filename="fig7_localized.png",
)

# Fig. 8: raised to alpha = 1.5 it grows by nucleation; odd t show the peak phase
storage = pde.MemoryStorage()
alternating(1.5).solve(localized, t_range=9, tracker=storage.tracker([1, 3, 5, 9]))
for field in storage:
    print(f"alpha=1.5: coverage {classify(field).coverage:.0%}")
titles = [f"alpha=1.5, t={t:g}" for t in storage.times]
shadowgraph(list(storage), titles=titles, filename="fig8_nucleation.png")
