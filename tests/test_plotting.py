"""Figures and movies."""

from __future__ import annotations

import pde
import pytest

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
