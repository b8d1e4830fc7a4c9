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

On a grid with walls (an axis that is not periodic) py-pde's Laplacian with Neumann
conditions (``bc="auto_periodic_neumann"``: no flux through a wall, periodic on the
periodic axes) is no convolution; with its 5-point stencil and mirrored ghost cells
the modes are those of the DCT-II on a wall axis, :math:`\\cos(\\pi m (i + 1/2) / N)`,
with the eigenvalue :math:`2 (\\cos(\\pi m / N) - 1) / dx^2`, and the Fourier modes on a
periodic axis. :func:`walled_symbol` gives these values and checks that py-pde's
operator acts on a random field as they say (another stencil is refused).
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


def domain_grid(
    shape: tuple[int, int], dx: float, periodic: tuple[bool, bool]
) -> CartesianGrid:
    """The py-pde grid of `shape`, spacing `dx` and periodicity (one object while
    py-pde's settings stay the same, as :func:`periodic_grid`)."""
    if all(periodic):
        return periodic_grid(shape, dx)
    return _domain_grid(tuple(shape), float(dx), tuple(periodic), config_key())


@functools.lru_cache(maxsize=16)
def _domain_grid(shape, dx: float, periodic: tuple, settings: tuple) -> CartesianGrid:
    bounds = [(0.0, n * dx) for n in shape]
    return CartesianGrid(bounds, list(shape), periodic=list(periodic))


def boundary_conditions(periodic: tuple[bool, bool]) -> str:
    """py-pde's boundary conditions of the diffusion stage: periodic, else no flux."""
    return "periodic" if all(periodic) else "auto_periodic_neumann"


def axis_wavenumbers(n: int, dx: float, *, periodic: bool, half: bool) -> np.ndarray:
    """The wave numbers of one axis's modes in the layout of its transform.

    Args:
        n (int): Number of grid points
        dx (float): Grid spacing
        periodic (bool): A periodic axis (Fourier modes, k = 2 pi m / L) or one with
            walls (DCT-II modes, k = pi m / L, m = 0 ... n - 1)
        half (bool): The layout of the real FFT (only the non-negative frequencies)

    Returns:
        :class:`~numpy.ndarray`: k >= 0 (its sign does not matter to a symbol)
    """
    if not periodic:
        return np.pi * np.arange(n) / (n * dx)
    cycles = fft.rfftfreq(n) if half else fft.fftfreq(n)
    return 2 * np.pi * np.abs(cycles) / dx


def transform_axes(periodic: tuple[bool, bool]) -> tuple[list[int], list[int]]:
    """The wall axes (DCT-II) and the periodic axes (real FFT over the last)."""
    walls = [axis for axis, wraps in enumerate(periodic) if not wraps]
    return walls, [axis for axis, wraps in enumerate(periodic) if wraps]


def forward_transform(data: np.ndarray, periodic: tuple[bool, bool]) -> np.ndarray:
    """The orthonormal DCT-II on the wall axes, then the real FFT on periodic ones."""
    walls, periodic_axes = transform_axes(periodic)
    spectrum = fft.dctn(data, type=2, norm="ortho", axes=walls) if walls else data
    if periodic_axes:
        spectrum = fft.rfftn(spectrum, axes=periodic_axes)
    return spectrum


def inverse_transform(
    spectrum: np.ndarray, periodic: tuple[bool, bool], shape: tuple[int, int]
) -> np.ndarray:
    """The inverse of :func:`forward_transform` for data of `shape`."""
    walls, periodic_axes = transform_axes(periodic)
    if periodic_axes:
        sizes = [shape[axis] for axis in periodic_axes]
        spectrum = fft.irfftn(spectrum, s=sizes, axes=periodic_axes)
    return fft.idctn(spectrum, type=2, norm="ortho", axes=walls) if walls else spectrum


def walled_symbol(
    shape: tuple[int, int], dx: float, periodic: tuple[bool, bool], *, stencil: bool
) -> np.ndarray:
    """The Laplacian's eigenvalues in the layout of :func:`forward_transform`.

    Args:
        shape (tuple): Number of grid points along both axes
        dx (float): Grid spacing
        periodic (tuple): Whether each axis is periodic (at least one is not)
        stencil (bool): py-pde's 5-point Laplacian with Neumann conditions on wall
            axes (``2 (cos(k dx) - 1) / dx^2`` per axis, checked against py-pde's
            operator) rather than the continuum's ``-k^2``

    Returns:
        :class:`~numpy.ndarray`: the eigenvalues (<= 0), read-only
    """
    key = (tuple(shape), float(dx), tuple(periodic), bool(stencil))
    return _walled_symbol(*key, config_key())


@functools.lru_cache(maxsize=16)
def _walled_symbol(shape, dx, periodic, stencil, settings) -> np.ndarray:
    _, periodic_axes = transform_axes(periodic)
    parts = []
    for axis, n in enumerate(shape):
        half = bool(periodic_axes) and axis == periodic_axes[-1]
        k = axis_wavenumbers(n, dx, periodic=periodic[axis], half=half)
        part = 2 * (np.cos(k * dx) - 1) / dx**2 if stencil else -(k**2)
        parts.append(part.reshape([-1 if a == axis else 1 for a in range(2)]))
    symbol = parts[0] + parts[1]
    if stencil:
        _check_walled_stencil(domain_grid(shape, dx, periodic), symbol)
    symbol.flags.writeable = False
    return symbol


def _check_walled_stencil(grid: CartesianGrid, symbol: np.ndarray) -> None:
    """Check that py-pde's Neumann Laplacian on `grid` has the 5-point symbol."""
    rng = np.random.default_rng(0)
    field = ScalarField(grid, rng.uniform(-1, 1, grid.shape))
    periodic = tuple(grid.periodic)
    direct = field.laplace(bc=boundary_conditions(periodic)).data
    spectral = inverse_transform(
        forward_transform(field.data, periodic) * symbol, periodic, grid.shape
    )
    scale = np.abs(symbol).max()
    if not np.allclose(direct, spectral, rtol=0, atol=SYMBOL_RTOL * scale):
        msg = (
            "py-pde's Laplacian with walls is not the 5-point stencil with Neumann "
            "conditions (its settings chose another stencil), whose modes the "
            "'spectral-fd' method and the stability bounds assume on a grid with walls"
        )
        raise ValueError(msg)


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


def stiffest_eigenvalue(
    shape: tuple[int, int], dx: float, periodic: tuple[bool, bool] = (True, True)
) -> float:
    """The largest magnitude of the Laplacian's eigenvalues, ``max |lambda|`` (> 0)."""
    if all(periodic):
        return float(-laplacian_symbol(shape, dx).min())
    return float(-walled_symbol(shape, dx, periodic, stencil=True).min())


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
