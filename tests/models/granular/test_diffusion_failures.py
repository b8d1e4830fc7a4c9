"""Where the second stage's methods fail: refused upfront, or stopped with the cause."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from scipy import fft

import pdegran
from pdegran.models.base import MapStepError
from pdegran.models.granular.diffusion import DiffusionStage, smallest_diffusion_steps

NUMPY = {"backend": "numpy"}


def stage(name, steps=None, *, shape=(8, 8), dx=1.0, diffusion=3.65, **options):
    """Build (but do not run) a diffusion stage on the numpy backend."""
    return DiffusionStage(
        shape, dx, diffusion, method=name, steps=steps, options=NUMPY | options
    )


@pytest.mark.parametrize(
    ("method", "steps", "dx", "options", "match"),
    [
        # explicit Euler: D t_d / n <= dx^2 / 4, i.e. n >= 3.65 * 4 = 14.6 at dx = 1
        ("euler", 14, 1.0, {}, "unstable.*needs diffusion_steps >= 15"),
        ("euler", 58, 0.5, {}, "unstable.*needs diffusion_steps >= 59"),
        ("euler", None, 1.0, {}, "give diffusion_steps \\(at least 15"),
        ("runge-kutta", 10, 1.0, {}, "unstable.*needs diffusion_steps >= 11"),
        # implicit Euler's iteration: D t_d / n * 8 / dx^2 < 1
        ("implicit", 29, 1.0, {}, "does not converge.*>= 30 converge, >= 59"),
        ("crank-nicolson", 14, 1.0, {"explicit_fraction": 0}, ">= 15 converge"),
        ("crank-nicolson", 14, 1.0, {"explicit_fraction": 0}, "explicit_fraction=None"),
        ("implicit", None, 1.0, {}, "give diffusion_steps \\(at least 30"),
    ],
)
def test_unstable_or_divergent_substeps_are_refused(method, steps, dx, options, match):
    """The bound comes from the symbol of py-pde's Laplacian; the message says how
    many substeps are admissible."""
    with pytest.raises(ValueError, match=match):
        stage(method, steps, dx=dx, **options)


@pytest.mark.parametrize(
    ("method", "steps", "options"),
    [
        ("euler", 15, {}),
        ("runge-kutta", 11, {}),
        ("implicit", 30, {}),
        ("crank-nicolson", 15, {"explicit_fraction": 0}),
        ("crank-nicolson", 1, {}),  # pdegran's under-relaxation always contracts
        ("euler", None, {"adaptive": True}),
        ("scipy", None, {}),
    ],
)
def test_admissible_substeps_are_accepted(method, steps, options):
    """The smallest admissible counts build, and are what the query says."""
    assert stage(method, steps, **options).method.solver is not None
    smallest = smallest_diffusion_steps(
        method, (8, 8), 1.0, 3.65, options=NUMPY | options
    )
    assert smallest == (steps or 1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "euler", "options": {"maxerror": 1}}, "takes no option 'maxerror'"),
        ({"method": "spectral", "options": {"backend": "numpy"}}, "no option"),
        (
            {"method": "implicit", "options": {"maxiter": 0}},
            "maxiter must be an integer >= 1",
        ),
        ({"method": "implicit", "options": {"maxerror": -1}}, "maxerror must be > 0"),
        (
            {"method": "crank-nicolson", "options": {"explicit_fraction": 1}},
            "\\[0, 1\\)",
        ),
        ({"method": "euler", "options": {"adaptive": "yes"}}, "True or False"),
        ({"method": "euler", "options": {"backend": "jax"}}, "backend must be one of"),
        ({"method": "scipy", "options": {"method": "LSODA"}}, "dense Jacobian"),
        ({"method": "scipy", "options": {"method": "Euler"}}, "method must be one of"),
        ({"method": "heat"}, "diffusion_method must be one of"),
        ({"method": "euler", "steps": 0}, "diffusion_steps must be an integer >= 1"),
        ({"method": "euler", "steps": 2.5}, "diffusion_steps must be an integer >= 1"),
        ({"method": "euler", "steps": True}, "diffusion_steps must be an integer >= 1"),
    ],
)
def test_bad_options_are_refused(rng, kwargs, match):
    """Each bad choice gets its own clear error."""
    with pytest.raises(ValueError, match=match):
        pdegran.diffuse(rng.uniform(1, 2, (8, 8)), diffusion=1, **kwargs)


def test_sizes_beyond_the_feasible_are_refused():
    """The numpy backend's Python loop and scipy's sparse LU have stated limits."""
    with pytest.raises(ValueError, match="numpy backend is refused beyond 1024"):
        stage("implicit", 64, shape=(40, 40))
    with pytest.raises(ValueError, match="refused beyond 16384 sites"):
        stage("scipy", shape=(136, 128))
    with pytest.raises(ValueError, match="refused beyond 1024 sites"):
        stage("scipy", shape=(40, 40), method="Radau")


def test_other_data_types_are_refused():
    """The stage keeps float64 or float32 and refuses the rest."""
    with pytest.raises(ValueError, match="must be float64 or float32, not float16"):
        DiffusionStage((8, 8), 1.0, 1.0, dtype=np.float16)


def test_maxerror_below_float32_round_off_is_refused(rng):
    """float32 iterates change by round-off of about 1e-6 at densities of 10."""
    density = rng.uniform(5, 15, (8, 8)).astype(np.float32)
    options = NUMPY | {"maxerror": 1e-8}
    with pytest.raises(ValueError, match="below the round-off of float32"):
        pdegran.diffuse(
            density, diffusion=3.65, method="implicit", steps=64, options=options
        )
    double = density.astype(np.float64)
    out = pdegran.diffuse(
        double, diffusion=3.65, method="implicit", steps=64, options=options
    )  # fine in float64, and it reaches the tight maxerror
    assert out.dtype == np.float64
    # 64 implicit Euler substeps divide each mode by (1 - D t_d / 64 lambda(k))^64,
    # lambda the 5-point symbol; float32 could not come within 1e-7 of it near 10
    # (its spacing there is 9.5e-7), and maxerror = 1e-6 does not either (7e-7)
    ky = 2 * np.pi * fft.fftfreq(8)[:, None]
    kx = 2 * np.pi * fft.rfftfreq(8)[None, :]
    symbol = -4 * (np.sin(ky / 2) ** 2 + np.sin(kx / 2) ** 2)
    exact = fft.irfft2(fft.rfft2(double) / (1 - 3.65 / 64 * symbol) ** 64, s=(8, 8))
    np.testing.assert_allclose(out, exact, rtol=0, atol=1e-7)


def test_non_converged_iteration_stops_the_run_with_step_and_cause():
    """py-pde's ConvergenceError becomes an error naming method, step and cause."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    state = pdegran.initial_state(grid, seed=1)
    eq = pdegran.GranularPDE(
        alpha=3,
        epsilon=-3,
        radius=3,
        diffusion_method="implicit",
        diffusion_steps=64,
        diffusion_options={"backend": "numpy", "maxiter": 2},
    )
    before = state.copy()
    with pytest.raises(MapStepError) as info:
        eq.solve(state, t_range=(5, 7), tracker=None)
    message = str(info.value)
    assert "In the step n=5 -> 6" in message
    assert "diffusion_method='implicit' with diffusion_steps=64" in message
    assert "maxiter=2" in message
    assert "Likely cause: the substep" in message
    assert isinstance(info.value.__cause__.__cause__, pde.solvers.base.ConvergenceError)
    np.testing.assert_array_equal(state.data, before.data)  # solve works on a copy


