"""The kink scenes: two domains of stripes (``kink``) or of squares (``kink-squares``)
in opposite phase, meeting at kinks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import fft

from pdegran.analysis import dominant_wavelength, find_fronts
from pdegran.scenes import get_scene

MARGIN = 8  # cells kept away from the fronts: their width is about 8 to 11
START = {"kink": [0.0, 32.0], "kink-squares": [1.0, 30.9]}  # where the fronts start


def domains(field):
    """The density of each domain, away from the fronts at x = 0 and x = 32."""
    data = field.data
    half = data.shape[0] // 2
    return data[MARGIN : half - MARGIN], data[half + MARGIN : -MARGIN]


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


def assert_fronts_at(positions: np.ndarray, expected: list[float], atol: float):
    """Fronts at the expected places on the periodic box of side 64."""
    assert len(positions) == len(expected)
    for x in expected:
        gap = np.abs((np.asarray(positions) - x + 32) % 64 - 32)
        assert gap.min() <= atol, (positions, x)


def shifted(profile: np.ndarray, shift: float) -> np.ndarray:
    """`profile` (periodic) moved by `shift` cells, through the Fourier transform."""
    k = 2 * np.pi * fft.rfftfreq(len(profile))
    return fft.irfft(fft.rfft(profile) * np.exp(-1j * k * shift), n=len(profile))


@pytest.fixture(scope="module", params=sorted(START))
def kink_start(request):
    """The scene's initial state, its next collision and the scene."""
    scene = get_scene(request.param)
    state, eq = scene.create()
    later = eq.solve(state.copy(), t_range=1, tracker=None)
    return scene, state, later


def test_each_domain_alternates_and_the_domains_are_in_opposite_phase(kink_start):
    """Within each domain the state and the next collision's are anti-correlated;
    the two domains' stripes are shifted by half a wavelength against each other
    (squares along both axes: the shift that turns the lattice into its other
    phase). The fronts start at the cuts (squares: 1 cell inside the lower half)."""
    scene, state, later = kink_start
    for now, then in zip(domains(state), domains(later), strict=True):
        assert correlation(now, then) < -0.9
    half = dominant_wavelength(state) / 2
    axes = [0] if scene.name == "kink" else [0, 1]  # profiles along y (and x)
    for axis in axes:
        first, second = (d.mean(axis=axis) for d in domains(state))
        assert correlation(first, second) < -0.9
        assert correlation(shifted(first, half), second) > 0.9
    fronts = find_fronts(state, later)
    assert_fronts_at(fronts.positions, START[scene.name], atol=0.5)


@pytest.mark.slow
def test_the_kinks_stay_over_the_run(kink_start):
    """Over the scene's run (stripes 100 collisions, squares 30) the two fronts move
    by less than a cell."""
    scene, state, _ = kink_start
    eq = scene.make_equation()
    end = eq.solve(state, t_range=scene.steps, tracker=None)
    after = eq.solve(end.copy(), t_range=(scene.steps, scene.steps + 1), tracker=None)
    fronts = find_fronts(end, after)
    assert_fronts_at(fronts.positions, START[scene.name], atol=1.0)
