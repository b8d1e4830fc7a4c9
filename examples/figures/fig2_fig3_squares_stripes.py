"""Figs. 2 and 3: f/2 squares at high mobility, stripes at low mobility.
=====================================================================

Squares (alpha = 3, eps = -3) and stripes (alpha = 11, eps = +3) grow from the paper's
noisy flat layer (sigma_0 = 10, noise 1e-3, R = 6, D t_d = 3.65, c = 0.7). A 96 x 96
grid holds about six wavelengths, enough to see both orders; the paper used 128 x 128.
Writes ``fig2_shadowgraph.png`` (white = high density) and ``fig3_perspective.png``.
"""

import pde

import pdegran
from pdegran.plotting import perspective, shadowgraph

grid = pde.CartesianGrid([[0, 96], [0, 96]], [96, 96], periodic=True)
state = pdegran.initial_state(grid, mean=10, noise=1e-3, seed=1)

results = {}
for name, alpha, epsilon, steps in [("squares", 3, -3, 150), ("stripes", 11, 3, 300)]:
    eq = pdegran.GranularPDE(alpha=alpha, epsilon=epsilon, radius=6, diffusion=3.65)
    pattern = pdegran.trackers.PatternTracker(interrupts=steps)
    results[name] = eq.solve(state, t_range=steps, tracker=[pattern])
    print(f"{name}: classified as {pattern.kinds[-1]} after {steps} steps")

titles = ["(a) squares: alpha=3, eps=-3", "(b) stripes: alpha=11, eps=+3"]
shadowgraph(list(results.values()), titles=titles, filename="fig2_shadowgraph.png")
perspective(list(results.values()), titles=titles, filename="fig3_perspective.png")
