"""An ffmpeg for py-pde's movies where none is installed: the imageio-ffmpeg wheel's.

py-pde writes movies through two programs that look for ffmpeg differently:
:func:`pde.movie` through matplotlib (its ``animation.ffmpeg_path`` setting, by default
``"ffmpeg"`` looked up on the PATH) and :class:`pde.MovieStorage` through ffmpeg-python,
which always runs ``ffmpeg`` from the PATH. When no ffmpeg is on the PATH,
:func:`provide_ffmpeg` (called when pdegran is imported) links the wheel's binary as
``ffmpeg`` in a folder of the user's cache and puts that folder at the front of the
process's PATH, which serves both, and the processes this one starts. An ffmpeg that
is configured (on the PATH, or named by ``animation.ffmpeg_path``) is never
overridden. Reading a :class:`pde.MovieStorage` back also needs ``ffprobe``, which the
wheel does not carry: that needs an FFmpeg installation.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import shutil
import sys
import tempfile
import uuid
from importlib import resources
from pathlib import Path

_logger = logging.getLogger(__name__)

NO_FFMPEG_MESSAGE = (
    "Movies need ffmpeg: install the 'imageio-ffmpeg' package (pip install "
    "imageio-ffmpeg, a dependency of pdegran) or put an ffmpeg program on the PATH"
)
"""str: what to do when no ffmpeg can be found"""
EXECUTABLE = "ffmpeg.exe" if sys.platform.startswith("win") else "ffmpeg"
"""str: the name under which programs look for ffmpeg on the PATH"""


def wheel_ffmpeg() -> str | None:
    """The ffmpeg binary of the imageio-ffmpeg wheel, found without running it.

    ``IMAGEIO_FFMPEG_EXE`` takes precedence, as in imageio-ffmpeg. The binary is looked
    up in the wheel's ``binaries`` folder rather than by
    :func:`imageio_ffmpeg.get_ffmpeg_exe`, which runs it once (about 50 ms) and would
    slow down ``import pdegran``.

    Returns:
        str: the path of the binary, or None if the wheel is not installed
    """
    explicit = os.environ.get("IMAGEIO_FFMPEG_EXE")
    if explicit:
        return explicit
    try:
        folder = resources.files("imageio_ffmpeg") / "binaries"
    except ModuleNotFoundError:
        return None
    binaries = [
        path
        for path in folder.iterdir()
        if path.name.startswith("ffmpeg") and os.access(path, os.X_OK)
    ]
    return str(binaries[0]) if len(binaries) == 1 else None


def _link_folder(binary: str) -> Path | None:
    """A folder holding ``ffmpeg`` as a link to ``binary``, made once and kept.

    The folder lies in the user's cache (``$XDG_CACHE_HOME`` or ``~/.cache``), named
    after the binary, so that processes share it and a killed process leaves no
    folder behind; the link is made under a unique name and renamed into place, which
    is atomic when workers start at once (only a process killed between the two
    leaves its uniquely named link). Where the cache cannot be written, a private
    temporary folder is used and removed when the process ends.
    """
    digest = hashlib.sha1(binary.encode(), usedforsecurity=False).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    folder = cache / "pdegran" / f"ffmpeg-{digest}"
    link = folder / EXECUTABLE
    try:
        if not (link.is_symlink() and os.readlink(link) == binary):
            folder.mkdir(parents=True, exist_ok=True)
            # unique on every host sharing the folder (a home directory on a cluster)
            partial = folder / f".{EXECUTABLE}.{uuid.uuid4().hex}"
            partial.symlink_to(binary)
            os.replace(partial, link)
        return folder
    except OSError:
        _logger.debug("Could not link %s into %s", binary, folder)
    folder = Path(tempfile.mkdtemp(prefix="pdegran-ffmpeg-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    try:
        (folder / EXECUTABLE).symlink_to(binary)
    except OSError:  # no symbolic links (e.g. Windows without privileges)
        _logger.debug("Could not link %s into %s", binary, folder)
        return None
    return folder


def provide_ffmpeg() -> str | None:
    """Put the wheel's ffmpeg on the PATH unless an ffmpeg is found there already.

    The link to the binary lives in a folder of the user's cache (see
    ``_link_folder``); the folder goes first on the PATH of this process (and so
    of the processes it starts).

    Returns:
        str: the folder added to the PATH, or None if nothing was done
    """
    if shutil.which("ffmpeg") is not None:
        return None  # configured: ffmpeg-python and matplotlib's default find it
    binary = wheel_ffmpeg()
    folder = None if binary is None else _link_folder(binary)
    if folder is None:
        return None
    os.environ["PATH"] = os.pathsep.join([str(folder), os.environ.get("PATH", "")])
    _logger.debug("Put %s on the PATH as ffmpeg (through %s)", binary, folder)
    return str(folder)


def matplotlib_ffmpeg() -> str:
    """Make sure matplotlib (and so :func:`pde.movie`) finds an ffmpeg; return it.

    An ffmpeg named by matplotlib's ``animation.ffmpeg_path`` (by default looked up on
    the PATH) is kept; otherwise the setting is pointed at the wheel's binary.

    Raises:
        RuntimeError: if there is none, with a message saying how to get one
    """
    import matplotlib as mpl

    path = shutil.which(mpl.rcParams["animation.ffmpeg_path"])
    if path is not None:
        return path
    try:
        import imageio_ffmpeg

        path = imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as err:
        raise RuntimeError(NO_FFMPEG_MESSAGE) from err
    mpl.rcParams["animation.ffmpeg_path"] = path
    return path


__all__ = ["matplotlib_ffmpeg", "provide_ffmpeg", "wheel_ffmpeg"]
