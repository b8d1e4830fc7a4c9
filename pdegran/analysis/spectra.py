"""Spectra of patterns: the structure factor, the dominant wavelength, flatness.

The functions work on any scalar field on a two-dimensional periodic
:class:`~pde.grids.CartesianGrid` and on plain two-dimensional arrays, which are
treated as fields on a periodic grid with unit spacing whose cell :math:`i` sits at
coordinate :math:`i`; a :class:`~pde.FieldCollection` is analysed by its first field
(:func:`pattern_field`). The smoothing and extremum helpers here are shared by the
classification and the oscillon finder.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import fft, ndimage

from ..core.fourier import wavevectors
from ..core.validation import check_analysis_range
from .region import window_data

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

PEAK_POWER_FLOOR = 1e-12
"""float: The strongest shell among the admissible wave numbers must hold more than
this fraction of the total power; below it the power there is round-off, and the
variation lies entirely at wavelengths too long for a pattern (see :data:`MIN_REPEATS`).
"""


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


def _field_data(field, inside=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return data, grid spacing and coordinate of the first cell of a 2-D field.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            A scalar field on a two-dimensional Cartesian grid or a 2-D array (of a
            :class:`~pde.FieldCollection` its :func:`pattern_field`)
        inside (:class:`~numpy.ndarray`, optional): A container's mask: the data of
            its inscribed window are returned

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
        # on a grid with walls the whole grid is the window (see analysis.region)
        data = np.asarray(field.data, dtype=float)
        spacing = np.asarray(grid.discretization, dtype=float)
        origin = np.array([b[0] for b in grid.axes_bounds], dtype=float) + spacing / 2
    if inside is not None and data.ndim == 2:
        data, origin = window_data(data, inside, origin, spacing)
    if data.ndim != 2:
        msg = f"Field must be two-dimensional scalar data, got shape {data.shape}"
        raise ValueError(msg)
    if min(data.shape) < 4:
        msg = f"Field needs at least 4 cells along each axis, got shape {data.shape}"
        raise ValueError(msg)
    check_analysis_range(data)
    return data, spacing, origin


@dataclass(frozen=True)
class _Modes:
    """The wave vectors of the half-plane FFT of one grid, with what depends on them."""

    kx: np.ndarray
    ky: np.ndarray
    kmag: np.ndarray
    kmag2: np.ndarray  # kmag**2, the exponent of every Gaussian filter
    gradient: np.ndarray  # (i kx, i ky), the Fourier factors of the gradient
    weight: np.ndarray  # 2 for the modes with a conjugate partner outside, else 1
    dk: float
    k_min: float  # smallest wave number considered a pattern
    shell: np.ndarray  # index of the shell of width dk that each mode lies in


@functools.lru_cache(maxsize=4)
def _modes(shape: tuple[int, int], spacing: tuple[float, float]) -> _Modes:
    """The modes of a grid, computed once: the trackers analyse one grid many times
    (a few grids are kept; at 2048^2 one takes 150 MB)."""
    kx, ky = wavevectors(shape, spacing, real=True)
    weight = np.full(kx.shape[1], 2.0)
    weight[0] = 1.0
    if shape[1] % 2 == 0:
        weight[-1] = 1.0  # the Nyquist column has no partner either
    kmag = np.hypot(kx, ky)
    shortest = min(n * h for n, h in zip(shape, spacing, strict=True))
    dk = 2 * np.pi / shortest
    modes = _Modes(
        kx=kx,
        ky=ky,
        kmag=kmag,
        kmag2=kmag * kmag,
        gradient=np.stack([1j * kx, 1j * ky]),
        weight=weight,
        dk=dk,
        k_min=MIN_REPEATS * dk,
        shell=np.rint(kmag / dk).astype(int),
    )
    for array in (kx, ky, kmag, modes.kmag2, modes.gradient, weight, modes.shell):
        array.setflags(write=False)  # shared by every later call on this grid
    return modes


@dataclass(frozen=True)
class _Spectrum:
    """Power of all modes of the half-plane FFT with their wave vectors."""

    power: np.ndarray  # power of each rfft mode, counting its conjugate partner
    modes: _Modes
    transform: np.ndarray  # rfft2 of the mean-free data

    @property
    def kx(self) -> np.ndarray:
        return self.modes.kx

    @property
    def ky(self) -> np.ndarray:
        return self.modes.ky

    @property
    def kmag(self) -> np.ndarray:
        return self.modes.kmag

    @property
    def dk(self) -> float:
        return self.modes.dk

    @property
    def k_min(self) -> float:
        return self.modes.k_min


def _spectrum(data: np.ndarray, spacing: np.ndarray) -> _Spectrum:
    """Half-plane power spectrum of mean-free data, normalised to the variance."""
    nx, ny = data.shape
    modes = _modes(data.shape, tuple(float(h) for h in spacing))
    transform = fft.rfft2(data - data.mean())
    power = np.abs(transform) ** 2 * modes.weight / (nx * ny) ** 2
    return _Spectrum(power=power, modes=modes, transform=transform)


def _peak_shell(spec: _Spectrum) -> tuple[np.ndarray, np.ndarray, float]:
    """Radial spectrum and the power-weighted wave number of its dominant shell.

    Returns:
        tuple: bin centres, radial power and k_peak (0 if there is no power)
    """
    index = spec.modes.shell
    radial = np.bincount(index.ravel(), spec.power.ravel())
    k = spec.dk * np.arange(len(radial))
    candidates = np.where(k >= spec.k_min - spec.dk / 2, radial, 0.0)
    peak = int(np.argmax(candidates))
    if candidates[peak] <= PEAK_POWER_FLOOR * radial.sum():  # round-off, not a pattern
        return k, radial, 0.0
    shell = (np.abs(index - peak) <= 1) & (spec.kmag >= spec.k_min - spec.dk / 2)
    w = spec.power[shell]
    return k, radial, float(np.sum(w * spec.kmag[shell]) / np.sum(w))


def structure_factor(field, *, n_angles: int = 36, inside=None) -> StructureFactor:
    """Radially and angularly resolved power spectrum of a field.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        n_angles (int):
            Number of angle bins covering [0, pi)
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        :class:`StructureFactor`: the spectrum of the field with its mean removed
    """
    if n_angles < 1:
        msg = f"n_angles must be positive, got {n_angles}"
        raise ValueError(msg)
    data, spacing, _ = _field_data(field, inside)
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


def dominant_wavelength(field, *, inside=None) -> float:
    """Dominant wavelength of a pattern.

    The wave number is the power-weighted mean over the modes of the strongest shell of
    the radial spectrum (the shell and its two neighbours), which resolves it below the
    bin width. Only wavelengths that fit :data:`MIN_REPEATS` times into the shorter
    side of the box are considered.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        float: 2 pi / k_peak in units of the grid coordinates; inf for a flat field
    """
    data, spacing, _ = _field_data(field, inside)
    k_peak = _peak_shell(_spectrum(data, spacing))[2]
    return 2 * np.pi / k_peak if k_peak > 0 else np.inf


def _is_flat(data: np.ndarray) -> bool:
    """Whether the standard deviation is below FLAT_AMPLITUDE of max(|mean|, 1)."""
    return bool(data.std() < FLAT_AMPLITUDE * max(abs(data.mean()), 1.0))


def is_flat(field, *, inside=None) -> bool:
    """Whether a field is flat, as :func:`classify` decides it first.

    Its standard deviation is below :data:`FLAT_AMPLITUDE` times ``max(|mean|, 1)``.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        bool: True for a flat field
    """
    return _is_flat(_field_data(field, inside)[0])


def _gauss(spec: _Spectrum, sigma) -> np.ndarray:
    """Fourier-space Gaussian kernel of width `sigma` (grid coordinates).

    A sequence of widths gives a stack of kernels, one per width.
    """
    sigma = np.asarray(sigma, dtype=float)
    kernel = (-0.5 * sigma * sigma)[..., None, None] * spec.modes.kmag2
    # numpy's vector exp takes a slow path for each result below the normal range,
    # most modes of the wide filters (6x the cost); a kernel of 1e-304 instead of less
    # changes nothing at double precision
    np.maximum(kernel, -700.0, out=kernel)
    return np.exp(kernel, out=kernel)  # in place: fewer fresh pages on large grids


def _smooth(data: np.ndarray, spec: _Spectrum, sigma) -> np.ndarray:
    """Periodic Gaussian smoothing of `data` on the grid of `spec`.

    `data` may be a stack of fields (m, n0, n1) with one width per field, smoothed by
    one pair of transforms: each call of scipy's FFT costs tens of microseconds besides
    the transform on the small grids of the trackers.
    """
    axes = (-2, -1)
    transform = fft.rfft2(data, axes=axes)
    transform *= _gauss(spec, sigma)
    return fft.irfft2(transform, s=data.shape[-2:], axes=axes)


def _running_max(values: np.ndarray, width: int) -> np.ndarray:
    """Maximum over the periodic window of odd `width` centred on each index of the
    first axis of `values`.

    The window is doubled until it spans the largest power of two up to `width`; two
    overlapping such windows cover `width`. A few whole-array maxima, instead of
    scipy's scan of every line, which dominates on the small grids of the trackers.
    """
    n, half = len(values), width // 2
    result = values[np.arange(-half, n + half) % n]
    span = 1
    while 2 * span <= width:
        result = np.maximum(result[:-span], result[span:])
        span *= 2
    return np.maximum(result[:n], result[width - span : width - span + n])


def _maximum_filter(values: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``ndimage.maximum_filter(values, size, mode="wrap")`` for odd sizes."""
    return _running_max(_running_max(values, size[0]).T, size[1]).T


