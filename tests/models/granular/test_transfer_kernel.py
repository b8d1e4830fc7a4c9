"""The compiled first stage equals its NumPy twin and keeps the map's invariants."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

import pdegran
from pdegran.models.granular._transfer_numpy import transfer_numpy


def random_field(rng: np.random.Generator, shape: tuple[int, int], kind: str):
    """A density of the given character: smooth, rough or with many empty sites."""
    if kind == "rough":
        return rng.uniform(0, 20, shape)
    if kind == "smooth":
        y, x = np.meshgrid(*(np.arange(n) / n for n in shape), indexing="ij")
        phase = rng.uniform(0, 2 * np.pi, 2)
        wave = np.sin(2 * np.pi * 3 * x + phase[0]) * np.cos(
            2 * np.pi * 2 * y + phase[1]
        )
        return 10 + 5 * wave + rng.uniform(-1e-3, 1e-3, shape)
    # many empty sites, some values tied at exactly zero
    field = rng.exponential(5, shape)
    field[rng.random(shape) < 0.4] = 0.0
    return field


def draw_parameters(rng: np.random.Generator) -> dict:
    """Parameters spread over the whole range the tests promise."""
    dx = rng.choice([1.0, 0.5, 0.7, 1.3])
    return {
        "alpha": float(np.exp(rng.uniform(np.log(0.1), np.log(50)))),
        "epsilon": float(rng.uniform(-6, 6)),
        "radius": float(rng.uniform(1.5, 10) * dx / 1.3),  # R / dx is rarely whole
        "c": float(rng.uniform(0, 2)),
        "dx": float(dx),
    }


@pytest.mark.parametrize("seed", range(24))
def test_kernel_equals_numpy_reference(seed):
    """Over random fields and parameters the kernel matches the readable definition."""
    rng = np.random.default_rng(seed)
    shape = [(96, 160), (64, 64), (50, 72)][seed % 3]
    kind = ["smooth", "rough", "empty"][seed // 3 % 3]
    params = draw_parameters(rng)
    params["radius"] = max(params["radius"], 1.5 * params["dx"])
    density = random_field(rng, shape, kind)

    compiled = pdegran.transfer(density, **params)
    reference, case2 = transfer_numpy(density, **params)
    np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12 * 20)
    assert pdegran.case2_fraction(density, **params) == case2.mean()


@pytest.mark.parametrize(
    ("radius", "dx"), [(1.5, 1.0), (10, 1.0), (6, 0.5), (3.3, 1.1)]
)
def test_kernel_equals_reference_at_range_edges(rng, radius, dx):
    """The smallest and largest radii and extreme epsilon and alpha agree, too."""
    density = random_field(rng, (96, 160), "rough")
    for alpha, epsilon in [(0.1, -6), (50, 6), (50, -6), (0.1, 6)]:
        params = {"alpha": alpha, "epsilon": epsilon, "radius": radius, "dx": dx}
        reference, _ = transfer_numpy(density, **params)
        np.testing.assert_allclose(
            pdegran.transfer(density, **params), reference, rtol=1e-12, atol=1e-11
        )


@pytest.mark.slow
def test_custom_functions_are_compiled_and_match_reference(rng):
    """A user's slope and mobility functions run in the kernel and in the twin."""

    def cubic_slope(x, c):
        return x + c * x * x * x

    @nb.njit
    def exponential_mobility(status, epsilon):
        return np.exp(epsilon * (status - 1))

    density = random_field(rng, (48, 64), "smooth")
    params = {"alpha": 4.0, "epsilon": -2.0, "radius": 4.0, "c": 0.3}
    funcs = {"slope": cubic_slope, "mobility": exponential_mobility}
    compiled = pdegran.transfer(density, **params, **funcs)
    reference, _ = transfer_numpy(density, **params, **funcs)
    np.testing.assert_allclose(compiled, reference, rtol=1e-12)
    paper = pdegran.transfer(density, **params)
    assert not np.allclose(compiled, paper)  # the functions were really used


@pytest.mark.parametrize("kind", ["smooth", "rough", "empty"])
def test_transfer_conserves_mass_and_stays_non_negative(rng, kind):
    """The first stage moves grains without creating or destroying any."""
    density = random_field(rng, (64, 96), kind)
    for epsilon in (-6, -3, 0, 3, 6):
        out = pdegran.transfer(density, alpha=50, epsilon=epsilon, radius=5)
        assert out.min() >= 0  # exactly, not up to round-off
        assert out.sum() == pytest.approx(density.sum(), rel=1e-13)


