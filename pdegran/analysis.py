"""Analysis of two-dimensional patterns: spectra, pattern class, oscillons, period.

The functions work on any scalar field on a two-dimensional periodic
:class:`~pde.grids.CartesianGrid` and on plain two-dimensional arrays, which are
treated as fields on a periodic grid with unit spacing whose cell :math:`i` sits at
coordinate :math:`i`; a :class:`~pde.FieldCollection` is analysed by its first field
(:func:`pattern_field`). All length scales used internally (smoothing, the size of the
neighbourhood in which extrema are sought, the window of the amplitude envelope) are
measured in units of the pattern's own dominant wavelength, so the same thresholds
apply to patterns of any size and on any grid spacing.

.. autosummary::
   :nosignatures:

   structure_factor
   dominant_wavelength
   classify
   find_oscillons
   census
   structure_centre
   period
   pattern_field
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import fft, ndimage
from scipy.spatial import cKDTree

__all__ = [
    "Oscillons",
    "PatternClass",
    "StructureFactor",
    "census",
    "classify",
    "dominant_wavelength",
    "find_oscillons",
    "is_flat",
    "pattern_field",
    "period",
    "structure_centre",
    "structure_factor",
]

_logger = logging.getLogger(__name__)

PatternKind = Literal[
    "flat", "stripes", "squares", "hexagons", "localized", "disordered"
]
Arrangement = Literal["none", "single", "dipole", "tetramer", "chain", "cluster"]

# --- thresholds and scales --------------------------------------------------------
FLAT_AMPLITUDE = 1e-2
"""float: A field is flat when its standard deviation is below this fraction of
``max(|mean|, 1)``. It is the onset criterion of the prototype runs (std > 0.1 at mean
density 10): fresh grid noise (1e-3 around 10, std 6e-5) lies two decades below it and
saturated patterns (relative std 0.1 to 1) one to two decades above it."""

MIN_REPEATS = 2
"""int: The dominant wavelength is sought among wavelengths that fit at least this many
times into the shorter side of the box; longer modulations are the envelope of a
localized structure or a drift of the mean, not a pattern."""

SMOOTHING = 1 / 8
"""float: Width of the Gaussian (in wavelengths) applied before extrema and gradients
are taken. It removes grid-scale noise and breaks plateaus (emptied sites) while it
damps the pattern's own mode only by a factor exp(-(2 pi / 8)^2 / 2) = 0.73."""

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
directions the expected |<exp(i n theta)>| is sqrt(pi / (4 n)) = 0.36 (n = 6) and 0.44
(n = 4); the extrema of band-limited isotropic noise (many modes) score 0.49 on average
and 0.61 at the 99th percentile, while lattices with grain boundaries and dislocations
from real runs score 0.67 to 0.95 and perfect lattices 1."""

STRIPE_COHERENCE = 0.6
"""float: A pattern is striped when the gradient-energy weighted coherence of the
structure tensor reaches this value. One plane wave gives 1 and superpositions of
equally strong waves in two or three directions (squares, hexagons) give 0 to 0.3;
band-limited isotropic noise gives 0.35 on average and 0.43 at the 99th percentile,
labyrinthine stripes of real runs 0.74 to 0.85. The value lies midway."""

OSCILLON_LEVEL = 0.4
"""float: A localized excitation must deviate from the background by at least this
fraction of the strongest deviation. Down-phase oscillons of a density field are
bounded by the emptied state and reach about half the height of up-phase ones, while the
shallow rings that mass conservation digs around an excitation stay near a quarter of
its height."""

OSCILLON_BOND_RANGE = 3.0
"""float: Two excitations are bound (parts of one structure) when their distance is
below this multiple of the sum of their equivalent radii (radius of the disc with the
area above the detection level). Neighbouring sites of sinusoidal lattices are about
2.3 such radii apart."""

ANGLE_TOLERANCE = np.pi / 9
"""float: Angular tolerance (20 degrees) when matching the geometry of an oscillon
structure, the angle between bonds of a tetramer, or the bend of a chain."""

PEAK_POWER_FLOOR = 1e-12
"""float: The strongest shell among the admissible wave numbers must hold more than
this fraction of the total power; below it the power there is round-off, and the
variation lies entirely at wavelengths too long for a pattern (see :data:`MIN_REPEATS`).
"""

STATIC_ATOL = 1e-9
"""float: A sequence is static (period 1) when its change per step is below this
fraction of its magnitude: six decades above double-precision round-off accumulated
over many steps, and far below any change a pattern makes."""


# --- result classes -----------------------------------------------------------------
@dataclass(frozen=True)
class StructureFactor:
    """Radially and angularly resolved power spectrum of a field with its mean removed.

    The power is normalised so that its sum over all modes equals the variance of the
    field. `power` is summed over shells of width `dk` around the wave numbers `k`,
    i.e. it is the power per interval of wave number. `angular_power` is the power of
    the modes in the dominant shell (the bin of `k_peak` and its two neighbours) per
    direction of the wave vector, folded into [0, pi).
    """

    k: np.ndarray
    """:class:`~numpy.ndarray`: centres of the wave-number bins"""
    power: np.ndarray
    """:class:`~numpy.ndarray`: radial power S(k) summed over each shell"""
    angles: np.ndarray
    """:class:`~numpy.ndarray`: centres of the angle bins in [0, pi)"""
    angular_power: np.ndarray
    """:class:`~numpy.ndarray`: power of the dominant shell per angle bin"""
    k_peak: float
    """float: power-weighted wave number of the dominant shell"""

    @property
    def dk(self) -> float:
        """float: Width of the wave-number bins."""
        return float(self.k[1] - self.k[0]) if len(self.k) > 1 else float(self.k[0])

    @property
    def wavelength(self) -> float:
        """float: Dominant wavelength 2 pi / k_peak (inf for a flat field)."""
        return 2 * np.pi / self.k_peak if self.k_peak > 0 else np.inf

    @property
    def peak_angles(self) -> np.ndarray:
        """:class:`~numpy.ndarray`: Directions of the strongest modes.

        These are the local maxima of `angular_power` that carry at least half the
        power of the strongest direction, strongest first.
        """
        p = self.angular_power
        is_max = (p >= np.roll(p, 1)) & (p > np.roll(p, -1)) & (p >= p.max() / 2)
        idx = np.flatnonzero(is_max)
        return self.angles[idx[np.argsort(p[idx])[::-1]]]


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
        """Name of the spot sign: "peaks", "cells" or None (no spots)."""
        return {1: "peaks", -1: "cells"}.get(self.spot_sign)


@dataclass(frozen=True)
class Oscillons:
    """Localized excitations found by :func:`find_oscillons`."""

    positions: np.ndarray
    """:class:`~numpy.ndarray`: (n, 2) positions in grid coordinates"""
    phases: np.ndarray
    """:class:`~numpy.ndarray`: (n,) +1 for excitations above the background (up),
    -1 for those below it (down)"""
    radii: np.ndarray
    """:class:`~numpy.ndarray`: (n,) equivalent radius of the area above the level"""
    box: np.ndarray
    """:class:`~numpy.ndarray`: (2,) periodic box lengths"""

    @property
    def count(self) -> int:
        """int: Number of excitations."""
        return len(self.phases)

    def separations(self) -> np.ndarray:
        """Pairwise minimum-image displacement vectors.

        Returns:
            :class:`~numpy.ndarray`: (n, n, 2) array whose entry [i, j] points from
            excitation i to excitation j
        """
        d = self.positions[None, :, :] - self.positions[:, None, :]
        return d - self.box * np.round(d / self.box)

    @property
    def arrangement(self) -> Arrangement:
        """str: geometry of the excitations as one bound structure.

        "none" and "single" for zero and one excitation; "dipole" for two bound
        excitations of opposite phase; "tetramer" for four bound excitations, one in
        the centre and three around it at about 120 degrees; "chain" for three or more
        bound excitations on a line with alternating phases; "cluster" for anything
        else, including excitations that are not all bound into one structure.
        """
        n = self.count
        if n < 2:
            return "single" if n == 1 else "none"
        sep = self.separations()
        dist = np.hypot(sep[..., 0], sep[..., 1])
        bonded = dist < OSCILLON_BOND_RANGE * (
            self.radii[:, None] + self.radii[None, :]
        )
        if not _is_connected(bonded):
            return "cluster"
        if n == 2:
            return "dipole" if self.phases[0] != self.phases[1] else "cluster"
        if n == 4 and _is_tetramer(sep, dist):
            return "tetramer"
        if _is_chain(_unwrap(sep, bonded), self.phases):
            return "chain"
        return "cluster"


# --- input handling -----------------------------------------------------------------
def pattern_field(state):
    """The scalar field that shows the pattern of a state.

    A scalar field (or array) shows itself. A :class:`~pde.FieldCollection` shows its
    first field: the models keep their pattern there (Re psi for the order-parameter
    model, the layer's surface at one phase of the subharmonic cycle).

    Args:
        state: A :class:`~pde.fields.ScalarField`, an array or a
            :class:`~pde.FieldCollection`

    Returns:
        the field that :func:`classify` and the figures use
    """
    from pde import FieldCollection

    return state[0] if isinstance(state, FieldCollection) else state


def _field_data(field) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return data, grid spacing and coordinate of the first cell of a 2-D field.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            A scalar field on a two-dimensional periodic Cartesian grid or a 2-D array
            (of a :class:`~pde.FieldCollection` its :func:`pattern_field`)

    Returns:
        tuple: the data (float array), the spacing (2,) and the origin (2,)
    """
    field = pattern_field(field)
    grid = getattr(field, "grid", None)
    if grid is None:
        data = np.asarray(field, dtype=float)
        spacing, origin = np.ones(2), np.zeros(2)
    else:
        from pde import CartesianGrid

        if not isinstance(grid, CartesianGrid):
            name = grid.__class__.__name__
            msg = f"Field must be defined on a CartesianGrid, not {name}"
            raise ValueError(msg)
        if not all(grid.periodic):
            msg = "Field must be defined on a grid that is periodic along all axes"
            raise ValueError(msg)
        data = np.asarray(field.data, dtype=float)
        spacing = np.asarray(grid.discretization, dtype=float)
        origin = np.array([b[0] for b in grid.axes_bounds], dtype=float) + spacing / 2
    if data.ndim != 2:
        msg = f"Field must be two-dimensional scalar data, got shape {data.shape}"
        raise ValueError(msg)
    if min(data.shape) < 4:
        msg = f"Field needs at least 4 cells along each axis, got shape {data.shape}"
        raise ValueError(msg)
    if not np.all(np.isfinite(data)):
        msg = "Field contains non-finite values"
        raise ValueError(msg)
    return data, spacing, origin


# --- spectra ------------------------------------------------------------------------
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
    kx = 2 * np.pi * fft.fftfreq(nx, spacing[0])[:, None]
    ky = 2 * np.pi * fft.rfftfreq(ny, spacing[1])[None, :]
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


def structure_factor(field, *, n_angles: int = 36) -> StructureFactor:
    """Radially and angularly resolved power spectrum of a field.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        n_angles (int):
            Number of angle bins covering [0, pi)

    Returns:
        :class:`StructureFactor`: the spectrum of the field with its mean removed
    """
    if n_angles < 1:
        msg = f"n_angles must be positive, got {n_angles}"
        raise ValueError(msg)
    data, spacing, _ = _field_data(field)
    spec = _spectrum(data, spacing)
    k, radial, k_peak = _peak_shell(spec)
    angles = (np.arange(n_angles) + 0.5) * np.pi / n_angles
    angular = np.zeros(n_angles)
    if k_peak > 0:
        shell = np.abs(spec.kmag - k_peak) <= 1.5 * spec.dk
        theta = np.mod(np.arctan2(spec.ky, spec.kx), np.pi)
        bins = np.minimum((theta * n_angles / np.pi).astype(int), n_angles - 1)
        angular = np.bincount(bins[shell], spec.power[shell], minlength=n_angles)
    return StructureFactor(
        k=k, power=radial, angles=angles, angular_power=angular, k_peak=k_peak
    )


def dominant_wavelength(field) -> float:
    """Dominant wavelength of a pattern.

    The wave number is the power-weighted mean over the modes of the strongest shell of
    the radial spectrum (the shell and its two neighbours), which resolves it below the
    bin width. Only wavelengths that fit :data:`MIN_REPEATS` times into the shorter
    side of the box are considered.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)

    Returns:
        float: 2 pi / k_peak in units of the grid coordinates; inf for a flat field
    """
    data, spacing, _ = _field_data(field)
    k_peak = _peak_shell(_spectrum(data, spacing))[2]
    return 2 * np.pi / k_peak if k_peak > 0 else np.inf


# --- classification -----------------------------------------------------------------
def _is_flat(data: np.ndarray) -> bool:
    """Whether the standard deviation is below FLAT_AMPLITUDE of max(|mean|, 1)."""
    return bool(data.std() < FLAT_AMPLITUDE * max(abs(data.mean()), 1.0))


def is_flat(field) -> bool:
    """Whether a field is flat, as :func:`classify` decides it first.

    Its standard deviation is below :data:`FLAT_AMPLITUDE` times ``max(|mean|, 1)``.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)

    Returns:
        bool: True for a flat field
    """
    return _is_flat(_field_data(field)[0])


def _gauss(spec: _Spectrum, sigma: float) -> np.ndarray:
    """Fourier-space Gaussian kernel of width `sigma` (grid coordinates)."""
    return np.exp(-0.5 * (sigma * spec.kmag) ** 2)


def _smooth(data: np.ndarray, spec: _Spectrum, sigma: float) -> np.ndarray:
    """Periodic Gaussian smoothing of `data` on the grid of `spec`."""
    return fft.irfft2(fft.rfft2(data) * _gauss(spec, sigma), s=data.shape)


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


def _bond_order(points: np.ndarray, box: np.ndarray) -> tuple[float, float]:
    """Mean local bond-orientational orders psi4 and psi6 of a periodic point set.

    For each point the order is |<exp(i n theta)>| over its n nearest neighbours,
    which is high inside every grain of a polycrystal whatever the grain orientation.
    """
    if len(points) < 7:
        return 0.0, 0.0
    tree = cKDTree(np.mod(points, box), boxsize=box)
    _, idx = tree.query(np.mod(points, box), k=7)
    result = []
    for n in (4, 6):
        d = points[idx[:, 1 : n + 1]] - points[:, None, :]
        d -= box * np.round(d / box)
        phase = np.exp(1j * n * np.arctan2(d[..., 1], d[..., 0]))
        result.append(float(np.mean(np.abs(phase.mean(axis=1)))))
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
    data: np.ndarray, spec: _Spectrum, spacing: np.ndarray, wavelength: float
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
        results[sign] = (*_bond_order(points, box), len(points))
    order = {s: max(r[0], r[1]) for s, r in results.items()}
    # spots are the sharp, isolated extrema, towards which the field is skewed; when
    # those do not form a lattice, the other sign is taken if it does better
    sign = 1 if _skewness(data) >= 0 else -1
    if order[sign] < ORDER_THRESHOLD and order[-sign] > order[sign]:
        sign = -sign
    return (sign, *results[sign])


def classify(field) -> PatternClass:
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

    Returns:
        :class:`PatternClass`: the kind of pattern and the numbers behind the verdict
    """
    data, spacing, _ = _field_data(field)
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
    sign, psi4, psi6, n_spots = _spots(data, spec, spacing, wavelength)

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


# --- oscillons ----------------------------------------------------------------------
def _periodic_labels(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """Label connected regions of `mask`, joining regions across periodic edges.

    Returns:
        tuple: labels (-1 outside the mask, 0..n-1 inside) and the number n of regions
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    labels, n = ndimage.label(mask)
    if n == 0:
        return labels - 1, 0
    pairs = [
        np.stack([labels[0, :], labels[-1, :]]),
        np.stack([labels[:, 0], labels[:, -1]]),
    ]
    edges = np.concatenate(pairs, axis=1)
    edges = edges[:, (edges[0] > 0) & (edges[1] > 0)] - 1
    graph = coo_matrix((np.ones(edges.shape[1]), (edges[0], edges[1])), shape=(n, n))
    n_merged, mapping = connected_components(graph, directed=False)
    merged = np.where(labels > 0, mapping[labels - 1], -1)
    return merged, n_merged


def _regions(
    excess: np.ndarray, mask: np.ndarray, spacing: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Centres (cell indices) and equivalent radii of the regions of `mask`.

    Centres are weighted by the excess over the detection level, so that cells at the
    rim of a region, which enter or leave it with the discretisation, barely count.
    """
    labels, n = _periodic_labels(mask)
    if n == 0:
        return np.empty((0, 2)), np.empty(0)
    idx = np.nonzero(mask)
    lab = labels[idx]
    weight = excess[idx]
    _, first = np.unique(lab, return_index=True)  # reference cell of each region
    centres = np.empty((n, 2))
    for axis, size in enumerate(mask.shape):
        # unwrap every cell relative to the reference cell of its region
        d = idx[axis] - idx[axis][first][lab]
        d = (d + size // 2) % size - size // 2
        mean = np.bincount(lab, weight * d, n) / np.bincount(lab, weight, n)
        centres[:, axis] = np.mod(idx[axis][first] + mean, size)
    area = np.bincount(lab, minlength=n) * np.prod(spacing)
    return centres, np.sqrt(area / np.pi)


def find_oscillons(
    field, *, level: float = OSCILLON_LEVEL, floor: float | None = None
) -> Oscillons:
    """Find localized excitations on a flat background.

    The background is the median of the field. Connected regions (joined across the
    periodic edges) where the deviation from the background exceeds ``level`` times
    the largest deviation, and at least `floor`, are excitations; the phase is +1 for
    regions above the background and -1 for those below, the position is the
    deviation-weighted centre of the region.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        level (float):
            Detection level relative to the largest deviation from the background
        floor (float, optional):
            Smallest absolute deviation that counts. The default is the flatness
            threshold :data:`FLAT_AMPLITUDE` times ``max(|median|, 1)``, so a field
            that :func:`classify` calls flat has no excitations.

    Returns:
        :class:`Oscillons`: positions (grid coordinates), phases and sizes
    """
    if not 0 < level < 1:
        msg = f"level must lie in (0, 1), got {level}"
        raise ValueError(msg)
    data, spacing, origin = _field_data(field)
    background = float(np.median(data))
    if floor is None:
        floor = FLAT_AMPLITUDE * max(abs(background), 1.0)
    dev = data - background
    threshold = max(level * float(np.abs(dev).max()), floor)
    centres, radii, phases = [], [], []
    for phase in (1, -1):
        excess = phase * dev - threshold
        c, r = _regions(excess, excess >= 0, spacing)
        centres.append(c)
        radii.append(r)
        phases.append(np.full(len(r), phase, dtype=int))
    box = np.array(data.shape) * spacing
    positions = origin + np.concatenate(centres) * spacing
    _logger.debug("found %d excitations above %g", len(positions), threshold)
    return Oscillons(
        positions=positions,
        phases=np.concatenate(phases),
        radii=np.concatenate(radii),
        box=box,
    )


LENGTH_TOLERANCE = 0.3
"""float: Relative tolerance when bonds of an oscillon structure must have equal
lengths (the three arms of a tetramer)."""


def _is_connected(bonded: np.ndarray) -> bool:
    """Whether the bond graph given by a boolean adjacency matrix is connected."""
    from scipy.sparse.csgraph import connected_components

    return connected_components(bonded, directed=False)[0] == 1


def _is_tetramer(sep: np.ndarray, dist: np.ndarray) -> bool:
    """Whether one of four points is surrounded by the others at 120 degrees."""
    for centre in range(4):
        arms = [j for j in range(4) if j != centre]
        lengths = dist[centre, arms]
        if lengths.max() > (1 + LENGTH_TOLERANCE) * lengths.min():
            continue
        theta = np.sort(np.arctan2(sep[centre, arms, 1], sep[centre, arms, 0]))
        gaps = np.diff(np.r_[theta, theta[0] + 2 * np.pi])
        if np.all(np.abs(gaps - 2 * np.pi / 3) <= ANGLE_TOLERANCE):
            return True
    return False


def _unwrap(sep: np.ndarray, bonded: np.ndarray) -> np.ndarray:
    """Positions of a connected structure unwrapped along its bonds.

    Minimum-image vectors are only valid between close points, so each point is placed
    relative to the one it is bonded to in a breadth-first traversal from point 0.
    """
    from scipy.sparse.csgraph import breadth_first_order

    order, predecessors = breadth_first_order(bonded, 0, directed=False)
    positions = np.zeros((len(sep), 2))
    for j in order[1:]:
        i = predecessors[j]
        positions[j] = positions[i] + sep[i, j]
    return positions


def _is_chain(points: np.ndarray, phases: np.ndarray) -> bool:
    """Whether (unwrapped) points lie on a line with alternating phases along it."""
    centred = points - points.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] > np.tan(ANGLE_TOLERANCE) * sv[0]:
        return False
    order = np.argsort(centred @ vt[0])
    return bool(np.all(phases[order][1:] != phases[order][:-1]))


# --- temporal period ----------------------------------------------------------------
def period(states: Sequence, *, rtol: float = 0.1) -> int | None:
    r"""Temporal period of a sequence of consecutive states.

    With states :math:`s_0, \dots, s_{m-1}` at consecutive steps and
    :math:`\Delta_p(n) = \max|s_{n+p} - s_n|`, the period is the smallest
    :math:`p \in \{1, 2, 4\}` for which
    :math:`\max_n \Delta_p(n) \le \mathrm{rtol} \max_n \Delta_1(n)`, both maxima
    taken over the last window :math:`n = m-2p, \dots, m-1-p` (p comparisons, one per
    phase of the cycle; fewer if the sequence is shorter). Since :math:`\Delta_1`
    cannot be small against itself, p = 1 is returned when the sequence is static: the
    change per step is below :data:`STATIC_ATOL` times the largest magnitude.

    Args:
        states (sequence of :class:`~pde.fields.ScalarField` or arrays):
            At least two states at consecutive steps
        rtol (float):
            Largest change over one period relative to the change per step

    Returns:
        int or None: 1, 2 or 4, or None if no such period fits
    """
    data = [np.asarray(getattr(s, "data", s), dtype=float) for s in states]
    if len(data) < 2:
        msg = f"Need at least two states, got {len(data)}"
        raise ValueError(msg)
    if any(d.shape != data[0].shape for d in data):
        msg = "All states must have the same shape"
        raise ValueError(msg)
    if not all(np.all(np.isfinite(d)) for d in data):
        msg = "States contain non-finite values"
        raise ValueError(msg)
    m = len(data)
    scale = max(float(np.abs(d).max()) for d in data[-2:])

    def change(p: int, window: range) -> float:
        return max(float(np.abs(data[n + p] - data[n]).max()) for n in window)

    if change(1, range(m - 2, m - 1)) <= STATIC_ATOL * scale:
        return 1
    for p in (2, 4):
        if m < p + 1:
            break
        window = range(max(m - 2 * p, 0), m - p)
        if change(p, window) <= rtol * change(1, window):
            return p
    return None


def census(first, second) -> Oscillons:
    """The oscillons of a period-2 cycle, from two consecutive states.

    Each oscillon peaks in one of the two states: the excitations above the
    background that :func:`~pdegran.analysis.find_oscillons` finds in `first` get
    phase +1, those in `second` phase -1. Craters are not counted: a crater is
    bounded by the emptied state, so it reaches about half the height of a peak and
    may lie below the detection level, while its peak in the other phase does not.
    Nor are rings: the crater phase of an oscillon is often surrounded by a ring
    above the level, an excitation whose centre lies in the crater; only
    excitations that are higher than the background at their centre count.

    Args:
        first (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`): A
            state (a 2-D array has unit spacing, as for ``find_oscillons``)
        second (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`): The
            state one step later

    Returns:
        :class:`~pdegran.analysis.Oscillons`: positions, phases and radii of both
        states' peaks, whose ``arrangement`` is that of the whole structure
    """
    positions, phases, radii = [], [], []
    for sign, state in ((1, first), (-1, second)):
        found = find_oscillons(state)
        peaks = (found.phases > 0) & _raised_at(state, found.positions)
        positions.append(found.positions[peaks])
        phases.append(np.full(peaks.sum(), sign))
        radii.append(found.radii[peaks])
    return Oscillons(
        positions=np.concatenate(positions),
        phases=np.concatenate(phases),
        radii=np.concatenate(radii),
        box=found.box,
    )


def _raised_at(state, positions: np.ndarray) -> np.ndarray:
    """Whether the density at each position (its nearest cell) exceeds the median."""
    data, spacing, origin = _field_data(state)
    cells = np.round((positions - origin) / spacing).astype(int) % data.shape
    return data[cells[:, 0], cells[:, 1]] > np.median(data)


def structure_centre(oscillons: Oscillons) -> np.ndarray:
    """The centre of a structure on the periodic box: the circular mean per axis.

    Args:
        oscillons (:class:`~pdegran.analysis.Oscillons`): At least one oscillon

    Returns:
        :class:`~numpy.ndarray`: (2,) the centre, in the box's coordinates
    """
    if oscillons.count == 0:
        msg = "A structure without oscillons has no centre"
        raise ValueError(msg)
    angle = 2 * np.pi * oscillons.positions / oscillons.box
    mean = np.arctan2(np.sin(angle).mean(axis=0), np.cos(angle).mean(axis=0))
    return np.mod(mean, 2 * np.pi) * oscillons.box / (2 * np.pi)
