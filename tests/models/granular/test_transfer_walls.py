"""The first stage with walls and containers equals its twin and keeps invariants."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from test_transfer_kernel import draw_parameters, random_field

import pdegran
from pdegran.core.validation import circle_mask
from pdegran.models.granular._transfer_numpy import transfer_numpy

DOMAINS = {
    "box": ((False, False), None),
    "channel": ((True, False), None),
    "circle": ((True, True), "circle"),
    "circle in a box": ((False, False), "circle"),
    "ring in a channel": ((False, True), "ring"),
}
"""dict: walls (periodic per axis) and containers the tests run on"""


def domain(name: str, shape: tuple[int, int]) -> tuple[tuple[bool, bool], np.ndarray]:
    """The periodicity and the container's mask (or None) of domain `name`."""
    periodic, container = DOMAINS[name]
    grid = pde.CartesianGrid([[0, n] for n in shape], shape, periodic=list(periodic))
    if container is None:
        return periodic, None
    mask = circle_mask(grid)
    if container == "ring":  # not convex: a hole in the middle, touching no wall
        x, y = (
            coords - n / 2 for coords, n in zip(grid.axes_coords, shape, strict=True)
        )
        mask &= x[:, None] ** 2 + y[None, :] ** 2 > (min(shape) / 6) ** 2
    return periodic, mask


def state_in(rng, shape, kind, mask) -> np.ndarray:
    """A random density of `kind` with no grains outside `mask`."""
    density = random_field(rng, shape, kind)
    if mask is not None:
        density[~mask] = 0
    return density


@pytest.mark.parametrize("disc", ["lattice", "area"])
@pytest.mark.parametrize("name", list(DOMAINS))
@pytest.mark.parametrize("seed", range(3))
def test_kernel_equals_twin_with_walls_and_containers(disc, name, seed):
    """With walls and containers the kernel matches the readable definition."""
    rng = np.random.default_rng([seed, len(name), len(disc)])
    shape = [(48, 64), (40, 40), (37, 52)][seed]
    kind = ["smooth", "rough", "empty"][seed]
    params = draw_parameters(rng)
    params["radius"] = min(max(params["radius"], 1.5 * params["dx"]), 7)
    periodic, mask = domain(name, shape)
    density = state_in(rng, shape, kind, mask)
    where = {"periodic": periodic, "container": mask, "disc": disc}

    compiled = pdegran.transfer(density, **params, **where)
    reference, case2 = transfer_numpy(density, **params, **where)
    np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12 * 20)
    inside = density.size if mask is None else mask.sum()
    fraction = pdegran.case2_fraction(density, **params, **where)
    assert fraction == case2.sum() / inside
    if mask is not None:
        assert not compiled[~mask].any()


def test_normalization_is_per_site_at_a_wall():
    """A lone peak in a corner sends alpha / K(r) G to each of its K(r) neighbours."""
    density = np.zeros((16, 16))
    density[0, 0] = 1.0
    alpha, c = 0.5, 0.7
    # R = 1.5: the corner's neighbours inside are (0, 1), (1, 0), (1, 1): K(r) = 3
    out = pdegran.transfer(
        density, alpha=alpha, epsilon=2, radius=1.5, c=c, periodic=False
    )
    sent = alpha / 3 * (1 + c)  # status 1, M = 1, G(1) = 1 + c
    assert out[0, 0] == pytest.approx(1 - 3 * sent)
    assert out[1, 1] == pytest.approx(sent)
    assert out[0, 1] == pytest.approx(sent)
    assert out[-1, -1] == 0  # the periodic image is beyond the wall
    assert out.sum() == pytest.approx(1, rel=1e-15)


def test_site_without_neighbour_inside_sends_nothing():
    """An isolated cell of a container keeps its grains."""
    mask = np.zeros((20, 20), bool)
    mask[5:12, 5:12] = True
    mask[16, 16] = True  # three cells away from any other: R = 2 sees nothing
    density = np.where(mask, 1.0, 0.0)
    density[8, 8] = 3.0
    out = pdegran.transfer(density, alpha=5, epsilon=0, radius=2, container=mask)
    assert out[16, 16] == 1.0
    assert out.sum() == pytest.approx(density.sum(), rel=1e-14)


@pytest.mark.parametrize("disc", ["lattice", "area"])
@pytest.mark.parametrize("name", ["box", "circle", "ring in a channel"])
def test_mass_is_conserved_over_1000_steps_and_nothing_leaves(rng, disc, name):
    """Walls and containers lose no grain: mass to 1e-12, the outside stays empty."""
    shape = (24, 24)
    periodic, mask = domain(name, shape)
    density = state_in(rng, shape, "rough", mask)
    stage = pdegran.models.granular.TransferStage(
        shape,
        1.0,
        pdegran.Condition(alpha=3, epsilon=-3, radius=3, c=0.7, disc=disc),
        periodic=periodic,
        inside=mask,
    )
    mass = density.sum()
    for _ in range(1000):
        stage(density)
    assert density.sum() == pytest.approx(mass, rel=1e-12)
    assert density.min() >= 0
    if mask is not None:
        assert not density[~mask].any()


