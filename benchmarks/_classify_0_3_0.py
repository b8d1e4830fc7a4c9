"""pdegran 0.3.0's classifier, kept as the baseline of ``bench_classify.py``.

This is data for the benchmark (and the test that holds the package's classifier to
it), not a code path of the package: ``pdegran.analysis.classify`` as it was before
its transforms were batched and its filters cached, with the helpers of
``pdegran.analysis.spectra`` it used, so that later changes of the package do not move
the baseline. Only the input handling (the field's data, the container's window, the
range check, the wave vectors) comes from the package. Call it as
``classify_0_3_0(field, inside=None)``; it returns a ``PatternClass`` of the package.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft, ndimage
from scipy.spatial import cKDTree

from pdegran.analysis.classification import (
    COHERENCE_WINDOW,
    COVERAGE_LEVEL,
    ENVELOPE_WINDOW,
    LOCALIZED_COVERAGE,
    ORDER_THRESHOLD,
    SPOT_LEVEL,
    SPOT_NEIGHBOURHOOD,
    STRIPE_COHERENCE,
    PatternClass,
    PatternKind,
)
from pdegran.analysis.spectra import (
    FLAT_AMPLITUDE,
    MIN_REPEATS,
    PEAK_POWER_FLOOR,
    SMOOTHING,
    _field_data,
)
from pdegran.core.fourier import wavevectors


@dataclass(frozen=True)
class _Spectrum:
    """Power of all modes of the half-plane FFT with their wave vectors."""

    power: np.ndarray  # power of each rfft mode, counting its conjugate partner
    kx: np.ndarray
    ky: np.ndarray
    kmag: np.ndarray
    dk: float
    k_min: float  # smallest wave number considered a pattern
    transform: np.ndarray  # rfft2 of the mean-free data


def _spectrum(data: np.ndarray, spacing: np.ndarray) -> _Spectrum:
    """Half-plane power spectrum of mean-free data, normalised to the variance."""
    nx, ny = data.shape
    transform = fft.rfft2(data - data.mean())
    weight = np.full(transform.shape[1], 2.0)
    weight[0] = 1.0
    if ny % 2 == 0:
        weight[-1] = 1.0  # the Nyquist column has no partner either
    power = np.abs(transform) ** 2 * weight / (nx * ny) ** 2
    kx, ky = wavevectors(data.shape, spacing, real=True)
    lengths = np.array(data.shape) * spacing
    return _Spectrum(
        power=power,
        kx=kx,
        ky=ky,
        kmag=np.hypot(kx, ky),
        dk=2 * np.pi / lengths.min(),
        k_min=MIN_REPEATS * 2 * np.pi / lengths.min(),
        transform=transform,
    )


def _peak_shell(spec: _Spectrum) -> tuple[np.ndarray, np.ndarray, float]:
    """Radial spectrum and the power-weighted wave number of its dominant shell.

    Returns:
        tuple: bin centres, radial power and k_peak (0 if there is no power)
    """
    index = np.rint(spec.kmag / spec.dk).astype(int)
    radial = np.bincount(index.ravel(), spec.power.ravel())
    k = spec.dk * np.arange(len(radial))
    candidates = np.where(k >= spec.k_min - spec.dk / 2, radial, 0.0)
    peak = int(np.argmax(candidates))
    if candidates[peak] <= PEAK_POWER_FLOOR * radial.sum():  # round-off, not a pattern
        return k, radial, 0.0
    shell = (np.abs(index - peak) <= 1) & (spec.kmag >= spec.k_min - spec.dk / 2)
    w = spec.power[shell]
    return k, radial, float(np.sum(w * spec.kmag[shell]) / np.sum(w))


def _is_flat(data: np.ndarray) -> bool:
    """Whether the standard deviation is below FLAT_AMPLITUDE of max(|mean|, 1)."""
    return bool(data.std() < FLAT_AMPLITUDE * max(abs(data.mean()), 1.0))


def _gauss(spec: _Spectrum, sigma: float) -> np.ndarray:
    """Fourier-space Gaussian kernel of width `sigma` (grid coordinates)."""
    return np.exp(-0.5 * (sigma * spec.kmag) ** 2)


def _smooth(data: np.ndarray, spec: _Spectrum, sigma: float) -> np.ndarray:
    """Periodic Gaussian smoothing of `data` on the grid of `spec`."""
    return fft.irfft2(fft.rfft2(data) * _gauss(spec, sigma), s=data.shape)


def _extrema(values: np.ndarray, size: tuple[int, int], level: float) -> np.ndarray:
    """Positions (m, 2), in cell units, of the local maxima of `values` above `level`.

    Each maximum is refined to sub-cell accuracy by a parabola through it and its two
    neighbours along each axis, so that bond angles are not quantised by the grid.
    """
    is_max = (values == ndimage.maximum_filter(values, size=size, mode="wrap")) & (
        values > level
    )
    labels, n = ndimage.label(is_max)
    if n == 0:
        return np.empty((0, 2))
    # plateaus give several equal maxima next to each other: keep one per group
    _, first = np.unique(labels.ravel(), return_index=True)
    cells = np.array(np.unravel_index(first[1:], values.shape))
    positions = cells.astype(float)
    centre = values[cells[0], cells[1]]
    for axis, length in enumerate(values.shape):
        shift = np.zeros((2, 1), dtype=int)
        shift[axis] = 1
        up = (cells + shift) % np.array(values.shape)[:, None]
        down = (cells - shift) % np.array(values.shape)[:, None]
        v_up, v_down = values[up[0], up[1]], values[down[0], down[1]]
        curvature = v_up + v_down - 2 * centre
        safe = np.where(curvature < 0, curvature, -1.0)
        offset = np.where(curvature < 0, (v_down - v_up) / (2 * safe), 0.0)
        positions[axis] = np.mod(positions[axis] + np.clip(offset, -0.5, 0.5), length)
    return positions.T


def _stripe_coherence(spec: _Spectrum, shape, wavelength: float) -> float:
    """Gradient-energy weighted coherence of the structure tensor."""
    smoothed = spec.transform * _gauss(spec, SMOOTHING * wavelength)
    gx = fft.irfft2(1j * spec.kx * smoothed, s=shape)
    gy = fft.irfft2(1j * spec.ky * smoothed, s=shape)
    sigma = COHERENCE_WINDOW * wavelength
    jxx = _smooth(gx * gx, spec, sigma)
    jyy = _smooth(gy * gy, spec, sigma)
    jxy = _smooth(gx * gy, spec, sigma)
    energy = np.sum(jxx + jyy)
    if energy <= 0:
        return 0.0
    return float(np.sum(np.hypot(jxx - jyy, 2 * jxy)) / energy)


def _bond_order(
    points: np.ndarray, box: np.ndarray, *, periodic: bool = True
) -> tuple[float, float]:
    """Mean local bond-orientational orders psi4 and psi6 of a point set.

    For each point the order is ``|<exp(i n theta)>|`` over its n nearest neighbours,
    which is high inside every grain of a polycrystal whatever the grain orientation.
    In a window (`periodic` False) distances do not wrap, and only the points whose
    n nearest neighbours are nearer than the window's edge count (those nearer the
    edge have neighbours beyond it, which the window does not show).
    """
    if len(points) < 7:
        return 0.0, 0.0
    if periodic:
        tree = cKDTree(np.mod(points, box), boxsize=box)
        distance, idx = tree.query(np.mod(points, box), k=7)
    else:
        distance, idx = cKDTree(points).query(points, k=7)
        edge = np.minimum(points, box - points).min(axis=1)
    result = []
    for n in (4, 6):
        d = points[idx[:, 1 : n + 1]] - points[:, None, :]
        if periodic:
            d -= box * np.round(d / box)
        order = np.abs(np.exp(1j * n * np.arctan2(d[..., 1], d[..., 0])).mean(axis=1))
        if not periodic:
            order = order[distance[:, n] < edge]
        result.append(float(np.mean(order)) if order.size else 0.0)
    return result[0], result[1]


def _skewness(data: np.ndarray) -> float:
    """Sample skewness of the values of `data` (0 for constant data)."""
    dev = data - data.mean()
    var = np.mean(dev**2)
    return float(np.mean(dev**3) / var**1.5) if var > 0 else 0.0


def _coverage(data: np.ndarray, spec: _Spectrum, wavelength: float) -> float:
    """Fraction of the area where the amplitude envelope exceeds its half maximum."""
    envelope = _smooth(
        np.abs(data - np.median(data)), spec, ENVELOPE_WINDOW * wavelength
    )
    return float(np.mean(envelope >= COVERAGE_LEVEL * envelope.max()))


def _spots(
    data: np.ndarray,
    spec: _Spectrum,
    spacing: np.ndarray,
    wavelength: float,
    *,
    periodic: bool = True,
) -> tuple[int, float, float, int]:
    """Lattice order of the spots and the sign that forms the better lattice.

    Returns:
        tuple: sign (+1 maxima, -1 minima), psi4, psi6 and number of spots of that sign
    """
    smoothed = fft.irfft2(
        spec.transform * _gauss(spec, SMOOTHING * wavelength), s=data.shape
    )
    size = tuple(
        max(3, round(SPOT_NEIGHBOURHOOD * wavelength / h) | 1) for h in spacing
    )
    level = SPOT_LEVEL * smoothed.std()
    box = np.array(data.shape) * spacing
    results = {}
    for sign in (1, -1):
        points = _extrema(sign * smoothed, size, level) * spacing
        results[sign] = (*_bond_order(points, box, periodic=periodic), len(points))
    order = {s: max(r[0], r[1]) for s, r in results.items()}
    # spots are the sharp, isolated extrema, towards which the field is skewed; when
    # those do not form a lattice, the other sign is taken if it does better
    sign = 1 if _skewness(data) >= 0 else -1
    if order[sign] < ORDER_THRESHOLD and order[-sign] > order[sign]:
        sign = -sign
    return (sign, *results[sign])


def classify_0_3_0(field, *, inside=None) -> PatternClass:
    """Classify the pattern of a field as pdegran 0.3.0 did (see ``classify``)."""
    data, spacing, _ = _field_data(field, inside)
    periodic = inside is None and all(
        getattr(getattr(field, "grid", None), "periodic", [True])
    )
    amplitude = float(np.ptp(data)) / 2
    if _is_flat(data):
        return PatternClass("flat", np.inf, amplitude, 0.0, 0.0, 0.0, 0.0, 0)

    spec = _spectrum(data, spacing)
    k_peak = _peak_shell(spec)[2]
    if k_peak == 0:  # all variation is longer than the box allows for a pattern
        return PatternClass("disordered", np.inf, amplitude, 0.0, 0.0, 0.0, 1.0, 0)
    wavelength = 2 * np.pi / k_peak
    coverage = _coverage(data, spec, wavelength)
    coherence = _stripe_coherence(spec, data.shape, wavelength)
    sign, psi4, psi6, n_spots = _spots(
        data, spec, spacing, wavelength, periodic=periodic
    )

    kind: PatternKind
    if coverage < LOCALIZED_COVERAGE:
        kind = "localized"
        sign = 1 if _skewness(data) >= 0 else -1
    elif coherence >= STRIPE_COHERENCE:
        kind = "stripes"
    elif psi6 >= ORDER_THRESHOLD and psi6 > psi4:
        kind = "hexagons"
    elif psi4 >= ORDER_THRESHOLD and psi4 > psi6:
        kind = "squares"
    else:
        kind = "disordered"
    if kind in {"stripes", "disordered"}:
        sign = 0
    return PatternClass(
        kind, wavelength, amplitude, psi4, psi6, coherence, coverage, sign, n_spots
    )
