"""Files that are complete at every moment: atomic writes, JSON and CSV values.

Every file pdegran writes for a run or a sweep goes through :func:`atomic_file`: the
content is written to a hidden file beside the target (named after the writing
process, so two processes never share one) and renamed over the target when it is
complete. A rename is atomic, so a reader, or a run resumed after a kill, sees the old
file or the new one, never half of one. What a crash of the machine may still damage
(nothing is synced to disk) is found by checksums written inside the files
(:func:`write_npz` with ``checksum``, :func:`read_npz`, :func:`json_digest`), which
raise a :class:`DamagedFileError` naming the file. A write that fails (a full disk,
a file-size limit) raises an :class:`OSError` that names the target
(:func:`write_error`) and leaves the target as it was.

An output directory is written by one process at a time: :class:`DirectoryLock` holds
an advisory lock (``flock``) on it, which the kernel releases when the process ends,
however it ends, so a killed run never leaves a stuck lock.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import logging
import math
import os
import re
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

try:
    import fcntl
except ImportError:  # not on Windows: no lock
    fcntl = None

if TYPE_CHECKING:
    from collections.abc import Iterable, Iterator

_logger = logging.getLogger(__name__)


class DirectoryBusyError(ValueError):
    """Another live process is writing into the output directory."""


class WriteError(OSError):
    """A write failed (a full disk, a file-size limit); ``filename`` names the file."""


class DamagedFileError(ValueError):
    """A file is truncated or corrupted: it does not hold what its checksum says."""

    def __init__(self, path: str | Path, reason: str):
        """
        Args:
            path (str or :class:`~pathlib.Path`): The damaged file
            reason (str): What is wrong with it
        """
        super().__init__(f"{path} is damaged ({reason})")
        self.path = Path(path)
        self.reason = reason


def write_error(err: BaseException, path: str | Path) -> WriteError:
    """A :class:`WriteError` that names `path` and the cause of a failed write.

    Python's own errors of a failed ``write`` carry no file name, and HDF5's reach
    h5py as a :class:`RuntimeError` whose message holds ``errno = N``.

    Args:
        err: The error of the failed write
        path: The file that was being written

    Returns:
        :class:`WriteError`: with ``errno``, ``strerror`` and ``filename`` set
    """
    number = getattr(err, "errno", None)
    if number is None:
        found = re.search(r"errno = (\d+)", str(err))
        number = int(found.group(1)) if found else None
    reason = os.strerror(number) if number else str(err)
    return WriteError(number or 0, reason, str(path))


@contextlib.contextmanager
def _replacing(path: Path, partial: Path) -> Iterator[Path]:
    """`partial`, which replaces `path` when the block ends without error (and is
    removed when it raises, leaving `path` as it was)."""
    try:
        yield partial
        os.replace(partial, path)
    except WriteError:
        raise
    except OSError as err:
        raise write_error(err, path) from err
    finally:
        partial.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_file(path: str | Path) -> Iterator[IO[bytes]]:
    """A binary file whose content replaces `path` when the block ends without error.

    Args:
        path (str or :class:`~pathlib.Path`): The file to write

    Yields:
        The open file; if the block raises, `path` is left as it was
    """
    path = Path(path)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    with _replacing(path, partial), partial.open("wb") as file:
        yield file


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A path for another program to write `path` at, replacing it when the block
    ends without error.

    The path keeps the suffix of `path`, by which programs such as ffmpeg choose the
    format.

    Args:
        path (str or :class:`~pathlib.Path`): The file to write

    Yields:
        :class:`~pathlib.Path`: where to write; if the block raises, `path` is left
        as it was
    """
    path = Path(path)
    partial = path.with_name(f".{path.stem}.{os.getpid()}.partial{path.suffix}")
    with _replacing(path, partial):
        yield partial


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Write `data` (text as UTF-8) to `path` through :func:`atomic_file`."""
    with atomic_file(path) as file:
        file.write(data.encode() if isinstance(data, str) else data)


def write_json(path: str | Path, data: Any, *, indent: int | None = 2) -> None:
    """Write `data` as JSON (nan and inf refused) through :func:`atomic_file`."""
    write_atomic(path, json.dumps(data, indent=indent, allow_nan=False))


def write_npz(path: str | Path, *, checksum: bool = False, **arrays: np.ndarray):
    """Write arrays to an ``.npz`` archive through :func:`atomic_file`.

    Args:
        path (str or :class:`~pathlib.Path`): The archive
        checksum (bool): Whether to add the :func:`array_digest` of the arrays as
            the entry ``sha256``, which :func:`read_npz` checks
        **arrays: The arrays, by name
    """
    if checksum:
        arrays = {**arrays, CHECKSUM: np.array(array_digest(arrays))}
    with atomic_file(path) as file:
        np.savez(file, **arrays)


CHECKSUM = "sha256"
"""str: the entry of an archive (and the key of a JSON record) holding its checksum"""


def array_digest(arrays: dict[str, np.ndarray]) -> str:
    """The SHA-256 (hex) of named arrays: names, types, shapes and values."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{array.dtype.str}:{array.shape};".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def read_npz(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of an archive :func:`write_npz` wrote with its checksum.

    Args:
        path (str or :class:`~pathlib.Path`): The archive

    Returns:
        dict: the arrays by name, the checksum removed

    Raises:
        DamagedFileError: if the archive cannot be read, lacks its checksum or holds
            other arrays than it says
        FileNotFoundError: if there is no such file
    """
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
    except FileNotFoundError:
        raise
    except Exception as err:  # any damage: zip, header or data
        raise DamagedFileError(path, f"{type(err).__name__}: {err}") from None
    stored = arrays.pop(CHECKSUM, None)
    if stored is None:
        raise DamagedFileError(path, "no checksum")
    if str(stored) != array_digest(arrays):
        raise DamagedFileError(path, "its checksum does not match its content")
    return arrays


def json_digest(value: Any) -> str:
    """The SHA-256 (hex) of JSON values, written canonically (sorted keys)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def json_native(value: Any) -> Any:
    """`value` as JSON allows it: NumPy scalars as Python ones, nan and inf as None."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _csv_value(value: Any) -> str:
    """A CSV cell: empty for None, lower-case booleans, exact floats."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def csv_table(header: list[str], rows: list[list[Any]]) -> bytes:
    """CSV text of `rows` under `header` (floats written exactly, None as empty)."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[_csv_value(v) for v in row] for row in rows])
    return text.getvalue().encode()


class DirectoryLock:
    """An exclusive lock on an output directory while this process writes there.

    The lock is an advisory ``flock`` on the directory itself, so it writes nothing.
    The kernel releases it when the holding process ends, even by SIGKILL, so the lock
    of a dead process is taken over by the next run. ``flock`` does not lock across
    the machines of a network file system that lacks it.
    """

    def __init__(self, folder: str | Path):
        """
        Args:
            folder (str or :class:`~pathlib.Path`): The output directory (it must
                exist)
        """
        self.path = Path(folder)
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock, or refuse at once if another process holds it.

        Raises:
            DirectoryBusyError: if another live process holds the lock
        """
        fd = os.open(self.path, os.O_RDONLY)
        if fcntl is None:
            _logger.warning("No file locks on this system: %s is not locked", self.path)
        else:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                msg = (
                    f"{self.path} is being written by another process; wait for it "
                    "to finish or stop it first"
                )
                raise DirectoryBusyError(msg) from None
            except BaseException:
                os.close(fd)
                raise
        self._fd = fd

    def release(self) -> None:
        """Give the lock up (closing the descriptor releases the ``flock``)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> DirectoryLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


@contextlib.contextmanager
def locked_directory(folder: str | Path) -> Iterator[list[Path]]:
    """Create an output directory if needed and hold its :class:`DirectoryLock`.

    Args:
        folder (str or :class:`~pathlib.Path`): The output directory

    Yields:
        list of :class:`~pathlib.Path`: the folders this call created, innermost
        first (so that a caller can remove them again if its work fails)

    Raises:
        ValueError: if the output is not a directory or cannot be created
        DirectoryBusyError: if another live process writes into the directory
    """
    path = Path(folder)
    if path.exists() and not path.is_dir():
        msg = f"The output {path} is not a directory"
        raise ValueError(msg)
    created = [p for p in (path, *path.parents) if not p.exists()]
    lock = DirectoryLock(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        lock.acquire()
    except OSError as err:
        remove_empty_folders(created)
        raise unwritable_directory(path, err) from None
    try:
        yield created
    finally:
        lock.release()


def unwritable_directory(path: Path, err: OSError) -> ValueError:
    """The error for an output directory that cannot be created or written."""
    reason = err.strerror or str(err)
    msg = f"Cannot create or write the output directory {path}: {reason}"
    return ValueError(msg)


def remove_empty_folders(folders: Iterable[Path]) -> None:
    """Remove those of `folders` that are empty, in the order given."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


__all__ = [
    "CHECKSUM",
    "DamagedFileError",
    "DirectoryBusyError",
    "DirectoryLock",
    "WriteError",
    "array_digest",
    "atomic_file",
    "atomic_path",
    "csv_table",
    "json_digest",
    "json_native",
    "locked_directory",
    "read_npz",
    "remove_empty_folders",
    "unwritable_directory",
    "write_atomic",
    "write_error",
    "write_json",
    "write_npz",
]
