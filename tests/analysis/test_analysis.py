"""Tests of the pattern analysis in :mod:`pdegran.analysis`."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran
from pdegran import analysis
from pdegran.analysis import (
    classify,
    dominant_wavelength,
    find_oscillons,
    period,
    structure_factor,
)

GRIDS = [  # (cells, lengths): square, non-square, and spacing different from 1
    ((128, 128), (128.0, 128.0)),
    ((96, 160), (96.0, 160.0)),
    ((64, 80), (128.0, 160.0)),
]


def _grid(shape, lengths) -> pde.CartesianGrid:
    return pde.CartesianGrid([[0, length] for length in lengths], shape, periodic=True)


def _waves(grid, n, wavelength, rng, *, sign=1, noise=0.02):
    """Sum of `n` plane waves (1 stripes, 2 squares, 3 hexagons) fitting the box.

    Wave vectors use integer mode numbers; for hexagons the third is minus the sum of
    the other two, so the triad is resonant and the pattern a true lattice.
    """
    lengths = np.array([b[1] - b[0] for b in grid.axes_bounds])
    theta = rng.uniform(0, np.pi)
    step = {1: np.pi, 2: np.pi / 2, 3: 2 * np.pi / 3}[n]
    modes = [
        np.rint(np.array([np.cos(a), np.sin(a)]) * lengths / wavelength)
        for a in (theta, theta + step)[: min(n, 2)]
    ]
    if n == 3:
        modes.append(-(modes[0] + modes[1]))
    ks = [2 * np.pi * m / lengths for m in modes]
    x = grid.cell_coords - rng.uniform(0, 1, 2) * lengths
    data = sum(np.cos(x @ k) for k in ks)
    data = sign * data + noise * rng.standard_normal(grid.shape)
    return pde.ScalarField(grid, data), ks


def _gaussian_window(grid, centre, width):
    lengths = np.array([b[1] - b[0] for b in grid.axes_bounds])
    d = grid.cell_coords - centre
    d -= lengths * np.round(d / lengths)
    return np.exp(-np.sum(d**2, axis=-1) / (2 * width**2))


def _band_noise(shape, wavelength, rng, bandwidth=0.1):
    """Isotropic random field with power in a ring around 2 pi / wavelength."""
    kx, ky = np.meshgrid(*(np.fft.fftfreq(n) for n in shape), indexing="ij")
    k = 2 * np.pi * np.hypot(kx, ky)
    k0 = 2 * np.pi / wavelength
    spectrum = np.fft.fft2(rng.standard_normal(shape))
    return np.fft.ifft2(spectrum * np.exp(-(((k - k0) / (bandwidth * k0)) ** 2))).real


# --- input validation ---------------------------------------------------------------
def test_invalid_input():
    """Non-2-D data, non-Cartesian grids and NaNs are rejected."""
    with pytest.raises(ValueError, match="two-dimensional"):
        classify(np.zeros((8, 8, 8)))
    with pytest.raises(ValueError, match="two-dimensional"):
        classify(pde.ScalarField(pde.UnitGrid([8, 8, 8], periodic=True)))
    polar = pde.ScalarField(pde.PolarSymGrid(4, 8))
    with pytest.raises(ValueError, match="CartesianGrid"):
        structure_factor(polar)
    bad = np.ones((16, 16))
    bad[3, 4] = np.nan
    for func in (classify, structure_factor, dominant_wavelength, find_oscillons):
        with pytest.raises(ValueError, match="non-finite"):
            func(bad)
    with pytest.raises(ValueError, match="two states"):
        period([np.zeros((4, 4))])
    with pytest.raises(ValueError, match="level"):
        find_oscillons(np.zeros((8, 8)), level=1.5)


# --- spectra ------------------------------------------------------------------------
@pytest.mark.parametrize(("shape", "lengths"), GRIDS)
@pytest.mark.parametrize("n", [1, 2, 3])
def test_dominant_wavelength(shape, lengths, n, rng):
    """The dominant wavelength of plane-wave sums is found within a few percent."""
    grid = _grid(shape, lengths)
    for _ in range(3):
        field, ks = _waves(grid, n, rng.uniform(8, 20) * grid.discretization[0], rng)
        expected = np.mean([2 * np.pi / np.hypot(*k) for k in ks])
        assert dominant_wavelength(field) == pytest.approx(expected, rel=0.04)
        assert structure_factor(field).wavelength == dominant_wavelength(field)


def test_dominant_wavelength_sub_bin(rng):
    """Between two neighbouring modes the power-weighted wave number interpolates."""
    grid = _grid((128, 128), (128.0, 128.0))
    x = grid.cell_coords[..., 0]
    k1, k2 = 2 * np.pi * 10 / 128, 2 * np.pi * 11 / 128
    field = pde.ScalarField(grid, np.cos(k1 * x) + np.cos(k2 * x))
    assert dominant_wavelength(field) == pytest.approx(4 * np.pi / (k1 + k2), rel=1e-6)
    noise = 1e-3 * rng.standard_normal(grid.shape)
    assert dominant_wavelength(field.data + noise) == pytest.approx(
        4 * np.pi / (k1 + k2), rel=1e-3
    )


@pytest.mark.parametrize("n", [1, 2, 3])
def test_structure_factor_angles(n, rng):
    """The angular power peaks in the directions of the wave vectors."""
    field, ks = _waves(_grid((128, 128), (128.0, 128.0)), n, 12.0, rng)
    sf = structure_factor(field, n_angles=36)
    assert len(sf.angles) == len(sf.angular_power) == 36
    assert np.all((sf.angles > 0) & (sf.angles < np.pi))
    expected = np.sort(np.mod([np.arctan2(k[1], k[0]) for k in ks], np.pi))
    found = np.sort(sf.peak_angles)
    assert len(found) == n
    diff = np.abs(found - expected)
    np.testing.assert_array_less(np.minimum(diff, np.pi - diff), np.pi / 36 + 1e-9)
    # the normalisation makes the total power the variance of the field
    assert sf.power.sum() == pytest.approx(field.data.var(), rel=1e-9)
    assert sf.k[np.argmax(sf.power)] == pytest.approx(sf.k_peak, abs=1.5 * sf.dk)


def test_structure_factor_flat():
    """A constant field has no power and an infinite wavelength."""
    sf = structure_factor(np.full((16, 16), 3.0))
    assert sf.k_peak == 0
    assert sf.wavelength == np.inf
    assert np.all(sf.angular_power == 0)
    with pytest.raises(ValueError, match="n_angles"):
        structure_factor(np.zeros((16, 16)), n_angles=0)


# --- classification -----------------------------------------------------------------
@pytest.mark.parametrize(("shape", "lengths"), GRIDS)
@pytest.mark.parametrize(
    ("n", "sign", "kind", "phase"),
    [
        (1, 1, "stripes", None),
        (2, 1, "squares", None),  # cos + cos is symmetric: both signs are lattices
        (3, 1, "hexagons", "peaks"),
        (3, -1, "hexagons", "cells"),
    ],
)
def test_classify_plane_waves(shape, lengths, n, sign, kind, phase, rng):
    """Superpositions of plane waves are stripes, squares and hexagons."""
    grid = _grid(shape, lengths)
    for _ in range(3):
        wavelength = rng.uniform(8, 16) * grid.discretization[0]
        field, _ = _waves(grid, n, wavelength, rng, sign=sign)
        result = classify(10 + 3 * field)
        assert result.kind == kind
        assert result.coverage > 0.9
        assert result.amplitude == pytest.approx(np.ptp(3 * field.data) / 2)
        if phase is not None:
            assert result.phase == phase
            assert result.spot_sign == (1 if phase == "peaks" else -1)
        if kind == "stripes":
            assert result.stripe_coherence > 0.95
            assert result.spot_sign == 0
        else:
            assert result.stripe_coherence < 0.3


def test_classify_flat(rng):
    """Constant fields and fresh grid noise around a mean are flat."""
    grid = _grid((64, 64), (64.0, 64.0))
    for mean in (0.0, 10.0):
        assert classify(pde.ScalarField(grid, mean)).kind == "flat"
    noisy = pde.ScalarField(grid, 10 + rng.uniform(-1e-3, 1e-3, grid.shape))
    result = classify(noisy)
    assert result.kind == "flat"
    assert result.phase is None


@pytest.mark.parametrize("mean", [0.0, 10.0])
def test_classify_disordered(mean, rng):
    """White noise and band-limited isotropic noise are disordered."""
    for _ in range(3):
        white = classify(mean + rng.standard_normal((128, 128)))
        assert white.kind == "disordered"
        band = _band_noise((128, 128), rng.uniform(8, 16), rng)
        result = classify(mean + band / band.std())
        assert result.kind == "disordered"
        assert result.coverage > 0.9
        assert result.spot_sign == 0


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("width", [6.0, 12.0, 20.0])
def test_classify_localized(n, width, rng):
    """A patch of squares or hexagons in a Gaussian window is localized."""
    grid = _grid((128, 128), (128.0, 128.0))
    field, _ = _waves(grid, n, 12.0, rng, noise=0)
    window = _gaussian_window(grid, rng.uniform(0, 128, 2), width)
    result = classify(pde.ScalarField(grid, 10 + 3 * field.data * window))
    assert result.kind == "localized"
    assert result.coverage < 0.25


def test_classify_single_bump():
    """A single Gaussian bump (an oscillon) is a localized peak."""
    grid = _grid((128, 128), (128.0, 128.0))
    data = 10 + 5 * _gaussian_window(grid, np.array([40.0, 70.0]), 3.0)
    result = classify(pde.ScalarField(grid, data))
    assert result.kind == "localized"
    assert result.phase == "peaks"


@pytest.mark.parametrize(("n", "kind"), [(2, "squares"), (3, "hexagons")])
@pytest.mark.parametrize("n_grains", [2, 3])
def test_classify_polycrystal(n, kind, n_grains, rng):
    """Grains of different orientation joined smoothly keep their lattice kind."""
    grid = _grid((128, 128), (128.0, 128.0))
    centres = rng.uniform(0, 128, (n_grains, 2))
    d = grid.cell_coords[None] - centres[:, None, None]
    d -= 128 * np.round(d / 128)
    distance = np.hypot(d[..., 0], d[..., 1])
    # soft Voronoi weights: grain boundaries about two grid cells wide
    weights = np.exp(-(distance - distance.min(axis=0)) / 2)
    weights /= weights.sum(axis=0)
    grains = [_waves(grid, n, 12.0, rng)[0].data for _ in range(n_grains)]
    data = 10 + 3 * sum(w * g for w, g in zip(weights, grains, strict=True))
    result = classify(pde.ScalarField(grid, data))
    assert result.kind == kind
    assert max(result.psi4, result.psi6) > analysis.ORDER_THRESHOLD


def test_classify_array_and_field_agree(rng):
    """An array is treated as a field on a periodic grid with unit spacing."""
    field, _ = _waves(pde.UnitGrid([64, 64], periodic=True), 3, 10.0, rng)
    assert classify(field.data) == classify(field)


# --- real pattern-forming equations -------------------------------------------------
def _swift_hohenberg(delta, rate, t_range, seed):
    """Swift-Hohenberg run on a 48^2 grid in a box that fits a hexagonal lattice.

    The box holds eight critical wavelengths along x and seven rows of hexagons along
    y, so a perfect hexagon lattice (wave number 1) is commensurate with it.
    """
    lengths = [16 * np.pi, 28 * np.pi / np.sqrt(3)]
    grid = pde.CartesianGrid([[0, length] for length in lengths], 48, periodic=True)
    state = pde.ScalarField.random_normal(
        grid, std=0.1, rng=np.random.default_rng(seed)
    )
    eq = pde.SwiftHohenbergPDE(rate=rate, kc2=1, delta=delta)
    return eq.solve(
        state,
        t_range=t_range,
        dt=0.05,
        solver="euler",
        adaptive=True,
        backend="numpy",
        tracker=None,
    )


def test_swift_hohenberg_stripes(swift_hohenberg_stripes):
    """Swift-Hohenberg without a quadratic term gives stripes of wavelength 2 pi (the
    run of conftest.py, shared with the tracker tests)."""
    result = classify(swift_hohenberg_stripes.final)
    assert result.kind == "stripes"
    assert result.wavelength == pytest.approx(2 * np.pi, rel=0.05)


@pytest.mark.slow  # 4000 explicit steps on the numpy backend
def test_swift_hohenberg_hexagons(rng):
    """Swift-Hohenberg with a quadratic term gives up-hexagons of wavelength 2 pi."""
    seed = int(rng.integers(2**31))
    result = classify(_swift_hohenberg(1.0, 0.1, 200, seed))
    assert result.kind == "hexagons"
    assert result.wavelength == pytest.approx(2 * np.pi, rel=0.05)
    assert result.phase == "peaks"  # delta > 0 favours up-hexagons


def _granular(t_range, seed=0, **kwargs):
    grid = pde.CartesianGrid([[0, 128], [0, 128]], 128, periodic=True)
    state = pdegran.initial_state(grid, mean=10, noise=1e-3, seed=seed)
    eq = pdegran.GranularPDE(radius=6, diffusion=3.65, **kwargs)
    return eq, eq.solve(state, t_range=t_range, tracker=None)


@pytest.mark.slow
def test_granular_squares_and_stripes():
    """The paper's square and stripe conditions give squares and stripes."""
    _, squares = _granular(60, alpha=3, epsilon=-3, c=0.7)
    result = classify(squares)
    assert result.kind == "squares"
    assert result.phase == "peaks"
    # saturated squares are wider than the linear 12.8 (and the paper's 2 R = 12):
    # 14.3-14.8 at dx = 1 for every method and seed of the speed-accuracy study
    # (studies/speed_accuracy/results/speed_accuracy_points.csv), 14.52-14.80 for
    # seeds 0-2 here
    assert result.wavelength == pytest.approx(14.6, rel=0.03)
    _, stripes = _granular(150, alpha=11, epsilon=3, c=0.7)
    assert classify(stripes).kind == "stripes"