def _extrema(values: np.ndarray, size: tuple[int, int], level: float) -> np.ndarray:
    """Positions (m, 2), in cell units, of the local maxima of `values` above `level`.

    Each maximum is refined to sub-cell accuracy by a parabola through it and its two
    neighbours along each axis, so that bond angles are not quantised by the grid.
    """
    is_max = (values == _maximum_filter(values, size)) & (values > level)
    first = np.flatnonzero(is_max)
    if first.size == 0:
        return np.empty((0, 2))
    # plateaus give several equal maxima next to each other: keep one per group (the
    # first in raster order); labelling is needed only where maxima touch
    if (is_max[1:] & is_max[:-1]).any() or (is_max[:, 1:] & is_max[:, :-1]).any():
        labels = ndimage.label(is_max)[0].ravel()[first]
        first = first[np.unique(labels, return_index=True)[1]]
    shape = np.array(values.shape)[:, None]
    cells = np.array(np.unravel_index(first, values.shape))
    centre = values[cells[0], cells[1]]
    up, down = (cells + 1) % shape, (cells - 1) % shape
    v_up = np.array([values[up[0], cells[1]], values[cells[0], up[1]]])
    v_down = np.array([values[down[0], cells[1]], values[cells[0], down[1]]])
    curvature = v_up + v_down - 2 * centre
    safe = np.where(curvature < 0, curvature, -1.0)
    offset = np.where(curvature < 0, (v_down - v_up) / (2 * safe), 0.0)
    return np.mod(cells + np.clip(offset, -0.5, 0.5), shape).T


__all__ = [
    "StructureFactor",
    "dominant_wavelength",
    "is_flat",
    "pattern_field",
    "structure_factor",
]
