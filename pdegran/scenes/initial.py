"""Initial conditions of scenes, each an object with ``make(grid, seed) -> state``.

A scene's ``initial`` builds its state from the scene's grid and seed (the
order-parameter model's also take the scene's mass, ``make(grid, seed, rho0=...)``).
The flat layers, bumps and patches of the Ko-Jeong-Moon map, the seeds of localized
structures (peaks and craters for dipoles and tetramers, a ringed bump) and the
amplitude states of the order-parameter model are here; they draw their fields from
:mod:`pdegran.initial` and the models' own ``initial_state``. :class:`FinalStateOf`
and :class:`PatchOf` start from what another scene ends with.

A period-2 oscillon is a peak in one phase of the cycle and a crater in the other, so
structures of oscillons of opposite phase (dipoles, tetramers) start as peaks and
craters side by side: :class:`Excitations` places Gaussian bumps of either sign at
offsets from the centre of the grid; :class:`RingedBump` is one bump inside the
trough that conservation of mass digs around it. The layer under a seed is the
paper's: mean density 10 with uniform noise of 1e-3 drawn from `seed`, so five seeds
are five realizations of the same structure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pde

from .. import paper
from ..core.validation import check_finite_number, check_integer
from ..initial import cut_patch, gaussian_bump, initial_state, periodic_distance
from ..models.order_parameter import OrderParameterPDE
from .registry import get_scene

if TYPE_CHECKING:
    from pde import FieldCollection, ScalarField

    from .base import SceneBase


@dataclass(frozen=True)
class NoisyFlat:
    """The paper's initial condition: flat with uniform noise in [-noise, noise]."""

    mean: float = paper.MEAN_DENSITY
    """float: mean density sigma_0"""
    noise: float = paper.NOISE
    """float: half-width of the uniform deviations"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        return initial_state(grid, mean=self.mean, noise=self.noise, seed=seed)


@dataclass(frozen=True)
class GaussianBump:
    """A flat layer with a Gaussian bump in the middle, as
    :func:`~pdegran.gaussian_bump` makes it."""

    amplitude: float
    """float: height of the bump above the mean"""
    width: float
    """float: standard deviation of the Gaussian, in length units"""
    mean: float = paper.MEAN_DENSITY
    """float: value far from the bump"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The field on `grid` (the seed is not used)."""
        return gaussian_bump(
            grid, amplitude=self.amplitude, width=self.width, mean=self.mean
        )


@dataclass(frozen=True)
class FinalStateOf:
    """The final state of another scene, run on the same grid with the same seed.

    A scene that starts from it continues the source's condition cycle when the
    source runs an even number of steps (both start with ``conditions[0]``).
    """

    source: str | SceneBase
    """str or :class:`SceneBase`: the scene to run, or the name of a registered one"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        source = self.source
        if isinstance(source, str):
            source = get_scene(source)
        steps = source.steps if self.steps is None else self.steps
        return source.solve(source.prepare(source.initial.make(grid, seed)), steps)


def _check_axis(axis: int) -> None:
    """Refuse an axis of a 2-D grid other than 0 or 1."""
    if isinstance(axis, bool) or axis not in (0, 1):
        msg = f"axis must be 0 or 1, not {axis!r}"
        raise ValueError(msg)


@dataclass(frozen=True)
class PlaneWave:
    """Straight stripes or squares on the paper's noisy layer: a cosine along one
    axis, or one along each of two.

    Seeding a stripe-forming condition with a cosine along one axis gives straight
    stripes at a chosen wavelength, where noise gives a labyrinth; cosines along
    both axes (``axis=(0, 1)``) seed a square lattice the same way. Each cosine has
    an integer number of wavelengths across the box, so the mass is the layer's.
    """

    amplitude: float
    """float: amplitude of each cosine"""
    wavelengths: int
    """int: how many wavelengths fit across the box along each of `axis`"""
    axis: int | tuple[int, ...] = 0
    """int or tuple: the axis along which the density varies (stripes run along the
    other), or the axes (0, 1): a square lattice"""
    mean: float = paper.MEAN_DENSITY
    """float: mean density sigma_0"""
    noise: float = paper.NOISE
    """float: half-width of the uniform deviations"""

    def __post_init__(self) -> None:
        if isinstance(self.axis, tuple | list):  # both axes, in either order
            axes = tuple(self.axis)
            if (
                len(axes) != 2
                or any(isinstance(a, bool) for a in axes)
                or set(axes) != {0, 1}
            ):
                msg = f"axis must be 0, 1 or (0, 1), not {self.axis!r}"
                raise ValueError(msg)
            object.__setattr__(self, "axis", tuple(int(a) for a in axes))
        else:
            _check_axis(self.axis)
            object.__setattr__(self, "axis", int(self.axis))
        check_finite_number(self.amplitude, "amplitude", minimum=0)
        wavelengths = check_integer(self.wavelengths, "wavelengths", minimum=1)
        object.__setattr__(self, "wavelengths", wavelengths)
        _check_layer(self.mean, self.noise)

    @property
    def axes(self) -> tuple[int, ...]:
        """tuple: the axes along which the density varies"""
        return (self.axis,) if isinstance(self.axis, int) else self.axis

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        data = _layer(grid, self.mean, self.noise, seed)
        for axis in self.axes:
            low, high = grid.axes_bounds[axis]
            x = grid.cell_coords[..., axis] - low
            phase = 2 * np.pi * self.wavelengths * x / (high - low)
            data = data + self.amplitude * np.cos(phase)
        return pde.ScalarField(grid, data, label="density")


@dataclass(frozen=True)
class KinkOf:
    """Two domains of another scene's pattern in opposite phase: two straight kinks.

    The source runs on the same grid with the same seed for `steps` collisions, and
    one more. The half of the box below the middle of `axis` takes the state after
    `steps`, the other half the state one collision later, which an f/2 pattern
    shows in the opposite phase: the domains meet at two fronts of constant
    coordinate along `axis`, in the middle and at the box's edge (periodic). Where the
    source's stripes run across the fronts, the domains' stripes are shifted by half a
    wavelength against each other. Both halves have the mean of the pattern, so mass
    is what the source's was.
    """

    source: str | SceneBase
    """str or :class:`SceneBase`: the scene whose pattern forms the domains"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""
    axis: int = 0
    """int: the axis the fronts cross"""

    def __post_init__(self) -> None:
        _check_axis(self.axis)

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        source = get_scene(self.source) if isinstance(self.source, str) else self.source
        steps = source.steps if self.steps is None else self.steps
        state = FinalStateOf(source, steps).make(grid, seed)
        later = source.make_equation().solve(
            state.copy(), (steps, steps + 1), tracker=None, **source.solve_arguments()
        )
        low, high = grid.axes_bounds[self.axis]
        lower = grid.cell_coords[..., self.axis] < (low + high) / 2
        data = np.where(lower, state.data, later.data)
        return pde.ScalarField(grid, data, label="density", dtype=state.dtype)


