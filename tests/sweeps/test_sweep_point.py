"""One point of a sweep, the ramp protocol and the settling test, without Dask."""

from __future__ import annotations

import numpy as np

from pdegran.sweeps import SweepSpec, ramp_point, run_point

TINY = SweepSpec(epsilons=(-2.0,), alphas=(0.5, 6.0), steps=40, size=16, radius=3)


def test_up_ramp_starts_from_noise_until_a_pattern_exists():
    """Flat points run the whole cap from fresh noise; patterns are carried on."""
    settings = TINY.to_dict()
    low = ramp_point(settings, -2.0, 0.5, "up", None)
    assert low["record"]["kind"] == "flat"
    assert low["record"]["steps"] == TINY.steps
    assert not low["record"]["settled"]
    assert low["record"]["start"] == "noise"
    assert low["record"]["seed"] == TINY.point_seed(-2.0, 0.5)
    high = ramp_point(settings, -2.0, 6.0, "up", low)  # after a flat point: noise
    assert high["record"]["start"] == "noise"
    assert high["record"]["kind"] != "flat"
    carried = ramp_point(settings, -2.0, 6.0, "up", high)
    assert carried["record"]["start"] == "previous"
    assert carried["record"]["seed"] is None
    # the record and state of run_point alone, from the same start
    record, state = run_point(
        TINY, -2.0, 6.0, high["state"], t_start=high["record"]["t_end"]
    )
    np.testing.assert_array_equal(state, carried["state"])
    assert record["kind"] == carried["record"]["kind"]


def test_up_ramp_without_carrying_starts_every_point_from_noise():
    """carry_up=False: the kind at each alpha is the one selected from flat."""
    settings = TINY.to_dict() | {"carry_up": False}
    high = ramp_point(settings, -2.0, 6.0, "up", None)
    assert high["record"]["kind"] != "flat"
    again = ramp_point(settings, -2.0, 6.0, "up", high)
    assert again["record"]["start"] == "noise"
    np.testing.assert_array_equal(again["state"], high["state"])


def test_down_ramp_ends_after_its_first_flat_point():
    """The point after a flat down point is not run."""
    settings = TINY.to_dict()
    top = ramp_point(settings, -2.0, 6.0, "up", None)
    flat = ramp_point(settings, -2.0, 0.5, "down", top)
    assert flat["record"]["kind"] == "flat"
    assert flat["record"]["start"] == "previous"
    assert ramp_point(settings, -2.0, 0.5, "down", flat) is None
    assert ramp_point(settings, -2.0, 0.5, "down", None) is None


def test_alternating_points_end_after_a_whole_cycle():
    """With two conditions a point that settles mid-cycle runs on to the cycle's end,
    so every point ends after the same condition (here the cellular phase, eps = 3)."""
    spec = SweepSpec(
        epsilons=(-3.0,),
        alphas=(5.0,),
        steps=100,
        size=32,
        radius=4,
        conditions=({}, {"epsilon": 3}),
    )
    first = ramp_point(spec.to_dict(), -3.0, 5.0, "up", None)
    second = ramp_point(spec.to_dict(), -3.0, 5.0, "up", first)
    assert second["record"]["settled"]
    for result in (first, second):
        assert result["record"]["t_end"] % 2 == 0
        assert result["record"]["kind"] == "hexagons"
        assert result["record"]["phase"] == "cells"
