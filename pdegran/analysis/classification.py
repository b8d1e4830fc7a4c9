"""The kind of a pattern: flat, stripes, squares, hexagons, localized or disordered.

All length scales used (smoothing, the neighbourhood in which extrema are sought, the
window of the amplitude envelope) are measured in units of the pattern's own dominant
wavelength, so the same thresholds apply to patterns of any size and grid spacing; each
threshold's docstring says why it has its value.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import fft
from scipy.spatial import cKDTree

from .spectra import (
    SMOOTHING,
    _extrema,
    _field_data,
    _gauss,
    _is_flat,
    _peak_shell,
    _smooth,
    _Spectrum,
    _spectrum,
)

_logger = logging.getLogger(__name__)


PatternKind = Literal[
    "flat", "stripes", "squares", "hexagons", "localized", "disordered"
]

COHERENCE_WINDOW = 1 / 2
"""float: Width of the Gaussian (in wavelengths) over which the structure tensor is
averaged. Half a wavelength averages over a whole unit cell: the residual modulation of
the tensor at the wave number 2k of a stripe or sqrt(2) k of squares is below 1e-4."""

ENVELOPE_WINDOW = 1.0
"""float: Width of the Gaussian (in wavelengths) that turns the local deviation from the
background into an amplitude envelope. It averages over several unit cells, so that the
envelope of a domain-filling pattern, and even of isotropic noise, is nearly uniform
(it stays above half its maximum on more than 98 % of the area), and still resolves
patches a few wavelengths wide."""

COVERAGE_LEVEL = 1 / 2
"""float: The pattern covers the part of the domain where the amplitude envelope exceeds
this fraction of its maximum: the usual full-width-at-half-maximum definition of a
structure's extent."""

LOCALIZED_COVERAGE = 1 / 2
"""float: A pattern that covers less than this fraction of the domain is localized: it
occupies a minority of the area while the rest stays flat. Domain-filling patterns,
including polycrystals whose amplitude drops at grain boundaries, cover more than 0.9;
the localized structures of the paper (a few cells) cover a few percent."""

SPOT_NEIGHBOURHOOD = 1 / 2
"""float: Side (in wavelengths) of the square neighbourhood in which a spot must be the
extremum. It is well below the nearest-neighbour distances of the lattices of interest
(square 1, triangular 2/sqrt(3), honeycomb 2/3 wavelengths) and suppresses the shallow
wiggles that noise adds along ridges."""

SPOT_LEVEL = 1 / 2
"""float: A spot must deviate from the mean by at least this many standard deviations.
Lattice sites of sinusoidal superpositions lie at 1.2 to 2.5 standard deviations, so
they are all kept, while noise wiggles in flat regions are dropped."""

ORDER_THRESHOLD = 0.65
"""float: A spot set forms a lattice when its mean local bond-orientational order
(psi4 or psi6, whichever is larger) reaches this value. For n bonds in random
directions the expected ``|<exp(i n theta)>|`` is sqrt(pi / (4 n)) = 0.36 (n = 6) and
0.44 (n = 4); the extrema of band-limited isotropic noise (many modes) score 0.49 on
average and 0.61 at the 99th percentile, while lattices with grain boundaries and
dislocations from real runs score 0.67 to 0.95 and perfect lattices 1."""

STRIPE_COHERENCE = 0.6
"""float: A pattern is striped when the gradient-energy weighted coherence of the
structure tensor reaches this value. One plane wave gives 1 and superpositions of
equally strong waves in two or three directions (squares, hexagons) give 0 to 0.3;
band-limited isotropic noise gives 0.35 on average and 0.43 at the 99th percentile,
labyrinthine stripes of real runs 0.74 to 0.85. The value lies midway."""

ANGLE_TOLERANCE = np.pi / 9
"""float: Angular tolerance (20 degrees) when matching the geometry of an oscillon
structure, the angle between bonds of a tetramer, or the bend of a chain."""


@dataclass(frozen=True)
class PatternClass:
    """Verdict of :func:`classify` with the numbers it is based on."""

    kind: PatternKind
    """str: one of "flat", "stripes", "squares", "hexagons", "localized" and
    "disordered\""""
    wavelength: float
    """float: dominant wavelength in units of the grid coordinates"""
    amplitude: float
    """float: half the range (max - min) / 2 of the field"""
    psi4: float
    """float: mean local four-fold bond order of the spots of sign `spot_sign`"""
    psi6: float
    """float: mean local six-fold bond order of the spots of sign `spot_sign`"""
    stripe_coherence: float
    """float: gradient-energy weighted coherence of the structure tensor"""
    coverage: float
    """float: fraction of the area covered by the pattern"""
    spot_sign: int
    """int: +1 if spots are density peaks, -1 if they are cells (holes), 0 if the
    pattern has no spots (flat, stripes, disordered)"""
    n_spots: int = 0
    """int: number of detected spots of sign `spot_sign`"""

    @property
    def phase(self) -> str | None:
        """str or None: the name of the spot sign, "peaks", "cells" or None (no
        spots)"""
        return {1: "peaks", -1: "cells"}.get(self.spot_sign)


