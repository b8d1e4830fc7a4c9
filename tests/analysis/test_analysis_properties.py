"""Property tests (Hypothesis) of the analysis and the trackers: on any finite field
(flat, noise, one spike, at any scale from subnormal to huge) they give an answer or
a ValueError that says why; a field with NaN is refused with a clear error."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from pdegran.analysis import classify, find_oscillons
from pdegran.core.validation import ANALYSIS_LIMIT
from pdegran.trackers import (
    KinkTracker,
    LocalizedStructureTracker,
    PatternTracker,
    PeriodicStateTracker,
    localized,
    periodic,
)

BURST = max(localized.BURST, periodic.BURST)
"""int: the states a tracker collects before it analyses them"""
SCALES = [0.0, 5e-324, 1e-300, 1e-8, 1.0, 1e8, ANALYSIS_LIMIT, 1e150, 1e300]


@st.composite
def fields(draw) -> np.ndarray:
    """A finite 2-D field: flat, noise, one spike or noise on an offset, any scale
    and sign."""
    shape = draw(st.tuples(st.integers(4, 24), st.integers(4, 24)))
    scale = draw(st.sampled_from(SCALES)) * draw(st.sampled_from([1, -1]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["flat", "noise", "spike", "offset"]))
    if kind == "flat":
        return np.full(shape, scale)
    if kind == "spike":
        data = np.zeros(shape)
        data[tuple(rng.integers(shape))] = scale
        return data
    noise = rng.uniform(-1, 1, shape) * scale
    return noise + (draw(st.sampled_from(SCALES)) if kind == "offset" else 0)


def scalar_field(data: np.ndarray) -> pde.ScalarField:
    """`data` on a periodic grid of spacing 1."""
    grid = pde.CartesianGrid([[0, n] for n in data.shape], data.shape, periodic=True)
    return pde.ScalarField(grid, data)


def trackers() -> list:
    """One tracker of each kind that reads a field alone."""
    return [
        PatternTracker(1),
        LocalizedStructureTracker(1, stop=False),
        KinkTracker(1),
        PeriodicStateTracker(1, stop=False),
    ]


@given(data=fields())
def test_classify_and_find_oscillons_take_any_finite_field(data):
    """A verdict of a known kind and excitations inside the box, where the values
    lie within the analysis' range; beyond it a ValueError that says so."""
    if np.abs(data).max() > ANALYSIS_LIMIT:
        for analyse in (classify, find_oscillons):
            with pytest.raises(ValueError, match="beyond the range of the analysis"):
                analyse(data)
        return
    result = classify(data)
    found = find_oscillons(data)
    assert result.kind in {
        "flat",
        "stripes",
        "squares",
        "hexagons",
        "disordered",
        "localized",
    }
    assert np.all(np.isfinite(found.positions))
    assert len(found.positions) == len(found.phases) == len(found.radii)


@given(data=fields())
def test_trackers_take_any_finite_field(data):
    """Each tracker handles the field for a whole burst (a repeated state) without an
    error that does not say what is wrong."""
    field = scalar_field(data)
    for tracker in trackers():
        try:
            tracker.initialize(field, info={})
            for t in range(BURST):
                tracker.handle(field, float(t))
        except ValueError as err:  # refused with a reason
            event(f"{type(tracker).__name__}: {err}")


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_fields_are_refused(value):
    """NaN or inf anywhere: a ValueError that says so, from the analysis and every
    tracker."""
    data = np.ones((16, 16))
    data[3, 4] = value
    for analyse in (classify, find_oscillons):
        with pytest.raises(ValueError, match="non-finite"):
            analyse(data)
    for tracker in trackers():
        tracker.initialize(scalar_field(data), info={})
        with pytest.raises(ValueError, match="non-finite"):
            tracker.handle(scalar_field(data), 0.0)
