"""Linear stability of the flat layer against the map itself (epsilon = 0)."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from scipy.special import j1

import pdegran
from pdegran.models.granular import flat_growth_factors, flat_onset, linear_evolution
from pdegran.models.granular.stability import disc_transform

PAPER = {"radius": 6.0, "diffusion": 3.65}


def _mode_amplitudes(alpha: float, wavevector, size: int, steps: int) -> np.ndarray:
    """Projection of the density on cos(k.x) at each step, from a tiny cosine."""
    grid = pde.CartesianGrid([[0, size], [0, size]], size, periodic=True)
    x = np.arange(size)
    mode = np.cos(wavevector[0] * x[:, None] + wavevector[1] * x[None, :])
    state = pde.ScalarField(grid, 10 + 1e-7 * mode)
    eq = pdegran.GranularPDE(alpha=alpha, epsilon=0, **PAPER)
    amplitudes = []
    for t in range(steps + 1):
        amplitudes.append(np.sum((state.data - 10) * mode) / np.sum(mode**2))
        if t < steps:
            state = eq.solve(state, t_range=(t, t + 1), tracker=None)
    return np.array(amplitudes)


@pytest.mark.parametrize("factor", [0.995, 1.005])
def test_critical_mode_grows_as_the_linear_map_says(factor):
    """Just below alpha_c the critical mode decays, just above it grows, by lambda(k).

    On 64^2 (L = 64) the critical wavelength 12.8 of the paper's 128^2 fits five
    times, so alpha_c is the same as on 128^2.
    """
    size = 64
    onset = flat_onset((size, size), 1.0, **PAPER)
    assert onset.alpha == pytest.approx(flat_onset((128, 128), 1.0, **PAPER).alpha)
    alpha = factor * onset.alpha
    lam = flat_growth_factors((size, size), 1.0, alpha=alpha, **PAPER)
    index = np.unravel_index(np.argmin(lam), lam.shape)
    predicted = lam[index]
    ratios = np.diff(np.log(np.abs(_mode_amplitudes(alpha, onset.wavevector, size, 4))))
    signs = np.sign(_mode_amplitudes(alpha, onset.wavevector, size, 2))
    np.testing.assert_allclose(np.exp(ratios), abs(predicted), rtol=1e-5)
    assert list(signs) == [1, -1, 1]  # period 2: lambda < -1 at onset
    assert (abs(predicted) > 1) == (factor > 1)


def test_onset_of_the_paper_grid_and_its_mode():
    """128^2, R = 6, D t_d = 3.65: alpha_c = 4.446 at wavelength 12.8 (10 per box).

    The closed form, written out here with its own disc and wave vectors: at epsilon =
    0 a mode k is multiplied by (1 - alpha (1 - h(k))) e^{-D t_d k^2}, h(k) the mean
    of cos(k.q) over the K = 112 lattice offsets 0 < |q| <= 6, so the flat state first
    loses stability (lambda = -1) at min_k (1 + e^{D t_d k^2}) / (1 - h(k)).
    """
    i, j = np.mgrid[-6:7, -6:7]
    inside = (i**2 + j**2 <= 36) & (i**2 + j**2 > 0)
    assert inside.sum() == 112  # Gauss's circle problem: N(6) = 113 with the centre
    k = 2 * np.pi * np.fft.fftfreq(128)  # wave numbers of L = 128, dx = 1
    k0, k1 = (a.ravel() for a in np.meshgrid(k, k[:65], indexing="ij"))
    h = np.cos(np.multiply.outer(k0, i[inside]) + np.multiply.outer(k1, j[inside]))
    h = h.mean(axis=1)
    with np.errstate(divide="ignore"):  # k = 0 never goes unstable
        thresholds = (1 + np.exp(3.65 * (k0**2 + k1**2))) / (1 - h)
    thresholds[(k0 == 0) & (k1 == 0)] = np.inf
    critical = np.argmin(thresholds)
    onset = flat_onset((128, 128), 1.0, **PAPER)
    assert onset.alpha == pytest.approx(thresholds[critical], rel=1e-12)
    assert onset.alpha == pytest.approx(4.446156, abs=1e-6)
    assert 2 * np.pi / np.hypot(k0[critical], k1[critical]) == pytest.approx(12.8)
    assert onset.wavelength == pytest.approx(12.8)
    lam = flat_growth_factors((128, 128), 1.0, alpha=onset.alpha, **PAPER)
    assert lam.min() == pytest.approx(-1, abs=1e-12)
    assert lam.max() == pytest.approx(1)  # the mean (k = 0) is conserved
    assert disc_transform((128, 128), 1.0, 6.0)[0, 0] == pytest.approx(1)


@pytest.mark.parametrize("disc", ["lattice", "area"])
def test_disc_transform_approaches_the_continuum_on_fine_grids(disc):
    """Either disc's average tends to 2 J1(kR) / (kR) as dx -> 0."""
    k = 2 * np.pi * 3 / 32  # a mode of the box L = 32 on every grid below
    continuum = 2 * j1(k * 6) / (k * 6)
    errors = []
    for n in (32, 128):
        h = disc_transform((n, n), 32 / n, 6.0, disc=disc)
        errors.append(abs(h[0, 3] - continuum))
    assert errors[1] < errors[0] / 2
    assert errors[1] < 0.01


@pytest.mark.parametrize(("c", "rtol"), [(0.0, 1e-9), (0.7, 1e-3)])
def test_linear_evolution_is_the_map_for_small_noise(c, rtol):
    """From the paper's noise (1e-3), the map at epsilon = 0 is the linear map, every
    mode at once: to round-off for G(x) = x, to second order for c = 0.7."""
    grid = pde.CartesianGrid([[0, 48], [0, 48]], 48, periodic=True)
    state = pdegran.initial_state(grid, seed=4)
    eq = pdegran.GranularPDE(alpha=4.0, epsilon=0, c=c, **PAPER)
    steps = 3
    final = eq.solve(state, t_range=steps, tracker=None)
    linear = linear_evolution(state.data, steps, alpha=4.0, **PAPER)
    change = np.abs(final.data - state.data).max()
    assert np.abs(final.data - linear).max() < rtol * change
