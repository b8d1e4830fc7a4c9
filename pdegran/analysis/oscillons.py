"""Oscillons: localized excitations, their phases and the structures they form."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import ndimage

from .classification import ANGLE_TOLERANCE
from .spectra import FLAT_AMPLITUDE, _field_data

_logger = logging.getLogger(__name__)


Arrangement = Literal["none", "single", "dipole", "tetramer", "chain", "cluster"]

OSCILLON_LEVEL = 0.4
"""float: A localized excitation must deviate from the background by at least this
fraction of the strongest deviation. Down-phase oscillons of a density field are
bounded by the emptied state and reach about half the height of up-phase ones, while the
shallow rings that mass conservation digs around an excitation stay near a quarter of
its height."""

OSCILLON_BOND_RANGE = 3.0
"""float: Two excitations are bound (parts of one structure) when their distance is
below this multiple of the sum of their equivalent radii (radius of the disc with the
area above the detection level). Neighbouring sites of sinusoidal lattices are about
2.3 such radii apart."""


@dataclass(frozen=True)
class Oscillons:
    """Localized excitations found by :func:`find_oscillons`."""

    positions: np.ndarray
    """:class:`~numpy.ndarray`: (n, 2) positions in grid coordinates"""
    phases: np.ndarray
    """:class:`~numpy.ndarray`: (n,) +1 for excitations above the background (up),
    -1 for those below it (down)"""
    radii: np.ndarray
    """:class:`~numpy.ndarray`: (n,) equivalent radius of the area above the level"""
    box: np.ndarray
    """:class:`~numpy.ndarray`: (2,) periodic box lengths"""

    @property
    def count(self) -> int:
        """int: Number of excitations."""
        return len(self.phases)

    def separations(self) -> np.ndarray:
        """Pairwise minimum-image displacement vectors.

        Returns:
            :class:`~numpy.ndarray`: (n, n, 2) array whose entry [i, j] points from
            excitation i to excitation j
        """
        d = self.positions[None, :, :] - self.positions[:, None, :]
        return d - self.box * np.round(d / self.box)

    @property
    def arrangement(self) -> Arrangement:
        """str: geometry of the excitations as one bound structure.

        "none" and "single" for zero and one excitation; "dipole" for two bound
        excitations of opposite phase; "tetramer" for four bound excitations, one in
        the centre and three around it at about 120 degrees; "chain" for three or more
        bound excitations on a line with alternating phases; "cluster" for anything
        else, including excitations that are not all bound into one structure.
        """
        n = self.count
        if n < 2:
            return "single" if n == 1 else "none"
        sep = self.separations()
        dist = np.hypot(sep[..., 0], sep[..., 1])
        bonded = dist < OSCILLON_BOND_RANGE * (
            self.radii[:, None] + self.radii[None, :]
        )
        if not _is_connected(bonded):
            return "cluster"
        if n == 2:
            return "dipole" if self.phases[0] != self.phases[1] else "cluster"
        if n == 4 and _is_tetramer(sep, dist):
            return "tetramer"
        if _is_chain(_unwrap(sep, bonded), self.phases):
            return "chain"
        return "cluster"


def _periodic_labels(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """Label connected regions of `mask`, joining regions across periodic edges.

    Returns:
        tuple: labels (-1 outside the mask, 0..n-1 inside) and the number n of regions
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    labels, n = ndimage.label(mask)
    if n == 0:
        return labels - 1, 0
    pairs = [
        np.stack([labels[0, :], labels[-1, :]]),
        np.stack([labels[:, 0], labels[:, -1]]),
    ]
    edges = np.concatenate(pairs, axis=1)
    edges = edges[:, (edges[0] > 0) & (edges[1] > 0)] - 1
    graph = coo_matrix((np.ones(edges.shape[1]), (edges[0], edges[1])), shape=(n, n))
    n_merged, mapping = connected_components(graph, directed=False)
    merged = np.where(labels > 0, mapping[labels - 1], -1)
    return merged, n_merged


