"""py-pde's own movies after ``import pdegran``, with no ffmpeg installed."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import imageio_ffmpeg
import matplotlib as mpl
import pytest

from pdegran.ffmpeg import matplotlib_ffmpeg, provide_ffmpeg, wheel_ffmpeg

MOVIES = """
import os
import shutil
import pde
import pdegran

assert os.path.samefile(shutil.which("ffmpeg"), pdegran.ffmpeg.wheel_ffmpeg())
grid = pde.CartesianGrid([[0, 16], [0, 16]], 16, periodic=True)
state = pdegran.initial_state(grid, seed=0)
eq = pdegran.GranularPDE(alpha=3, epsilon=-3, radius=3)
movies = [pde.MovieStorage(f"phase{i}.mkv", vmax=30, write_times=True) for i in (0, 1)]
to_movies = pdegran.trackers.PhaseSnapshotTracker(5, storages=movies)
phases = pdegran.trackers.PhaseSnapshotTracker(5)
eq.solve(state, t_range=20, tracker=[to_movies, phases])
pde.movie(phases.storages[1], "phase1.mp4", progress=False)
try:
    pde.MovieStorage("phase0.mkv")[0]
except FileNotFoundError as err:  # reading needs ffprobe, which the wheel lacks
    print(err)
"""


def path_without_ffmpeg() -> str:
    """The PATH without the folders that hold ffmpeg or ffprobe."""
    folders = os.environ.get("PATH", "").split(os.pathsep)
    return os.pathsep.join(
        folder
        for folder in folders
        if not any(shutil.which(name, path=folder) for name in ("ffmpeg", "ffprobe"))
    )


@pytest.mark.slow
def test_py_pde_movies_work_without_system_ffmpeg(tmp_path):
    """pde.movie of one phase, and pde.MovieStorage as the phases tracker's storages."""
    env = os.environ | {
        "PATH": path_without_ffmpeg(),
        "MPLBACKEND": "agg",
        "XDG_CACHE_HOME": str(tmp_path / "cache"),
    }
    env.pop("IMAGEIO_FFMPEG_EXE", None)
    out = subprocess.run(
        [sys.executable, "-c", MOVIES],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "ffprobe" in out
    frames = {"phase0.mkv": 5, "phase1.mkv": 4, "phase1.mp4": 4}  # 0, 6, 10, 16, 20
    # and 1, 5, 11, 15: interrupts every 5 steps, each followed by the next step
    for name, count in frames.items():
        assert imageio_ffmpeg.count_frames_and_secs(tmp_path / name)[0] == count


def test_wheel_binary_goes_first_on_the_path(monkeypatch, tmp_path):
    """Without ffmpeg on the PATH, a link to the wheel's binary in the user's cache is
    put first; later processes reuse it, so a killed one leaves nothing behind."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv("IMAGEIO_FFMPEG_EXE", raising=False)
    folders = []
    for _ in range(2):
        monkeypatch.setenv("PATH", str(tmp_path))
        folders.append(provide_ffmpeg())
        assert os.environ["PATH"].split(os.pathsep)[0] == folders[-1]
        found = shutil.which("ffmpeg")
        assert os.path.samefile(found, imageio_ffmpeg.get_ffmpeg_exe())
        assert os.path.samefile(found, wheel_ffmpeg())
    assert folders[0] == folders[1]
    assert Path(folders[0]).parent == tmp_path / "cache" / "pdegran"
    assert sorted(os.listdir(folders[0])) == ["ffmpeg"]


def test_unwritable_cache_falls_back_to_a_private_folder(monkeypatch, tmp_path):
    """Where the cache cannot be written, the link goes into a temporary folder."""
    blocked = tmp_path / "not-a-folder"
    blocked.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("IMAGEIO_FFMPEG_EXE", raising=False)
    folder = provide_ffmpeg()
    try:
        assert Path(folder).name.startswith("pdegran-ffmpeg-")
        assert os.path.samefile(shutil.which("ffmpeg"), wheel_ffmpeg())
    finally:
        shutil.rmtree(folder)


def test_configured_ffmpeg_is_never_overridden(monkeypatch, tmp_path):
    """An ffmpeg on the PATH, or named by matplotlib's setting, is kept."""
    own = tmp_path / "ffmpeg"
    own.write_text("#!/bin/sh\n")
    own.chmod(0o755)
    monkeypatch.setenv("PATH", str(tmp_path))
    assert provide_ffmpeg() is None
    assert os.environ["PATH"] == str(tmp_path)
    monkeypatch.setitem(mpl.rcParams, "animation.ffmpeg_path", str(own))
    assert matplotlib_ffmpeg() == str(own)
    assert mpl.rcParams["animation.ffmpeg_path"] == str(own)


def test_matplotlib_falls_back_to_the_wheel(monkeypatch):
    """A setting that names no program is pointed at the imageio-ffmpeg binary."""
    monkeypatch.setitem(mpl.rcParams, "animation.ffmpeg_path", "no-such-ffmpeg")
    path = matplotlib_ffmpeg()
    assert "imageio_ffmpeg" in path
    assert mpl.rcParams["animation.ffmpeg_path"] == path
