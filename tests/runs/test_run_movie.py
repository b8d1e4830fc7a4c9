"""The movie of a run in a container masks the outside, as its stills do."""

from __future__ import annotations

from movie_frames import movie_frames, outside_pixels

from pdegran.cli import main


def test_run_movie_masks_the_outside_of_the_container(tmp_path):
    """``--movie`` in a circular cell: every frame shows the masked colour, so the
    runner passed the scene's container (unmasked, the empty outside is black)."""
    out = tmp_path / "circle"
    argv = ["run", "circle-squares", "--steps", "6", "--size", "32", "--movie"]
    assert main([*argv, "--no-progress", "--out", str(out)]) == 0
    frames = movie_frames(out / "movie.mp4")
    assert len(frames) >= 2
    for frame in frames:
        assert outside_pixels(frame).mean() > 0.1  # 21 % of the cells are outside
