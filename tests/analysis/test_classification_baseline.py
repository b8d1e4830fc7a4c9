"""The classifier against pdegran 0.3.0's, and its fast parts against scipy's.

``classify`` was made faster (stacked transforms, the grid's modes cached, the spots
of the other sign looked at only when needed, ...); its verdicts and numbers must stay
those of 0.3.0's classifier (``benchmarks/_classify_0_3_0.py``, kept as data) to
round-off, on random fields and on the map's real patterns.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pde
import pytest
from scipy import ndimage
from scipy.spatial import cKDTree
from test_analysis import _band_noise, _gaussian_window, _grid, _waves

import pdegran
from pdegran.analysis import classify
from pdegran.analysis.classification import PAIRWISE_POINTS, _neighbours
from pdegran.analysis.spectra import _maximum_filter
from pdegran.core.validation import circle_mask

BASELINE = Path(__file__).parents[2] / "benchmarks" / "_classify_0_3_0.py"

NUMBERS = ("wavelength", "amplitude", "psi4", "psi6", "stripe_coherence", "coverage")


@pytest.fixture(scope="module")
def classify_0_3_0():
    """0.3.0's classify, loaded from its file (registered while the tests run, since
    dataclasses look their module up)."""
    spec = importlib.util.spec_from_file_location("_classify_0_3_0", BASELINE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
        yield module.classify_0_3_0
    finally:
        del sys.modules[spec.name]


def assert_as_before(classify_0_3_0, field, **kwargs) -> None:
    """The same kind, sign and spot count as 0.3.0's verdict, the numbers to 1e-9."""
    new, old = classify(field, **kwargs), classify_0_3_0(field, **kwargs)
    assert (new.kind, new.spot_sign, new.n_spots) == (
        old.kind,
        old.spot_sign,
        old.n_spots,
    ), old
    np.testing.assert_allclose(
        [getattr(new, name) for name in NUMBERS],
        [getattr(old, name) for name in NUMBERS],
        rtol=1e-9,
        atol=1e-14,
        err_msg=str(dataclasses.astuple(old)),
    )


def test_classify_is_0_3_0s_on_random_fields(rng, classify_0_3_0):
    """White noise of many shapes, band-limited noise (hundreds of spots), a grid of
    spacing 2 and one with walls."""
    for _ in range(12):
        shape = tuple(int(n) for n in rng.integers(6, 97, 2))
        assert_as_before(classify_0_3_0, rng.uniform(0, 20, shape))
    for wavelength in (6.0, 11.0):
        assert_as_before(classify_0_3_0, 5 + _band_noise((96, 80), wavelength, rng))
    coarse = _grid((64, 48), (128.0, 96.0))
    assert_as_before(classify_0_3_0, pde.ScalarField.random_normal(coarse, rng=rng))
    walled = pde.CartesianGrid([[0, 64]] * 2, 64, periodic=False)
    assert_as_before(classify_0_3_0, pde.ScalarField.random_uniform(walled, rng=rng))


@pytest.mark.parametrize("shape", [(48, 48), (128, 96)])
def test_classify_is_0_3_0s_on_lattices(rng, classify_0_3_0, shape):
    """Stripes, squares and hexagons of either sign with noise (on 48^2 fewer spots
    than PAIRWISE_POINTS, on 128 x 96 more), a patch of squares, a circular cell."""
    grid = _grid(shape, shape)
    for n in (1, 2, 3):
        for sign in (1, -1):
            field, _ = _waves(grid, n, 12.0, rng, sign=sign, noise=0.1)
            assert_as_before(classify_0_3_0, field)
    squares, _ = _waves(grid, 2, 12.0, rng)
    window = _gaussian_window(grid, np.array(shape) / 2, 8.0)
    assert_as_before(classify_0_3_0, squares * window)
    mask = circle_mask(grid)
    assert_as_before(classify_0_3_0, np.where(mask, 5 + squares.data, 0), inside=mask)


def test_classify_is_0_3_0s_on_the_maps_patterns(classify_0_3_0):
    """Squares, stripes and hexagons of the map on 56^2 (200 steps), a patch of the
    squares and the flat noisy layer."""
    grid = pde.CartesianGrid([[0, 56]] * 2, 56, periodic=True)
    state = pdegran.initial_state(grid, seed=1)
    patterns = {
        "squares": [pdegran.Condition(alpha=3, epsilon=-3)],
        "stripes": [pdegran.Condition(alpha=11, epsilon=3)],
        "hexagons": [
            pdegran.Condition(alpha=5, epsilon=-3),
            pdegran.Condition(alpha=5, epsilon=3),
        ],
    }
    for conditions in patterns.values():
        eq = pdegran.GranularPDE(conditions=conditions)
        pattern = eq.solve(state, t_range=200, tracker=None)
        assert_as_before(classify_0_3_0, pattern)
    assert_as_before(classify_0_3_0, pdegran.cut_patch(pattern, width=4.0))
    assert_as_before(classify_0_3_0, state)


def test_neighbours_among_pairs_are_the_k_d_trees(rng):
    """Up to PAIRWISE_POINTS points, the nearest neighbours among all pairs are those
    of scipy's k-d tree, in a periodic box and in a window."""
    for _ in range(50):
        box = rng.uniform(10, 100, 2)
        points = rng.uniform(0, 1, (int(rng.integers(7, PAIRWISE_POINTS + 1)), 2)) * box
        distance, idx = _neighbours(points, box, periodic=True)
        tree = cKDTree(points, boxsize=box).query(points, k=7)
        np.testing.assert_array_equal(idx, tree[1])
        np.testing.assert_allclose(distance, tree[0], rtol=1e-12)
        distance, idx = _neighbours(points, box, periodic=False)
        tree = cKDTree(points).query(points, k=7)
        np.testing.assert_array_equal(idx, tree[1])
        np.testing.assert_allclose(distance, tree[0], rtol=1e-12)


def test_maximum_filter_is_scipys(rng):
    """The periodic maximum filter by window doubling equals scipy's exactly, for odd
    sizes up to twice the side, on smooth values and on plateaus."""
    for _ in range(200):
        shape = tuple(int(n) for n in rng.integers(1, 40, 2))
        values = rng.uniform(0, 1, shape)
        if rng.uniform() < 0.5:
            values = np.round(3 * values)  # plateaus of equal values
        size = tuple(int(2 * rng.integers(0, n) + 1) for n in shape)
        expected = ndimage.maximum_filter(values, size=size, mode="wrap")
        np.testing.assert_array_equal(_maximum_filter(values, size), expected)