@pytest.mark.parametrize("disc", ["lattice", "area"])
def test_box_keeps_its_mirror_and_rotation_symmetry(rng, disc):
    """A state with the square box's symmetries keeps them (to round-off)."""
    quarter = rng.uniform(0, 20, (12, 12))
    half = np.concatenate([quarter, quarter[::-1]], axis=0)
    density = np.concatenate([half, half[:, ::-1]], axis=1)
    density = (density + density.T) / 2  # all of the square's 8 symmetries
    params = {"alpha": 3, "epsilon": -2, "radius": 4.5, "disc": disc}
    for container in (None, circle_mask(pde.CartesianGrid([[0, 24]] * 2, 24))):
        state = density if container is None else np.where(container, density, 0)
        for _ in range(5):
            state = pdegran.transfer(
                state, periodic=False, container=container, **params
            )
        scale = state.max()
        for image in (state[::-1], state[:, ::-1], state.T, np.rot90(state)):
            np.testing.assert_allclose(image, state, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("disc", ["lattice", "area"])
def test_full_container_equals_the_box(rng, disc):
    """A container covering the whole box is the box."""
    density = random_field(rng, (30, 30), "rough")
    params = {"alpha": 3, "epsilon": 1.5, "radius": 4, "disc": disc, "periodic": False}
    everything = np.ones(density.shape, bool)
    np.testing.assert_array_equal(
        pdegran.transfer(density, container=everything, **params),
        pdegran.transfer(density, **params),
    )


def test_periodic_container_differs_from_walls(rng):
    """A container on a periodic grid sees no wall: the cells across the edge count."""
    mask = np.zeros((24, 24), bool)
    mask[:, :6] = mask[:, -6:] = True  # a band across the periodic edge of axis 1
    density = np.where(mask, random_field(rng, mask.shape, "rough"), 0.0)
    params = {"alpha": 3, "epsilon": 0, "radius": 3}
    periodic = pdegran.transfer(density, container=mask, **params)
    reference, _ = transfer_numpy(density, container=mask, **params)
    np.testing.assert_allclose(periodic, reference, rtol=1e-12, atol=1e-11)
    walls = pdegran.transfer(density, container=mask, periodic=(True, False), **params)
    assert not np.allclose(periodic, walls)


@pytest.mark.parametrize(
    ("container", "message"),
    [
        (np.ones((10, 12), bool), "shape"),
        (np.zeros((12, 12), bool), "empty"),
        (np.ones((12, 12)), "boolean"),
        ("square", "container must be"),
    ],
)
def test_bad_containers_are_refused(container, message):
    """A mask of the wrong shape or type, or an empty one, is a clear ValueError."""
    with pytest.raises(ValueError, match=message):
        pdegran.transfer(
            np.ones((12, 12)), alpha=1, epsilon=0, radius=2, container=container
        )


def test_grains_outside_are_refused():
    """A density with grains outside the container is refused before any step."""
    mask = np.zeros((12, 12), bool)
    mask[2:10, 2:10] = True
    with pytest.raises(ValueError, match="outside the container"):
        pdegran.transfer(
            np.ones((12, 12)), alpha=1, epsilon=0, radius=2, container=mask
        )


@pytest.mark.parametrize("periodic", [(True,), "yes", (1, 0)])
def test_bad_periodicity_is_refused(periodic):
    """periodic is a flag or a flag per axis."""
    with pytest.raises(ValueError, match="periodic"):
        pdegran.transfer(
            np.ones((12, 12)), alpha=1, epsilon=0, radius=2, periodic=periodic
        )


@pytest.mark.slow  # compiles the float32 kernels with a domain: 8-10 s each, cold
@pytest.mark.parametrize("disc", ["lattice", "area"])
def test_float32_with_walls_and_a_container_follows_the_twin(rng, disc):
    """The float32 kernel in a domain stays within float32 round-off of the twin."""
    periodic, mask = domain("circle in a box", (40, 40))
    density = state_in(rng, (40, 40), "rough", mask).astype(np.float32)
    where = {"periodic": periodic, "container": mask, "disc": disc}
    params = {"alpha": 3.0, "epsilon": -2.0, "radius": 4.5}
    compiled = pdegran.transfer(density, **params, **where)
    assert compiled.dtype == np.float32
    reference, _ = transfer_numpy(density, **params, **where)
    np.testing.assert_allclose(compiled, reference, rtol=1e-4, atol=1e-4 * 20)
    assert not compiled[~mask].any()
    assert compiled.sum(dtype=float) == pytest.approx(
        density.sum(dtype=float), rel=1e-5
    )
