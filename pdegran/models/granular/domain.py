"""The domain of the first stage: which cells are inside, and what the kernel needs.

A grid axis that is not periodic has walls at its ends; a container (a boolean mask)
marks the cells inside on any grid. :class:`Domain` pads the mask as the kernel pads
the density (periodic images on periodic axes, outside beyond a wall), sums each
site's S(N(r)) over its neighbours inside and lists the cells outside for the kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import DTypeLike

    from .disc import Disc


class Domain:
    """Which cells of a grid are inside: walls on axes that are not periodic, and a
    container (a mask) on any grid."""

    def __init__(
        self,
        shape: tuple[int, int],
        periodic: tuple[bool, bool],
        inside: np.ndarray | None,
        pad: int,
    ):
        """
        Args:
            shape (tuple): Number of grid points (n0, n1)
            periodic (tuple): Whether each axis is periodic
            inside (:class:`~numpy.ndarray`, optional): The container's mask
            pad (int): Width of the halo around the grid (the disc's reach)
        """
        self.periodic = tuple(bool(p) for p in periodic)
        self.inside = None if inside is None else np.asarray(inside, dtype=bool)
        if self.inside is not None and self.inside.shape != tuple(shape):
            msg = f"The mask has shape {self.inside.shape}, not the grid's {shape}"
            raise ValueError(msg)
        self.shape, self.pad = tuple(shape), pad
        self.walled = not all(self.periodic) or self.inside is not None
        """bool: whether some cells (a halo on a wall axis included) are outside"""

    @property
    def mask(self) -> np.ndarray:
        """:class:`~numpy.ndarray`: True for the cells inside, of the grid's shape"""
        return np.ones(self.shape, bool) if self.inside is None else self.inside

    def padded_mask(self) -> np.ndarray:
        """The mask with a halo of `pad` cells: periodic images on periodic axes,
        outside (False) on wall axes."""
        mask = self.mask
        for axis, periodic in enumerate(self.periodic):
            width = [(0, 0), (0, 0)]
            width[axis] = (self.pad, self.pad)
            mode = "wrap" if periodic else "constant"
            mask = np.pad(mask, width, mode=mode)
        return mask

    def sizes(self, disc: Disc, dtype: DTypeLike) -> np.ndarray:
        """S(N(r)) / dx^2 of every site: the weights of its neighbours inside, summed
        in the disc's order (the kernel's), in `dtype`; zero outside."""
        padded, pad = self.padded_mask(), self.pad
        n0, n1 = self.shape
        total = np.zeros(self.shape, dtype)
        zero = np.zeros((), dtype)
        weights = disc.weights.astype(dtype)
        for di, dj, weight in zip(disc.di, disc.dj, weights, strict=True):
            neighbour = padded[pad + di : pad + di + n0, pad + dj : pad + dj + n1]
            total += np.where(neighbour, weight, zero)
        return np.where(self.mask, total, zero)

    def kernel_args(self) -> tuple:
        """The kernel's `domain`: padded cells and sites outside (empty if none)."""
        if not self.walled:
            return ()
        rows, cols = np.nonzero(~self.padded_mask())
        site_rows, site_cols = np.nonzero(~self.mask)
        return tuple(a.astype(np.int64) for a in (rows, cols, site_rows, site_cols))
