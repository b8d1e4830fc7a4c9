"""The order-parameter model of Tsimring and Aranson as a py-pde PDE.

A complex amplitude :math:`\\psi` of the subharmonic oscillation of the layer is coupled
to the local mass (layer thickness) :math:`\\rho`,

.. math::
    \\partial_t \\psi &= \\gamma \\psi^* - (1 - i\\omega)\\psi + (1 + ib)\\nabla^2\\psi
        - |\\psi|^2\\psi - \\rho\\psi \\\\
    \\partial_t \\rho &= \\alpha \\nabla\\cdot(\\rho \\nabla|\\psi|^2)
        + \\beta\\nabla^2\\rho

(parametric forcing :math:`\\gamma`, detuning :math:`\\omega`, dispersion b, grains
driven out of strongly oscillating regions with mobility :math:`\\alpha`, mass diffusion
:math:`\\beta`). The layer's surface at even periods of the drive is
:math:`+\\mathrm{Re}\\,\\psi` and at odd periods :math:`-\\mathrm{Re}\\,\\psi`.

Where the form comes from, and what the papers' stored copies confirm of it: the model
notes (``docs/models/order_parameter.md``).

The state is a :class:`~pde.FieldCollection` of three real scalar fields
(Re psi, Im psi, rho), so that the first field is Re psi, the mass is real and the
numba backend sees one float array. Space is discretised on a periodic Cartesian grid:
the 5-point Laplacian for psi and rho, and for the mass flux
:math:`-\\alpha\\rho\\nabla|\\psi|^2 - \\beta\\nabla\\rho` the Scharfetter-Gummel flux
between neighbouring cells, which is exact for the drift-diffusion equilibrium
:math:`\\rho \\propto e^{-\\alpha|\\psi|^2/\\beta}`, keeps rho non-negative (for dt
below the explicit limit) and conserves the mass to round-off, as every face flux
leaves one cell and enters its neighbour. Central differences of the same flux make rho
negative and the run diverge once :math:`\\alpha|\\Delta|\\psi|^2|/\\beta` per cell
exceeds about 2, as in saturated patterns at the mobilities where squares form.

Linear stability of the flat state :math:`\\psi = 0`, :math:`\\rho = \\rho_0`: a mode of
wave number k grows at the rate
:math:`\\sigma = -(1 + \\rho_0 + k^2) + \\sqrt{\\gamma^2 - (\\omega - b k^2)^2}`, so the
threshold is :math:`\\gamma_c^2 = \\min_k (1 + \\rho_0 + k^2)^2 + (\\omega - b k^2)^2`,
at :math:`k^2 = \\max(0, (b\\omega - 1 - \\rho_0) / (1 + b^2))`
(:meth:`OrderParameterPDE.threshold`; on a grid k^2 becomes the eigenvalue of the
5-point Laplacian).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba as nb
import numpy as np
from pde import FieldCollection, PDEBase, ScalarField

from ..core.fourier import wavevectors
from ..core.validation import (
    check_finite_number,
    check_grid,
    check_real_field,
    random_generator,
)
from .base import Onset, PatternModel

if TYPE_CHECKING:
    from collections.abc import Callable

    from pde.backends.base import BackendBase

FIELD_LABELS = ("Re psi", "Im psi", "rho")
"""tuple: labels of the fields of the state, in order"""

SMALL_PECLET = 1e-4
"""float: below this ``|x|`` the Bernoulli function x / (e^x - 1) is taken from its
Taylor series 1 - x/2 + x^2/12, whose error (x^4 / 720) is below round-off there, while
the quotient would lose digits to cancellation"""


# --- the discretised right-hand side: a compiled kernel and its NumPy twin ---------
@nb.njit(cache=True, inline="always")
def _bernoulli(x: float) -> float:
    """B(x) = x / (e^x - 1), the Scharfetter-Gummel weight (B(-x) = B(x) + x)."""
    if abs(x) < SMALL_PECLET:
        return 1.0 - 0.5 * x + x * x / 12.0
    em = math.expm1(-abs(x))  # in (-1, 0): no overflow for large |x|
    return x * (1.0 + em) / -em if x > 0 else x / em


@nb.njit(cache=True)
def evolution_rate_compiled(
    data: np.ndarray,
    out: np.ndarray,
    dx: float,
    gamma: float,
    omega: float,
    b: float,
    alpha: float,
    beta: float,
) -> None:
    """Write the rate of change of (Re psi, Im psi, rho) into `out` (compiled).

    Args:
        data (:class:`~numpy.ndarray`): State of shape (3, nx, ny), periodic
        out (:class:`~numpy.ndarray`): Array of the same shape for the rates
        dx (float): Grid spacing
        gamma, omega, b, alpha, beta (float): The model's parameters (beta > 0)
    """
    nx, ny = data.shape[1], data.shape[2]
    h = 1.0 / (dx * dx)
    drift = alpha / beta
    u, v, rho = data[0], data[1], data[2]
    du, dv, drho = out[0], out[1], out[2]
    drho[:, :] = 0.0
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        for j in range(ny):
            jm = j - 1 if j > 0 else ny - 1
            jp = j + 1 if j < ny - 1 else 0
            uc, vc, rc = u[i, j], v[i, j], rho[i, j]
            lap_u = (u[im, j] + u[ip, j] + u[i, jm] + u[i, jp] - 4.0 * uc) * h
            lap_v = (v[im, j] + v[ip, j] + v[i, jm] + v[i, jp] - 4.0 * vc) * h
            amp2 = uc * uc + vc * vc
            damping = 1.0 + amp2 + rc
            du[i, j] = gamma * uc - damping * uc - omega * vc + lap_u - b * lap_v
            dv[i, j] = -gamma * vc - damping * vc + omega * uc + lap_v + b * lap_u
            # Scharfetter-Gummel flux through the faces to (ip, j) and (i, jp), each
            # computed once and moved from one cell to the other
            for k, m in ((ip, j), (i, jp)):
                peclet = drift * (u[k, m] * u[k, m] + v[k, m] * v[k, m] - amp2)
                weight = _bernoulli(peclet)
                flux = beta * h * (weight * rc - (weight + peclet) * rho[k, m])
                drho[i, j] -= flux
                drho[k, m] += flux


def _bernoulli_numpy(x: np.ndarray) -> np.ndarray:
    """B(x) = x / (e^x - 1) on arrays, with the Taylor series near 0."""
    small = np.abs(x) < SMALL_PECLET
    em = np.expm1(-np.maximum(np.abs(x), SMALL_PECLET))  # in (-1, 0)
    large = np.where(x > 0, x * (1.0 + em) / -em, x / em)
    return np.where(small, 1.0 - 0.5 * x + x * x / 12.0, large)


def mass_rate_numpy(
    rho: np.ndarray, amp2: np.ndarray, dx: float, alpha: float, beta: float
) -> np.ndarray:
    """The discretised mass rate, ``alpha div(rho grad |psi|^2) + beta lap rho``.

    The readable twin of the mass part of :func:`evolution_rate_compiled`.

    Args:
        rho (:class:`~numpy.ndarray`): Mass on a periodic 2-D grid
        amp2 (:class:`~numpy.ndarray`): ``|psi|^2`` on the same grid
        dx (float): Grid spacing
        alpha, beta (float): Mobility and mass diffusivity (beta > 0)

    Returns:
        :class:`~numpy.ndarray`: the rate of change of rho
    """
    rate = np.zeros_like(rho)
    for axis in (0, 1):
        rho_next = np.roll(rho, -1, axis)  # the neighbour across the face at +1/2
        peclet = alpha / beta * (np.roll(amp2, -1, axis) - amp2)
        weight = _bernoulli_numpy(peclet)
        flux = beta / dx**2 * (weight * rho - (weight + peclet) * rho_next)
        rate += (
            np.roll(flux, 1, axis) - flux
        )  # in through the face at -1/2, out at +1/2
    return rate


# --- the model ----------------------------------------------------------------------
class OrderParameterPDE(PatternModel, PDEBase):
    """The order-parameter model of Tsimring and Aranson (see the module docstring).

    Solved by py-pde's own solvers and backends: ``eq.solve(state, t_range, dt=...,
    solver="euler")`` with the numba backend uses the compiled kernel, the numpy backend
    :meth:`evolution_rate`. Explicit schemes are stable for dt below
    :meth:`stable_dt` (the flat state's limit; about dx^2 / (4 (1 + b^2)) for fine
    grids). The mass of rho is conserved to round-off by every py-pde solver, since each
    stage of a step adds rates that sum to zero.
    """

    explicit_time_dependence = False
    growth_kind = "rate"

    def __init__(
        self,
        *,
        gamma: float,
        omega: float,
        b: float = 2.0,
        alpha: float = 0.2,
        beta: float = 0.1,
    ):
        """
        Args:
            gamma (float): Amplitude of the parametric forcing (>= 0)
            omega (float): Detuning of the drive from the subharmonic resonance
            b (float): Dispersion of the waves
            alpha (float): Mobility of the grains driven out of oscillating regions
                (>= 0)
            beta (float): Diffusivity of the mass (> 0)
        """
        super().__init__()
        self.gamma = check_finite_number(gamma, "gamma", minimum=0)
        self.omega = check_finite_number(omega, "omega")
        self.b = check_finite_number(b, "b")
        self.alpha = check_finite_number(alpha, "alpha", minimum=0)
        self.beta = check_finite_number(beta, "beta", minimum=0, strict=True)

    @property
    def parameters(self) -> dict[str, float]:
        """dict: the model's parameters as JSON-native values"""
        names = ("gamma", "omega", "b", "alpha", "beta")
        return {name: getattr(self, name) for name in names}

    def __repr__(self) -> str:
        args = ", ".join(f"{key}={value:g}" for key, value in self.parameters.items())
        return f"{self.__class__.__name__}({args})"

    @property
    def expression(self) -> str:
        """str: the right-hand side of the equations"""
        return (
            "d_t psi = gamma psi* - (1 - i omega) psi + (1 + i b) lap psi "
            "- |psi|^2 psi - rho psi; d_t rho = alpha div(rho grad |psi|^2) "
            "+ beta lap rho"
        )

    # --- state ----------------------------------------------------------------------
    @staticmethod
    def make_state(
        grid,
        *,
        rho0: float,
        noise: float = 1e-2,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
    ) -> FieldCollection:
        """A flat layer of mass rho0 with Gaussian noise in Re psi and Im psi.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            rho0 (float): Mean mass (>= 0)
            noise (float): Standard deviation of Re psi and Im psi
            seed (int, optional): Seed of a new random generator
            rng (:class:`~numpy.random.Generator`, optional): Generator to use instead

        Returns:
            :class:`~pde.FieldCollection`: (Re psi, Im psi, rho)
        """
        check_grid(grid)
        rho0 = check_finite_number(rho0, "rho0", minimum=0)
        noise = check_finite_number(noise, "noise", minimum=0)
        rng = random_generator(seed, rng)
        fields = [
            ScalarField(grid, noise * rng.standard_normal(grid.shape)),
            ScalarField(grid, noise * rng.standard_normal(grid.shape)),
            ScalarField(grid, rho0),
        ]
        return FieldCollection(fields, labels=list(FIELD_LABELS))

    def initial_state(
        self,
        grid,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        rho0: float,
        noise: float = 1e-2,
    ) -> FieldCollection:
        """A flat layer of mass rho0 with Gaussian noise in Re psi and Im psi.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            seed (int, optional): Seed of a new random generator
            rng (:class:`~numpy.random.Generator`, optional): Generator to use instead
            rho0 (float): Mean mass (>= 0)
            noise (float): Standard deviation of Re psi and Im psi

        Returns:
            :class:`~pde.FieldCollection`: (Re psi, Im psi, rho), as
            :meth:`make_state`
        """
        return self.make_state(grid, rho0=rho0, noise=noise, seed=seed, rng=rng)

    def check_state(self, state) -> None:
        """Check that the model can evolve `state`.

        Args:
            state (:class:`~pde.FieldCollection`): (Re psi, Im psi, rho)
        """
        if not isinstance(state, FieldCollection) or len(state) != 3:
            msg = (
                "The order-parameter model's state is a FieldCollection of three "
                "scalar fields (Re psi, Im psi, rho), e.g. from "
                "OrderParameterPDE.make_state"
            )
            raise ValueError(msg)
        if not all(isinstance(field, ScalarField) for field in state):
            msg = "Each field of the state must be a ScalarField"
            raise ValueError(msg)
        check_grid(state.grid)
        data = check_real_field(state.data, "The state")
        if data[2].min() < 0:
            msg = f"rho must not be negative, but its minimum is {data[2].min():g}"
            raise ValueError(msg)

    def solve(self, state, t_range, dt=None, tracker="auto", **kwargs):
        """Solve with py-pde, after checking the state (before any tracker starts).

        Args:
            state (:class:`~pde.FieldCollection`): The initial (Re psi, Im psi, rho)
            t_range (float or tuple): Time range
            dt (float): Time step (see :meth:`stable_dt`)
            tracker: py-pde trackers
            **kwargs: Passed on to :meth:`pde.PDEBase.solve` (solver, backend, ...)

        Returns:
            The final state, as :meth:`pde.PDEBase.solve` returns it
        """
        self.check_state(state)
        return super().solve(state, t_range, dt, tracker, **kwargs)

    # --- right-hand side ------------------------------------------------------------
    def evolution_rate(self, state: FieldCollection, t: float = 0) -> FieldCollection:
        """The rates of change of (Re psi, Im psi, rho), with NumPy.

        Args:
            state (:class:`~pde.FieldCollection`): (Re psi, Im psi, rho)
            t (float): Time (the model is autonomous)

        Returns:
            :class:`~pde.FieldCollection`: the rates, in the same order
        """
        dx = state.grid.discretization[0]  # checked by solve, not in every step
        u, v, rho = state
        lap_u, lap_v = u.laplace("periodic"), v.laplace("periodic")
        amp2 = u * u + v * v
        damping = 1 + amp2 + rho
        du = self.gamma * u - damping * u - self.omega * v + lap_u - self.b * lap_v
        dv = -self.gamma * v - damping * v + self.omega * u + lap_v + self.b * lap_u
        drho = ScalarField(
            state.grid, mass_rate_numpy(rho.data, amp2.data, dx, self.alpha, self.beta)
        )
        return FieldCollection([du, dv, drho], labels=list(FIELD_LABELS))

    def make_evolution_rate(
        self, state: FieldCollection, backend: BackendBase
    ) -> Callable[[np.ndarray, float], np.ndarray]:
        """The compiled right-hand side, for py-pde's numba backend.

        Args:
            state (:class:`~pde.FieldCollection`): An example of the state
            backend (:class:`~pde.backends.base.BackendBase`): py-pde's backend

        Returns:
            Function ``rhs(state_data, t)`` returning the rates
        """
        if backend.name != "numba":
            msg = f"{self.__class__.__name__} has a compiled rate for numba only"
            raise NotImplementedError(msg)
        self.check_state(state)
        dx = state.grid.discretization[0]
        gamma, omega, b = self.gamma, self.omega, self.b
        alpha, beta = self.alpha, self.beta

        def pde_rhs(state_data: np.ndarray, t: float = 0) -> np.ndarray:
            """The rates of change of (Re psi, Im psi, rho)."""
            out = np.empty_like(state_data)
            evolution_rate_compiled(state_data, out, dx, gamma, omega, b, alpha, beta)
            return out

        return pde_rhs

    # --- linear stability of the flat state ----------------------------------------
    def _dispersion(self, k2: np.ndarray, rho0: float) -> np.ndarray:
        """The two eigenvalues of the linearised psi equations at the squared k."""
        root = np.sqrt(
            (self.gamma**2 - (self.omega - self.b * k2) ** 2).astype(complex)
        )
        base = -(1 + rho0 + k2)
        return np.stack([base + root, base - root])

    def threshold(self, rho0: float = 0.0, *, grid=None) -> float:
        """The forcing gamma_c above which the flat state is unstable.

        Args:
            rho0 (float): Mass of the flat state
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the minimum over
                the modes of this grid (with the 5-point Laplacian's eigenvalues)
                instead of over all k

        Returns:
            float: gamma_c = sqrt(min over k of (1 + rho0 + k^2)^2 + (omega - b k^2)^2)
        """
        if grid is None:
            k2 = np.array([self._critical_k2(rho0)])
        else:
            k2 = laplacian_eigenvalues(grid)
        return float(np.sqrt(self._threshold_squared(k2, rho0).min()))

    def linear_growth(self, grid, rho0: float = 0.0) -> np.ndarray:
        """The growth rate of each mode of `grid` (:meth:`growth_rates`)."""
        return self.growth_rates(grid, rho0)

    def flat_onset(self, grid=None, rho0: float = 0.0) -> Onset:
        """The forcing gamma_c above which the flat state is unstable.

        Args:
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the modes of this
                grid (eigenvalues of the 5-point Laplacian); without one, all k
            rho0 (float): Mass of the flat state

        Returns:
            :class:`~pdegran.models.base.Onset`: gamma_c (:meth:`threshold`) and a
            critical mode
        """
        if grid is None:
            k = (self._critical_k2(rho0) ** 0.5, 0.0)
        else:
            k0, k1 = wavevectors(grid.shape, check_grid(grid))
            values = self._threshold_squared(laplacian_eigenvalues(grid), rho0)
            index = np.unravel_index(np.argmin(values), values.shape)
            k = (float(k0[index]), float(k1[index]))
        return Onset("gamma", self.threshold(rho0, grid=grid), k)

    def critical_wavenumber(self, grid=None, rho0: float = 0.0) -> float:
        """The wave number k_c of the first unstable mode (0: uniform oscillation).

        Args:
            grid (:class:`~pde.grids.CartesianGrid`, optional): Take the modes of this
                grid; without one, all k
            rho0 (float): Mass of the flat state
        """
        if isinstance(grid, (int, float)):  # pdegran 0.2: critical_wavenumber(rho0)
            grid, rho0 = None, float(grid)
        return self.flat_onset(grid, rho0).wavenumber

    def _critical_k2(self, rho0: float) -> float:
        """k^2 of the first unstable mode of the plane."""
        return max((self.b * self.omega - 1 - rho0) / (1 + self.b**2), 0.0)

    def _threshold_squared(self, k2: np.ndarray, rho0: float) -> np.ndarray:
        """gamma^2 at which the modes of squared wave number k2 stop decaying."""
        return (1 + rho0 + k2) ** 2 + (self.omega - self.b * k2) ** 2

    def growth_rates(self, grid, rho0: float = 0.0) -> np.ndarray:
        """Growth rate of each mode of `grid` about the flat state (rho = rho0).

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            rho0 (float): Mass of the flat state

        Returns:
            :class:`~numpy.ndarray`: the larger real part of the two eigenvalues of
            each mode, of shape ``grid.shape`` (the modes of :func:`numpy.fft.fft2`)
        """
        return self._dispersion(laplacian_eigenvalues(grid), rho0).real.max(axis=0)

    def stable_dt(self, grid, rho0: float = 0.0, *, scheme: str = "euler") -> float:
        """The largest time step of an explicit scheme for the flat state.

        The decaying modes of the linearisation (psi and rho) must stay bounded,
        :math:`|R(\\lambda\\, dt)| \\le 1` with the scheme's stability function R; modes
        that grow physically are left out. Saturated patterns add damping through
        :math:`|\\psi|^2` and rho and were measured to allow about the same dt
        (docs/models/order_parameter.md).

        Args:
            grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid
            rho0 (float): Mass of the flat state
            scheme (str): "euler" (py-pde's "euler"/"explicit") or "runge-kutta"
                (classical RK4)

        Returns:
            float: the limit on dt
        """
        k2 = laplacian_eigenvalues(grid)
        eigenvalues = np.concatenate(
            [self._dispersion(k2, rho0).ravel(), -self.beta * k2.ravel()]
        )
        decaying = eigenvalues[eigenvalues.real < 0]
        if scheme == "euler":  # |1 + z| <= 1
            return float(np.min(-2 * decaying.real / np.abs(decaying) ** 2))
        if scheme == "runge-kutta":
            return _rk4_limit(decaying)
        msg = f"scheme must be 'euler' or 'runge-kutta', not {scheme!r}"
        raise ValueError(msg)