@pytest.mark.slow
def test_granular_hexagons():
    """Alternating conditions give hexagons: peak phase after eps=-3, cells after +3."""
    conditions = [
        pdegran.Condition(alpha=5, epsilon=-3),
        pdegran.Condition(alpha=5, epsilon=3),
    ]
    eq, odd = _granular(149, conditions=conditions)
    even = eq.solve(odd, t_range=[149, 150], tracker=None)
    peak, cell = classify(odd), classify(even)
    assert (peak.kind, peak.phase) == ("hexagons", "peaks")
    assert (cell.kind, cell.phase) == ("hexagons", "cells")
    assert odd.data.max() > even.data.max()


# --- oscillons ----------------------------------------------------------------------
def _bumps(grid, centres, phases, width=2.5):
    data = 10 + sum(
        5 * p * _gaussian_window(grid, np.asarray(c), width)
        for c, p in zip(centres, phases, strict=True)
    )
    return pde.ScalarField(grid, data)


@pytest.fixture
def osc_grid():
    """A non-square periodic grid for the oscillon tests."""
    return _grid((64, 96), (64.0, 96.0))


def test_oscillons_none_and_single(osc_grid, rng):
    """Flat fields have no oscillons; a bump is one, also across the boundary."""
    flat = pde.ScalarField(osc_grid, 10 + 1e-3 * rng.uniform(-1, 1, osc_grid.shape))
    assert find_oscillons(flat).arrangement == "none"
    for phase in (1, -1):
        centre = np.array([rng.uniform(0, 64), 0.3])  # straddles the periodic edge
        result = find_oscillons(_bumps(osc_grid, [centre], [phase]))
        assert result.count == 1
        assert result.arrangement == "single"
        assert result.phases.tolist() == [phase]
        np.testing.assert_allclose(result.positions[0] % [64, 96], centre, atol=0.2)


