"""Seeds of localized structures: bumps, craters, rings on the paper's layer."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from pdegran.analysis import find_oscillons
from pdegran.scenes.initial import Excitations, RingedBump


@pytest.fixture
def grid():
    return pde.CartesianGrid([[0, 48], [0, 48]], 48, periodic=True)


def test_single_bump_on_the_noisy_layer(grid):
    """The bump sits in the centre; far from it the layer is the paper's noise."""
    field = Excitations.single(8.0, 2.0).make(grid, seed=3)
    found = find_oscillons(field)
    assert found.count == 1
    np.testing.assert_allclose(found.positions[0], [24, 24], atol=0.5)
    # the centre (24, 24) is a corner of four cells, 0.5 from their centres on each axis
    assert field.data.max() == pytest.approx(10 + 8 * np.exp(-0.5 / 8), abs=1e-3)
    corner = field.data[:8, :8]
    assert np.all(np.abs(corner - 10) <= 1e-3)
    assert corner.std() > 1e-4  # noise, drawn from the seed
    again = Excitations.single(8.0, 2.0).make(grid, seed=3)
    np.testing.assert_array_equal(field.data, again.data)
    other = Excitations.single(8.0, 2.0).make(grid, seed=4)
    assert not np.array_equal(field.data, other.data)


def test_dipole_is_a_bump_and_a_crater(grid):
    """A peak and a crater `distance` apart; the crater is cut at zero."""
    field = Excitations.dipole(15.0, 2.0, 10.0).make(grid, seed=0)
    assert field.data.min() == 0.0  # a crater deeper than the layer empties it
    found = find_oscillons(field)
    assert sorted(found.phases) == [-1, 1]
    bump, crater = (found.positions[found.phases == p][0] for p in (1, -1))
    np.testing.assert_allclose(bump, [19, 24], atol=0.5)  # the bump at -d/2 along x
    np.testing.assert_allclose(crater, [29, 24], atol=0.5)


def test_tetramer_has_three_arms_at_120_degrees(grid):
    """One bump in the centre, three craters around it at `distance`."""
    seed = Excitations.tetramer(6.0, 1.5, 9.0)
    assert seed.phases == (1, -1, -1, -1)
    arms = np.array(seed.offsets[1:])
    np.testing.assert_allclose(np.hypot(arms[:, 0], arms[:, 1]), 9.0)
    angles = np.sort(np.degrees(np.arctan2(arms[:, 1], arms[:, 0])) % 360)
    np.testing.assert_allclose(np.diff(angles), [120, 120])
    found = find_oscillons(seed.make(grid, seed=0))
    assert sorted(found.phases) == [-1, -1, -1, 1]
    assert found.arrangement == "tetramer"
    flipped = Excitations.tetramer(6.0, 1.5, 9.0, centre_phase=-1)
    assert flipped.phases == (-1, 1, 1, 1)


def test_ringed_bump_holds_the_mass_of_the_layer(grid):
    """The trough takes as much mass as the bump adds (nothing is cut at zero)."""
    field = RingedBump(5.0, 2.0, 7.0).make(grid, seed=0)
    flat = Excitations(1e-9, 1.0).make(grid, seed=0)
    assert field.data.min() > 0
    assert field.data.sum() == pytest.approx(flat.data.sum(), rel=1e-12)
    r = np.hypot(*(grid.cell_coords - 24).T).T
    ring = field.data[(r > 6.5) & (r < 7.5)]
    assert ring.mean() < 10 < field.data[r < 1].mean()


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Excitations(0.0, 2.0), "amplitude must be > 0"),
        (lambda: Excitations(1.0, -1.0), "width must be > 0"),
        (lambda: Excitations(1.0, 1.0, ((0, 0), (1, 1)), (1,)), "one phase per"),
        (lambda: Excitations(1.0, 1.0, ((0, 0),), (2,)), "phases must be"),
        (lambda: RingedBump(1.0, 1.0, 0.0), "ring_radius must be > 0"),
    ],
)
def test_bad_seeds(make, match):
    """Bad parameters name the problem."""
    with pytest.raises(ValueError, match=match):
        make()
