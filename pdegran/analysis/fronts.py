"""Kinks: the fronts between domains of an f/2 pattern that oscillate in opposite phase.

An f/2 pattern changes sign from one collision to the next, so the alternating part of
two consecutive states, :math:`d = (\\sigma_n - \\sigma_{n+1}) / 2`, is the pattern
times the temporal phase :math:`s = \\pm 1` of its domain. Across a kink s changes
sign: the pattern of one domain is that of the other shifted by half a wavelength.
Complex demodulation at the pattern's wave vector :math:`\\vec k` (half the
strongest wave vector of :math:`d^2`, which the change of sign leaves alone),
:math:`a = G * (d\\, e^{-i \\vec k \\cdot \\vec r})` with a Gaussian window G of
:data:`DEMODULATION_WINDOW` wavelengths, gives the local amplitude
:math:`a \\approx s A e^{i \\varphi} / 2`; with the phase
:math:`\\varphi = \\arg(\\sum a^2) / 2` (the square removes s) the signed envelope
:math:`m = \\mathrm{Re}(a e^{-i \\varphi})` changes sign at every front.
:func:`find_fronts` takes fronts that are straight lines across the box, perpendicular
to one axis: the profile of m averaged along the fronts crosses zero at each of them,
and a front of profile :math:`M \\tanh((x - x_0) / w)` between saturated domains has
the width :math:`w = M / |m'(x_0)|`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft, ndimage

from ..core.fourier import wavevectors
from .spectra import _field_data, _peak_shell, _spectrum

DEMODULATION_WINDOW = 1 / 2
"""float: standard deviation of the Gaussian window (in wavelengths) of the
demodulation. It damps the term at twice the wave vector by exp(-2 pi^2) (1e-9) and
the other modes of squares and hexagons by 5e-5 or less. The window widens the
fronts it measures: a tanh front of width w comes out 5 % narrower to 17 % wider for
w from 1.5 to 1 wavelength, and up to 50 % wider at w = 0.6 wavelengths, so widths
below a wavelength are upper bounds."""

CANDIDATES = 8
"""int: the strongest modes of the square of the pattern that :func:`find_fronts`
tries as twice the carrier (the harmonics, cross modes and side bands of squares)"""


@dataclass(frozen=True)
class Fronts:
    """The kinks of a pattern: positions and widths of fronts across the box."""

    positions: np.ndarray
    """:class:`~numpy.ndarray`: where each front crosses the axis, in the grid's
    coordinates within the box, in increasing order"""
    widths: np.ndarray
    """:class:`~numpy.ndarray`: the width w of each front (its tanh profile's)"""
    amplitude: float
    """float: the largest signed envelope ``|m|`` away from the fronts, half the
    pattern's peak-to-peak alternation"""
    wavevector: tuple[float, float]
    """tuple: the dominant wave vector used for the demodulation"""

    @property
    def count(self) -> int:
        """int: the number of fronts"""
        return len(self.positions)


def signed_envelope(first, second) -> tuple[np.ndarray, tuple[float, float]]:
    """The signed envelope m of two consecutive states (see the module's description).

    Args:
        first: A state (field or 2-D array, as for the other analysis functions)
        second: The state one collision later, on the same grid

    Returns:
        tuple: m on the grid (positive in one temporal phase, negative in the other)
        and the wave vector of the demodulation
    """
    return _envelope(first, second)[:2]


def _envelope(first, second) -> tuple[np.ndarray, tuple, np.ndarray, np.ndarray]:
    """:func:`signed_envelope`, with the grid's spacing and first cell's coordinate."""
    data, spacing, origin = _field_data(first)
    later = _field_data(second)[0]
    if later.shape != data.shape:
        msg = f"The states differ in shape: {data.shape} and {later.shape}"
        raise ValueError(msg)
    alternating = (data - later) / 2
    alternating -= alternating.mean()
    k = _carrier(alternating, spacing)
    if k is None:
        return np.zeros_like(data), (0.0, 0.0), spacing, origin
    x = [origin[i] + spacing[i] * np.arange(data.shape[i]) for i in (0, 1)]
    phase = k[0] * x[0][:, None] + k[1] * x[1][None, :]
    demodulated = alternating * np.exp(-1j * phase)
    sigma = DEMODULATION_WINDOW * 2 * np.pi / np.hypot(*k) / spacing
    local = ndimage.gaussian_filter(demodulated.real, sigma, mode="wrap")
    local = local + 1j * ndimage.gaussian_filter(demodulated.imag, sigma, mode="wrap")
    reference = np.angle(np.sum(local**2)) / 2
    return np.real(local * np.exp(-1j * reference)), k, spacing, origin


def _carrier(alternating: np.ndarray, spacing: np.ndarray) -> tuple | None:
    """The wave vector k of the pattern in `alternating`, or None if it is flat.

    Where the box holds both phases, the pattern's power splits into side bands about
    k, an odd number of the box's wave numbers dk on either side, so its dominant
    wave number lies within a few dk of |k|. The square of the pattern, which a change
    of sign leaves alone, has its strongest mode there at 2k. Squares of few
    wavelengths in the box also put their cross mode k1 + k2 (|k1 + k2| = 1.41 |k|,
    within 3.5 dk of 2|k| below six wavelengths) into that shell, stronger than 2 k1:
    of the :data:`CANDIDATES` strongest modes q of the shell, the strongest counts
    whose demodulation at q / 2 finds at least half the largest energy of any of them
    (none at the cross mode's half).
    """
    spec = _spectrum(alternating, spacing)
    magnitude = _peak_shell(spec)[2]
    if magnitude == 0:
        return None
    squared = alternating**2
    power = np.abs(fft.rfft2(squared - squared.mean())) ** 2
    k0, k1 = wavevectors(alternating.shape, spacing, real=True)
    shell = np.abs(np.hypot(k0, k1) - 2 * magnitude) <= 3.5 * spec.dk
    shell &= power > 0
    if not np.any(shell):
        return None
    order = np.argsort(-np.where(shell, power, 0), axis=None, kind="stable")
    strongest = order[: min(CANDIDATES, np.count_nonzero(shell))]
    candidates = np.column_stack([k0.ravel()[strongest], k1.ravel()[strongest]]) / 2
    energy = _demodulated_energy(alternating, spacing, candidates)
    k = candidates[np.argmax(energy >= energy.max() / 2)]  # the strongest of those
    return float(k[0]), float(k[1])


def _demodulated_energy(
    alternating: np.ndarray, spacing: np.ndarray, carriers: np.ndarray
) -> np.ndarray:
    """The energy sum |a|^2 of the demodulation at each carrier (rows of
    `carriers`), from the pattern's power spectrum P (Parseval): the Gaussian window
    of :data:`DEMODULATION_WINDOW` wavelengths weighs the power at p by
    exp(-s^2 |p - k|^2), s its standard deviation, a product over the two axes."""
    power = np.abs(fft.fft2(alternating)) ** 2
    d0, d1 = spacing
    p0 = 2 * np.pi * fft.fftfreq(alternating.shape[0], d0)
    p1 = 2 * np.pi * fft.fftfreq(alternating.shape[1], d1)
    s2 = (DEMODULATION_WINDOW * 2 * np.pi / np.hypot(*carriers.T))[:, None] ** 2
    w0 = np.exp(-s2 * (p0[None, :] - carriers[:, :1]) ** 2)
    w1 = np.exp(-s2 * (p1[None, :] - carriers[:, 1:]) ** 2)
    return np.einsum("ci,ij,cj->c", w0, power, w1)


def find_fronts(first, second, *, axis: int = 0) -> Fronts:
    """The kinks between two consecutive states of an f/2 pattern.

    Args:
        first: A state (field or 2-D array, as for the other analysis functions)
        second: The state one collision later
        axis (int): The axis the fronts cross (fronts are lines of constant
            coordinate along it)

    Returns:
        :class:`Fronts`: their positions and widths (none where the pattern has one
        phase, or is flat)
    """
    if axis not in (0, 1):
        msg = f"axis must be 0 or 1, not {axis!r}"
        raise ValueError(msg)
    envelope, k, spacing, origin = _envelope(first, second)
    profile = envelope.mean(axis=1 - axis)
    amplitude = float(np.abs(profile).max())
    if amplitude == 0:
        return Fronts(np.zeros(0), np.zeros(0), 0.0, k)
    step = spacing[axis]
    following = np.roll(profile, -1)
    crossing = np.flatnonzero(np.sign(profile) * np.sign(following) < 0)
    fraction = profile[crossing] / (profile[crossing] - following[crossing])
    low = origin[axis] - step / 2  # the box's edge
    offset = origin[axis] - low + step * (crossing + fraction)
    positions = low + offset % (step * len(profile))
    slopes = np.abs(following[crossing] - profile[crossing]) / step
    order = np.argsort(positions)
    return Fronts(
        positions=positions[order],
        widths=(amplitude / slopes)[order],
        amplitude=amplitude,
        wavevector=k,
    )


__all__ = ["DEMODULATION_WINDOW", "Fronts", "find_fronts", "signed_envelope"]
