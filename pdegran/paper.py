"""The settings of Ko, Jeong and Moon's simulations, defined once for the package.

This module imports nothing, so every part of pdegran can take its defaults from it.

The paper runs on a 128 x 128 grid with L = 128 and periodic boundaries, starts from a
mean density of 10 with uniform deviations within [-1e-3, 1e-3], and uses R = 6,
D t_d = 3.65 and c = 0.7 for every figure (Figs. 2-8). The model, the scenes, the
sweeps and the functional API take their defaults from here.
"""

from __future__ import annotations

RADIUS = 6.0
"""float: radius R of the interaction region"""
DIFFUSION = 3.65
"""float: D t_d of the diffusion stage, about (2 pi / lambda_0)^-2 with lambda_0 = 2R"""
C = 0.7
"""float: the quadratic coefficient of G(x) = x + c x^2 ("for the stability of oscillon
structures")"""
MEAN_DENSITY = 10.0
"""float: the mean density sigma_0 of the initial state"""
NOISE = 1e-3
"""float: half-width of the uniform deviations of the initial state"""
SIZE = 128
"""int: grid points per side"""
LENGTH = 128.0
"""float: side L of the square domain"""
