"""The measurements of the speed-accuracy study: one function per point, run on Dask.

Every point is a plain function of plain values (dicts, ints, strings), so that Dask
workers import it from this module (``run.py`` imports it by name: the workers it
starts inherit its path; workers started elsewhere need this folder on theirs).
Models are kept per worker process (:func:`model`): py-pde's time steppers compile
once per grid and substep count (10-25 s), and the points of one choice share that.

The grids all cover the same periodic box [0, L)^2 with their points at ``i * dx``
(py-pde's cells are centred there when the box is shifted by dx / 2), so a coarse
grid's points are points of every finer grid and fields compare point by point.

In a :class:`Domain` with walls or a container the grids cover [0, L]^2 (the walls at
0 and L, the circular cell centred at L / 2 with radius L / 2 on every grid), with
cells centred at ``(i + 1/2) dx``: a coarse cell's centre is the common corner of the
four central cells of its block on a finer grid (an even number of them per side), and
fields compare there (:meth:`Domain.coarsen`), inside the container only.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pde

import pdegran
from pdegran.analysis import classify, dominant_wavelength
from pdegran.core.validation import (
    WALLS,
    check_container,
    check_container_spec,
    check_walls,
)
from pdegran.models.granular import flat_growth_factors, flat_onset
from pdegran.models.granular.stability import disc_transform
from pdegran.sweeps import SweepSpec, run_point

LENGTH = 128.0
"""float: side L of the periodic box"""
SIZES = (64, 128, 256, 512)
"""tuple: grid points per side (dx = 2, 1, 0.5, 0.25)"""
RADIUS, DIFFUSION, C = 6.0, 3.65, 0.7
"""float: the paper's R, D t_d and c"""
PATTERNS = {"squares": (3.0, -3.0), "stripes": (11.0, 3.0)}
"""dict: (alpha, epsilon) of the paper's Fig. 2"""

FIELD_MODES = ((3, 5, 0.4), (-7, 4, 1.9), (9, 2, 4.1), (1, -8, 5.3))
"""tuple: (m, n, phase) of the cosines of the smooth initial condition of the field
observable, wave vector 2 pi (m, n) / L (wavelengths 14 to 22)"""
FIELD_AMPLITUDE = 0.5
"""float: amplitude of each cosine (on the mean density 10)"""
FIELD_STEPS = 10
"""int: map steps of the field observable"""

NOISE_RMS = 0.01
"""float: root-mean-square of the smooth random start of the saturated patterns"""
NOISE_SHORTEST = 8.0
"""float: its shortest wavelength (4 points at dx = 2)"""
SATURATED_STEPS = 150
"""int: map steps to the saturated pattern (an even number: the same phase)"""

ONSET_STEPS = 300
"""int: step cap of an onset point (the paper's protocol, as the sweeps')"""
ONSET_RTOL = 0.01
"""float: an onset is bisected until its bracket is narrower than this fraction"""
ONSET_RTOL_LINEAR = 1e-3
"""float: the same at epsilon = 0, where the linearised map predicts the onset: a
bracket ten times narrower than the changes with dx tests that prediction"""
ONSET_GUESS = 0.4
"""float: where the bracket of the coarsest grid starts at epsilon != 0"""


