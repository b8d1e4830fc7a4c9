"""Numba kernels of the first stage (grain transfer); arrays and scalars only.

Layout: arrays are indexed [i, j] in py-pde's axis order (axis 0 is x, axis 1 is y),
of shape (n0, n1); axis 1 is contiguous in memory, so a "line" i is the n1 sites with
first index i. The density lives in the interior of a periodically padded array whose
halo is `pad` cells wide, so that every disc offset (di, dj) is a plain shifted slice.
The kernel runs lines in parallel and makes two passes over the disc: the first sums
each site's lower neighbours and their demand, decides Case 1 or 2 and stores the
site's outflow per unit of G; the second gathers what each site receives from its
higher neighbours.

Within a line, four disc offsets are taken per sweep over its contiguous sites (the
discs' sizes are multiples of 4), so each site's running sums are loaded and stored
once per four offsets, and the sweep is vectorised by LLVM (256-bit vectors on
AVX-512 cores, whose LLVM tuning prefers them). Each pair of sites is compared, and
its G evaluated, once per pass from either side: visiting each pair once and adding
to both sites (half the disc) measured slower, since the partner's sums then cost a
load and a store per pair, which the gather keeps in registers. The code has no
branches: a neighbour that does not count adds ``-0.0``, which leaves every sum
unchanged (``x + -0.0 == x`` for every x, also -0.0), so the select compiles to a
masked add. Each site's sums run over the offsets in the disc's order whatever the
number of threads, so results are identical bit for bit, and they add the terms in
the order of the NumPy twin.

The kernel is type-generic: a float32 density gives a float32 kernel, since every
constant and scalar it uses has the density's type (numba would promote the arithmetic
to float64 on a single float64 scalar or literal).

Variants are compiled from the same code by :func:`map_kernel`, specialised
on what is fixed: the lattice disc (unit weights; the mobility enters through a table
of ``alpha / K M(k / K)`` for the K + 1 possible counts, so the kernel evaluates no
power) and the area disc (each neighbour weighted by its covered fraction; the status
is continuous, so the mobility is evaluated per site), each on a periodic grid or in a
domain with walls or a container. In a domain, the interaction region N(r) holds only
the cells inside: the cells outside (the halo on a wall axis, the container's outside
and its periodic images) are set to +inf in the padded density before the first pass,
so they are never lower, and to -inf before the second, so they are never higher; the
inner loops are those of the periodic grid, with no extra work per pair. A site's
S(N(r)) is then per site: the lattice table has a row per size K(r) that occurs,
indexed per site, and the area disc divides by the site's own S(N(r)). Sites outside
compute values that are thrown away (nothing exceeds their +inf, so none is in Case 2)
and are set to zero at the end.

The compiled entry, :func:`map_steps_paper` and its variants, runs whole steps of the
map: the transfer, and where the second stage is the compiled spectral diffusion
(``diffusion/_spectral_kernel.py``) that too, with a finiteness check per step, so
that a run makes many steps in one call and allocates nothing per step. Without
``diffuse`` it makes one transfer, which is how the first stage runs alone. One
compiled function serves both, so a variant compiles once. Numba's disk cache is
invalidated by changes to this file, not to the spectral kernel it calls: the tests
hold the steps made here to the stages run one by one, bit for bit.
"""

from __future__ import annotations

import functools
import types
from typing import TYPE_CHECKING

import numba as nb
import numpy as np

from .diffusion._spectral_kernel import diffuse_lines
from .functions import compiled_function, paper_mobility, paper_slope

if TYPE_CHECKING:
    from collections.abc import Callable

FASTMATH = {"contract"}
"""set: LLVM may fuse a multiplication and an addition into one FMA; nothing else
(no reassociation, so the order of every sum stays as written)"""


@nb.njit(cache=True)
def fill_halo(padded, pad):
    """Copy the periodic images of the interior into the halo of `padded`.

    Loops, not slice assignments: those compile numba's broadcasting error messages,
    seconds on a cold cache.
    """
    n0 = padded.shape[0] - 2 * pad
    n1 = padded.shape[1] - 2 * pad
    for i in range(pad, pad + n0):
        for j in range(pad):
            padded[i, j] = padded[i, n1 + j]
            padded[i, pad + n1 + j] = padded[i, pad + j]
    for i in range(pad):
        for j in range(n1 + 2 * pad):
            padded[i, j] = padded[n0 + i, j]
            padded[pad + n0 + i, j] = padded[pad + i, j]


@nb.njit(inline="always")
def _periodic_domain(padded, domain, value):
    """On a periodic grid every cell is inside: nothing to mark."""


@nb.njit(inline="always")
def _periodic_out(out, domain):
    """On a periodic grid every cell is inside: nothing to clear."""


