"""Analysis in a container: the inscribed window, and the outside ignored."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from test_analysis import _grid, _waves

from pdegran.analysis import classify, dominant_wavelength, find_oscillons
from pdegran.analysis.region import inscribed_window
from pdegran.core.validation import circle_mask


def test_inscribed_window_of_masks():
    """The largest rectangle inside: the whole box, a square in a circle, a bar."""
    assert inscribed_window(np.ones((6, 9), bool)) == (slice(0, 6), slice(0, 9))
    mask = np.zeros((10, 12), bool)
    mask[2:5, 1:11] = True  # a bar of 30 cells
    mask[6:10, 3:7] = True  # a block of 16
    assert inscribed_window(mask) == (slice(2, 5), slice(1, 11))
    circle = circle_mask(pde.CartesianGrid([[0, 100]] * 2, 100, periodic=False))
    rows, cols = inscribed_window(circle)
    side = 50 * np.sqrt(2)  # the square inscribed in a circle of radius 50
    assert abs((rows.stop - rows.start) - side) <= 2
    assert abs((rows.stop - rows.start) - (cols.stop - cols.start)) <= 2
    assert abs((rows.start + rows.stop) / 2 - 50) <= 1
    assert circle[rows, cols].all()
    with pytest.raises(ValueError, match="empty"):
        inscribed_window(np.zeros((4, 4), bool))


@pytest.mark.parametrize(("n", "kind"), [(1, "stripes"), (2, "squares")])
def test_patterns_in_a_circle_are_classified_inside(rng, n, kind):
    """A pattern in a circular cell, zero outside, has its kind and wavelength when
    the mask is given; the empty outside spoils the whole-grid verdict."""
    grid = _grid((128, 128), (128.0, 128.0))
    field, _ = _waves(grid, n, 12.0, rng)
    mask = circle_mask(grid)
    field.data[...] = np.where(mask, 5 + field.data, 0.0)
    walled = pde.ScalarField(
        pde.CartesianGrid([[0, 128]] * 2, 128, periodic=False), field.data
    )
    result = classify(walled, inside=mask)
    assert result.kind == kind
    assert result.wavelength == pytest.approx(12, rel=0.05)
    assert dominant_wavelength(field, inside=mask) == pytest.approx(12, rel=0.05)
    assert classify(field).kind != kind or classify(field).wavelength > 13


def test_oscillon_positions_are_in_grid_coordinates_inside(rng):
    """An excitation in the window is found at its place on the whole grid."""
    grid = pde.CartesianGrid([[0, 64]] * 2, 64, periodic=False)
    mask = circle_mask(grid)
    x, y = np.meshgrid(np.arange(64) + 0.5, np.arange(64) + 0.5, indexing="ij")
    data = np.where(mask, 10 + 5 * np.exp(-((x - 30) ** 2 + (y - 36) ** 2) / 4), 0)
    found = find_oscillons(pde.ScalarField(grid, data), inside=mask)
    assert found.count == 1
    np.testing.assert_allclose(found.positions[0], [30, 36], atol=0.1)
    with pytest.raises(ValueError, match="shape"):
        find_oscillons(data, inside=mask[:-1])


@pytest.mark.parametrize(("n", "kind"), [(2, "squares"), (3, "hexagons")])
def test_lattices_in_a_box_that_does_not_fit_them(rng, n, kind):
    """On a grid with walls a lattice need not fit the box: bonds do not wrap, and
    the spots near the edge do not count."""
    grid = pde.CartesianGrid([[0, 100]] * 2, 100, periodic=False)
    x = grid.cell_coords
    angles = rng.uniform(0, np.pi) + np.arange(n) * (
        np.pi / 2 if n == 2 else 2 * np.pi / 3
    )
    k = 2 * np.pi / 13.7 * np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    data = sum(np.cos(x @ q) for q in k) + 0.02 * rng.standard_normal(grid.shape)
    result = classify(pde.ScalarField(grid, data))
    assert result.kind == kind
    assert result.wavelength == pytest.approx(13.7, rel=0.05)