@dataclass(frozen=True)
class Choice:
    """One way to compute the map: disc, diffusion method and substeps, precision."""

    disc: str = "lattice"
    method: str = "spectral"
    steps: int | None = None
    dtype: str = "float64"

    @property
    def label(self) -> str:
        """str: e.g. ``lattice spectral float64`` or ``lattice euler(60) float64``"""
        method = self.method if self.steps is None else f"{self.method}({self.steps})"
        return f"{self.disc} {method} {self.dtype}"

    @property
    def curve(self) -> str:
        """str: the curve of a chart the choice belongs to (substeps left out)"""
        return f"{self.disc} {self.method} {self.dtype}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Domain:
    """Where every point of a study is computed: the grid's walls and a container."""

    walls: str = "periodic"
    """str: "periodic", "box" or "channel" (:data:`pdegran.core.validation.WALLS`)"""
    container: str | None = None
    """str: the model's container ("circle") or None"""

    def __post_init__(self):
        check_walls(self.walls)
        check_container_spec(self.container)

    @property
    def periodic(self) -> bool:
        """bool: the periodic box without a container (the points at ``i * dx``)"""
        return self.walls == "periodic" and self.container is None

    @property
    def name(self) -> str:
        """str: e.g. ``periodic``, ``box``, ``circle`` (a circle in a box)"""
        if self.container is None:
            return self.walls
        return (
            self.container if self.walls == "box" else f"{self.walls}-{self.container}"
        )

    @property
    def exact(self) -> str:
        """str: the exact second stage (the continuum's, or the container's)"""
        return "spectral" if self.container is None else "container-exact"

    @property
    def stencil_exact(self) -> str:
        """str: the 5-point Laplacian applied exactly (the steppers' reference)"""
        return "spectral-fd" if self.container is None else "container-exact"

    @property
    def steppers(self) -> tuple[str, ...]:
        """tuple: the time steppers the domain admits"""
        if self.container is None:
            return ("euler", "runge-kutta", "implicit", "crank-nicolson")
        return ("container-explicit",)

    @property
    def reference(self) -> Choice:
        """Choice: the continuum reference (on the finest grid)"""
        return Choice(disc="area", method=self.exact)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def grid(self, size: int) -> pde.CartesianGrid:
        """The square of side L on `size` points per side."""
        if self.periodic:
            dx = LENGTH / size
            bounds = [-dx / 2, LENGTH - dx / 2]
            return pde.CartesianGrid([bounds, bounds], size, periodic=True)
        periodic = list(WALLS[self.walls])
        return pde.CartesianGrid([[0, LENGTH], [0, LENGTH]], size, periodic=periodic)

    def inside(self, size: int) -> np.ndarray | None:
        """The container's mask on the grid of `size` (None without one)."""
        return check_container(self.container, self.grid(size))

    def coarsen(self, data: np.ndarray, size: int) -> np.ndarray:
        """Finer `data` at the points of the grid of `size`.

        Periodic: the points themselves; else each coarse cell's centre: the finer
        cell there, or the mean of the four around it (second order in the finer dx).
        """
        stride = data.shape[0] // size
        if self.periodic or stride == 1:
            return data[::stride, ::stride]
        half = stride // 2
        if stride % 2:  # a finer cell is centred there
            return data[half::stride, half::stride]
        blocks = [
            data[i::stride, j::stride]
            for i in (half - 1, half)
            for j in (half - 1, half)
        ]
        return sum(blocks) / 4

    def compared(self, size: int, finest: int) -> np.ndarray | None:
        """Where a field of `size` is compared with one of `finest`: the cells inside
        whose four finer cells are inside too (None: everywhere)."""
        inside = self.inside(size)
        if inside is None:
            return None
        fine = self.inside(finest).astype(float)
        return inside & (self.coarsen(fine, size) == 1)


PERIODIC = Domain()
"""Domain: the periodic box (the study's default)"""


def _restricted(
    grid: pde.CartesianGrid, data: np.ndarray, domain: Domain, dtype: str
) -> pde.ScalarField:
    """The density `data` with no grains outside the container."""
    inside = domain.inside(grid.shape[0])
    if inside is not None:
        data = np.where(inside, data, 0.0)
    return pde.ScalarField(grid, data, label="density", dtype=dtype)


def mode_field(
    size: int, dtype: str = "float64", domain: Domain = PERIODIC
) -> pde.ScalarField:
    """The smooth initial condition of the field observable: a few cosines."""
    grid = domain.grid(size)
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    data = np.full(grid.shape, 10.0)
    for m, n, phase in FIELD_MODES:
        data += FIELD_AMPLITUDE * np.cos(2 * np.pi * (m * x + n * y) / LENGTH + phase)
    return _restricted(grid, data, domain, dtype)