def test_oscillons_dipole(osc_grid, rng):
    """An up and a down excitation next to each other form a dipole."""
    centre = rng.uniform(10, 50, 2)
    direction = np.array([np.cos(a := rng.uniform(0, np.pi)), np.sin(a)])
    spots = [centre, centre + 8 * direction]
    result = find_oscillons(_bumps(osc_grid, spots, [1, -1]))
    assert result.arrangement == "dipole"
    assert sorted(result.phases.tolist()) == [-1, 1]
    far = find_oscillons(_bumps(osc_grid, [[10, 10], [42, 58]], [1, -1]))
    assert far.arrangement == "cluster"  # two unbound oscillons


def test_oscillons_tetramer(osc_grid, rng):
    """One excitation with three of opposite phase around it at 120 degrees."""
    centre = rng.uniform(20, 40, 2)
    angles = rng.uniform(0, 2 * np.pi) + np.array([0, 2, 4]) * np.pi / 3
    arms = [centre + 8 * np.array([np.cos(a), np.sin(a)]) for a in angles]
    result = find_oscillons(_bumps(osc_grid, [centre, *arms], [1, -1, -1, -1]))
    assert result.count == 4
    assert result.arrangement == "tetramer"
    # a square of four is not a tetramer
    square = [centre + 8 * np.array(v) for v in [(0, 0), (1, 0), (1, 1), (0, 1)]]
    other = find_oscillons(_bumps(osc_grid, square, [1, -1, 1, -1]))
    assert other.arrangement == "cluster"


