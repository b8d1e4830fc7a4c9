"""Oscillons, a dipole and a triangular tetramer, and how they grow past their limit.
==================================================================================

The scenes "oscillon", "dipole" and "tetramer" (found by
``studies/oscillon_search/run.py``) are localized period-2 structures: each oscillon is
a peak at one step and a crater at the next, so both phases are shown, at the end of
the run and one step later. Past the upper limit of the localized structures they
grow: "oscillon-nucleation" (eps = -2) nucleates new oscillons beside a tetramer,
"oscillon-elongation" (eps = +3) turns a bump into stripe segments that nucleate
parallel waves. The scenes state their grids and step counts; see ``pdegran scenes``.
Writes ``oscillon.png``, ``dipole.png``, ``tetramer.png``,
``oscillon_nucleation.png`` and ``oscillon_elongation.png``.
"""

import pde

from pdegran.analysis import census, classify
from pdegran.plotting import shadowgraph
from pdegran.scenes import get_scene

# the localized structures: both phases of the period-2 cycle
for name in ("oscillon", "dipole", "tetramer"):
    scene = get_scene(name)
    state, eq = scene.create()
    final = eq.solve(state, t_range=scene.steps, tracker=None)
    after = eq.solve(final, t_range=(scene.steps, scene.steps + 1), tracker=None)
    found = census(final, after)
    print(f"{name}: {found.count} oscillons, {found.arrangement}")
    shadowgraph(
        [final, after],
        titles=[f"{name}, t={scene.steps}", f"t={scene.steps + 1}"],
        filename=f"{name}.png",
    )

# growth past the upper limit: snapshots of one phase (even t)
for name, times in (
    ("oscillon-nucleation", [0, 40, 80, 300]),
    ("oscillon-elongation", [10, 40, 80, 150]),
):
    scene = get_scene(name)
    state, eq = scene.create()
    storage = pde.MemoryStorage()
    eq.solve(state, t_range=max(times), tracker=storage.tracker(times))
    for t, field in storage.items():
        print(f"{name}, t={t:g}: covers {classify(field).coverage:.0%}")
    titles = [f"{name}, t={t:g}" for t in storage.times]
    shadowgraph(list(storage), titles=titles, filename=f"{name.replace('-', '_')}.png")