def smooth_noise(
    size: int, seed: int, dtype: str = "float64", domain: Domain = PERIODIC
) -> pde.ScalarField:
    """Random Fourier modes of wavelength >= NOISE_SHORTEST: the same at every dx
    (evaluated at the cells' centres, ``i * dx`` or ``(i + 1/2) dx``)."""
    top = math.floor(LENGTH / NOISE_SHORTEST)
    m = np.arange(-top, top + 1)
    mm, nn = np.meshgrid(m, m, indexing="ij")
    keep = (mm**2 + nn**2 <= top**2) & ((mm != 0) | (nn != 0))
    rng = np.random.default_rng(seed)
    coef = np.where(
        keep, rng.normal(size=keep.shape) + 1j * rng.normal(size=keep.shape), 0
    )
    coef *= NOISE_RMS / np.sqrt(np.sum(np.abs(coef) ** 2) / 2)  # rms of the real part
    centres = np.arange(size) + (0 if domain.periodic else 0.5)  # in units of dx
    phase = np.exp(2j * np.pi * np.outer(centres, m) / size)  # x / L = i / N
    data = 10.0 + (phase @ coef @ phase.T).real
    return _restricted(domain.grid(size), data, domain, dtype)


@functools.lru_cache(maxsize=6)
def model(choice: Choice, domain: Domain = PERIODIC) -> pdegran.GranularPDE:
    """Both patterns' conditions in one model, so that they share one diffusion stage.

    ``make_steps(state)[0]`` is a step of squares, ``[1]`` one of stripes.
    """
    conditions = [pdegran.Condition(alpha=a, epsilon=e) for a, e in PATTERNS.values()]
    return pdegran.GranularPDE(
        conditions=conditions,
        radius=RADIUS,
        diffusion=DIFFUSION,
        c=C,
        disc=choice.disc,
        diffusion_method=choice.method,
        diffusion_steps=choice.steps,
        container=domain.container,
    )


def run_steps(
    choice: Choice,
    pattern: str,
    state: pde.ScalarField,
    count: int,
    domain: Domain = PERIODIC,
) -> tuple[np.ndarray, list[float], float]:
    """`count` steps of `pattern` from `state`: final data, CPU seconds per step,
    Case-2 fraction of the last step (of the sites inside)."""
    eq = model(choice, domain)
    step = eq.make_steps(state)[list(PATTERNS).index(pattern)]
    data = state.data.copy()
    times, case2 = [], 0
    for _ in range(count):
        start = time.thread_time()
        case2 = step(data)
        times.append(time.thread_time() - start)
    return data, times, eq.step_info(case2, state)["case2_fraction"]


def _failure(err: Exception) -> str:
    """The first line of a method's refusal or failure, for the record."""
    return f"{type(err).__name__}: {str(err).splitlines()[0]}"


def field_point(
    pattern: str, size: int, choice: dict, domain: dict | None = None
) -> dict[str, Any]:
    """The field after FIELD_STEPS steps from :func:`mode_field`, and the cost.

    Returns:
        dict: ``{"record": ..., "data": final density or None}``
    """
    choice, domain = Choice(**choice), Domain(**(domain or {}))
    record = _base(pattern, size, choice, domain) | {"map_steps": FIELD_STEPS}
    start = mode_field(size, choice.dtype, domain)
    try:
        data, times, _ = run_steps(choice, pattern, start, FIELD_STEPS, domain)
    except (ValueError, pdegran.MapStepError) as err:  # refused, or failed in a step
        return {"record": record | {"status": _failure(err)}, "data": None}
    record |= {"status": "ok", "cost": float(np.median(times))}
    return {"record": record, "data": data}


