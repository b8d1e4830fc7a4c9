"""The continuum coupled map of Venkataramani and Ott as a py-pde map model.

A field :math:`\\xi_n(\\vec r)` on a periodic plane maps from one plate collision to the
next by a local map with period doubling, followed by a spatial coupling through a
Fourier-space filter with a preferred wave number,

.. math::
    \\xi_{n+1} = \\mathcal F^{-1}\\left[ f(k)\\, \\mathcal F[M_r(\\xi_n)] \\right],
    \\qquad M_r(\\xi) = r\\, \\xi\\, e^{-(\\xi - 1)^2 / 2},
    \\qquad f(k) = \\left(1 + \\frac{\\beta k^2}{2}\\right) e^{-k^2 / 2}.

Lengths are in units of the filter's width (the 1 in k^2 / 2). Where the form comes
from, and what the papers' stored copies confirm of it: the model notes
(``docs/models/coupled_map.md``).

Linear stability of the flat state (derived here, tested in the test suite): for r > 1
the local map has the fixed point :math:`\\xi^* = 1 + \\sqrt{2 \\ln r}` with slope
:math:`M_r'(\\xi^*) = 1 - \\xi^*(\\xi^* - 1)`, and a mode of wave number k is multiplied
by :math:`\\mu(k) = f(k) M_r'(\\xi^*)` per step. f peaks at
:math:`k^2 = 2(\\beta - 1)/\\beta` with
:math:`f_{max} = \\beta e^{-(\\beta - 1)/\\beta}` for :math:`\\beta > 1`, so the flat
state loses stability to a period-2 pattern (:math:`\\mu < -1`) where
:math:`\\xi^*(\\xi^* - 1) = 1 + 1/f_{max}`
(:func:`period_doubling_onset`: r_c = 1.556 at beta = 2, 1.416 at beta = 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..core.fourier import wavenumbers_squared, wavevectors
from ..core.validation import check_grid, check_real_field
from ..initial import noisy_flat
from .base import MapCondition, MapPDE, Onset
from .spectral import SpectralFilter

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from pde import CartesianGrid, ScalarField


def local_map(xi: np.ndarray, r: float) -> np.ndarray:
    """The local map :math:`M_r(\\xi) = r \\xi e^{-(\\xi - 1)^2 / 2}`.

    Args:
        xi (:class:`~numpy.ndarray`): The field
        r (float): Height of the map, its bifurcation parameter

    Returns:
        :class:`~numpy.ndarray`: M_r(xi), of the shape of `xi`
    """
    return r * xi * np.exp(-0.5 * (xi - 1.0) ** 2)


def coupling_filter(k2: np.ndarray, beta: float) -> np.ndarray:
    """The spatial filter :math:`f(k) = (1 + \\beta k^2 / 2) e^{-k^2 / 2}`.

    Args:
        k2 (:class:`~numpy.ndarray`): Squared wave numbers
        beta (float): Weight of the k^2 term; the peak leaves k = 0 for beta > 1

    Returns:
        :class:`~numpy.ndarray`: f, with f(0) = 1 (the filter keeps the mean)
    """
    # beta times the bounded k^2 e^{-k^2/2} (at most 2/e), not (1 + beta k^2 / 2)
    # times e^{-k^2/2}: finite for every finite beta, where that product overflows
    decay = np.exp(-0.5 * k2)
    return decay + 0.5 * beta * (k2 * decay)


def flat_state(r: float) -> float:
    """The stable uniform fixed point of the local map: 1 + sqrt(2 ln r), or 0."""
    return 1.0 + math.sqrt(2.0 * math.log(r)) if r >= 1 else 0.0


def flat_slope(r: float) -> float:
    """The slope M_r'(xi*) of the local map at :func:`flat_state`."""
    xi = flat_state(r)
    return r * math.exp(-0.5 * (xi - 1.0) ** 2) * (1.0 - xi * (xi - 1.0))


def filter_peak(beta: float) -> tuple[float, float]:
    """Where the filter is largest: (k^2 of the peak, f at the peak)."""
    if beta <= 1:
        return 0.0, 1.0
    return 2.0 * (beta - 1.0) / beta, beta * math.exp(-(beta - 1.0) / beta)


