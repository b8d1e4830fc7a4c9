"""Reading an MP4 back frame by frame (imageio-ffmpeg's reader, a real ffmpeg)."""

from __future__ import annotations

import imageio_ffmpeg
import numpy as np
from matplotlib.colors import to_rgb

from pdegran.plotting import OUTSIDE_COLOUR


def movie_frames(path) -> list[np.ndarray]:
    """Every frame of the movie at `path` as an RGB array (rows, columns, 3)."""
    reader = imageio_ffmpeg.read_frames(str(path))
    width, height = next(reader)["size"]  # the first item is the metadata
    return [np.frombuffer(raw, np.uint8).reshape(height, width, 3) for raw in reader]


def outside_pixels(frame: np.ndarray, tolerance: int = 12) -> np.ndarray:
    """Where a frame shows the colour of the cells outside a container (to within
    the encoder's rounding): not a gray, so no density has it."""
    colour = np.round(255 * np.array(to_rgb(OUTSIDE_COLOUR)))
    return np.all(np.abs(frame.astype(int) - colour) <= tolerance, axis=-1)
