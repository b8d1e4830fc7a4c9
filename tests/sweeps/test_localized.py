"""A trial of the oscillon search: its seed, its record, its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from pdegran.scenes import get_scene
from pdegran.sweeps.localized import Trial, make_seed, run_trial


def test_tracker_stops_a_decaying_or_invading_run():
    """With `stop`, the run ends at the census that found decay or invasion."""
    trial = Trial(
        epsilon=-3, alpha=0.3, seed={"kind": "bump", "amplitude": 4, "width": 2}
    )
    record = run_trial(trial.to_dict() | {"size": 32, "steps": 600})["record"]
    assert record["outcome"] == "decayed"
    assert record["times"] == [100.0]  # stopped at its first census
    noisy = trial.to_dict() | {"size": 32, "steps": 600, "alpha": 3.0}
    record = run_trial(noisy)["record"]
    assert record["outcome"] == "invaded"
    assert record["times"][-1] < 600
    assert record["coverage"] >= 0.5


def test_trial_round_trip_key_and_bad_input():
    """Plain values in and out; the key names the settings; bad input is refused."""
    trial = Trial(
        epsilon=-2,
        alpha=0.8,
        seed={"kind": "dipole", "amplitude": 10, "width": 2, "distance": 8},
        conditions=({}, {"epsilon": 3}),
    )
    again = Trial.from_dict(trial.to_dict())
    assert again == trial
    assert again.key == trial.key
    assert Trial.from_dict(trial.to_dict() | {"noise_seed": 1}).key != trial.key
    eq = trial.model()
    assert [c.epsilon for c in eq.conditions] == [-2, 3]
    assert [c.alpha for c in eq.conditions] == [0.8, 0.8]
    with pytest.raises(ValueError, match="Unknown seed kind 'blob'"):
        Trial(epsilon=0, alpha=1, seed={"kind": "blob"})
    with pytest.raises(ValueError, match="Bad bump seed"):
        Trial(epsilon=0, alpha=1, seed={"kind": "bump", "amplitude": 1})
    with pytest.raises(ValueError, match="Unknown condition field 'beta'"):
        Trial(
            epsilon=0,
            alpha=1,
            seed={"kind": "bump", "amplitude": 1, "width": 1},
            conditions=({"beta": 1},),
        )
    bump = {"kind": "bump", "amplitude": 1, "width": 1}
    with pytest.raises(ValueError, match="must be at least check_every"):
        Trial(epsilon=0, alpha=1, seed=bump, steps=50, check_every=100)
    with pytest.raises(ValueError, match="Unknown scene 'nosuch'"):
        Trial(
            epsilon=0, alpha=1, seed={"kind": "patch", "source": "nosuch", "width": 4}
        )
    with pytest.raises(ValueError, match="mean must be > 0"):
        Trial(epsilon=0, alpha=1, seed=bump | {"mean": -1})
    with pytest.raises(ValueError, match="steps must be an integer >= 1"):
        Trial(
            epsilon=0,
            alpha=1,
            seed={"kind": "bump", "amplitude": 1, "width": 1},
            steps=0,
        )


def test_patch_seed_is_cut_from_its_source_scene():
    """A patch seed runs the source scene with the noise seed, then cuts it."""
    seed = make_seed({"kind": "patch", "source": "squares", "width": 4.0, "steps": 20})
    assert seed.source == get_scene("squares")
    pinned = {"kind": "patch", "source": "stripes", "width": 4.0}
    pinned["settings"] = {"disc": "lattice", "dtype": "float64"}
    assert make_seed(pinned).source.disc == "lattice"
    assert get_scene("stripes").disc == "area"  # the scene's own choice
    with pytest.raises(ValueError, match="disc must be one of"):
        make_seed(pinned | {"settings": {"disc": "disk"}})
    trial = Trial(
        epsilon=-3,
        alpha=0.4,
        seed={"kind": "patch", "source": "squares", "width": 4.0, "steps": 20},
        size=32,
    )
    state = trial.initial_state()
    assert state.grid.shape == (32, 32)
    np.testing.assert_array_equal(state.data, trial.initial_state().data)
    assert np.ptp(state.data[16 - 2 : 16 + 2, 16 - 2 : 16 + 2]) > np.ptp(
        state.data[:4, :4]
    )
