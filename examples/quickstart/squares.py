"""First simulation: f/2 squares from a flat layer (the paper's Fig. 2a).
======================================================================

Runs the map at alpha = 3, epsilon = -3 on the paper's 128 x 128 grid for 100
collisions (about a second) and writes the shadowgraph to ``squares.png``. The first
run on a machine compiles the kernels first (10-30 s); numba caches them on disk.
"""

import pde

import pdegran

grid = pde.CartesianGrid([[0, 128], [0, 128]], [128, 128], periodic=True)
eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=6, diffusion=3.65, c=0.7)
state = eq.initial_state(grid, seed=0)  # the paper's: mean 10, uniform noise 1e-3

print("the first run compiles the kernels (10-30 s); later runs load them from cache")
result = eq.solve(state, t_range=100, tracker=["progress"])
result.plot(
    title="squares, alpha=3, epsilon=-3, t=100",
    cmap="gray",
    filename="squares.png",
    action="close",
)
print("wrote squares.png")
