"""Continue a run whose process was killed, from the frames it stored.
===================================================================

Run it, stop it any way you like (Ctrl-C, ``kill -9``, a lost session) and run it
again: it continues after the last frame that ``run.h5`` holds and ends exactly as an
unbroken run, then writes the final state to ``restart.png``. The frames are written
by :class:`pdegran.DurableFileStorage`, a ``pde.FileStorage`` whose file is complete
after every frame (py-pde's own leaves no frame when the process is killed). Time
counts collisions, so the continued run keeps the phase of the condition cycle.
Trackers start afresh; to continue them too, use ``pdegran.CheckpointTracker``.
"""

from pathlib import Path

import pde

import pdegran

PATH = Path("run.h5")
T_END, EVERY = 1000, 25

grid = pde.CartesianGrid([[0, 64], [0, 64]], 64, periodic=True)
eq = pdegran.GranularPDE(
    conditions=[
        pdegran.Condition(alpha=5, epsilon=-3),
        pdegran.Condition(alpha=5, epsilon=3),
    ],
    radius=4,
)


def last_frame(path: Path):
    """The last state and time stored in `path`, or None if there is none."""
    if not path.exists():
        return None
    with pde.FileStorage(path, write_mode="read_only") as stored:
        return (stored[-1], stored.times[-1]) if len(stored) else None


frame = last_frame(PATH)
if frame is None:  # a new run
    state, t_start = pdegran.initial_state(grid, seed=0), 0
    storage = pdegran.DurableFileStorage(PATH)
    interrupts = EVERY
else:  # continue: the next frame is due EVERY collisions after the last one
    state, t_start = frame
    storage = pdegran.DurableFileStorage(PATH, write_mode="append")
    interrupts = pde.ConstantInterrupts(EVERY, t_start=t_start + EVERY)
    print(f"continuing from t = {t_start:g}")

result = eq.solve(
    state, t_range=(t_start, T_END), tracker=["progress", storage.tracker(interrupts)]
)
result.plot(
    title=f"hexagons, t={T_END}", cmap="gray", filename="restart.png", action="close"
)
print("wrote run.h5 and restart.png")
