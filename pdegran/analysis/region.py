"""Where a pattern is analysed in a container: the largest rectangle inside it.

The spectra, the classification and the oscillon search treat their data as periodic
(FFTs, periodic smoothing and distances). In a container (a boolean mask of the cells
that hold grains, passed as an array: the analysis knows no models) they analyse the
**inscribed window**: the largest axis-aligned rectangle of cells that are all inside
(for a circular cell of radius rho, a square of side about rho sqrt 2), taken as a
window of the pattern, so the cells outside and the boundary layer along the curved
wall are ignored. On a grid with walls and no container the window is the whole grid.
A window of a pattern is not periodic: its edges add some leakage to the spectrum (the
wavelength and kind are those of its bulk). The mass check is not windowed: the mass is
summed over the whole grid, which holds no grains outside.
"""

from __future__ import annotations

import numpy as np


def inscribed_window(inside: np.ndarray) -> tuple[slice, slice]:
    """The largest axis-aligned rectangle of cells that are all inside.

    Among rectangles of the same area the first in row-major order of its lower
    corner is taken (for symmetric masks the central one comes out when it is the
    only largest).

    Args:
        inside (:class:`~numpy.ndarray`): Boolean mask, True for the cells inside

    Returns:
        tuple: the slices along both axes
    """
    inside = np.asarray(inside, dtype=bool)
    if inside.ndim != 2 or not inside.any():
        msg = f"The container's mask must be 2-D and not empty, not {inside.shape}"
        raise ValueError(msg)
    n0, n1 = inside.shape
    heights = np.zeros(n1, dtype=int)
    best = (0, 0, 0, 0, 0)  # area, first row, last row + 1, first col, last col + 1
    for row in range(n0):
        # the run of cells inside ending at this row, per column
        heights = np.where(inside[row], heights + 1, 0)
        stack: list[int] = []  # the largest rectangle under a histogram
        for col in range(n1 + 1):
            height = heights[col] if col < n1 else 0
            while stack and heights[stack[-1]] >= height:
                top = heights[stack.pop()]
                start = stack[-1] + 1 if stack else 0
                area = int(top) * (col - start)
                if area > best[0]:
                    best = (area, row - top + 1, row + 1, start, col)
            stack.append(col)
    _, r0, r1, c0, c1 = (int(value) for value in best)
    return slice(r0, r1), slice(c0, c1)


def window_data(
    data: np.ndarray, inside: np.ndarray | None, origin: np.ndarray, spacing: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The data in the inscribed window of `inside` and the window's first cell.

    Args:
        data (:class:`~numpy.ndarray`): The field's values
        inside (:class:`~numpy.ndarray`, optional): The container's mask; the whole
            data without one
        origin (:class:`~numpy.ndarray`): Coordinates of the data's first cell
        spacing (:class:`~numpy.ndarray`): Grid spacing per axis

    Returns:
        tuple: the windowed data and the coordinates of its first cell
    """
    if inside is None:
        return data, origin
    inside = np.asarray(inside)
    if inside.shape != data.shape:
        msg = f"The container's mask has shape {inside.shape}, the data {data.shape}"
        raise ValueError(msg)
    rows, cols = inscribed_window(inside)
    corner = np.array([rows.start, cols.start], dtype=float)
    return data[rows, cols], origin + corner * spacing


__all__ = ["inscribed_window", "window_data"]