@nb.njit
def _mark_outside(padded, domain, value):
    """Set the padded cells outside the domain (their rows and columns) to `value`."""
    rows, cols = domain[0], domain[1]
    for k in range(rows.size):
        padded[rows[k], cols[k]] = value


@nb.njit
def _clear_outside(out, domain):
    """Set the sites outside the domain to zero: they hold no grains."""
    rows, cols = domain[2], domain[3]
    zero = out.dtype.type(0)
    for k in range(rows.size):
        out[rows[k], cols[k]] = zero


# the functions a variant is specialised on (module globals, replaced per variant)
_slope = compiled_function(paper_slope)
_mobility = compiled_function(paper_mobility)


@nb.njit(inline="always")
def _unit_weight(weight, value):
    """A lattice neighbour counts once."""
    return value


@nb.njit(inline="always")
def _area_weight(weight, value):
    """An area neighbour counts with the fraction of its cell inside the circle."""
    return weight * value


@nb.njit(inline="always")
def _table_scale(lower, scale_args, i, j):
    """alpha / K * M(k / K) of a site with k lower neighbours, from the table."""
    (table,) = scale_args
    return table[int(lower)]


@nb.njit(inline="always", error_model="numpy")
def _area_scale(lower, scale_args, i, j):
    """alpha / S(N) * M(S(N<) / S(N)) of a site, with S(N<) / dx^2 = `lower`."""
    alpha, epsilon, size = scale_args
    if lower > 0:
        return alpha / size * _mobility(lower / size, epsilon)
    return lower  # zero: a local minimum sends nothing


@nb.njit(inline="always")
def _site_table_scale(lower, scale_args, i, j):
    """alpha / K(r) * M(k / K(r)) from the table row of the site's own K(r)."""
    tables, rows = scale_args
    return tables[rows[i, j], int(lower)]


@nb.njit(inline="always", error_model="numpy")
def _site_area_scale(lower, scale_args, i, j):
    """alpha / S(N(r)) * M(S(N<) / S(N(r))) with the site's own S(N(r)) / dx^2."""
    alpha, epsilon, sizes = scale_args
    if lower > 0:
        size = sizes[i, j]
        return alpha / size * _mobility(lower / size, epsilon)
    return lower  # zero: a site with no lower neighbour inside sends nothing


@nb.njit(inline="always")
def _no_spectral_diffusion(density, factor, spectrum, axes, threads):
    """In a domain the second stage runs in Python (DCT or container methods)."""


_weigh = _unit_weight
_site_scale = _table_scale
_mark_domain = _periodic_domain
_clear_domain = _periodic_out


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _sum_lower(padded, pad, i, di, dj, weights, c, lower, demand):
    """Sum, for each site of line `i`, its lower neighbours and the G of each."""
    n1 = lower.shape[0]
    zero = padded.dtype.type(0)
    one = padded.dtype.type(1)
    nothing = -zero  # adding it leaves any value unchanged
    centre = padded[pad + i, pad : pad + n1]
    for j in range(n1):
        lower[j] = zero
        demand[j] = zero
    for q in range(0, di.size, 4):
        row0 = padded[pad + i + di[q], pad + dj[q] :]
        row1 = padded[pad + i + di[q + 1], pad + dj[q + 1] :]
        row2 = padded[pad + i + di[q + 2], pad + dj[q + 2] :]
        row3 = padded[pad + i + di[q + 3], pad + dj[q + 3] :]
        a0, a1, a2, a3 = weights[q], weights[q + 1], weights[q + 2], weights[q + 3]
        for j in range(n1):
            diff0 = centre[j] - row0[j]
            diff1 = centre[j] - row1[j]
            diff2 = centre[j] - row2[j]
            diff3 = centre[j] - row3[j]
            count = lower[j]
            count += _weigh(a0, one) if diff0 > zero else nothing
            count += _weigh(a1, one) if diff1 > zero else nothing
            count += _weigh(a2, one) if diff2 > zero else nothing
            count += _weigh(a3, one) if diff3 > zero else nothing
            lower[j] = count
            total = demand[j]
            total += _weigh(a0, _slope(diff0, c)) if diff0 > zero else nothing
            total += _weigh(a1, _slope(diff1, c)) if diff1 > zero else nothing
            total += _weigh(a2, _slope(diff2, c)) if diff2 > zero else nothing
            total += _weigh(a3, _slope(diff3, c)) if diff3 > zero else nothing
            demand[j] = total


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _settle(padded, weight, pad, i, lower, demand, scale_args, result):
    """Case 1 or 2 for each site of line `i`: what stays, and its outflow per unit of G.

    Returns the number of sites in Case 2.
    """
    n1 = result.shape[0]
    zero = padded.dtype.type(0)
    centre = padded[pad + i, pad : pad + n1]
    per_unit = weight[pad + i, pad : pad + n1]
    emptied = 0
    for j in range(n1):
        sigma = centre[j]
        scale = _site_scale(lower[j], scale_args, i, j)
        total = scale * demand[j]
        available = max(sigma, zero)  # round-off negatives have no grains
        is_case2 = total > available  # Case 2: everything leaves, pro rata
        per_unit[j] = available / demand[j] if is_case2 else scale
        result[j] = sigma - (available if is_case2 else total)
        emptied += is_case2
    return emptied


