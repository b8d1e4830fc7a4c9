"""Property tests (Hypothesis) of the first stage: on any state and parameters, across
and beyond the documented ranges, the compiled kernel keeps the mass, leaves no
negative density and equals its NumPy twin, or the input is refused up front."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import pdegran
from pdegran.models.granular._transfer_numpy import transfer_numpy

SHAPES = st.tuples(st.integers(7, 14), st.integers(7, 14))
SCALES = st.sampled_from([0.0, 5e-324, 1e-310, 1e-200, 1e-8, 1.0, 10.0, 1e8, 1e150])


@st.composite
def densities(draw) -> np.ndarray:
    """Zeros, a constant, one nonzero cell, noise or sparse noise, at any scale from
    subnormal to huge."""
    shape, scale = draw(SHAPES), draw(SCALES)
    kind = draw(st.sampled_from(["zeros", "flat", "spike", "noise", "sparse"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "zeros":
        return np.zeros(shape)
    if kind == "flat":
        return np.full(shape, scale)
    if kind == "spike":
        field = np.zeros(shape)
        where = (draw(st.integers(0, shape[0] - 1)), draw(st.integers(0, shape[1] - 1)))
        field[where] = scale or 1.0
        return field
    field = rng.uniform(0, 1, shape) * scale
    if kind == "sparse":
        field[rng.random(shape) < 0.5] = 0.0
    return field


PARAMETERS = st.fixed_dictionaries(
    {
        "alpha": st.floats(1e-300, 1e300),
        "epsilon": st.floats(-300, 300),
        "radius": st.sampled_from([1.0, 1.5, 2.0, 2.9, 3.0]),
        "c": st.one_of(st.floats(0, 3), st.floats(0, 1e200)),
        "disc": st.sampled_from(["lattice", "area"]),
    }
)


@given(density=densities(), params=PARAMETERS)
def test_kernel_keeps_mass_and_sign_and_equals_its_twin(density, params):
    """Finite, non-negative, the same mass (to round-off of the largest value) and
    the twin's values; or a ValueError before anything is computed."""
    try:
        result = pdegran.transfer(density, **params)
    except ValueError as err:
        event(str(err).split(":")[0][:40])  # refused up front, with a reason
        return
    reference, case2 = transfer_numpy(density, **params)
    assert np.all(np.isfinite(result))
    assert result.min() >= 0
    scale = max(float(density.max()), np.finfo(float).tiny) * density.size
    assert abs(result.sum() - density.sum()) <= 1e-12 * scale
    np.testing.assert_allclose(result, reference, rtol=1e-10, atol=1e-12 * scale)
    assert pdegran.case2_fraction(density, **params) == pytest.approx(case2.mean())