@pytest.mark.parametrize("n", [3, 5])
def test_oscillons_chain(osc_grid, n, rng):
    """Alternating excitations on a line form a chain, also across the boundary."""
    start = rng.uniform(0, 64, 2)
    direction = np.array([np.cos(a := rng.uniform(0, np.pi)), np.sin(a)])
    spots = [start + 8 * i * direction for i in range(n)]
    phases = [(-1) ** i for i in range(n)]
    result = find_oscillons(_bumps(osc_grid, spots, phases))
    assert result.count == n
    assert result.arrangement == "chain"


# --- period -------------------------------------------------------------------------
@pytest.mark.parametrize("p", [1, 2, 4])
def test_period(p, rng):
    """Periodic sequences with small drift are recognised, random ones are not."""
    cycle = [rng.uniform(0, 10, (16, 16)) for _ in range(p)]
    drift = 1e-3 * rng.standard_normal((16, 16))
    states = [cycle[n % p] + n * drift for n in range(12)]
    if p == 1:
        states = [cycle[0]] * 6
    assert period(states) == p
    assert period([pde.ScalarField(pde.UnitGrid([16, 16]), s) for s in states]) == p


def test_period_none(rng):
    """Aperiodic sequences and slow drifts have no period."""
    assert period([rng.uniform(0, 1, (8, 8)) for _ in range(10)]) is None
    ramp = [np.full((8, 8), 1.0 + n) for n in range(10)]
    assert period(ramp) is None
    # a period-4 cycle is not found with too few states to see it
    cycle = [rng.uniform(0, 1, (8, 8)) for _ in range(4)]
    assert period(cycle * 1) is None
    assert period(cycle + cycle[:1]) == 4