def laplacian_eigenvalues(grid) -> np.ndarray:
    """-(eigenvalues) of the periodic 5-point Laplacian: the grid's k^2, per fft mode.

    Args:
        grid (:class:`~pde.grids.CartesianGrid`): Periodic 2-D grid

    Returns:
        :class:`~numpy.ndarray`: (4 / dx^2) (sin^2(kx dx / 2) + sin^2(ky dx / 2))
    """
    dx = check_grid(grid)
    k0, k1 = wavevectors(grid.shape, dx)
    return 4 / dx**2 * (np.sin(k0 * dx / 2) ** 2 + np.sin(k1 * dx / 2) ** 2)


def _rk4_limit(eigenvalues: np.ndarray) -> float:
    """The largest dt with ``|R(lambda dt)| <= 1`` for RK4, R(z) = sum z^n / n!,
    n <= 4."""

    def stable(dt: np.ndarray) -> np.ndarray:
        z = eigenvalues * dt
        return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1

    # RK4's region reaches at most |z| = 2.83 (on the imaginary axis); bisect below it
    low, high = 0.0, 3.0 / float(np.abs(eigenvalues).max())
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if stable(middle).all() else (low, middle)
    return low


__all__ = [
    "FIELD_LABELS",
    "OrderParameterPDE",
    "evolution_rate_compiled",
    "laplacian_eigenvalues",
    "mass_rate_numpy",
]