def test_case2_sites_are_emptied_exactly():
    """A site whose demand exceeds its density keeps nothing, not round-off."""
    density = np.full((32, 32), 1.0)
    density[16, 16] = 5.0  # a lone peak: all its neighbours are lower
    out = pdegran.transfer(density, alpha=50, epsilon=0, radius=3)
    assert out[16, 16] == 0.0
    assert out.sum() == pytest.approx(density.sum(), rel=1e-14)


def test_round_off_negative_input_is_accepted_and_not_spread():
    """A density of -1e-15 (left by the FFT) is valid input and gives no grains."""
    density = np.full((24, 24), 2.0)
    density[5, 5] = -1e-15
    density[12, 12] = 3.0
    out = pdegran.transfer(density, alpha=3, epsilon=1, radius=3)
    assert out.sum() == pytest.approx(density.sum(), rel=1e-14)
    assert out[5, 5] > 0  # the emptied site only received grains
    assert (out[np.arange(24) != 5] >= 0).all()


def test_flat_state_is_a_fixed_point():
    """Without density differences nothing moves."""
    density = np.full((32, 40), 7.5)
    np.testing.assert_array_equal(
        pdegran.transfer(density, alpha=10, epsilon=-3, radius=4), density
    )


def test_single_peak_matches_paper_rule_by_hand():
    """A lone peak in Case 1 sends alpha/K * G * M(1) to each of its K neighbours."""
    density = np.zeros((16, 16))
    density[8, 8] = 1.0
    alpha, c, radius = 0.5, 0.7, 1.5  # K = 8 neighbours, status 1, M = 1
    out = pdegran.transfer(density, alpha=alpha, epsilon=2, radius=radius, c=c)
    sent = alpha / 8 * (1 + c)  # G(1) = 1 + c; total 0.2125 < 1: Case 1
    assert out[8, 8] == pytest.approx(1 - 8 * sent)
    assert out[7, 7] == pytest.approx(sent)
    assert out[8, 10] == 0  # outside the disc
    # with alpha large enough, Case 2 sends the unit density pro rata instead
    out = pdegran.transfer(density, alpha=8, epsilon=2, radius=radius, c=c)
    assert out[8, 8] == 0
    assert out[7, 8] == pytest.approx(1 / 8)


@pytest.mark.skipif(
    nb.config.NUMBA_NUM_THREADS < 2, reason="needs numba to allow two threads"
)
def test_result_does_not_depend_on_thread_count(rng):
    """Rows run in parallel, but every site sums in the same order."""
    density = random_field(rng, (64, 64), "rough")
    params = {"alpha": 3.0, "epsilon": -3.0, "radius": 6.0}
    threads = nb.get_num_threads()
    try:
        nb.set_num_threads(1)
        serial = pdegran.transfer(density, **params)
    finally:
        nb.set_num_threads(threads)
    np.testing.assert_array_equal(serial, pdegran.transfer(density, **params))


@pytest.mark.skipif(
    nb.config.NUMBA_NUM_THREADS < 2, reason="needs numba to allow two threads"
)
@pytest.mark.parametrize(
    ("disc", "dtype"), [("area", np.float64), ("lattice", np.float32)]
)
def test_variants_do_not_depend_on_thread_count(rng, disc, dtype):
    """The area disc and float32 give the same bits on one thread and on two."""
    density = random_field(rng, (64, 64), "rough").astype(dtype)
    params = {"alpha": 3.0, "epsilon": -3.0, "radius": 6.0, "disc": disc}
    threads = nb.get_num_threads()
    results = []
    try:
        for number in (1, 2):
            nb.set_num_threads(number)
            results.append(pdegran.transfer(density, **params))
    finally:
        nb.set_num_threads(threads)
    np.testing.assert_array_equal(*results)


@pytest.mark.parametrize(("shape", "pad"), [((8, 8), 1), ((12, 20), 5), ((7, 9), 3)])
def test_fill_halo_equals_numpy_wrap_padding(rng, shape, pad):
    """The compiled halo fill is np.pad(..., mode="wrap")."""
    from pdegran.models.granular._transfer_kernel import fill_halo

    interior = rng.random(shape)
    padded = np.full((shape[0] + 2 * pad, shape[1] + 2 * pad), np.nan)
    padded[pad:-pad, pad:-pad] = interior
    fill_halo(padded, pad)
    np.testing.assert_array_equal(padded, np.pad(interior, pad, mode="wrap"))