def _smoothed_and_gradients(
    spec: _Spectrum, shape: tuple[int, int], wavelength: float
) -> np.ndarray:
    """The data smoothed by :data:`SMOOTHING` wavelengths, and its gradient (x, y).

    Returns:
        :class:`~numpy.ndarray`: the stack (3, n0, n1) of the three fields, from one
        inverse transform (see ``_smooth``)
    """
    stack = np.empty((3, *spec.transform.shape), dtype=complex)
    np.multiply(spec.transform, _gauss(spec, SMOOTHING * wavelength), out=stack[0])
    np.multiply(stack[0], spec.modes.gradient, out=stack[1:])
    return fft.irfft2(stack, s=shape, axes=(-2, -1))


def _local_averages(
    data: np.ndarray,
    gx: np.ndarray,
    gy: np.ndarray,
    spec: _Spectrum,
    wavelength: float,
) -> np.ndarray:
    """The amplitude envelope and the structure tensor's jxx - jyy and 2 jxy.

    The envelope is the local deviation from the background averaged over
    :data:`ENVELOPE_WINDOW`, the tensor's components the products of the gradient
    averaged over :data:`COHERENCE_WINDOW`. The coherence needs only these two
    components of the tensor, and smoothing is linear, so two fields are smoothed
    instead of three; all three averages come from one pair of transforms.

    Returns:
        :class:`~numpy.ndarray`: the stack (3, n0, n1) of envelope, jxx - jyy, 2 jxy
    """
    stack = np.empty((3, *data.shape))
    np.subtract(data, np.median(data), out=stack[0])
    np.abs(stack[0], out=stack[0])
    np.multiply(gx, gx, out=stack[1])
    stack[1] -= gy * gy
    np.multiply(2 * gx, gy, out=stack[2])
    windows = np.array([ENVELOPE_WINDOW, COHERENCE_WINDOW, COHERENCE_WINDOW])
    return _smooth(stack, spec, windows * wavelength)


def _coverage(envelope: np.ndarray) -> float:
    """Fraction of the area where the amplitude envelope exceeds its half maximum."""
    return float(np.mean(envelope >= COVERAGE_LEVEL * envelope.max()))


def _stripe_coherence(
    gx: np.ndarray, gy: np.ndarray, anisotropy: np.ndarray, shear: np.ndarray
) -> float:
    """Gradient-energy weighted coherence of the structure tensor.

    Args:
        gx (:class:`~numpy.ndarray`): The gradient along x
        gy (:class:`~numpy.ndarray`): The gradient along y
        anisotropy (:class:`~numpy.ndarray`): The tensor's jxx - jyy
        shear (:class:`~numpy.ndarray`): The tensor's 2 jxy
    """
    # the trace's sum, which smoothing (gain 1 at k = 0) keeps
    energy = np.sum(gx * gx + gy * gy)
    if energy <= 0:
        return 0.0
    # np.hypot: the squares of the tensor overflow for fields near ANALYSIS_LIMIT
    return float(np.sum(np.hypot(anisotropy, shear)) / energy)


PAIRWISE_POINTS = 48
"""int: Up to this many spots, their nearest neighbours are found among all pairs,
which costs less than building a k-d tree (a third at 13 spots; even at about 60)."""


