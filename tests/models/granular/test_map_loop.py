"""The compiled loop over whole steps (GranularPDE.make_loop) against the steps."""

from __future__ import annotations

import numpy as np
import pde
import pytest

import pdegran

HEXAGONS = [
    pdegran.Condition(alpha=3.6, epsilon=-1),
    pdegran.Condition(alpha=3.6, epsilon=1),
]


def run_steps(eq, state, first, last):
    """The data after the steps n = first .. last - 1 of make_steps, one by one."""
    data = state.data.copy()
    steps = eq.make_steps(state)
    for n in range(first, last):
        steps[n % len(steps)](data)
    return data


@pytest.mark.parametrize(
    ("options", "dtype"),
    [
        ({"alpha": 3, "epsilon": -3}, np.float64),
        ({"alpha": 3, "epsilon": -3}, np.float32),
        ({"conditions": HEXAGONS}, np.float64),
        ({"alpha": 3, "epsilon": -3, "disc": "area"}, np.float64),
        ({"alpha": 3, "epsilon": -3, "diffusion_method": "spectral-fd"}, np.float64),
    ],
)
def test_the_loop_makes_the_steps_bit_for_bit(options, dtype):
    """From an odd start (the second condition first), over several steps."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=True)
    eq = pdegran.GranularPDE(radius=3, **options)
    state = eq.initial_state(grid, seed=2, dtype=dtype)
    loop = eq.make_loop(state)
    data = state.data.copy()
    steps, _ = loop(data, 3, 12)
    assert steps == 9  # all made, the state stayed finite
    np.testing.assert_array_equal(data, run_steps(eq, state, 3, 12))
    assert data.dtype == dtype


def test_the_last_result_is_the_case2_count_of_the_last_step():
    """The loop's result is what the last step returns."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    state = eq.solve(eq.initial_state(grid, seed=1), t_range=40, tracker=None)
    data = state.data.copy()
    _, case2 = eq.make_loop(state)(data, 0, 2)
    steps = eq.make_steps(state)
    reference = state.data.copy()
    steps[0](reference)
    assert case2 == steps[0](reference) > 0


@pytest.mark.parametrize(
    "options",
    [
        {"alpha": 3, "epsilon": -3, "diffusion_method": "euler", "diffusion_steps": 20},
        {"alpha": 3, "epsilon": -3, "diffusion": 0.0},
        {"conditions": [pdegran.Condition(alpha=3, epsilon=e) for e in (-1, 0, 1)]},
    ],
)
def test_no_loop_where_the_kernel_cannot_make_the_steps(options):
    """py-pde's steppers, no diffusion, three conditions: the steps run in Python."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=True)
    eq = pdegran.GranularPDE(radius=3, **options)
    assert eq.make_loop(eq.initial_state(grid, seed=0)) is None


def test_no_loop_with_walls():
    """With walls the second stage is the DCT, in Python."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=False)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    assert eq.make_loop(eq.initial_state(grid, seed=0)) is None


def test_a_transfer_alone_writes_any_layout(rng):
    """In place, into a contiguous array, into a view: the same values."""
    from pdegran.models.granular import TransferStage

    cond = pdegran.Condition(alpha=3, epsilon=-3, radius=3, c=0.7, disc="lattice")
    stage = TransferStage((20, 20), 1.0, cond)
    density = rng.uniform(9, 11, (20, 20))
    original = density.copy()
    reference = np.empty_like(density)
    case2 = stage(density, reference)
    view = np.zeros((22, 22))[1:-1, 1:-1]  # like py-pde's data
    assert stage(density, view) == case2
    in_place = density.copy()
    assert stage(in_place) == case2
    np.testing.assert_array_equal(view, reference)
    np.testing.assert_array_equal(in_place, reference)
    np.testing.assert_array_equal(density, original)  # the input is left as it was


def test_two_loops_on_one_grid_share_no_work_array():
    """The model keeps one diffusion method per grid; each loop gets its spectrum,
    so runs on the same grid may run at the same time (threads)."""
    grid = pde.CartesianGrid([[0, 24], [0, 24]], 24, periodic=True)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
    state = eq.initial_state(grid, seed=0)
    (_, first), (_, second) = (eq.make_stages(state)[0] for _ in range(2))
    assert first is second  # the cached method
    factor_a, spectrum_a, _ = first.kernel_args()
    factor_b, spectrum_b, _ = second.kernel_args()
    assert factor_a is factor_b
    assert not np.shares_memory(spectrum_a, spectrum_b)
