"""The plane-wave source: straight stripes along one axis, squares along two."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from scipy import fft

from pdegran.scenes import NoisyFlat, PlaneWave


@pytest.fixture
def grid():
    """A box of unequal sides, so that the two axes' wave vectors differ."""
    return pde.CartesianGrid([[0, 64], [-8, 40]], [64, 48], periodic=True)


def spectrum(field: pde.ScalarField) -> np.ndarray:
    """The power of every Fourier mode of the field (mean removed)."""
    return np.abs(fft.fft2(field.data - field.data.mean())) ** 2


def peaks(power: np.ndarray, count: int) -> set[tuple[int, int]]:
    """The `count` strongest modes, as integer wave numbers (n0, n1)."""
    n0, n1 = (np.rint(fft.fftfreq(n) * n).astype(int) for n in power.shape)
    strongest = np.argsort(power, axis=None)[::-1][:count]
    return {
        (int(n0[i]), int(n1[j]))
        for i, j in zip(*np.unravel_index(strongest, power.shape), strict=True)
    }


@pytest.mark.parametrize(
    ("axis", "modes"), [(0, {(4, 0)}), (1, {(0, 4)}), ((0, 1), {(4, 0), (0, 4)})]
)
def test_spectrum_peaks_at_the_wave_vectors_and_mass_is_the_layers(grid, axis, modes):
    """Four wavelengths along each axis varied (stripes: one peak at +-k; squares:
    two, each cosine of the amplitude given), 1e6 times stronger than any mode of
    the noise; the mass is the noisy layer's under the same seed."""
    wave = PlaneWave(0.5, 4, axis=axis)
    field = wave.make(grid, seed=2)
    layer = NoisyFlat().make(grid, seed=2)
    power = spectrum(field)
    both = {m for n0, n1 in modes for m in ((n0, n1), (-n0, -n1))}  # +k and -k
    assert peaks(power, len(both)) == both
    strong = np.sort(power, axis=None)[::-1]
    assert strong[len(both) - 1] > 1e6 * strong[len(both)]
    amplitudes = 2 * np.sqrt(strong[: len(both)]) / field.data.size  # of each cosine
    np.testing.assert_allclose(amplitudes, 0.5, rtol=1e-3)  # the noise's share
    assert field.integral == pytest.approx(layer.integral, rel=1e-13)


def test_squares_are_the_sum_of_the_two_stripes(grid):
    """axis (0, 1) (or [1, 0]) adds the cosines of axis 0 and of axis 1."""
    squares = PlaneWave(0.3, 4, axis=(0, 1))
    assert PlaneWave(0.3, 4, axis=[1, 0]).axes == (1, 0)
    assert squares.axes == (0, 1)
    assert PlaneWave(0.3, 4, axis=1).axes == (1,)
    assert PlaneWave(0.3, 4, axis=np.int64(1)).axes == (1,)  # any whole number
    layer = NoisyFlat().make(grid, seed=0).data
    stripes = [
        PlaneWave(0.3, 4, axis=a).make(grid, seed=0).data - layer for a in (0, 1)
    ]
    np.testing.assert_allclose(
        squares.make(grid, seed=0).data - layer, sum(stripes), atol=1e-12
    )


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"axis": 2}, "axis must be 0 or 1"),
        ({"axis": True}, "axis must be 0 or 1"),
        ({"axis": (0, 0)}, r"axis must be 0, 1 or \(0, 1\)"),
        ({"axis": (0, 1, 1)}, r"axis must be 0, 1 or \(0, 1\)"),
        ({"axis": "01"}, "axis must be 0 or 1"),
        ({"axis": (0, True)}, r"axis must be 0, 1 or \(0, 1\)"),
        ({"axis": (0, "y")}, r"axis must be 0, 1 or \(0, 1\)"),
        ({"wavelengths": 2.5}, "wavelengths must be an integer >= 1"),
        ({"wavelengths": 0}, "wavelengths must be an integer >= 1"),
        ({"amplitude": -0.1}, "amplitude must be >= 0"),
        ({"amplitude": np.inf}, "amplitude must be finite"),
        ({"noise": 11.0}, "must not exceed the mean density"),
    ],
)
def test_bad_plane_waves_are_refused(options, match):
    """Every field is checked when the source is made, before any grid."""
    with pytest.raises(ValueError, match=match):
        PlaneWave(**({"amplitude": 0.5, "wavelengths": 5} | options))