def period_doubling_onset(beta: float) -> float:
    """The r at which the flat state becomes unstable to a period-2 pattern.

    At onset the most amplified mode has multiplier -1:
    :math:`f_{max} (\\xi^*(\\xi^* - 1) - 1) = 1`, with s = xi* - 1 = sqrt(2 ln r).

    Args:
        beta (float): The filter's parameter

    Returns:
        float: r_c (for beta <= 1 the uniform mode doubles first, at r = e^(1/2))
    """
    return _doubling_onset(filter_peak(beta)[1])


def _doubling_onset(f_max: float) -> float:
    """r_c at which f_max (xi*(xi* - 1) - 1) = 1, with s = xi* - 1 = sqrt(2 ln r)."""
    s = (-1.0 + math.sqrt(5.0 + 4.0 / f_max)) / 2.0  # s (s + 1) = 1 + 1 / f_max
    return math.exp(0.5 * s * s)


@dataclass(frozen=True)
class CoupledMapCondition(MapCondition):
    """Parameters of one step of the continuum coupled map.

    Alternating or cycling conditions apply ``conditions[n % m]`` in the step from
    t = n, as for :class:`~pdegran.GranularPDE`. A `beta` left at None is the model's.
    """

    r: float
    """float: height of the local map, the driving strength (> 0)"""
    beta: float | None = None
    """float: weight of the k^2 term of the filter (>= 0)"""

    bounds: ClassVar[dict[str, dict[str, Any]]] = {
        "r": {"minimum": 0.0, "strict": True},
        "beta": {"minimum": 0.0},
    }