@nb.njit(fastmath=FASTMATH, error_model="numpy")
def _gather_higher(padded, weight, pad, i, di, dj, weights, c, gain):
    """Add to each site of line `i` what its higher neighbours send it.

    The sender's per-unit outflow multiplies the weighted G it summed in its demand
    (not the weight times its per-unit G), so that a weighted G below the subnormal
    range is lost on both sides and mass stays conserved there too.
    """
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
        a0, a1, a2, a3 = weights[q], weights[q + 1], weights[q + 2], weights[q + 3]
        for j in range(n1):
            diff0 = row0[j] - centre[j]
            diff1 = row1[j] - centre[j]
            diff2 = row2[j] - centre[j]
            diff3 = row3[j] - centre[j]
            total = gain[j]
            total += w0[j] * _weigh(a0, _slope(diff0, c)) if diff0 > zero else nothing
            total += w1[j] * _weigh(a1, _slope(diff1, c)) if diff1 > zero else nothing
            total += w2[j] * _weigh(a2, _slope(diff2, c)) if diff2 > zero else nothing
            total += w3[j] * _weigh(a3, _slope(diff3, c)) if diff3 > zero else nothing
            gain[j] = total


@nb.njit(inline="always")
def _transfer(state, work, disc, c, scale_args, domain):
    """Apply the grain transfer to `state` in place (inlined into the entry, whose
    loops over lines it parallelises).

    Args:
        state: The density, of shape (n0, n1) (axis 0 is x), contiguous
        work: Work arrays (padded, weight, lower, demand, result, emptied): the
            padded density and each site's outflow per unit of G, of shape
            (n0 + 2 pad, n1 + 2 pad) with pad the disc's reach; each site's
            S(N<) / dx^2, its sum of weighted G and its new density, of shape
            (n0, n1); the number of Case-2 sites of each line (int64, of shape n0,
            so that no parallel reduction allocates)
        disc: The disc's offsets (di along axis 0, dj along axis 1), their number a
            multiple of 4, and their weights
        c: Parameter of G
        scale_args: What gives a site's alpha / S(N) M(S(N<) / S(N)): (table,) with
            the values for k = 0..K lower neighbours on the lattice (table[0] = 0);
            (alpha, epsilon, S(N) / dx^2) for the area disc. In a domain: (tables,
            rows) with a table per K(r) and each site's row (int64, of shape
            (n0, n1)) on the lattice; (alpha, epsilon, sizes) with each site's
            S(N(r)) / dx^2 for the area disc
        domain: Empty on a periodic grid; in a domain (rows, cols, site_rows,
            site_cols): the padded cells outside (the halo on wall axes, the
            container's outside and its images) and the sites outside (int64)

    All floating point arrays and scalars have the density's type.
    Returns the number of sites in Case 2 (all their grains leave).
    """
    padded, weight, lower, demand, result, emptied = work
    di, dj, weights = disc
    n0, n1 = state.shape
    pad = (padded.shape[0] - n0) // 2
    for i in range(n0):  # a copy: not worth a parallel region
        for j in range(n1):
            padded[pad + i, pad + j] = state[i, j]
    fill_halo(padded, pad)
    _mark_domain(padded, domain, padded.dtype.type(np.inf))  # never lower

    # pass 1: each site's total demand decides how much leaves it; `weight` is its
    # outflow per unit of G, so that the neighbour r' receives weight * G
    for k in nb.prange(n0):
        i = nb.int64(k)  # prange's index is unsigned: one signature of each helper
        _sum_lower(padded, pad, i, di, dj, weights, c, lower[i], demand[i])
        emptied[i] = _settle(
            padded, weight, pad, i, lower[i], demand[i], scale_args, result[i]
        )
    fill_halo(weight, pad)
    _mark_domain(padded, domain, padded.dtype.type(-np.inf))  # never higher

    # pass 2: gather what each higher neighbour sends (the disc is symmetric)
    for k in nb.prange(n0):
        i = nb.int64(k)
        _gather_higher(padded, weight, pad, i, di, dj, weights, c, result[i])
        for j in range(n1):
            state[i, j] = result[i, j]
    _clear_domain(state, domain)
    case2 = 0
    for i in range(n0):
        case2 += emptied[i]
    return case2