def saturated_point(
    pattern: str, size: int, choice: dict, seed: int, domain: dict | None = None
) -> dict[str, Any]:
    """Wavelength, peak density and Case-2 fraction after SATURATED_STEPS steps
    (in a container: the wavelength and kind in its inscribed window, the peak and
    the Case-2 fraction over the cells inside)."""
    choice, domain = Choice(**choice), Domain(**(domain or {}))
    record = _base(pattern, size, choice, domain)
    record |= {"seed": seed, "map_steps": SATURATED_STEPS}
    start = smooth_noise(size, seed, choice.dtype, domain)
    try:
        data, times, case2 = run_steps(choice, pattern, start, SATURATED_STEPS, domain)
    except (ValueError, pdegran.MapStepError) as err:
        return {"record": record | {"status": _failure(err)}}
    final = pde.ScalarField(start.grid, data.astype(float))
    inside = domain.inside(size)
    record |= {
        "status": "ok",
        "cost": float(np.median(times)),
        "wavelength": float(dominant_wavelength(final, inside=inside)),
        "peak": float(data.max()),
        "case2": float(case2),
        "kind": classify(final, inside=inside).kind,
    }
    return {"record": record}


def _base(pattern: str, size: int, choice: Choice, domain: Domain) -> dict[str, Any]:
    record = {"pattern": pattern, "size": size, "dx": LENGTH / size}
    return record | choice.to_dict() | domain.to_dict()


# --- onsets -----------------------------------------------------------------------
def onset_spec(size: int, disc: str, domain: Domain = PERIODIC) -> SweepSpec:
    """The sweeps' settings for onset points on this grid (one alpha at a time)."""
    return SweepSpec(
        walls=domain.walls,
        container=domain.container,
        epsilons=(0.0,),
        alphas=(1.0,),
        steps=ONSET_STEPS,
        size=size,
        spacing=LENGTH / size,
        radius=RADIUS,
        diffusion=DIFFUSION,
        c=C,
        conditions=({"disc": disc},),
        refine=False,  # single points: the settings the stored tasks were keyed by
    )


def onset_noise(
    size: int, seed: int, kind: str, domain: Domain = PERIODIC
) -> np.ndarray:
    """The start of an onset point: the paper's grid noise, or smooth noise of the
    same root-mean-square (1e-3 / sqrt(3)) that means the same at every dx (zero
    outside a container)."""
    grid = onset_spec(size, "lattice", domain).grid()
    if kind == "grid":
        data = pdegran.initial_state(grid, mean=10, noise=1e-3, seed=seed).data
    else:
        smooth = smooth_noise(size, seed, domain=domain).data
        data = 10 + (smooth - 10) * (1e-3 / math.sqrt(3)) / NOISE_RMS
    inside = domain.inside(size)  # on the sweeps' grid, which is the domain's
    return data if inside is None else np.where(inside, data, 0.0)


