"""Initial conditions for localized structures: bumps and craters on a noisy layer.

Each seed follows the protocol of the scenes' initial conditions
(:class:`~pdegran.scenes.NoisyFlat`, :class:`~pdegran.scenes.PatchOf`): an object
with ``make(grid, seed) -> ScalarField``, so it serves as a scene's ``initial`` and as
the start of a trial of the oscillon search (:mod:`pdegran.sweeps.localized`). The
layer under the seed is the paper's: mean density 10 with uniform noise of 1e-3 drawn
from `seed`, so five seeds are five realizations of the same seed.

A period-2 oscillon is a peak in one phase of the cycle and a crater in the other, so
structures of oscillons of opposite phase (dipoles, tetramers) start as peaks and
craters side by side: :class:`Excitations` places Gaussian bumps of either sign at
offsets from the centre of the grid; :class:`RingedBump` is one bump inside the
trough that conservation of mass digs around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pde

from ..core.validation import check_finite_number
from ..initial import initial_state, periodic_distance


def _offsets(grid: pde.CartesianGrid, offsets: np.ndarray) -> np.ndarray:
    """Minimum-image distances of every cell from the grid's centre + each offset."""
    lower = np.array([b[0] for b in grid.axes_bounds])
    lengths = np.array([b[1] - b[0] for b in grid.axes_bounds])
    return periodic_distance(grid, lower + lengths / 2 + offsets)


def _check_layer(mean: float, noise: float) -> None:
    """Check the layer's mean density (> 0) and noise (>= 0, below the mean)."""
    check_finite_number(mean, "mean", minimum=0, strict=True)
    check_finite_number(noise, "noise", minimum=0)
    if noise > mean:
        msg = f"The noise {noise} must not exceed the mean density {mean}"
        raise ValueError(msg)


def _layer(grid: pde.CartesianGrid, mean: float, noise: float, seed: int) -> np.ndarray:
    """The paper's noisy flat layer under a seed."""
    return initial_state(grid, mean=mean, noise=noise, seed=seed).data


@dataclass(frozen=True)
class Excitations:
    """Gaussian bumps (phase +1) and craters (phase -1) on the paper's noisy layer.

    Bump i sits at the grid's centre plus ``offsets[i]`` and adds
    ``phases[i] * amplitude * exp(-r^2 / (2 width^2))``; where craters would make the
    density negative it is cut at zero (an emptied site, as the map makes them).
    :meth:`single`, :meth:`dipole` and :meth:`tetramer` build the usual structures.
    """

    amplitude: float
    """float: height of a bump and depth of a crater"""
    width: float
    """float: standard deviation of each Gaussian, in length units"""
    offsets: tuple[tuple[float, float], ...] = ((0.0, 0.0),)
    """tuple: position of each excitation relative to the grid's centre"""
    phases: tuple[int, ...] = (1,)
    """tuple: +1 (bump) or -1 (crater) for each excitation"""
    mean: float = 10.0
    """float: mean density of the layer"""
    noise: float = 1e-3
    """float: half-width of the uniform noise of the layer"""

    def __post_init__(self) -> None:
        check_finite_number(self.amplitude, "amplitude", minimum=0, strict=True)
        check_finite_number(self.width, "width", minimum=0, strict=True)
        _check_layer(self.mean, self.noise)
        offsets = tuple(
            (float(x), float(y))
            for x, y in np.asarray(self.offsets, float).reshape(-1, 2)
        )
        phases = tuple(int(p) for p in self.phases)
        if not offsets or len(offsets) != len(phases):
            msg = f"Give one phase per offset, not {len(phases)} for {len(offsets)}"
            raise ValueError(msg)
        if any(p not in (1, -1) for p in phases):
            msg = f"phases must be +1 or -1, not {phases}"
            raise ValueError(msg)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "phases", phases)

    @classmethod
    def single(cls, amplitude: float, width: float, **kwargs) -> Excitations:
        """One bump in the centre."""
        return cls(amplitude, width, **kwargs)

    @classmethod
    def dipole(
        cls, amplitude: float, width: float, distance: float, **kwargs
    ) -> Excitations:
        """A bump and a crater `distance` apart along the first axis."""
        half = distance / 2
        return cls(amplitude, width, ((-half, 0.0), (half, 0.0)), (1, -1), **kwargs)

    @classmethod
    def tetramer(
        cls,
        amplitude: float,
        width: float,
        distance: float,
        *,
        centre_phase: int = 1,
        **kwargs,
    ) -> Excitations:
        """One excitation in the centre and three of the other phase around it, at
        `distance` and 120 degrees apart (the experiments' triangular tetramer)."""
        angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
        arms = [(distance * math.cos(a), distance * math.sin(a)) for a in angles]
        phases = (centre_phase, -centre_phase, -centre_phase, -centre_phase)
        return cls(amplitude, width, ((0.0, 0.0), *arms), phases, **kwargs)

    def make(self, grid: pde.CartesianGrid, seed: int) -> pde.ScalarField:
        """The density on `grid` for this seed of the layer's noise."""
        distance = _offsets(grid, np.array(self.offsets))
        shape = np.exp(-(distance**2) / (2 * self.width**2)) @ np.array(self.phases)
        data = _layer(grid, self.mean, self.noise, seed) + self.amplitude * shape
        return pde.ScalarField(grid, np.maximum(data, 0.0), label="density")


@dataclass(frozen=True)
class RingedBump:
    """A Gaussian bump inside a Gaussian ring trough that holds the same mass.

    The trough ``exp(-(r - ring_radius)^2 / (2 width^2))`` is scaled so that it
    removes as much mass as the bump adds (on the grid), the profile of an oscillon
    in its peak phase; the density is cut at zero where the trough would empty it.
    """

    amplitude: float
    """float: height of the bump"""
    width: float
    """float: standard deviation of the bump and width of the trough"""
    ring_radius: float
    """float: radius of the trough"""
    mean: float = 10.0
    """float: mean density of the layer"""
    noise: float = 1e-3
    """float: half-width of the uniform noise of the layer"""

    def __post_init__(self) -> None:
        check_finite_number(self.amplitude, "amplitude", minimum=0, strict=True)
        check_finite_number(self.width, "width", minimum=0, strict=True)
        check_finite_number(self.ring_radius, "ring_radius", minimum=0, strict=True)
        _check_layer(self.mean, self.noise)

    def make(self, grid: pde.CartesianGrid, seed: int) -> pde.ScalarField:
        """The density on `grid` for this seed of the layer's noise."""
        r = periodic_distance(grid)
        bump = np.exp(-(r**2) / (2 * self.width**2))
        ring = np.exp(-((r - self.ring_radius) ** 2) / (2 * self.width**2))
        shape = bump - ring * bump.sum() / ring.sum()
        data = _layer(grid, self.mean, self.noise, seed) + self.amplitude * shape
        return pde.ScalarField(grid, np.maximum(data, 0.0), label="density")
