"""The Fourier symbol of py-pde's Laplacian on a periodic grid.

py-pde's solvers integrate ``DiffusionPDE`` with py-pde's own finite-difference
Laplacian, whose stencil py-pde's settings can change (e.g. the configuration option
``operators.cartesian.laplacian_2d_corner_weight`` selects a 9-point stencil). On a
periodic grid that operator is a convolution, so its impulse response is its stencil
and the discrete Fourier transform of the impulse response is its symbol
:math:`\\lambda(\\vec k) \\le 0`: the operator multiplies the mode
:math:`e^{i \\vec k \\cdot \\vec r}` by :math:`\\lambda(\\vec k)`. For the default
5-point stencil
:math:`\\lambda = -\\frac{4}{dx^2} [\\sin^2(k_x dx/2) + \\sin^2(k_y dx/2)]`, which
reaches :math:`-8/dx^2` at the checkerboard mode. Everything here reads the symbol off
py-pde's operator itself rather than assuming a stencil.
"""

from __future__ import annotations

import functools

import numpy as np
from pde import CartesianGrid, ScalarField, config
from scipy import fft, sparse

SYMBOL_RTOL = 1e-10
"""float: relative tolerance of the checks that py-pde's Laplacian is a real, symmetric,
mass-conserving convolution on this grid"""


def config_key() -> tuple:
    """py-pde's current settings as a hashable key.

    py-pde caches an operator per grid object, whatever its settings say later, so
    everything cached here is keyed by the settings too.
    """

    def leaves(node, prefix: str):
        for name, item in node.items():
            if isinstance(item, dict):
                yield from leaves(item, f"{prefix}{name}.")
            else:
                yield f"{prefix}{name}", repr(getattr(item, "value", item))

    return tuple(leaves(config.to_dict(), ""))


def periodic_grid(shape: tuple[int, int], dx: float) -> CartesianGrid:
    """The periodic py-pde grid of `shape` with spacing `dx` on both axes.

    The same object is returned while py-pde's settings stay the same, so py-pde's
    operators, which it caches per grid, compile once per grid rather than once per
    condition.
    """
    return _periodic_grid(tuple(shape), float(dx), config_key())


@functools.lru_cache(maxsize=16)
def _periodic_grid(shape: tuple[int, int], dx: float, settings: tuple) -> CartesianGrid:
    bounds = [(0.0, n * dx) for n in shape]
    return CartesianGrid(bounds, list(shape), periodic=True)


def laplacian_impulse_response(shape: tuple[int, int], dx: float) -> np.ndarray:
    """py-pde's periodic Laplacian applied to a unit impulse at the origin.

    Args:
        shape (tuple): Number of grid points along both axes
        dx (float): Grid spacing

    Returns:
        :class:`~numpy.ndarray`: the stencil, wrapped periodically around index (0, 0)
        (read-only)
    """
    return _impulse_response(tuple(shape), float(dx), config_key())


@functools.lru_cache(maxsize=16)
def _impulse_response(shape: tuple[int, int], dx: float, settings: tuple) -> np.ndarray:
    grid = _periodic_grid(shape, dx, settings)
    impulse = ScalarField(grid)
    impulse.data[0, 0] = 1
    response = impulse.laplace(bc="periodic").data.copy()
    _check_convolution(grid, response)
    response.flags.writeable = False
    return response


def laplacian_symbol(shape: tuple[int, int], dx: float) -> np.ndarray:
    """The symbol of py-pde's Laplacian on the real-FFT frequencies of the grid.

    Args:
        shape (tuple): Number of grid points along both axes
        dx (float): Grid spacing

    Returns:
        :class:`~numpy.ndarray`: the eigenvalues (<= 0) in the layout of
        :func:`scipy.fft.rfft2`
    """
    return _symbol(tuple(shape), float(dx), config_key())


@functools.lru_cache(maxsize=16)
def _symbol(shape: tuple[int, int], dx: float, settings: tuple) -> np.ndarray:
    spectrum = fft.rfft2(_impulse_response(shape, dx, settings))
    scale = np.abs(spectrum).max()
    if np.abs(spectrum.imag).max() > SYMBOL_RTOL * scale:
        msg = "py-pde's Laplacian on this grid is not symmetric (its symbol is complex)"
        raise ValueError(msg)
    symbol = spectrum.real
    if symbol.max() > SYMBOL_RTOL * scale:
        msg = (
            "py-pde's Laplacian on this grid amplifies some modes (its symbol has "
            f"positive values up to {symbol.max():g}); diffusion would be ill-posed"
        )
        raise ValueError(msg)
    symbol.flags.writeable = False
    return symbol


def stiffest_eigenvalue(shape: tuple[int, int], dx: float) -> float:
    """The largest magnitude of the Laplacian's eigenvalues, ``max |lambda|`` (> 0)."""
    return float(-laplacian_symbol(shape, dx).min())


def laplacian_matrix(shape: tuple[int, int], dx: float) -> sparse.csc_matrix:
    """py-pde's periodic Laplacian as a sparse matrix on the C-ordered sites.

    Args:
        shape (tuple): Number of grid points along both axes
        dx (float): Grid spacing

    Returns:
        :class:`scipy.sparse.csc_matrix`: the matrix L with ``L @ u.ravel()`` equal
        to py-pde's Laplacian of `u`, with as many non-zeros per row as the stencil
    """
    response = laplacian_impulse_response(shape, dx)
    offsets = np.argwhere(response != 0)
    index = np.arange(response.size).reshape(response.shape)
    rows, cols, values = [], [], []
    for di, dj in offsets:
        # (L u)(r) = sum_d h(d) u(r - d): row r takes the column of site r - d
        rows.append(index.ravel())
        cols.append(np.roll(index, (di, dj), axis=(0, 1)).ravel())
        values.append(np.full(response.size, response[di, dj]))
    size = response.size
    matrix = sparse.coo_matrix(
        (np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
        shape=(size, size),
    )
    return matrix.tocsc()  # duplicates (stencils wrapping a tiny grid) are summed


def _check_convolution(grid: CartesianGrid, response: np.ndarray) -> None:
    """Check that the Laplacian acts on a random field as its impulse response says."""
    rng = np.random.default_rng(0)
    field = ScalarField(grid, rng.uniform(-1, 1, grid.shape))
    direct = field.laplace(bc="periodic").data
    spectral = fft.irfft2(fft.rfft2(field.data) * fft.rfft2(response), s=grid.shape)
    scale = np.abs(response).sum()
    if not np.allclose(direct, spectral, rtol=0, atol=SYMBOL_RTOL * scale):
        msg = (
            "py-pde's Laplacian on this grid is not a translation-invariant "
            "convolution, so it has no symbol"
        )
        raise ValueError(msg)
    if abs(response.sum()) > SYMBOL_RTOL * scale:
        msg = "py-pde's Laplacian on this grid does not conserve mass"
        raise ValueError(msg)
