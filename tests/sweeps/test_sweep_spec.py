"""Sweep settings: the alpha and epsilon grids, derived seeds, validation."""

from __future__ import annotations

import numpy as np
import pytest

from pdegran.sweeps import SweepSpec, alpha_range, epsilon_range


def test_alpha_range_is_rounded_and_includes_stop_on_the_grid():
    """0.1:12:0.1 has 120 values, rounded, the last one 12; stop off the grid is not."""
    alphas = alpha_range(0.1, 12, 0.1)
    assert len(alphas) == 120
    assert alphas[:3] == (0.1, 0.2, 0.3)  # not 0.30000000000000004
    assert alphas[-1] == 12.0
    assert alpha_range(1, 2.05, 0.5) == (1.0, 1.5, 2.0)
    assert alpha_range(0.5, 0.5, 1) == (0.5,)


def test_epsilon_range_includes_both_ends():
    """-3:3:7 gives the paper's seven values, without a negative zero."""
    epsilons = epsilon_range(-3, 3, 7)
    assert epsilons == (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
    assert np.copysign(1, epsilon_range(-1, 1, 3)[1]) == 1
    assert epsilon_range(0.5, 0.5, 1) == (0.5,)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: alpha_range(0, 1, 0.1), "alpha start must be > 0"),
        (lambda: alpha_range(1, 0.5, 0.1), "alpha stop must be >= 1"),
        (lambda: alpha_range(1, 2, 0), "alpha step must be > 0"),
        (lambda: epsilon_range(0, 1, 0), "positive integer"),
        (lambda: epsilon_range(0, 1, 1), "start = stop"),
        (lambda: SweepSpec(epsilons=(0,), alphas=(2, 1)), "must increase"),
        (lambda: SweepSpec(epsilons=(0, 0), alphas=(1,)), "must differ"),
        (lambda: SweepSpec(epsilons=(0,), alphas=(1,), steps=0), "steps must be"),
        (lambda: SweepSpec(epsilons=(0,), alphas=(1,), conditions=({"a": 1},)), "'a'"),
        (lambda: SweepSpec(epsilons=(0,), alphas=(1,), size=8).check(), "does not fit"),
        (
            lambda: SweepSpec(epsilons=(-400,), alphas=(1,)).check(),
            "epsilon is too negative",
        ),
    ],
)
def test_bad_settings_are_refused(call, message):
    """Each bad value gets a ValueError that names it."""
    with pytest.raises(ValueError, match=message):
        call()


def test_point_seeds_are_reproducible_and_distinct():
    """Seeds depend on the sweep seed, epsilon and the rounded alpha only."""
    spec = SweepSpec(epsilons=(-1, 0), alphas=alpha_range(0.1, 1, 0.1))
    again = SweepSpec(epsilons=(-1, 0), alphas=(0.1, 0.30000000000000004))
    assert spec.point_seed(-1, 0.3) == again.point_seed(-1, again.alphas[1])
    seeds = {spec.point_seed(e, a) for e in spec.epsilons for a in spec.alphas}
    assert len(seeds) == 20
    other = SweepSpec(epsilons=(-1, 0), alphas=(0.1,), seed=1)
    assert other.point_seed(-1, 0.1) != spec.point_seed(-1, 0.1)
    noise = spec.noise_state(0, 0.5).data
    np.testing.assert_array_equal(noise, spec.noise_state(0, 0.5).data)
    assert abs(noise - 10).max() <= 1e-3


def test_settings_round_trip_and_alternating_conditions():
    """to_dict / from_dict, and templates that fix one condition's epsilon."""
    spec = SweepSpec(
        epsilons=(-3,), alphas=(1, 2), conditions=({}, {"epsilon": 3}), c=0.9
    )
    assert SweepSpec.from_dict(spec.to_dict()) == spec
    eq = spec.model(-3, 2)
    assert [(cond.alpha, cond.epsilon) for cond in eq.conditions] == [(2, -3), (2, 3)]
    assert eq.conditions[1].c == 0.9
    assert spec.period == 2


def test_refine_is_stored_only_when_on():
    """A dense scan's settings are those of 0.2 (no ``refine``), and settings without
    it read back as a dense scan; 0 and 1 are fine, other values are refused."""
    refined = SweepSpec(epsilons=(0,), alphas=(1, 2))
    dense = SweepSpec(epsilons=(0,), alphas=(1, 2), refine=0)
    assert refined.refine
    assert dense.refine is False
    assert "refine" not in dense.to_dict()
    assert refined.to_dict()["refine"] is True
    for spec in (refined, dense):
        assert SweepSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(ValueError, match="refine must be true or false"):
        SweepSpec(epsilons=(0,), alphas=(1,), refine="yes")
