"""Figs. 7 and 8: a localized hexagonal structure, and its growth by nucleation.
=============================================================================

In the hysteresis band of the alternating conditions (alpha = 1.1 for eps = -3 and
eps = +3) flat and hexagons coexist. The scene "localized-hexagons" cuts a patch from
a hexagon pattern with a Gaussian window around one cell; at alpha = 1.1 it settles
into a stable localized structure, a peak with a ring of about six (Fig. 7). Raised
to alpha = 1.5 (the scene "nucleation") it grows by nucleating oscillons of the same
phase on the hexagonal lattice (Fig. 8). The scenes state their grid (64 x 64) and
step counts; see ``pdegran scenes``.
Writes ``fig7_localized.png`` and ``fig8_nucleation.png``.
"""

import pde

from pdegran.analysis import classify
from pdegran.plotting import shadowgraph
from pdegran.scenes import get_scene

# Fig. 7: the patch stays localized at alpha = 1.1
scene = get_scene("localized-hexagons")
patch, eq = scene.create()
localized = eq.solve(patch, t_range=scene.steps, tracker="progress")
result = classify(localized)
print(
    f"alpha=1.1 after {scene.steps} steps: {result.kind}, covers {result.coverage:.0%}"
)
shadowgraph(
    [patch, localized],
    titles=["patch at t=0", f"alpha=1.1, t={scene.steps}"],
    filename="fig7_localized.png",
)

# Fig. 8: at alpha = 1.5 it grows by nucleation; odd t show the peak phase
growth = get_scene("nucleation").make_equation()
storage = pde.MemoryStorage()
growth.solve(localized, t_range=9, tracker=storage.tracker([1, 3, 5, 9]))
for t, field in storage.items():
    print(f"alpha=1.5, t={t:g}: covers {classify(field).coverage:.0%}")
titles = [f"alpha=1.5, t={t:g}" for t in storage.times]
shadowgraph(list(storage), titles=titles, filename="fig8_nucleation.png")