def test_failing_stage_leaves_the_density_as_it_was(rng):
    """A failure never hands back a half-diffused field."""
    density = rng.uniform(0, 20, (8, 8))
    copy = density.copy()
    bad = stage("crank-nicolson", 4, maxiter=1)
    with pytest.raises(MapStepError, match=r"did not reach maxerror=0\.0001"):
        bad(density)
    np.testing.assert_array_equal(density, copy)


def test_blow_up_stops_with_the_cause(rng):
    """A tolerance so loose that adaptive Euler takes unstable substeps is caught at
    the first step, before the densities overflow."""
    density = rng.uniform(0, 20, (8, 8))
    options = NUMPY | {"adaptive": True, "tolerance": 1e3}
    with pytest.raises(MapStepError, match=r"grew from .* tolerance=1000 is too loose"):
        pdegran.diffuse(density, diffusion=3.65, method="euler", options=options)


def test_time_stepper_without_steps_is_refused_before_storages_write(tmp_path):
    """The check runs before py-pde's trackers start."""
    grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3, diffusion_method="euler")
    path = tmp_path / "run.h5"
    with pytest.raises(ValueError, match="give diffusion_steps"):
        eq.solve(pdegran.initial_state(grid), t_range=2, tracker=pde.FileStorage(path))
    assert not path.exists()


def test_model_refuses_options_no_method_takes():
    """Options must belong to a method in use (a typo is not silently ignored)."""
    with pytest.raises(ValueError, match=r"No diffusion method in use.*'maxerror'"):
        pdegran.GranularPDE(alpha=3, epsilon=-3, diffusion_options={"maxerror": 1e-8})
    with pytest.raises(ValueError, match="diffusion_method must be one of"):
        pdegran.Condition(alpha=3, epsilon=-3, diffusion_method="fft")
    with pytest.raises(ValueError, match="diffusion_steps must be an integer >= 1"):
        pdegran.GranularPDE(alpha=3, epsilon=-3, diffusion_steps=-2)
