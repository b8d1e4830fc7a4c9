"""The first stage on densities whose transfer is worked out by hand from the paper.

The kernel's NumPy twin shares the disc and G and M with the kernel, so here the disc
is built afresh (integer offsets on the lattice, areas by quadrature for the area disc)
and every expected density is written out from the paper's Eqs. (4)-(8): a site r
sends alpha / S(N) a_q G(sigma(r) - sigma(r')) M_eps(S(N<) / S(N)) to each lower r'
(Case 1) unless the sum exceeds sigma(r), when it sends all of sigma(r) in proportion
to a_q G (Case 2), with G(x) = x + c x^2 and M_eps(s) = s^eps. Differences of 1 and 2
make G's quadratic term count (G(1) = 1 + c, G(2) = 2 + 4 c).
"""

from __future__ import annotations

import numpy as np
import pytest

import pdegran
from pdegran.models.granular._transfer_numpy import transfer_numpy
from pdegran.models.granular.disc import make_disc

C = 0.7
"""float: the paper's c"""

SIZE = 16
"""int: the periodic grid is SIZE x SIZE with dx = 1"""


def lattice_offsets(radius: float) -> list[tuple[int, int]]:
    """The lattice points 0 < i^2 + j^2 <= R^2, found by trying every one."""
    reach = int(radius) + 1
    return [
        (i, j)
        for i in range(-reach, reach + 1)
        for j in range(-reach, reach + 1)
        if 0 < i * i + j * j <= radius * radius
    ]


def covered_fraction(i: int, j: int, radius: float, points: int = 100_000) -> float:
    """The area of the cell around (i, j) inside the circle of `radius` (midpoints)."""
    x = i - 0.5 + (np.arange(points) + 0.5) / points
    half = np.sqrt(np.maximum(radius**2 - x**2, 0))
    height = np.clip(np.minimum(j + 0.5, half) - np.maximum(j - 0.5, -half), 0, 1)
    return float(height.mean())


def slope(x: float) -> float:
    """G(x) = x + c x^2."""
    return x + C * x * x


def both_transfers(density: np.ndarray, **params) -> list[np.ndarray]:
    """The compiled transfer and its NumPy twin."""
    return [
        pdegran.transfer(density, c=C, **params),
        transfer_numpy(density, c=C, **params)[0],
    ]


@pytest.mark.parametrize(("radius", "count"), [(1, 4), (2, 12), (3, 28), (6, 112)])
def test_lattice_disc_holds_the_lattice_points_of_the_circle(radius, count):
    """make_disc's offsets are the lattice points 0 < |q| <= R (Gauss: N(6) = 113)."""
    offsets = lattice_offsets(radius)
    assert len(offsets) == count
    disc = make_disc(radius, 1.0)
    assert sorted(zip(disc.di.tolist(), disc.dj.tolist(), strict=True)) == sorted(
        offsets
    )
    np.testing.assert_array_equal(disc.weights, 1)


def test_area_disc_weights_are_the_covered_areas():
    """The area disc of R = 2.5 weighs each cell by its area inside the circle; they
    add up to pi R^2 less the centre cell."""
    radius = 2.5
    cells = {
        (i, j): covered_fraction(i, j, radius)
        for i in range(-3, 4)
        for j in range(-3, 4)
        if (i, j) != (0, 0)
    }
    cells = {q: a for q, a in cells.items() if a > 0}
    disc = make_disc(radius, 1.0, "area")
    weights = dict(
        zip(
            zip(disc.di.tolist(), disc.dj.tolist(), strict=True),
            disc.weights,
            strict=True,
        )
    )
    assert weights.keys() == cells.keys()
    for q, area in cells.items():
        assert weights[q] == pytest.approx(area, abs=1e-7)
    assert sum(cells.values()) == pytest.approx(np.pi * radius**2 - 1, abs=1e-6)


@pytest.mark.parametrize("epsilon", [-3.0, 0.0, 2.5])
def test_lone_peak_sends_g_of_two_to_each_neighbour(epsilon):
    """A peak of 3 on 1: all K = 12 neighbours of R = 2 are lower by 2, status 1, so
    M = 1 for any epsilon; each gets alpha / K G(2). The background sends nothing."""
    density = np.ones((SIZE, SIZE))
    density[8, 8] = 3.0
    alpha = 0.5  # the demand alpha G(2) = 2.4 <= 3: Case 1
    expected = np.ones((SIZE, SIZE))
    expected[8, 8] = 3 - alpha * slope(2)  # 0.6
    for i, j in lattice_offsets(2):
        expected[8 + i, 8 + j] = 1 + alpha / 12 * slope(2)  # 1.2
    for out in both_transfers(density, alpha=alpha, epsilon=epsilon, radius=2):
        np.testing.assert_allclose(out, expected, rtol=1e-14)
    assert pdegran.case2_fraction(density, alpha=alpha, epsilon=epsilon, radius=2) == 0


