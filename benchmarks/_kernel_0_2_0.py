"""The first-stage kernel of pdegran 0.2.0, kept as the baseline of ``bench_step.py``.

This is data for the benchmark, not a code path of the package: 0.2.0's
``transfer_paper`` (paper's G, lattice disc, the mobility in a table) with its helpers,
so that later changes of the package do not move the baseline. It is type-generic
(float64 or float32, as the density). Call it as ``transfer_0_2_0(density, out, work,
disc, c, scale_args)`` with ``work = (padded, weight, lower, demand, result)``: the
first two of shape (n0 + 2 pad, n1 + 2 pad), the others (n0, n1); ``disc = (di, dj,
weights)`` with a multiple of 4 offsets and ``scale_args = (table,)``, table[k] =
alpha / K * M(k / K). ``diffuse_0_2_0(density, factor)`` is 0.2.0's second stage.

Two passes over the whole disc, rows in parallel: the first sums each site's lower
neighbours and their G, the second gathers what each site receives, so every
unordered pair is compared and its G evaluated twice per pass.
"""

from __future__ import annotations

import numba as nb
import rocket_fft  # noqa: F401 (registers scipy.fft with numba)
import scipy.fft

FASTMATH = {"contract"}


@nb.njit(cache=True)
def _fill_halo(padded, pad):
    """Copy the periodic images of the interior into the halo of `padded`."""
    n0 = padded.shape[0] - 2 * pad
    n1 = padded.shape[1] - 2 * pad
    for i in range(pad, pad + n0):
        for j in range(pad):
            padded[i, j] = padded[i, n1 + j]
            padded[i, pad + n1 + j] = padded[i, pad + j]
    for i in range(pad):
        padded[i, :] = padded[n0 + i, :]
        padded[pad + n0 + i, :] = padded[pad + i, :]


@nb.njit(inline="always")
def _slope(x, c):
    return x + c * x * x


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _sum_lower(padded, pad, i, di, dj, c, lower, demand):
    """Sum, for each site of row `i`, its lower neighbours and the G of each."""
    n1 = lower.shape[0]
    zero = padded.dtype.type(0)
    one = padded.dtype.type(1)
    nothing = -zero
    centre = padded[pad + i, pad : pad + n1]
    for j in range(n1):
        lower[j] = zero
        demand[j] = zero
    for q in range(0, di.size, 4):
        row0 = padded[pad + i + di[q], pad + dj[q] :]
        row1 = padded[pad + i + di[q + 1], pad + dj[q + 1] :]
        row2 = padded[pad + i + di[q + 2], pad + dj[q + 2] :]
        row3 = padded[pad + i + di[q + 3], pad + dj[q + 3] :]
        for j in range(n1):
            diff0 = centre[j] - row0[j]
            diff1 = centre[j] - row1[j]
            diff2 = centre[j] - row2[j]
            diff3 = centre[j] - row3[j]
            count = lower[j]
            count += one if diff0 > zero else nothing
            count += one if diff1 > zero else nothing
            count += one if diff2 > zero else nothing
            count += one if diff3 > zero else nothing
            lower[j] = count
            total = demand[j]
            total += _slope(diff0, c) if diff0 > zero else nothing
            total += _slope(diff1, c) if diff1 > zero else nothing
            total += _slope(diff2, c) if diff2 > zero else nothing
            total += _slope(diff3, c) if diff3 > zero else nothing
            demand[j] = total


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _settle(padded, weight, pad, i, lower, demand, table, result):
    """Case 1 or 2 for each site of row `i`; returns the number in Case 2."""
    n1 = result.shape[0]
    zero = padded.dtype.type(0)
    centre = padded[pad + i, pad : pad + n1]
    per_unit = weight[pad + i, pad : pad + n1]
    emptied = 0
    for j in range(n1):
        sigma = centre[j]
        scale = table[int(lower[j])]
        total = scale * demand[j]
        available = max(sigma, zero)
        is_case2 = total > available
        per_unit[j] = available / demand[j] if is_case2 else scale
        result[j] = sigma - (available if is_case2 else total)
        emptied += is_case2
    return emptied


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _gather_higher(padded, weight, pad, i, di, dj, c, gain):
    """Add to each site of row `i` what its higher neighbours send it."""
    n1 = gain.shape[0]
    zero = padded.dtype.type(0)
    nothing = -zero
    centre = padded[pad + i, pad : pad + n1]
    for q in range(0, di.size, 4):
        row0 = padded[pad + i + di[q], pad + dj[q] :]
        row1 = padded[pad + i + di[q + 1], pad + dj[q + 1] :]
        row2 = padded[pad + i + di[q + 2], pad + dj[q + 2] :]
        row3 = padded[pad + i + di[q + 3], pad + dj[q + 3] :]
        w0 = weight[pad + i + di[q], pad + dj[q] :]
        w1 = weight[pad + i + di[q + 1], pad + dj[q + 1] :]
        w2 = weight[pad + i + di[q + 2], pad + dj[q + 2] :]
        w3 = weight[pad + i + di[q + 3], pad + dj[q + 3] :]
        for j in range(n1):
            diff0 = row0[j] - centre[j]
            diff1 = row1[j] - centre[j]
            diff2 = row2[j] - centre[j]
            diff3 = row3[j] - centre[j]
            total = gain[j]
            total += w0[j] * _slope(diff0, c) if diff0 > zero else nothing
            total += w1[j] * _slope(diff1, c) if diff1 > zero else nothing
            total += w2[j] * _slope(diff2, c) if diff2 > zero else nothing
            total += w3[j] * _slope(diff3, c) if diff3 > zero else nothing
            gain[j] = total


@nb.njit(parallel=True, cache=True, fastmath=FASTMATH, error_model="numpy")
def transfer_0_2_0(density, out, work, disc, c, scale_args):
    """Apply 0.2.0's grain transfer to `density`, writing into `out`.

    Returns the number of sites in Case 2.
    """
    padded, weight, lower, demand, result = work
    di, dj, _ = disc
    (table,) = scale_args
    n0, n1 = density.shape
    pad = (padded.shape[0] - n0) // 2
    padded[pad : pad + n0, pad : pad + n1] = density
    _fill_halo(padded, pad)
    case2 = 0
    for i in nb.prange(n0):
        _sum_lower(padded, pad, i, di, dj, c, lower[i], demand[i])
        case2 += _settle(padded, weight, pad, i, lower[i], demand[i], table, result[i])
    _fill_halo(weight, pad)
    for i in nb.prange(n0):
        _gather_higher(padded, weight, pad, i, di, dj, c, result[i])
        for j in range(n1):
            out[i, j] = result[i, j]
    return case2


@nb.njit(cache=True)
def diffuse_0_2_0(density, factor):
    """0.2.0's second stage: the real FFT times `factor`, transformed back, in place
    (rocket-fft's ``scipy.fft`` overloads)."""
    spectrum = scipy.fft.rfft2(density)
    spectrum *= factor
    density[...] = scipy.fft.irfft2(spectrum, s=density.shape)