class CoupledMapPDE(MapPDE):
    """The continuum coupled map of Venkataramani and Ott (see the module docstring).

    Time counts plate collisions: the step from t = n to n + 1 applies
    ``conditions[n % len(conditions)]``. The state is a real field on a periodic 2-D
    grid with equal spacings, in units of the filter's width. The filter keeps the mean
    of M_r(xi), so the mean of xi follows the local map; nothing is conserved.
    """

    condition_class = CoupledMapCondition

    def __init__(
        self,
        *,
        r: float | None = None,
        conditions: Sequence[CoupledMapCondition] | None = None,
        beta: float = 2.0,
    ):
        """
        Args:
            r (float): Height of the local map of a single condition
            conditions (sequence of :class:`CoupledMapCondition`): Conditions applied
                in turn, instead of `r`
            beta (float): Weight of the filter's k^2 term, for conditions without one
        """
        if (r is None) == (conditions is None):
            msg = "Give either r or a list of conditions"
            raise ValueError(msg)
        if conditions is None:
            conditions = [CoupledMapCondition(r=r)]
        self.beta = CoupledMapCondition(r=1.0, beta=beta).beta  # checked like a field
        super().__init__(conditions, defaults={"beta": self.beta})

    @property
    def parameters(self) -> dict[str, Any]:
        """dict: the model's parameters as JSON-native values"""
        return {
            "conditions": [cond.to_dict() for cond in self.conditions],
            "beta": self.beta,
        }

    def __repr__(self) -> str:
        name = self.__class__.__name__
        if len(self.conditions) == 1 and self.conditions[0].beta == self.beta:
            return f"{name}(r={self.conditions[0].r:g}, beta={self.beta:g})"
        items = ", ".join(
            f"CoupledMapCondition(r={cond.r:g}, beta={cond.beta:g})"
            for cond in self.conditions
        )
        return f"{name}(conditions=[{items}], beta={self.beta:g})"

    def check_state(self, state: ScalarField) -> None:
        """Check that `state` is a finite real field on a periodic 2-D grid.

        Args:
            state (:class:`~pde.fields.ScalarField`): The field xi
        """
        check_grid(state.grid)
        check_real_field(state.data, "The coupled map's field")

    def initial_state(
        self,
        grid: CartesianGrid,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        mean: float | None = None,
        noise: float = 1e-3,
    ) -> ScalarField:
        """The flat state with uniform noise in [-noise, noise].

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            seed (int, optional): Seed of a new random generator
            rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
            mean (float, optional): The mean; by default the stable fixed point
                :func:`flat_state` of the first condition's r (a mean away from it
                excites the uniform mode)
            noise (float): Half-width of the uniform deviations

        Returns:
            :class:`~pde.fields.ScalarField`: the field xi
        """
        if mean is None:
            mean = flat_state(self.conditions[0].r)
        return noisy_flat(grid, mean=mean, noise=noise, seed=seed, rng=rng, label="xi")

    def linear_growth(self, grid: CartesianGrid) -> np.ndarray:
        """The factor by which one cycle multiplies each mode about the flat state.

        A mode of wave number k is multiplied by :math:`\\mu(k) = f(k) M_r'(\\xi^*)`
        per step; several conditions must share r (so that they share the flat state
        :math:`\\xi^*`), and their factors multiply.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid

        Returns:
            :class:`~numpy.ndarray`: mu of every mode of :func:`numpy.fft.fft2`
        """
        r = self._common("r")
        k2 = wavenumbers_squared(grid.shape, check_grid(grid), real=False)
        factor = np.ones(grid.shape)
        for cond in self.conditions:
            factor = factor * coupling_filter(k2, cond.beta) * flat_slope(r)
        return factor

    def flat_onset(self, grid: CartesianGrid | None = None) -> Onset:
        """The r above which the flat state is unstable to a period-2 pattern.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the modes of this
                grid; without one, the continuum (:func:`period_doubling_onset`)

        Returns:
            :class:`~pdegran.models.base.Onset`: r_c and the mode where f is largest
        """
        beta = self._common("beta")
        if grid is None:
            k2_peak = filter_peak(beta)[0]
            return Onset("r", period_doubling_onset(beta), (math.sqrt(k2_peak), 0.0))
        k0, k1 = wavevectors(grid.shape, check_grid(grid))
        f = coupling_filter(k0**2 + k1**2, beta)
        index = np.unravel_index(np.argmax(f), f.shape)
        onset = _doubling_onset(float(f[index]))
        return Onset("r", onset, (float(k0[index]), float(k1[index])))

    def _common(self, name: str) -> float:
        """The value of a condition field that every condition must share."""
        values = {getattr(cond, name) for cond in self.conditions}
        if len(values) > 1:
            msg = f"The flat state's stability needs conditions with the same {name}"
            raise ValueError(msg)
        return values.pop()

    def make_steps(self, state: ScalarField) -> list[Callable[[np.ndarray], None]]:
        """One step per condition: the local map, then the filter, in place.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the field

        Returns:
            list: functions ``step(data)`` advancing the data by one collision
        """
        self.check_state(state)
        dx = state.grid.discretization[0]
        shape = state.grid.shape

        def make_step(cond: CoupledMapCondition) -> Callable[[np.ndarray], None]:
            couple = SpectralFilter(
                shape, dx, lambda k2: coupling_filter(k2, cond.beta)
            )

            def step(data: np.ndarray) -> None:
                couple(local_map(data, cond.r), out=data)

            return step

        return [make_step(cond) for cond in self.conditions]

    def multipliers(self, state: ScalarField) -> np.ndarray:
        """Growth factor per step of each mode of the real FFT (pdegran 0.2's name).

        :meth:`linear_growth` gives the same on the full FFT layout, for cycles too.

        Args:
            state (:class:`~pde.fields.ScalarField`): An example of the field (its
                grid sets the modes)

        Returns:
            :class:`~numpy.ndarray`: mu(k) = f(k) M_r'(xi*) on the modes of
            :func:`scipy.fft.rfft2`; the flat state is linearly stable when all
            ``abs(mu) < 1``
        """
        if len(self.conditions) != 1:
            msg = "The multipliers of the flat state are defined for one condition"
            raise ValueError(msg)
        cond = self.conditions[0]
        k2 = wavenumbers_squared(state.grid.shape, check_grid(state.grid))
        return coupling_filter(k2, cond.beta) * flat_slope(cond.r)


__all__ = [
    "CoupledMapCondition",
    "CoupledMapPDE",
    "coupling_filter",
    "filter_peak",
    "flat_slope",
    "flat_state",
    "local_map",
    "period_doubling_onset",
]