def _regions(
    excess: np.ndarray, mask: np.ndarray, spacing: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Centres (cell indices) and equivalent radii of the regions of `mask`.

    Centres are weighted by the excess over the detection level, so that cells at the
    rim of a region, which enter or leave it with the discretisation, barely count.
    """
    labels, n = _periodic_labels(mask)
    if n == 0:
        return np.empty((0, 2)), np.empty(0)
    idx = np.nonzero(mask)
    lab = labels[idx]
    weight = excess[idx]
    _, first = np.unique(lab, return_index=True)  # reference cell of each region
    centres = np.empty((n, 2))
    for axis, size in enumerate(mask.shape):
        # unwrap every cell relative to the reference cell of its region
        d = idx[axis] - idx[axis][first][lab]
        d = (d + size // 2) % size - size // 2
        mean = np.bincount(lab, weight * d, n) / np.bincount(lab, weight, n)
        centres[:, axis] = np.mod(idx[axis][first] + mean, size)
    area = np.bincount(lab, minlength=n) * np.prod(spacing)
    return centres, np.sqrt(area / np.pi)


def find_oscillons(
    field,
    *,
    level: float = OSCILLON_LEVEL,
    floor: float | None = None,
    inside: np.ndarray | None = None,
) -> Oscillons:
    """Find localized excitations on a flat background.

    The background is the median of the field. Connected regions (joined across the
    periodic edges) where the deviation from the background exceeds ``level`` times
    the largest deviation, and at least `floor`, are excitations; the phase is +1 for
    regions above the background and -1 for those below, the position is the
    deviation-weighted centre of the region.

    Args:
        field (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`):
            Scalar field on a 2-D periodic Cartesian grid, or a 2-D array (spacing 1)
        level (float):
            Detection level relative to the largest deviation from the background
        floor (float, optional):
            Smallest absolute deviation that counts. The default is the flatness
            threshold :data:`FLAT_AMPLITUDE` times ``max(|median|, 1)``, so a field
            that :func:`classify` calls flat has no excitations.
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        :class:`Oscillons`: positions (grid coordinates), phases and sizes
    """
    if not 0 < level < 1:
        msg = f"level must lie in (0, 1), got {level}"
        raise ValueError(msg)
    data, spacing, origin = _field_data(field, inside)
    background = float(np.median(data))
    if floor is None:
        floor = FLAT_AMPLITUDE * max(abs(background), 1.0)
    dev = data - background
    threshold = max(level * float(np.abs(dev).max()), floor)
    centres, radii, phases = [], [], []
    for phase in (1, -1):
        excess = phase * dev - threshold
        c, r = _regions(excess, excess >= 0, spacing)
        centres.append(c)
        radii.append(r)
        phases.append(np.full(len(r), phase, dtype=int))
    box = np.array(data.shape) * spacing
    positions = origin + np.concatenate(centres) * spacing
    _logger.debug("found %d excitations above %g", len(positions), threshold)
    return Oscillons(
        positions=positions,
        phases=np.concatenate(phases),
        radii=np.concatenate(radii),
        box=box,
    )


LENGTH_TOLERANCE = 0.3
"""float: Relative tolerance when bonds of an oscillon structure must have equal
lengths (the three arms of a tetramer)."""


def _is_connected(bonded: np.ndarray) -> bool:
    """Whether the bond graph given by a boolean adjacency matrix is connected."""
    from scipy.sparse.csgraph import connected_components

    return connected_components(bonded, directed=False)[0] == 1


def _is_tetramer(sep: np.ndarray, dist: np.ndarray) -> bool:
    """Whether one of four points is surrounded by the others at 120 degrees."""
    for centre in range(4):
        arms = [j for j in range(4) if j != centre]
        lengths = dist[centre, arms]
        if lengths.max() > (1 + LENGTH_TOLERANCE) * lengths.min():
            continue
        theta = np.sort(np.arctan2(sep[centre, arms, 1], sep[centre, arms, 0]))
        gaps = np.diff(np.r_[theta, theta[0] + 2 * np.pi])
        if np.all(np.abs(gaps - 2 * np.pi / 3) <= ANGLE_TOLERANCE):
            return True
    return False


def _unwrap(sep: np.ndarray, bonded: np.ndarray) -> np.ndarray:
    """Positions of a connected structure unwrapped along its bonds.

    Minimum-image vectors are only valid between close points, so each point is placed
    relative to the one it is bonded to in a breadth-first traversal from point 0.
    """
    from scipy.sparse.csgraph import breadth_first_order

    order, predecessors = breadth_first_order(bonded, 0, directed=False)
    positions = np.zeros((len(sep), 2))
    for j in order[1:]:
        i = predecessors[j]
        positions[j] = positions[i] + sep[i, j]
    return positions


def _is_chain(points: np.ndarray, phases: np.ndarray) -> bool:
    """Whether (unwrapped) points lie on a line with alternating phases along it."""
    centred = points - points.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] > np.tan(ANGLE_TOLERANCE) * sv[0]:
        return False
    order = np.argsort(centred @ vt[0])
    return bool(np.all(phases[order][1:] != phases[order][:-1]))


def census(first, second, *, inside: np.ndarray | None = None) -> Oscillons:
    """The oscillons of a period-2 cycle, from two consecutive states.

    Each oscillon peaks in one of the two states: the excitations above the
    background that :func:`~pdegran.analysis.find_oscillons` finds in `first` get
    phase +1, those in `second` phase -1. Craters are not counted: a crater is
    bounded by the emptied state, so it reaches about half the height of a peak and
    may lie below the detection level, while its peak in the other phase does not.
    Nor are rings: the crater phase of an oscillon is often surrounded by a ring
    above the level, an excitation whose centre lies in the crater; only
    excitations that are higher than the background at their centre count.

    Args:
        first (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`): A
            state (a 2-D array has unit spacing, as for ``find_oscillons``)
        second (:class:`~pde.fields.ScalarField` or :class:`~numpy.ndarray`): The
            state one step later
        inside (:class:`~numpy.ndarray`, optional): The container's mask (True =
            inside); the field is analysed in its inscribed window
            (:mod:`~pdegran.analysis.region`)

    Returns:
        :class:`~pdegran.analysis.Oscillons`: positions, phases and radii of both
        states' peaks, whose ``arrangement`` is that of the whole structure
    """
    positions, phases, radii = [], [], []
    for sign, state in ((1, first), (-1, second)):
        found = find_oscillons(state, inside=inside)
        peaks = (found.phases > 0) & _raised_at(state, found.positions, inside)
        positions.append(found.positions[peaks])
        phases.append(np.full(peaks.sum(), sign))
        radii.append(found.radii[peaks])
    return Oscillons(
        positions=np.concatenate(positions),
        phases=np.concatenate(phases),
        radii=np.concatenate(radii),
        box=found.box,
    )


def _raised_at(state, positions: np.ndarray, inside=None) -> np.ndarray:
    """Whether the density at each position (its nearest cell) exceeds the median."""
    data, spacing, origin = _field_data(state, inside)
    cells = np.round((positions - origin) / spacing).astype(int) % data.shape
    return data[cells[:, 0], cells[:, 1]] > np.median(data)


def structure_centre(oscillons: Oscillons) -> np.ndarray:
    """The centre of a structure on the periodic box: the circular mean per axis.

    Args:
        oscillons (:class:`~pdegran.analysis.Oscillons`): At least one oscillon

    Returns:
        :class:`~numpy.ndarray`: (2,) the centre, in the box's coordinates
    """
    if oscillons.count == 0:
        msg = "A structure without oscillons has no centre"
        raise ValueError(msg)
    angle = 2 * np.pi * oscillons.positions / oscillons.box
    mean = np.arctan2(np.sin(angle).mean(axis=0), np.cos(angle).mean(axis=0))
    return np.mod(mean, 2 * np.pi) * oscillons.box / (2 * np.pi)


__all__ = ["Oscillons", "census", "find_oscillons", "structure_centre"]
