"""A sweep runs its points in a box, a channel or a circular cell."""

from __future__ import annotations

import numpy as np
import pytest

from pdegran.sweeps import SweepSpec, run_point


def test_sweep_points_run_in_the_container():
    """The grid has walls, the model the container, the noise is empty outside and
    the point is classified inside."""
    spec = SweepSpec(
        epsilons=(-3,),
        alphas=(3,),
        size=32,
        radius=3,
        steps=20,
        walls="box",
        container="circle",
    )
    assert SweepSpec.from_dict(spec.to_dict()) == spec
    assert spec.grid().periodic == [False, False]
    eq = spec.model(-3, 3)
    assert eq.container == "circle"
    state = spec.noise_state(-3, 3)
    inside = eq.inside(state.grid)
    assert not state.data[~inside].any()
    record, final = run_point(spec, -3, 3, state.data)
    assert not final[~inside].any()
    assert np.isclose(final.sum(), state.data.sum(), rtol=1e-12)
    assert record["kind"] != "flat"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"walls": "ring"}, "walls must be"), ({"container": "square"}, "container")],
)
def test_bad_domains_are_refused(kwargs, match):
    """Unknown walls or containers are refused when the sweep is made."""
    with pytest.raises(ValueError, match=match):
        SweepSpec(epsilons=(0,), alphas=(1,), **kwargs)