@dataclass(frozen=True)
class PatchOf:
    """A patch cut from the pattern of another scene, on a flat background.

    The source scene runs on the same grid with the same seed; the patch is cut with a
    Gaussian window of standard deviation `width` around the source's highest density
    (``center="peak"``) or its lowest (``center="cell"``), on the pattern's mean.
    """

    source: str | SceneBase
    """str or :class:`SceneBase`: the scene whose pattern is cut, or its name"""
    width: float
    """float: standard deviation of the Gaussian window, in length units"""
    steps: int | None = None
    """int: steps of the source run; the source scene's own by default"""
    center: str = "peak"
    """str: "peak" centres the patch on the highest density, "cell" on the lowest"""

    def __post_init__(self) -> None:
        if self.center not in {"peak", "cell"}:
            msg = f"center must be 'peak' or 'cell', not {self.center!r}"
            raise ValueError(msg)

    def make(self, grid: pde.CartesianGrid, seed: int) -> ScalarField:
        """The density on `grid` for this seed."""
        pattern = FinalStateOf(self.source, self.steps).make(grid, seed)
        pick = np.argmax if self.center == "peak" else np.argmin
        index = np.unravel_index(pick(pattern.data), pattern.data.shape)
        return cut_patch(pattern, width=self.width, center=grid.cell_coords[index])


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
    mean: float = paper.MEAN_DENSITY
    """float: mean density of the layer"""
    noise: float = paper.NOISE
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
    mean: float = paper.MEAN_DENSITY
    """float: mean density of the layer"""
    noise: float = paper.NOISE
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


@dataclass(frozen=True)
class NoisyAmplitude:
    """A flat layer of mass rho0 with Gaussian noise in Re psi and Im psi."""

    noise: float = 1e-2
    """float: standard deviation of Re psi and Im psi"""

    def make(self, grid, seed: int, *, rho0: float) -> FieldCollection:
        """The state (Re psi, Im psi, rho) on `grid` for this seed."""
        return OrderParameterPDE.make_state(
            grid, rho0=rho0, noise=self.noise, seed=seed
        )


@dataclass(frozen=True)
class AmplitudeBump:
    """A Gaussian bump of Re psi in the middle of a flat layer of mass rho0."""

    amplitude: float
    """float: height of the bump of Re psi"""
    width: float
    """float: standard deviation of the Gaussian, in length units"""

    def make(self, grid, seed: int, *, rho0: float) -> FieldCollection:
        """The state (Re psi, Im psi, rho) on `grid` (the seed is not used)."""
        state = OrderParameterPDE.make_state(grid, rho0=rho0, noise=0.0)
        middle = np.array([(low + high) / 2 for low, high in grid.axes_bounds])
        r2 = ((grid.cell_coords - middle) ** 2).sum(axis=-1)
        state[0].data[...] = self.amplitude * np.exp(-r2 / (2 * self.width**2))
        return state


__all__ = [
    "AmplitudeBump",
    "Excitations",
    "FinalStateOf",
    "GaussianBump",
    "KinkOf",
    "NoisyAmplitude",
    "NoisyFlat",
    "PatchOf",
    "PlaneWave",
    "RingedBump",
]
