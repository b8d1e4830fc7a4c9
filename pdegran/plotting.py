"""Figures in the style of the paper: shadowgraphs, 3-D perspectives and movies."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LightSource

from .core.io import atomic_file, atomic_path
from .ffmpeg import matplotlib_ffmpeg

if TYPE_CHECKING:
    from collections.abc import Sequence

    from pde import ScalarField
    from pde.storage.base import StorageBase

_logger = logging.getLogger(__name__)


def _extent(field: ScalarField) -> list[float]:
    """The plot extent [x0, x1, y0, y1] of a field on a 2-D Cartesian grid."""
    (x0, x1), (y0, y1) = field.grid.axes_bounds
    return [x0, x1, y0, y1]


OUTSIDE_COLOUR = "#b8c4d6"
"""str: the colour of the cells outside a container in the pictures"""


def _shadow_image(
    ax: mpl.axes.Axes, field: ScalarField, inside: np.ndarray | None
) -> mpl.image.AxesImage:
    """A field as a gray-scale image, white = high, the outside in OUTSIDE_COLOUR."""
    cmap = plt.get_cmap("gray").with_extremes(bad=OUTSIDE_COLOUR)
    # py-pde stores data[x, y]; images have rows of constant y
    image = ax.imshow(
        _masked(field, inside).T, cmap=cmap, origin="lower", extent=_extent(field)
    )
    ax.set_xticks([])
    ax.set_yticks([])
    return image


def _masked(field: ScalarField, inside: np.ndarray | None) -> np.ndarray:
    """The field's data, masked outside the container (the colour scale ignores it)."""
    return field.data if inside is None else np.ma.masked_where(~inside, field.data)


def shadowgraph(
    fields: Sequence[ScalarField],
    *,
    titles: Sequence[str] | None = None,
    filename: str | Path | None = None,
    inside: np.ndarray | None = None,
) -> mpl.figure.Figure:
    """Gray-scale images of densities side by side, white = high (paper's Fig. 2).

    Args:
        fields (sequence of :class:`~pde.fields.ScalarField`): Densities, e.g. both
            phases of an f/2 pattern
        titles (sequence of str, optional): One title per panel
        filename (str or :class:`~pathlib.Path`, optional): Where to save the figure
        inside (:class:`~numpy.ndarray`, optional): A container's mask: the cells
            outside are drawn in :data:`OUTSIDE_COLOUR`

    Returns:
        :class:`matplotlib.figure.Figure`: the figure (closed when it was saved)
    """
    fig, axes = plt.subplots(
        1,
        len(fields),
        figsize=(4 * len(fields), 4),
        squeeze=False,
        layout="constrained",
    )
    for i, (ax, field) in enumerate(zip(axes[0], fields, strict=True)):
        _shadow_image(ax, field, inside)
        if titles is not None:
            ax.set_title(titles[i])
    return _finish(fig, filename)


def perspective(
    fields: Sequence[ScalarField],
    *,
    titles: Sequence[str] | None = None,
    filename: str | Path | None = None,
    max_points: int = 96,
    inside: np.ndarray | None = None,
) -> mpl.figure.Figure:
    """Three-dimensional perspectives of densities (paper's Figs. 3 and 6).

    Args:
        fields (sequence of :class:`~pde.fields.ScalarField`): Densities (or other
            pattern fields, such as Re psi) to show
        titles (sequence of str, optional): One title per panel
        filename (str or :class:`~pathlib.Path`, optional): Where to save the figure
        max_points (int): Surfaces are drawn with at most this many points per axis
        inside (:class:`~numpy.ndarray`, optional): A container's mask: the surface
            is drawn inside only

    Returns:
        :class:`matplotlib.figure.Figure`: the figure (closed when it was saved)
    """
    fig = plt.figure(figsize=(5 * len(fields), 4), layout="constrained")
    top = max(field.data.max() for field in fields)
    # densities rise from 0; signed fields (Re psi) are drawn from their minimum
    bottom = min(0.0, *(field.data.min() for field in fields))
    for i, field in enumerate(fields):
        ax = fig.add_subplot(1, len(fields), i + 1, projection="3d")
        xx, yy = np.meshgrid(*field.grid.axes_coords, indexing="ij")
        step = max(1, int(np.ceil(max(field.data.shape) / max_points)))
        part = (slice(None, None, step),) * 2
        z = field.data[part]
        # shading from one light makes the relief readable, as in the paper's figures
        shaded = LightSource(azdeg=315, altdeg=40).shade(
            z, cmap=plt.get_cmap("gray"), vmin=bottom, vmax=top, blend_mode="soft"
        )
        if inside is not None:  # no surface outside the container
            z = np.where(inside[part], z, np.nan)
        ax.plot_surface(
            xx[part],
            yy[part],
            z,
            facecolors=shaded,
            linewidth=0,
            antialiased=False,
            shade=False,
        )
        ax.set_box_aspect((1, 1, 0.4))
        ax.view_init(elev=40, azim=-60)
        ax.set_zlim(bottom, top)
        ax.set_axis_off()
        if titles is not None:
            ax.set_title(titles[i])
    return _finish(fig, filename)


def _finish(fig: mpl.figure.Figure, filename: str | Path | None) -> mpl.figure.Figure:
    """Save and close `fig` if a filename is given."""
    if filename is not None:
        # complete at every moment: a failed write leaves the earlier file
        with atomic_file(filename) as file:
            fig.savefig(file, dpi=100, format=Path(filename).suffix[1:] or None)
        plt.close(fig)
        _logger.info("Wrote %s", filename)
    return fig


def movie(
    storage: StorageBase,
    filename: str | Path,
    *,
    framerate: float = 10,
    progress: bool = False,
    inside: np.ndarray | None = None,
) -> None:
    """Write an MP4 of the densities in `storage`, each frame drawn as
    :func:`shadowgraph` draws a still, through py-pde's movie writer.

    The frames go to :class:`pde.visualization.movies.Movie` (matplotlib's ffmpeg
    writer, with the ffmpeg of :func:`~pdegran.ffmpeg.matplotlib_ffmpeg`); the file
    appears complete or not at all.

    Args:
        storage (:class:`~pde.storage.base.StorageBase`): Frames, e.g. one phase of a
            :class:`~pdegran.trackers.PhaseSnapshotTracker`, so the movie does not
            flicker
        filename (str or :class:`~pathlib.Path`): Where to write the movie
        framerate (float): Frames per second
        progress (bool): Whether to show a progress bar
        inside (:class:`~numpy.ndarray`, optional): A container's mask: the cells
            outside are drawn in :data:`OUTSIDE_COLOUR` and left out of each frame's
            gray scale
    """
    from pde.tools.output import display_progress
    from pde.visualization.movies import Movie

    matplotlib_ffmpeg()
    frames = display_progress(storage.items(), total=len(storage), enabled=progress)
    fig, ax = plt.subplots(figsize=(4, 4), layout="constrained")
    image = None
    try:
        with (
            atomic_path(filename) as partial,
            Movie(str(partial), framerate=framerate) as writer,
        ):
            for t, field in frames:
                if image is None:
                    image = _shadow_image(ax, field, inside)
                else:  # each frame's gray scale spans its own range, as a still's
                    image.set_data(_masked(field, inside).T)
                    image.autoscale()
                ax.set_title(f"t = {t:g}")
                writer.add_figure(fig)
    finally:
        plt.close(fig)
    _logger.info("Wrote %s", filename)