def test_lone_peak_in_case_two_sends_all_it_has():
    """At alpha = 1 the peak's demand G(2) = 4.8 exceeds its 3 grains: it sends all
    of them, in equal parts since every difference is 2."""
    density = np.ones((SIZE, SIZE))
    density[8, 8] = 3.0
    expected = np.ones((SIZE, SIZE))
    expected[8, 8] = 0.0
    for i, j in lattice_offsets(2):
        expected[8 + i, 8 + j] = 1 + 3 / 12
    for out in both_transfers(density, alpha=1.0, epsilon=-3, radius=2):
        np.testing.assert_allclose(out, expected, rtol=1e-14)
        assert out[8, 8] == 0
    fraction = pdegran.case2_fraction(density, alpha=1.0, epsilon=-3, radius=2, c=C)
    assert fraction == 1 / SIZE**2


@pytest.mark.parametrize(
    ("epsilon", "alpha"), [(-1.0, 0.5), (2.0, 0.5), (-3.0, 1e-3), (-3.0, 1e-2)]
)
def test_lone_dip_receives_at_the_mobility_of_status_one_in_k(epsilon, alpha):
    """A dip of 1 in 3: each of its K = 12 neighbours has the dip as its only lower
    site, status 1/12, so it sends alpha / K G(2) (1/12)^eps; where that exceeds 3
    (eps = -3, alpha = 0.01: 6.9) it sends its 3 grains instead."""
    density = np.full((SIZE, SIZE), 3.0)
    density[8, 8] = 1.0
    demand = alpha / 12 * slope(2) * (1 / 12) ** epsilon
    sent = min(demand, 3.0)
    expected = np.full((SIZE, SIZE), 3.0)
    expected[8, 8] = 1 + 12 * sent
    for i, j in lattice_offsets(2):
        expected[8 + i, 8 + j] = 3 - sent
    params = {"alpha": alpha, "epsilon": epsilon, "radius": 2}
    for out in both_transfers(density, **params):
        np.testing.assert_allclose(out, expected, rtol=1e-13)
    case2 = pdegran.case2_fraction(density, c=C, **params)
    assert case2 == (12 / SIZE**2 if demand > 3 else 0)


@pytest.mark.parametrize("epsilon", [-3.0, 1.5])
def test_peak_with_a_shoulder_pins_g_of_one_and_two_and_the_status(epsilon):
    """A peak of 3 with a neighbour of 2 on 1. The peak sees 11 sites lower by 2 and
    the shoulder lower by 1 (status 1); the shoulder sees 11 sites lower by 1 and the
    peak above (status 11/12); the background has no lower site."""
    p, q = (8, 8), (8, 9)
    density = np.ones((SIZE, SIZE))
    density[p], density[q] = 3.0, 2.0
    alpha, offsets = 0.5, lattice_offsets(2)
    mobility_q = (11 / 12) ** epsilon
    peak_to_background = alpha / 12 * slope(2)
    peak_to_shoulder = alpha / 12 * slope(1)
    shoulder_to_background = alpha / 12 * slope(1) * mobility_q
    # both in Case 1: 2.27 <= 3 and at most 1.01 <= 2
    assert 11 * peak_to_background + peak_to_shoulder <= 3
    assert 11 * shoulder_to_background <= 2
    expected = density.copy()
    expected[p] -= 11 * peak_to_background + peak_to_shoulder
    expected[q] += peak_to_shoulder - 11 * shoulder_to_background
    for i, j in offsets:
        if (p[0] + i, p[1] + j) != q:
            expected[p[0] + i, p[1] + j] += peak_to_background
        if (q[0] + i, q[1] + j) != p:
            expected[q[0] + i, q[1] + j] += shoulder_to_background
    for out in both_transfers(density, alpha=alpha, epsilon=epsilon, radius=2):
        np.testing.assert_allclose(out, expected, rtol=1e-13)
        assert out.sum() == pytest.approx(density.sum(), rel=1e-14)


def test_lone_peak_on_the_area_disc_sends_by_covered_area():
    """On the area disc of R = 2.5 the peak of 3 on 1 sends alpha / S a_q G(2) to each
    covered cell, S = pi R^2 - 1 and a_q its area inside the circle."""
    radius, alpha = 2.5, 0.5
    density = np.ones((SIZE, SIZE))
    density[8, 8] = 3.0
    area = np.pi * radius**2 - 1
    expected = np.ones((SIZE, SIZE))
    expected[8, 8] = 3 - alpha * slope(2)
    for i in range(-3, 4):
        for j in range(-3, 4):
            covered = covered_fraction(i, j, radius)
            if (i, j) != (0, 0) and covered > 0:
                expected[8 + i, 8 + j] = 1 + alpha / area * covered * slope(2)
    params = {"alpha": alpha, "epsilon": -3, "radius": radius, "disc": "area"}
    for out in both_transfers(density, **params):
        np.testing.assert_allclose(out, expected, rtol=1e-7)
