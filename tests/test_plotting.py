"""Figures and movies."""

from __future__ import annotations

import numpy as np
import pde
import pytest
from movie_frames import movie_frames, outside_pixels

import pdegran
from pdegran import plotting


@pytest.fixture
def fields():
    """Two small densities."""
    grid = pde.CartesianGrid([[0, 32], [0, 16]], [32, 16], periodic=True)
    bump = pdegran.initial.gaussian_bump(grid, amplitude=5, width=3, center=(8, 8))
    return [bump, pdegran.initial_state(grid, seed=1)]


def test_shadowgraph_shows_high_density_white(fields, tmp_path):
    """Gray map, white = high, one panel per field, x to the right."""
    fig = plotting.shadowgraph(fields, titles=["a", "b"])
    image = fig.axes[0].images[0]
    assert image.get_cmap().name == "gray"
    assert image.get_array().shape == (16, 32)  # rows are y, columns x
    path = tmp_path / "s.png"
    plotting.shadowgraph(fields, filename=path)
    assert path.stat().st_size > 1000


def test_perspective_writes_file(fields, tmp_path):
    """3-D surfaces, one per field."""
    path = tmp_path / "p.png"
    plotting.perspective(fields, titles=["a", "b"], filename=path)
    assert path.stat().st_size > 1000


def test_movie_of_a_storage(fields, tmp_path):
    """An MP4 through py-pde's movie writer with a real ffmpeg."""
    storage = pde.MemoryStorage()
    storage.start_writing(fields[0])
    for t, field in enumerate(fields * 2):
        storage.append(field, t)
    path = tmp_path / "m.mp4"
    plotting.movie(storage, path)
    assert path.stat().st_size > 1000


def test_movie_masks_the_outside_of_a_container(tmp_path):
    """Frames drawn as the shadowgraph draws a still: in a circular cell the cells
    outside show the masked colour, the inside gray levels of the density; without
    the mask the empty outside is drawn as density (black), the colour nowhere."""
    grid = pde.CartesianGrid([[0, 32], [0, 32]], 32, periodic=False)
    eq = pdegran.GranularPDE(alpha=3, epsilon=-3, container="circle")
    inside = eq.inside(grid)
    storage = pde.MemoryStorage()
    states = [eq.initial_state(grid, noise=2, seed=seed) for seed in range(3)]
    storage.start_writing(states[0])
    for t, state in enumerate(states):
        storage.append(state, t)
    path = tmp_path / "circle.mp4"
    plotting.movie(storage, path, inside=inside)
    frames = movie_frames(path)
    assert len(frames) == 3
    assert not list(tmp_path.glob(".*"))  # no partial file left behind
    for frame in frames:
        outside = outside_pixels(frame)
        rows, cols = np.nonzero(outside)  # the corners of the image, around the cell
        box = frame[rows.min() : rows.max() + 1, cols.min() : cols.max() + 1]
        masked = outside[rows.min() : rows.max() + 1, cols.min() : cols.max() + 1]
        # a square image of the grid, as much of it masked as cells are outside
        assert abs(box.shape[0] / box.shape[1] - 1) < 0.05
        assert masked.mean() == pytest.approx((~inside).mean(), abs=0.03)
        for corner in (box[4:10, 4:10], box[-10:-4, -10:-4]):  # inside the edges
            assert outside_pixels(corner).all()
        centre = box[box.shape[0] // 2 - 20 : box.shape[0] // 2 + 20, :]
        centre = centre[:, box.shape[1] // 2 - 20 : box.shape[1] // 2 + 20]
        assert not outside_pixels(centre).any()
        spread = centre.astype(int).max(axis=-1) - centre.astype(int).min(axis=-1)
        assert spread.max() <= 12  # grays inside
        assert centre.std() > 20  # showing the density's noise
    plain = tmp_path / "plain.mp4"
    plotting.movie(storage, plain)
    assert not outside_pixels(movie_frames(plain)[0]).any()