@pytest.mark.parametrize("p", [3, 6, 8])
def test_period_among_other_candidates(p, rng):
    """Periods other than 1, 2 and 4 are found where they are asked for; the
    smallest that fits wins, and one not asked for is not returned."""
    cycle = [rng.uniform(0, 10, (16, 16)) for _ in range(p)]
    states = [cycle[n % p] for n in range(3 * p)]
    assert period(states) is None  # 1, 2 or 4 by default
    assert period(states, periods=range(1, 13)) == p
    assert period(states, periods=(2 * p, p, 1)) == p
    assert period(states, periods=(2, 5)) is None


def test_period_refuses_bad_candidates():
    """Candidate periods are integers >= 1."""
    states = [np.zeros((4, 4)), np.ones((4, 4))]
    for bad in ([0], [2.5], ["2"]):
        with pytest.raises(ValueError, match="a period must be an integer >= 1"):
            period(states, periods=bad)


def test_variation_longer_than_the_box_is_not_a_pattern():
    """A single wave across the box has no admissible wavelength: not stripes."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=True)
    x = grid.cell_coords[..., 0]
    result = classify(pde.ScalarField(grid, 10 + np.sin(2 * np.pi * x / 32)))
    assert result.kind == "disordered"
    assert result.wavelength == np.inf
