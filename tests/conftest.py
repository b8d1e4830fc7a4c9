"""Shared fixtures and settings for the pdegran test suite."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import pytest

mpl.use("Agg")


@pytest.fixture(autouse=True)
def _raise_on_floating_point_errors():
    """Turn silent floating point problems into errors, as py-pde's tests do."""
    with np.errstate(all="raise", under="ignore"):
        yield


@pytest.fixture
def rng() -> np.random.Generator:
    """A random number generator with a fixed seed, so failures reproduce."""
    return np.random.default_rng(0)