@nb.njit(inline="always")
def _all_finite(state):
    """Whether every value is finite (x - x is 0 for finite x, NaN otherwise)."""
    nonfinite = state.dtype.type(0)
    for i in range(state.shape[0]):
        for j in range(state.shape[1]):
            nonfinite += state[i, j] - state[i, j]
    return nonfinite == 0


@nb.njit(parallel=True, cache=True, fastmath=FASTMATH, error_model="numpy")
def map_steps_paper(state, first, last, period, conditions, diffuse, threads):
    """Make the steps n = first .. last - 1 of the map on `state`, in place.

    This is the paper's G and M on the lattice disc; :func:`map_kernel` compiles the
    same code for other functions and the area disc.

    Args:
        state: The density, of shape (n0, n1) (axis 0 is x), contiguous
        first, last: The steps to make; step n applies conditions[n % period]
        period: 1 or 2, the number of conditions that alternate
        conditions: Two conditions (the same one twice if period is 1), each as
            (transfer, diffusion): the transfer's (work, disc, c, scale_args,
            domain), see :func:`_transfer`, and the spectral diffusion's
            (factor, spectrum, axes), see ``diffuse_lines`` (placeholders of
            those types without `diffuse`)
        diffuse: Whether a step diffuses after the transfer (else it transfers only)
        threads: Number of threads (numba's) of the transforms

    All floating point arrays and scalars have the density's type.
    Returns (steps, case2, finite): the number of steps that kept the state finite
    and of the sites in Case 2 (all their grains leave) in the last step made;
    `finite` is False if the state became non-finite in the step first + steps,
    which ends the loop.
    """
    case2 = 0
    for n in range(first, last):
        transfer_args, diffusion_args = conditions[n % period]
        work, disc, c, scale_args, domain = transfer_args
        case2 = _transfer(state, work, disc, c, scale_args, domain)
        if diffuse:
            factor, spectrum, axes = diffusion_args
            diffuse_lines(state, factor, spectrum, axes, threads)
        if not _all_finite(state):
            return n - first, case2, False
    return last - first, case2, True


def _specialise(
    name: str,
    *,
    cache: bool,
    slope: Callable,
    mobility: Callable,
    area: bool,
    domain: bool,
) -> Callable:
    """The kernel's code compiled with other functions in its module globals.

    The helpers are copied into the same namespace, so that they see the new
    functions, too.
    """
    namespace = dict(globals(), _slope=compiled_function(slope))
    namespace["_mobility"] = compiled_function(mobility)
    namespace["_weigh"] = _area_weight if area else _unit_weight
    if domain:
        namespace["_mark_domain"] = _mark_outside
        namespace["_clear_domain"] = _clear_outside
        namespace["diffuse_lines"] = _no_spectral_diffusion

    def copy(dispatcher, name, **options):
        func = types.FunctionType(dispatcher.py_func.__code__, namespace, name)
        func.__qualname__ = name  # numba's disk cache files are named after it
        options = dispatcher.targetoptions | options
        options.pop("nopython", None)  # implied by njit
        return nb.njit(**options)(func)

    scales = {
        (False, False): _table_scale,
        (True, False): _area_scale,
        (False, True): _site_table_scale,
        (True, True): _site_area_scale,
    }
    namespace["_site_scale"] = copy(scales[area, domain], "scale")
    for helper in (_sum_lower, _settle, _gather_higher):
        namespace[helper.__name__] = copy(helper, helper.__name__)
    namespace["_transfer"] = copy(_transfer, "transfer")
    return copy(map_steps_paper, name, cache=cache)


@functools.cache
def map_kernel(
    slope: Callable, mobility: Callable, disc: str, *, domain: bool = False
) -> Callable:
    """The compiled map steps (:func:`map_steps_paper`) for these functions and disc.

    The paper's functions use kernels cached on disk; others compile once per process.

    Args:
        slope (callable): Slope function ``slope(x, c)``
        mobility (callable): Mobility function ``mobility(status, epsilon)`` (only the
            area disc calls it; the lattice disc takes its values from the table)
        disc (str): "lattice" or "area"
        domain (bool): Whether the grid has walls or a container (cells outside)

    Returns:
        callable: the kernel, with the arguments of :func:`map_steps_paper`
    """
    area = disc == "area"
    paper = slope is paper_slope and (mobility is paper_mobility or not area)
    if paper and not area and not domain:
        return map_steps_paper
    name = f"map_steps_{disc}{'_domain' if domain else ''}{'_paper' if paper else ''}"
    return _specialise(
        name, cache=paper, slope=slope, mobility=mobility, area=area, domain=domain
    )
