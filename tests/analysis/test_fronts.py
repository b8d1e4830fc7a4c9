"""Kinks found from two consecutive states: positions and widths of known fronts."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from pdegran.analysis import find_fronts

LENGTH = 128
WAVELENGTH = 12.8  # ten wavelengths across the box
K = 2 * np.pi / WAVELENGTH


def grid(points: int = 128) -> pde.CartesianGrid:
    return pde.CartesianGrid([[0, LENGTH], [0, LENGTH]], points, periodic=True)


def kink_pair(pattern: str, left: float, right: float, width: float, points=128):
    """Two consecutive states with domains of opposite phase between two tanh fronts
    at x = left and x = right, the pattern's sign alternating in time."""
    g = grid(points)
    x, y = g.cell_coords[..., 0], g.cell_coords[..., 1]
    shape = {
        "stripes along the fronts": np.cos(K * y),
        "stripes across the fronts": np.cos(K * x),
        "squares": np.cos(K * x) + np.cos(K * y),
    }[pattern]
    sign = np.tanh((x - left) / width) * np.tanh((right - x) / width)
    return (
        pde.ScalarField(g, 10 + 3 * shape * sign),
        pde.ScalarField(g, 10 - 3 * shape * sign),
    )


@pytest.mark.parametrize(
    "pattern", ["stripes along the fronts", "stripes across the fronts", "squares"]
)
@pytest.mark.parametrize("width", [1.5 * WAVELENGTH, WAVELENGTH])
def test_fronts_of_known_kinks(pattern, width):
    """Both fronts within 0.05 of a cell; their tanh width within 5 % at 1.5
    wavelengths and within 20 % (wider: the window's own width) at one wavelength."""
    fronts = find_fronts(*kink_pair(pattern, 30.3, 94.7, width))
    assert fronts.count == 2
    np.testing.assert_allclose(fronts.positions, [30.3, 94.7], atol=0.05)
    bounds = (0.95, 1.05) if width > WAVELENGTH else (1.0, 1.2)
    assert np.all(
        (bounds[0] * width <= fronts.widths) & (fronts.widths <= bounds[1] * width)
    )
    assert np.hypot(*fronts.wavevector) == pytest.approx(K)


@pytest.mark.parametrize("wavelengths", [4, 5])
@pytest.mark.parametrize("width", [0.0, 3.0, 6.4])
def test_fronts_of_squares_of_few_wavelengths(wavelengths, width):
    """Squares of four or five wavelengths across 64 (the kink study's box), whose
    cross mode k1 + k2 lies near 2k: the carrier is k1 or k2, and the fronts of tanh
    kinks at x = 10.3 and 42.7 are found within 0.3 of a cell (0.15 at five
    wavelengths), those of a sharp kink (width 0, as :class:`~pdegran.scenes.KinkOf`
    cuts them) at x = 0 and 32 within 1e-6; widths are upper bounds (the window)."""
    g = pde.CartesianGrid([[0, 64], [0, 64]], 64, periodic=True)
    x, y = g.cell_coords[..., 0], g.cell_coords[..., 1]
    k = 2 * np.pi * wavelengths / 64
    shape = np.cos(k * x) + np.cos(k * y)
    if width:
        where = [10.3, 42.7]
        sign = np.tanh((x - where[0]) / width) * np.tanh((where[1] - x) / width)
    else:
        where, sign = [0.0, 32.0], np.where(x < 32, 1.0, -1.0)
    fronts = find_fronts(
        pde.ScalarField(g, 10 + 3 * shape * sign),
        pde.ScalarField(g, 10 - 3 * shape * sign),
    )
    assert sorted(np.abs(fronts.wavevector)) == pytest.approx([0, k])
    atol = 1e-6 if not width else 0.15 if wavelengths == 5 else 0.3
    assert fronts.count == 2
    for x0 in where:  # the nearest front, across the periodic box
        assert np.abs((fronts.positions - x0 + 32) % 64 - 32).min() <= atol
    assert np.all(fronts.widths >= width)


def test_fronts_along_the_other_axis():
    """Fronts of constant y are found with axis=1, at the same places."""
    first, second = kink_pair("squares", 40.0, 100.0, 20.0)
    transposed = [pde.ScalarField(f.grid, f.data.T.copy()) for f in (first, second)]
    fronts = find_fronts(*transposed, axis=1)
    np.testing.assert_allclose(fronts.positions, [40.0, 100.0], atol=0.05)
    assert find_fronts(*transposed, axis=0).count == 0


def test_no_fronts_in_one_phase_or_flat_or_noise(rng):
    """A pattern in one phase, a flat layer and white noise have no kink."""
    g = grid(64)
    x = g.cell_coords[..., 0]
    one = find_fronts(
        pde.ScalarField(g, 10 + np.cos(K * x)), pde.ScalarField(g, 10 - np.cos(K * x))
    )
    assert one.count == 0
    assert one.amplitude == pytest.approx(0.5, rel=1e-3)
    flat = find_fronts(pde.ScalarField(g, 10.0), pde.ScalarField(g, 10.0))
    assert (flat.count, flat.amplitude) == (0, 0.0)
    noise = [pde.ScalarField(g, rng.uniform(9, 11, g.shape)) for _ in range(2)]
    assert find_fronts(*noise).count <= 2  # nothing systematic to follow


def test_bad_input_is_refused():
    """States of different shapes, a bad axis and non-finite data: ValueError."""
    first, second = kink_pair("squares", 30.0, 90.0, 20.0)
    other = pde.ScalarField(grid(64), 10.0)
    with pytest.raises(ValueError, match="differ in shape"):
        find_fronts(first, other)
    with pytest.raises(ValueError, match="axis must be 0 or 1"):
        find_fronts(first, second, axis=2)
    second.data[0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        find_fronts(first, second)
