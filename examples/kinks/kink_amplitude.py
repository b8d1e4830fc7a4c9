"""The pattern's amplitude across a kink.
=======================================

The scene "kink" puts two domains of straight f/2 stripes (alpha 8, eps +1, 64^2)
side by side in opposite phase: where one domain is high the other is low, and one
collision later the other way round. The alternating part of two consecutive states,
demodulated at the stripes' wave vector, is the signed envelope m
(:func:`pdegran.analysis.signed_envelope`): +A in one domain, -A in the other, zero
at the two fronts (x = 0 and 32). This script shows both phases of the pattern at
the start and after the scene's 100 collisions, and the profile of m across the
fronts (averaged along them) with the fronts the kink tracker found. Writes
``kink_amplitude.png``.
"""

import matplotlib.pyplot as plt
import numpy as np

from pdegran.analysis import find_fronts, signed_envelope
from pdegran.scenes import get_scene

scene = get_scene("kink")
state, eq = scene.create()
pairs = {}
for t in (0, scene.steps):
    first = state if t == 0 else eq.solve(state.copy(), t_range=t, tracker=None)
    second = eq.solve(first.copy(), t_range=(t, t + 1), tracker=None)
    pairs[t] = (first, second)

fig, axes = plt.subplots(2, 3, figsize=(12, 7.5), layout="constrained")
x = state.grid.axes_coords[0]
for line, (t, (first, second)) in zip(axes, pairs.items(), strict=True):
    for ax, field, label in ((line[0], first, t), (line[1], second, t + 1)):
        ax.imshow(field.data.T, cmap="gray", origin="lower", extent=[0, 64, 0, 64])
        ax.set(title=f"t = {label}", xticks=[0, 32, 64], yticks=[])
    envelope, _ = signed_envelope(first, second)
    fronts = find_fronts(first, second)
    profile = envelope.mean(axis=1)
    line[2].plot(x, profile, "k-", label="signed envelope m")
    line[2].plot(x, np.abs(profile), "C0--", label="amplitude |m|")
    for position, width in zip(fronts.positions, fronts.widths, strict=True):
        line[2].axvline(position, color="C3", lw=1)
        print(f"t={t}: front at x = {position:.2f}, width {width:.1f}")
    line[2].axhline(0, color="gray", lw=0.5)
    line[2].set(xlabel="x (across the fronts)", title=f"t = {t}: {fronts.count} fronts")
    line[2].legend(fontsize=8)
fig.savefig("kink_amplitude.png", dpi=80)
plt.close(fig)