def onset_point(
    epsilon: float,
    size: int,
    disc: str,
    seed: int,
    noise: str,
    domain: dict | None = None,
    *coarser: dict[str, Any],
) -> dict[str, Any]:
    """The onset alpha of the flat -> pattern transition by the sweeps' protocol.

    Each alpha runs :func:`pdegran.sweeps.run_point` (at most ONSET_STEPS steps; a
    pattern once ``classify`` says it is not flat) from the same noise. The bracket
    starts at a guess and widens by a factor until one side is flat and the other
    patterned, then is bisected in log alpha until narrower than ONSET_RTOL
    (ONSET_RTOL_LINEAR at epsilon = 0). The guess: at epsilon = 0 just below the
    linearised map's onset for this noise (:func:`linear_onsets`, factor 1.02; both
    sides of the bracket are simulated, so the guess only saves evaluations); else
    extrapolated from the onsets of the `coarser` grids (factor 1.05), or
    ONSET_GUESS (factor 1.1). In a domain with walls or a container the linear theory
    (of periodic modes) does not hold: at epsilon = 0 the guess is the periodic grid's
    alpha_c (factor 1.05, bisected to ONSET_RTOL), kept as ``alpha_c_periodic``.
    """
    domain = Domain(**(domain or {}))
    spec = onset_spec(size, disc, domain)
    start = onset_noise(size, seed, noise, domain)
    linear = linear_onsets(start, disc) if epsilon == 0 and domain.periodic else {}
    periodic = {}
    if epsilon == 0 and not domain.periodic:
        shape, dx = start.shape, LENGTH / size
        alpha_c = flat_onset(shape, dx, radius=RADIUS, diffusion=DIFFUSION, disc=disc)
        periodic = {"alpha_c_periodic": alpha_c.alpha}
    if linear:
        guess, factor = 0.99 * linear["alpha_linear"], 1.02
    elif periodic:
        guess, factor = periodic["alpha_c_periodic"], 1.05
    elif coarser:
        values = [c["record"]["onset"] for c in coarser]
        ratio = values[-1] / values[-2] if len(values) > 1 else 1.0
        guess, factor = values[-1] * ratio, 1.05
    else:
        guess, factor = ONSET_GUESS, 1.1
    evaluations = []

    def patterned(alpha: float) -> bool:
        record, _ = run_point(spec, epsilon, alpha, start)
        evaluations.append([alpha, record["kind"], record["steps"]])
        return record["kind"] != "flat"

    low = high = guess
    if patterned(guess):
        while patterned(low := low / factor):
            high = low
    else:
        while not patterned(high := high * factor):
            low = high
    rtol = ONSET_RTOL_LINEAR if linear else ONSET_RTOL
    while high / low - 1 > rtol:
        mid = math.sqrt(low * high)
        if patterned(mid):
            high = mid
        else:
            low = mid
    record = {
        "epsilon": epsilon,
        "size": size,
        "dx": LENGTH / size,
        "disc": disc,
        "seed": seed,
        "noise": noise,
        "low": low,
        "high": high,
        "onset": math.sqrt(low * high),
        "evaluations": evaluations,
    }
    return {"record": record | domain.to_dict() | linear | periodic}


# --- linear theory at epsilon = 0 -------------------------------------------------
def linear_onsets(start: np.ndarray, disc: str) -> dict[str, float]:
    """Two onsets of the map linearised at epsilon = 0 (exact at first order):
    alpha_c, above which a mode grows, and the alpha at which this noise reaches the
    flat threshold (std 0.1) within ONSET_STEPS steps, as the protocol asks.

    Each mode is multiplied per step by lambda = (1 + alpha (h - 1)) exp(-D t_d k^2)
    (:mod:`pdegran.models.granular.stability`).
    """
    shape, dx = start.shape, LENGTH / start.shape[0]
    disc_params = {"radius": RADIUS, "diffusion": DIFFUSION, "disc": disc}
    alpha_c = flat_onset(shape, dx, **disc_params).alpha
    decay = flat_growth_factors(shape, dx, alpha=0.0, **disc_params)  # the 2nd stage
    h = disc_transform(shape, dx, RADIUS, disc=disc)
    spectrum = np.abs(np.fft.rfft2(start - start.mean())) ** 2
    spectrum[:, 1 : (shape[1] + 1) // 2] *= 2  # the modes the real FFT leaves out

    def std_after(alpha: float) -> float:  # Parseval
        with np.errstate(over="ignore"):
            lam = np.abs((1 + alpha * (h - 1)) * decay) ** (2 * ONSET_STEPS)
            return math.sqrt(np.sum(spectrum * lam)) / start.size

    low, high = alpha_c / 2, 2 * alpha_c
    while high / low - 1 > 1e-9:
        mid = math.sqrt(low * high)
        low, high = (mid, high) if std_after(mid) < 0.1 else (low, mid)
    return {"alpha_c": alpha_c, "alpha_linear": math.sqrt(low * high)}