def _neighbours(
    points: np.ndarray, box: np.ndarray, *, periodic: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Distances and indices (m, 7) of each point's six nearest points, itself first.

    Distances wrap around the box if `periodic`.
    """
    if len(points) > PAIRWISE_POINTS:
        if periodic:
            wrapped = np.mod(points, box)
            return cKDTree(wrapped, boxsize=box).query(wrapped, k=7)
        return cKDTree(points).query(points, k=7)
    d = points[None, :, :] - points[:, None, :]
    if periodic:
        d -= box * np.round(d / box)
    squared = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    idx = np.argsort(squared, axis=1, kind="stable")[:, :7]
    return np.sqrt(np.take_along_axis(squared, idx, axis=1)), idx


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
    distance, idx = _neighbours(points, box, periodic=periodic)
    if not periodic:
        edge = np.minimum(points, box - points).min(axis=1)
    # the bond angles to the six nearest neighbours, of which psi4 takes four
    d = points[idx[:, 1:]] - points[:, None, :]
    if periodic:
        d -= box * np.round(d / box)
    theta = np.arctan2(d[..., 1], d[..., 0])
    result = []
    for n in (4, 6):
        # sums over sizes: numpy's mean costs more than the sum on so few values
        order = np.abs(np.exp(1j * n * theta[:, :n]).sum(axis=1) / n)
        if not periodic:
            order = order[distance[:, n] < edge]
        result.append(float(order.sum() / order.size) if order.size else 0.0)
    return result[0], result[1]


def _skewness(data: np.ndarray) -> float:
    """Sample skewness of the values of `data` (0 for constant data)."""
    dev = data - data.mean()
    dev2 = dev * dev
    var = np.mean(dev2)
    # dev2 * dev, not dev**3: numpy's power takes the slow generic path for 3
    return float(np.mean(dev2 * dev) / var**1.5) if var > 0 else 0.0


def _spots(
    smoothed: np.ndarray,
    spacing: np.ndarray,
    wavelength: float,
    skewness: float,
    *,
    periodic: bool = True,
) -> tuple[int, float, float, int]:
    """Lattice order of the spots and the sign that forms the better lattice.

    Args:
        smoothed (:class:`~numpy.ndarray`): The data smoothed by :data:`SMOOTHING`
        spacing (:class:`~numpy.ndarray`): The grid spacing along both axes
        wavelength (float): The pattern's dominant wavelength
        skewness (float): The skewness of the data, which picks the sign
        periodic (bool): Whether the bonds wrap around the box

    Returns:
        tuple: sign (+1 maxima, -1 minima), psi4, psi6 and number of spots of that sign
    """
    size = tuple(
        max(3, round(SPOT_NEIGHBOURHOOD * wavelength / h) | 1) for h in spacing
    )
    level = SPOT_LEVEL * smoothed.std()
    box = np.array(smoothed.shape) * spacing

    def lattice(sign: int) -> tuple[float, float, int]:
        points = _extrema(sign * smoothed, size, level) * spacing
        return (*_bond_order(points, box, periodic=periodic), len(points))

    # spots are the sharp, isolated extrema, towards which the field is skewed; when
    # those do not form a lattice, the other sign is taken if it does better (so it
    # is looked at only then)
    sign = 1 if skewness >= 0 else -1
    result = lattice(sign)
    if max(result[:2]) < ORDER_THRESHOLD:
        other = lattice(-sign)
        if max(other[:2]) > max(result[:2]):
            sign, result = -sign, other
    return (sign, *result)


def classify(field, *, inside=None) -> PatternClass:
    """Classify the pattern of a field.

    The decision proceeds in steps. A field whose standard deviation is below
    :data:`FLAT_AMPLITUDE` times ``max(|mean|, 1)`` is "flat". A pattern covering less
    than :data:`LOCALIZED_COVERAGE` of the area is "localized". A pattern whose
    structure tensor is coherent (:data:`STRIPE_COHERENCE`) has one orientation
    locally and is "stripes". Otherwise the local maxima and minima (spots) are
    detected; the sign whose spots form the better lattice is taken (the skewness
    decides when both do, as for squares), and the pattern is "hexagons" if the local
    six-fold order of these spots reaches :data:`ORDER_THRESHOLD` and exceeds the
    four-fold order, "squares" if the four-fold order reaches it, and "disordered"
    otherwise. Orders are computed per spot from its nearest neighbours, so
    polycrystals are classified by the order inside their grains.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        :class:`PatternClass`: the kind of pattern and the numbers behind the verdict
    """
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
    smoothed, gx, gy = _smoothed_and_gradients(spec, data.shape, wavelength)
    envelope, anisotropy, shear = _local_averages(data, gx, gy, spec, wavelength)
    coverage = _coverage(envelope)
    coherence = _stripe_coherence(gx, gy, anisotropy, shear)
    skewness = _skewness(data)
    sign, psi4, psi6, n_spots = _spots(
        smoothed, spacing, wavelength, skewness, periodic=periodic
    )

    kind: PatternKind
    if coverage < LOCALIZED_COVERAGE:
        kind = "localized"
        sign = 1 if skewness >= 0 else -1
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
    _logger.debug(
        "classified as %s: wavelength=%.3g coverage=%.3g coherence=%.3g "
        "psi4=%.3g psi6=%.3g",
        kind,
        wavelength,
        coverage,
        coherence,
        psi4,
        psi6,
    )
    return PatternClass(
        kind, wavelength, amplitude, psi4, psi6, coherence, coverage, sign, n_spots
    )


__all__ = ["PatternClass", "classify"]
