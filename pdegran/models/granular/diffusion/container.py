"""Diffusion in a container: the finite-volume Laplacian with no flux to cells outside.

In a container (any boolean mask of the grid, on a grid with or without walls) the
cells inside exchange grains through the faces they share; a face to a cell outside,
and a wall, carries no flux. With the grid spacing dx the operator on the cells inside
is the finite-volume 5-point Laplacian

.. math::
    (L \\sigma)(r) = \\frac{1}{dx^2} \\sum_{r' \\sim r,\\ r' \\text{ inside}}
    (\\sigma(r') - \\sigma(r)),

summed over the (up to) four face neighbours r' of r, with the periodic images on a
periodic axis. L is symmetric and its columns sum to zero, so it conserves mass; cells
outside have empty rows and stay at zero. On a box with every cell inside it is
py-pde's 5-point Laplacian with Neumann conditions.

``"container-exact"``
    :math:`e^{D t_d L} \\sigma` applied exactly (to round-off) by
    :func:`scipy.sparse.linalg.expm_multiply`. A cached eigendecomposition of L was
    measured slower wherever it fits in memory: at 32^2 its setup took 1.6 s for
    1.5 ms per step against 16 ms, at 64^2 it took 100 s and then 38 ms per step
    against 33 ms (2 shared cores).
``"container-explicit"``
    explicit Euler substeps of the same operator, ``diffusion_steps`` of them, stable
    for :math:`D t_d / \\text{steps} \\cdot \\max|\\lambda| \\le 2`; the bound uses
    Gershgorin's :math:`\\max|\\lambda| \\le 2 \\max_r \\text{(faces inside)} / dx^2`
    (:math:`8 / dx^2` with four faces).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import expm_multiply

from .base import DiffusionMethod, smallest_count

EULER_STABILITY_LIMIT = 2.0
"""float: explicit Euler is stable for h max|lambda| <= 2"""


def finite_volume_laplacian(
    shape: tuple[int, int],
    dx: float,
    periodic: tuple[bool, bool],
    inside: np.ndarray | None = None,
) -> sparse.csr_matrix:
    """The 5-point finite-volume Laplacian with no flux through walls or to outside.

    Args:
        shape (tuple): Number of grid points (n0, n1)
        dx (float): Grid spacing
        periodic (tuple): Whether each axis is periodic (else walls at both ends)
        inside (:class:`~numpy.ndarray`, optional): Boolean mask of the cells inside;
            all if omitted

    Returns:
        :class:`scipy.sparse.csr_matrix`: L on the C-ordered sites, symmetric, with
        zero column sums and empty rows for the cells outside
    """
    inside = np.ones(shape, bool) if inside is None else np.asarray(inside, bool)
    index = np.arange(inside.size).reshape(shape)
    rows, cols = [], []
    for axis, wraps in enumerate(periodic):
        if shape[axis] < 2:
            continue
        partner = np.roll(index, -1, axis=axis)  # the next cell along the axis
        shared = inside & np.roll(inside, -1, axis=axis)
        if not wraps:  # the last cell's next one is beyond the wall
            last = [slice(None)] * 2
            last[axis] = -1
            shared[tuple(last)] = False
        rows.append(index[shared])
        cols.append(partner[shared])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    faces = sparse.coo_matrix(
        (np.ones(rows.size), (rows, cols)), shape=(inside.size, inside.size)
    )
    faces = (faces + faces.T).tocsr()  # each face couples its two cells both ways
    degree = np.asarray(faces.sum(axis=1)).ravel()
    return ((faces - sparse.diags(degree)) / dx**2).tocsr()


class ContainerDiffusion(DiffusionMethod):
    """Diffusion with the finite-volume Laplacian of the domain (base class)."""

    in_container = True

    def __init__(self, shape, dx, diffusion, **kwargs):
        super().__init__(shape, dx, diffusion, **kwargs)
        operator = finite_volume_laplacian(self.shape, dx, self.periodic, self.inside)
        self.operator = (diffusion * operator).astype(self.dtype)
        """:class:`scipy.sparse.csr_matrix`: D t_d L, in the density's type"""

    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place (in its type)."""
        density[...] = self.apply(density.ravel()).reshape(self.shape)

    def apply(self, values: np.ndarray) -> np.ndarray:
        """The flattened density after one map step."""
        raise NotImplementedError


class ContainerExactDiffusion(ContainerDiffusion):
    """:math:`e^{D t_d L}` of the container's finite-volume Laplacian, exactly."""

    name = "container-exact"

    def __init__(self, shape, dx, diffusion, **kwargs):
        super().__init__(shape, dx, diffusion, **kwargs)
        self._trace = float(self.operator.diagonal().sum())

    def apply(self, values: np.ndarray) -> np.ndarray:
        """:func:`scipy.sparse.linalg.expm_multiply` (to double precision)."""
        return expm_multiply(self.operator, values, traceA=self._trace)


class ContainerExplicitDiffusion(ContainerDiffusion):
    """Explicit Euler substeps of the container's finite-volume Laplacian."""

    name = "container-explicit"
    uses_steps = True
    steps_required: ClassVar[bool] = True

    def __init__(self, shape, dx, diffusion, *, build: bool = True, **kwargs):
        """
        Args:
            shape (tuple): Number of grid points (n0, n1)
            dx (float): Grid spacing
            diffusion (float): The product D t_d (>= 0)
            build (bool): Whether to check the substeps (without, the method only
                answers :meth:`smallest_steps`)
            **kwargs: as :class:`~pdegran.models.granular.diffusion.DiffusionMethod`
        """
        super().__init__(shape, dx, diffusion, **kwargs)
        if build and diffusion > 0:
            self.check_settings()

    @property
    def stiffest(self) -> float:
        """float: Gershgorin's bound on max|lambda| of D t_d L, over D t_d"""
        if self.diffusion == 0:
            return 0.0
        return float(2 * np.abs(self.operator.diagonal()).max() / self.diffusion)

    def smallest_steps(self) -> int:
        """The fewest substeps inside the stability bound."""
        if self.stiffest == 0:  # no two cells share a face
            return 1
        return smallest_count(EULER_STABILITY_LIMIT, self.diffusion * self.stiffest)

    def check_settings(self) -> None:
        """Refuse missing substeps and substeps beyond the stability bound."""
        smallest = self.smallest_steps()
        if self.steps is None or self.steps < smallest:
            given = "none" if self.steps is None else self.steps
            msg = (
                f"diffusion_method={self.name!r} takes explicit Euler substeps, "
                f"stable for D t_d / diffusion_steps * max|lambda| <= 2 with "
                f"max|lambda| <= {self.stiffest:.6g} here: D t_d = "
                f"{self.diffusion:g} needs diffusion_steps >= {smallest} (given: "
                f"{given})"
            )
            raise ValueError(msg)

    def apply(self, values: np.ndarray) -> np.ndarray:
        """`diffusion_steps` Euler substeps."""
        substep = (self.operator / self.steps).astype(self.dtype)
        for _ in range(self.steps):
            values = values + substep @ values
        return values
