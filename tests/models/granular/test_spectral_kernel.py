"""The second stage's compiled transforms: in blocks of lines as in one call."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from pdegran.models.granular.diffusion._spectral_kernel import (
    _diffuse_blocks,
    diffuse_spectral,
)


@nb.njit(parallel=True)
def in_blocks(density, factor, spectrum, axes, blocks):
    """The map loop's transforms in `blocks` blocks (inlined, as in the loop)."""
    _diffuse_blocks(density, factor, spectrum, axes, blocks)


@pytest.mark.parametrize("shape", [(24, 24), (33, 17), (16, 40)])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_blocks_of_lines_give_the_one_call_bit_for_bit(rng, shape, dtype):
    """Row and column blocks of any number (more than the threads, and more than
    the lines: empty blocks) give DUCC0's 2-D transforms exactly, on odd and uneven
    shapes."""
    density = (10 * rng.random(shape)).astype(dtype)
    k0 = np.fft.fftfreq(shape[0])[:, None]
    k1 = np.fft.rfftfreq(shape[1])[None, :]
    factor = np.exp(-3.65 * (2 * np.pi) ** 2 * (k0**2 + k1**2)).astype(dtype)
    spectrum = np.empty(factor.shape, np.result_type(dtype, np.complex64))
    axes = np.arange(2)
    expected = density.copy()
    diffuse_spectral(expected, factor, spectrum, axes, 1)
    for blocks in (1, 2, 3, 5, 40):
        data = density.copy()
        in_blocks(data, factor, spectrum, axes, blocks)
        np.testing.assert_array_equal(data, expected)
        assert data.dtype == dtype
