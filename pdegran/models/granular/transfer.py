"""The first stage of the map: grain transfer within a disc.

:class:`TransferStage` holds what one grid and one condition need (disc offsets, work
arrays, compiled kernel), so the solver's loop only calls it. The functions
:func:`transfer` and :func:`case2_fraction` apply it once to a plain 2-D array
(periodic, or with walls and a container).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...core.validation import (
    check_density,
    check_dtype,
    check_finite_number,
    check_mask,
    check_outside_empty,
    check_periodic,
    check_slope_range,
)
from ._transfer_kernel import map_kernel
from .condition import Condition
from .disc import check_disc, make_disc
from .domain import Domain
from .functions import (
    check_functions,
    paper_mobility,
    paper_slope,
    python_function,
)

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import DTypeLike


class TransferStage:
    """The first stage for one condition on one grid, ready to run.

    Mass moves from each site r to the sites r' of its disc with lower density; the
    demand of r' is :math:`\\delta = \\alpha / S(N)\\, G(\\sigma(r) - \\sigma(r'))\\,
    M_\\varepsilon(S(N_<)/S(N))`. If the total demand :math:`\\Sigma(r)` does not exceed
    :math:`\\sigma(r)` every demand is met (Case 1), otherwise all of :math:`\\sigma(r)`
    leaves in proportion to the demands (Case 2). All outflows use the same state.
    The disc (:mod:`~pdegran.models.granular.disc`) is the condition's `disc`.

    In a domain with walls (axes that are not periodic) or a container, N(r) holds
    only the cells inside, :math:`N(r) = \\{r' \\text{ inside} \\mid 0 < |r' - r|
    \\le R\\}`, and S(N(r)) is per site: the paper's formulas with N taken literally.
    Cells outside hold no grains, send and receive nothing.
    """

    def __init__(
        self,
        shape: tuple[int, int],
        dx: float,
        condition: Condition,
        *,
        slope: Callable = paper_slope,
        mobility: Callable = paper_mobility,
        dtype: DTypeLike = np.float64,
        periodic: tuple[bool, bool] = (True, True),
        inside: np.ndarray | None = None,
    ):
        """
        Args:
            shape (tuple): Number of grid points (n0, n1) along py-pde's axes (x, y)
            dx (float): Grid spacing (the same on both axes)
            condition (:class:`~pdegran.Condition`): Resolved condition (radius, c
                and disc set)
            slope (callable): Slope function ``slope(x, c)``
            mobility (callable): Mobility function ``mobility(status, epsilon)``
            dtype: The density's type, float64 or float32; the stage computes in it
            periodic (tuple): Whether each axis is periodic; an axis that is not has
                walls at both ends
            inside (:class:`~numpy.ndarray`, optional): The container, a boolean
                mask of `shape` (True = inside); all cells are inside if omitted
        """
        self.dtype = check_dtype(dtype)
        disc_kind = condition.disc or "lattice"
        check_disc(condition.radius, dx, shape, disc_kind)
        self.disc = make_disc(condition.radius, dx, disc_kind)
        self.condition = condition
        self.shape = tuple(shape)
        self.pad = self.disc.reach
        self.domain = Domain(self.shape, periodic, inside, self.pad)
        statuses = self.disc.statuses
        if self.domain.walled and disc_kind == "lattice":
            # the neighbours inside of each site: K(r), and its statuses k / K(r)
            counts = self.domain.sizes(self.disc, np.float64).astype(np.int64)
            sizes = np.unique(counts)
            statuses = np.unique(
                np.concatenate([np.arange(1, k + 1) / k for k in sizes[sizes > 0]])
            )
        check_functions(
            slope,
            mobility,
            c=condition.c,
            epsilon=condition.epsilon,
            statuses=statuses,
        )
        padded_shape = (shape[0] + 2 * self.pad, shape[1] + 2 * self.pad)
        work = (padded_shape, padded_shape, shape, shape, shape)
        self._work = tuple(np.empty(size, self.dtype) for size in work)
        self._work += (np.empty(shape[0], np.int64),)  # Case-2 sites per line
        disc, scalar = self.disc, self.dtype.type
        weights = disc.weights.astype(self.dtype)
        self._disc = (disc.di, disc.dj, weights)
        self._c = scalar(condition.c)
        walled = self.domain.walled
        if disc_kind == "lattice" and not walled:
            self._scale_args = (self._scale_table(mobility, self.disc_size),)
        elif disc_kind == "lattice":
            # a table per size K(r) that occurs; each site indexes its own
            sizes, rows = np.unique(counts, return_inverse=True)
            tables = np.zeros((sizes.size, self.disc_size + 1), self.dtype)
            for row, size in enumerate(sizes):
                if size > 0:  # no neighbour inside: the site sends nothing
                    tables[row, : size + 1] = self._scale_table(mobility, size)
            self._scale_args = (tables, rows.reshape(self.shape).astype(np.int64))
        else:
            # S(N) summed in the kernel's order, so that a peak's status is exactly 1
            if walled:
                size = self.domain.sizes(self.disc, self.dtype)
            else:
                size = np.add.accumulate(weights)[-1]
            alpha, epsilon = scalar(condition.alpha), scalar(condition.epsilon)
            self._scale_args = (alpha, epsilon, size)
        self._slope = python_function(slope)
        self._domain_args = self.domain.kernel_args()
        self._kernel = map_kernel(slope, mobility, disc_kind, domain=walled)
        # a transfer alone: one step without diffusion, whose arguments are
        # placeholders of their types
        complex_type = np.result_type(self.dtype, np.complex64)
        unused = np.zeros((1, 1), self.dtype), np.zeros((1, 1), complex_type)
        alone = (self.kernel_args(), (*unused, np.arange(2)))
        self._alone = (alone, alone)
        self._state: np.ndarray | None = None  # contiguous, where `out` is not

    def check_range(self, density: np.ndarray) -> None:
        """Refuse a density so large that the sums of slopes could overflow.

        Args:
            density (:class:`~numpy.ndarray`): A checked density (see
                :func:`~pdegran.core.validation.check_density`)
        """
        c = self.condition.c
        check_slope_range(
            density, lambda x: self._slope(x, c), self.disc.weights.sum(), c=c
        )

    @property
    def disc_size(self) -> int:
        """int: number K of offsets in the interaction region"""
        return self.disc.size

    def _scale_table(self, mobility: Callable, size: int) -> np.ndarray:
        """alpha / K * M(k / K) for k = 0..K lower neighbours (lattice disc only)."""
        cond = self.condition
        status = np.arange(1, size + 1) / size
        mobility = python_function(mobility)(status, cond.epsilon)
        with np.errstate(over="ignore"):  # inf, clipped: such a demand is Case 2
            table = np.concatenate([[0.0], cond.alpha / size * mobility])
        # beyond float32's range every demand exceeds what a site holds anyway
        return np.minimum(table, np.finfo(self.dtype).max).astype(self.dtype)

    @property
    def kernel(self) -> Callable:
        """callable: the compiled map steps of this disc and these functions
        (``_transfer_kernel.map_steps_paper`` or a variant)"""
        return self._kernel

    def kernel_args(self) -> tuple:
        """The kernel's arguments of this transfer (work arrays, disc, c, scale,
        domain)."""
        return self._work, self._disc, self._c, self._scale_args, self._domain_args

    def __call__(self, density: np.ndarray, out: np.ndarray | None = None) -> int:
        """Apply the transfer to `density` (which may be `out` itself).

        Args:
            density (:class:`~numpy.ndarray`): The density sigma_n, of the stage's
                dtype
            out (:class:`~numpy.ndarray`, optional): Where to write the result;
                `density` is updated in place if omitted

        Returns:
            int: the number of sites in Case 2
        """
        if out is None:
            out = density
        state = out
        if not out.flags.c_contiguous:
            if self._state is None:
                self._state = np.empty(self.shape, self.dtype)
            state = self._state
        if state is not density:
            state[...] = density
        case2 = self._kernel(state, 0, 1, 1, self._alone, False, 1)[1]
        if state is not out:
            out[...] = state
        return int(case2)


def _apply_transfer(
    density, dx, slope, mobility, periodic, container, **params
) -> tuple[np.ndarray, int, int]:
    """Check the arguments and run one transfer.

    Returns:
        tuple: the result, the Case-2 count and the number of sites inside
    """
    data = np.ascontiguousarray(check_density(density))
    dx = check_finite_number(dx, "dx", minimum=0, strict=True)
    periodic = check_periodic(periodic)
    inside = check_mask(container, data.shape)
    check_outside_empty(data, inside)
    stage = TransferStage(
        data.shape,
        dx,
        Condition(**params),
        slope=slope,
        mobility=mobility,
        dtype=data.dtype,
        periodic=periodic,
        inside=inside,
    )
    stage.check_range(data)
    out = np.empty_like(data)
    sites = data.size if inside is None else int(inside.sum())
    return out, stage(data, out), sites


def transfer(
    density: np.ndarray,
    *,
    alpha: float,
    epsilon: float,
    radius: float,
    c: float = 0.7,
    dx: float = 1.0,
    slope: Callable = paper_slope,
    mobility: Callable = paper_mobility,
    disc: str = "lattice",
    periodic: bool | tuple[bool, bool] = True,
    container: np.ndarray | None = None,
) -> np.ndarray:
    """The density after the first stage (grain transfer) on a grid.

    Args:
        density (:class:`~numpy.ndarray`): 2-D density sigma_n
        alpha (float): Transfer strength (> 0)
        epsilon (float): Mobility exponent
        radius (float): Radius R of the interaction region (in units of dx)
        c (float): Parameter of the slope function G(x) = x + c x^2
        dx (float): Grid spacing
        slope (callable): Slope function ``slope(x, c)``
        mobility (callable): Mobility function ``mobility(status, epsilon)``
        disc (str): Discretization of the disc, "lattice" or "area"
        periodic (bool or tuple): Whether each axis is periodic (one value for both);
            an axis that is not has walls at both ends
        container (:class:`~numpy.ndarray`, optional): Boolean mask of the cells
            inside (True); the cells outside must hold no grains

    Returns:
        :class:`~numpy.ndarray`: the density sigma'_{n+1}, of the input's type if it
        is float32 or float64
    """
    params = {"alpha": alpha, "epsilon": epsilon, "radius": radius, "c": c}
    params["disc"] = disc
    return _apply_transfer(density, dx, slope, mobility, periodic, container, **params)[
        0
    ]


def case2_fraction(
    density: np.ndarray,
    *,
    alpha: float,
    epsilon: float,
    radius: float,
    c: float = 0.7,
    dx: float = 1.0,
    slope: Callable = paper_slope,
    mobility: Callable = paper_mobility,
    disc: str = "lattice",
    periodic: bool | tuple[bool, bool] = True,
    container: np.ndarray | None = None,
) -> float:
    """Fraction of sites whose grains all leave (Case 2) in the next transfer.

    The paper finds more than 85% for squares and less than 80% for stripes.

    Args:
        density (:class:`~numpy.ndarray`): Periodic 2-D density sigma_n
        alpha (float): Transfer strength (> 0)
        epsilon (float): Mobility exponent
        radius (float): Radius R of the interaction region (in units of dx)
        c (float): Parameter of the slope function
        dx (float): Grid spacing
        slope (callable): Slope function ``slope(x, c)``
        mobility (callable): Mobility function ``mobility(status, epsilon)``
        disc (str): Discretization of the disc, "lattice" or "area"
        periodic (bool or tuple): Whether each axis is periodic (one value for both)
        container (:class:`~numpy.ndarray`, optional): Boolean mask of the cells
            inside (True)

    Returns:
        float: the fraction in [0, 1] of the sites inside
    """
    params = {"alpha": alpha, "epsilon": epsilon, "radius": radius, "c": c}
    params["disc"] = disc
    _, case2, sites = _apply_transfer(
        density, dx, slope, mobility, periodic, container, **params
    )
    return case2 / sites
