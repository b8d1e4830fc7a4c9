"""A py-pde file storage that survives a killed process.

py-pde's :class:`~pde.FileStorage` keeps its HDF5 file open and completes it only when
writing ends: after a SIGKILL the file holds no frame. HDF5 is not crash-safe while a
file is open for writing (SWMR mode is, but a file left in SWMR mode opens only with
``swmr=True``, which :class:`~pde.FileStorage` does not pass).
:class:`DurableFileStorage` therefore never writes the file while it has its name:
frames go into a second file, which is then renamed over it. A rename is atomic, so the
file is a complete, closed HDF5 file at every moment and holds every frame appended
before; a file left half-written by a kill has another name and is never read.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import zlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pde import FileStorage
from pde.storage.base import StorageBase
from pde.tools.misc import hdf_write_attributes

from .budget import WriteBudget
from .io import DamagedFileError, WriteError, write_error

if TYPE_CHECKING:
    from collections.abc import Iterator

    from pde.fields.base import FieldBase
    from pde.storage.base import InfoDict, WriteModeType

GZIP_LEVEL = 1
"""int: the compression level of frames, whose bytes are shuffled first (HDF5's shuffle
filter): level 4 (h5py's default) compressed density frames no better in five times
the time; shuffled, a 64^2 frame of squares deflates to 0.84 of its size in 0.52 of
the time that it takes unshuffled (to 0.95)"""

_FILTERS = {
    (): (False, False),
    (1,): (False, True),
    (2,): (True, False),
    (2, 1): (True, True),
}
"""dict: (shuffle, deflate) of each HDF5 filter pipeline (deflate 1, shuffle 2) whose
chunks the storage encodes itself"""


class DurableFileStorage(FileStorage):
    """A :class:`~pde.FileStorage` whose file is complete after every frame.

    A process killed at any moment (SIGKILL included) leaves a file that
    :class:`~pde.FileStorage` reads, with every frame appended before the kill. The
    storage keeps a second file one frame behind, the spare (``.NAME.spare`` beside
    the file). A frame is appended to the spare, together with the frame it lacks; the
    file is kept under a second name by a hard link, the spare is renamed over it, and
    the old file becomes the next spare. Each frame is compressed once and written
    twice, so the cost per frame does not grow with the file. Where the file system has
    no hard links, each frame goes into a full copy of the file instead. Files left by
    a kill beside the file are removed when writing starts again. The layout and
    attributes are those of :class:`~pde.FileStorage`, and reading is inherited from it.
    This protects against the process dying, not against the machine losing power
    (nothing is synced to disk).

    With `max_overhead`, frames wait in memory and are written together once the
    time since the last write is long enough for writing to take at most that share
    of the run (:class:`~pdegran.core.budget.WriteBudget`): a killed run then keeps
    the frames up to its last write, and :meth:`commit` (which a
    :class:`~pdegran.CheckpointTracker` calls before it records the file's length)
    writes the waiting frames at once. Reading the storage shows written frames only.
    """

    def __init__(
        self,
        filename: str | Path,
        *,
        info: InfoDict | None = None,
        write_mode: WriteModeType = "truncate_once",
        compression: bool = True,
        max_overhead: float | None = None,
    ):
        """
        Args:
            filename (str or :class:`~pathlib.Path`): The HDF5 file
            info (dict): Extra information stored with the data
            write_mode (str): As for :class:`~pde.FileStorage`: "truncate_once",
                "truncate", "append" (keeps the frames in the file) or "readonly"
            compression (bool): Whether a new file stores frames compressed (HDF5's
                shuffle and gzip filters; frames appended to a file are stored as
                its frames are)
            max_overhead (float): Largest share of the run's time spent writing
                frames, in (0, 1]; None writes every frame when it comes
        """
        self._budget = WriteBudget(max_overhead)
        super().__init__(
            filename,
            info=info,
            write_mode=write_mode,
            compression=compression,
            keep_opened=False,
        )
        self.close()  # FileStorage opened an existing file for reading
        self._length = 0
        self._digests: list[bytes] = []  # of each frame, while writing
        self._behind: list[tuple[Any, float]] | None = None  # what the spare lacks
        self._waiting: list[tuple[Any, float]] = []  # frames not written yet
        # how frames are written (_start_spare): as encoded chunks, shuffled, deflated
        self._direct = self._shuffle = self._deflate = False

    def __len__(self) -> int:
        """The number of stored frames (counted while writing, else read)."""
        if self._is_writing:
            return self._length
        return super().__len__()

    def _beside(self, kind: str) -> Path:
        """A hidden file beside the file: "partial", "spare" or "link"."""
        return self.filename.with_name(f".{self.filename.name}.{kind}")

    def _remove_beside(self) -> None:
        """Remove the files beside the file (e.g. left by a killed process)."""
        for kind in ("partial", "spare", "link"):
            self._beside(kind).unlink(missing_ok=True)
        self._behind = None

    @contextlib.contextmanager
    def _naming_failures(self) -> Iterator[None]:
        """Turn a failed write into an :class:`OSError` that names the file.

        HDF5's write errors reach h5py as :class:`RuntimeError`; Python's own carry
        no file name. The file still holds every frame appended before.
        """
        try:
            yield
        except WriteError:
            raise
        except (OSError, RuntimeError) as err:
            raise write_error(err, self.filename) from err

    @contextlib.contextmanager
    def _replacing(self, *, copy: bool = True) -> Iterator[Any]:
        """An open HDF5 copy of the file that replaces the file when the block ends."""
        import h5py

        self.close()  # a reading handle would keep the replaced file
        partial = self._beside("partial")
        try:
            with self._naming_failures():
                if copy:
                    shutil.copyfile(self.filename, partial)
                with h5py.File(partial, "a" if copy else "w") as hdf:
                    yield hdf
                    hdf_write_attributes(hdf, self.info)
                os.replace(partial, self.filename)
        except BaseException:
            partial.unlink(missing_ok=True)
            raise

    def _create_file(self) -> None:
        """Write a file without frames."""
        self.filename.parent.mkdir(parents=True, exist_ok=True)
        kwargs: dict[str, Any] = {}
        if self.compression:  # shuffled, the bytes of a value deflate faster and better
            kwargs = {
                "compression": "gzip",
                "compression_opts": GZIP_LEVEL,
                "shuffle": True,
            }
        with self._replacing(copy=False) as hdf:
            for name, shape, dtype in [
                ("times", (), np.double),
                ("data", self.data_shape, self.dtype),
            ]:
                hdf.create_dataset(
                    name,
                    shape=(0, *shape),
                    maxshape=(None, *shape),
                    chunks=(1, *shape),
                    dtype=dtype,
                    **kwargs,
                )
        self._length = 0

    def _start_spare(self) -> None:
        """Make the spare a copy of the file; learn how its frames are stored."""
        import h5py

        self._remove_beside()
        with h5py.File(self.filename, "r") as hdf:
            data = hdf["data"]
            # whole encoded frames can be written directly into one-frame chunks (as
            # here and in py-pde's files) where the storage knows the filters, else
            # HDF5 encodes them
            plist = data.id.get_create_plist()
            pipeline = tuple(
                plist.get_filter(i)[0] for i in range(plist.get_nfilters())
            )
            one_frame = data.chunks == (1, *self.data_shape)
            self._direct = one_frame and pipeline in _FILTERS
            self._shuffle, self._deflate = _FILTERS.get(pipeline, (False, False))
        with self._naming_failures():
            shutil.copyfile(self.filename, self._beside("spare"))
        self._behind = []

    def start_writing(self, field: FieldBase, info: InfoDict | None = None) -> None:
        """Initialize the storage for writing `field`-like data.

        Args:
            field (:class:`~pde.fields.FieldBase`): An example of the data
            info (dict): Extra information stored with the data
        """
        if self._is_writing:
            msg = f"{self.__class__.__name__} is already in writing mode"
            raise RuntimeError(msg)
        self._remove_beside()
        self._waiting = []
        keep = self.write_mode == "append" and self.filename.is_file()
        if keep:
            self._length = len(self)  # reads the file's info and data shape
            self._digests = self._read_digests(self._length)
        else:
            self._digests = []
            self._data_shape = self._dtype = None  # a new file may hold other data
        StorageBase.start_writing(self, field, info)  # checks the data shape
        if info:
            self.info.update(info)
        self.close()
        if not keep:
            self._create_file()
        self._start_spare()
        if self.write_mode == "truncate_once":
            self.write_mode = "append"
        self._is_writing = True

    def _encode(self, data: np.ndarray) -> bytes | np.ndarray:
        """A frame as its chunk (as HDF5's shuffle and gzip filters encode it), or as
        is."""
        if not self._direct:
            return data.copy()
        chunk = np.ascontiguousarray(data, dtype=self.dtype)
        if self._shuffle:  # the first byte of every value, then the second, ...
            chunk = chunk.view(np.uint8).reshape(-1, chunk.itemsize).T
        chunk = chunk.tobytes()  # in the order of the (transposed) view
        return zlib.compress(chunk, GZIP_LEVEL) if self._deflate else chunk

    def _write_frames(self, hdf, frames: list[tuple[Any, float]], start: int) -> None:
        """Write encoded frames into an open file from index `start` on."""
        data, times = hdf["data"], hdf["times"]
        for n, (frame, time) in enumerate(frames, start):
            data.resize(n + 1, axis=0)
            if self._direct:
                data.id.write_direct_chunk((n,) + (0,) * len(self.data_shape), frame)
            else:
                data[n] = frame
            times.resize(n + 1, axis=0)
            times[n] = time
        self.info["data_length"] = start + len(frames)

    @property
    def max_overhead(self) -> float | None:
        """float: largest share of the run's time spent writing frames (None: all
        frames are written when they come)"""
        return self._budget.share

    def _append_data(self, data: np.ndarray, time: float) -> None:
        """Append one frame, written now or with the next ones (`max_overhead`)."""
        if not self._is_writing:
            msg = f"Writing not initialized. Call `{type(self).__name__}.start_writing`"
            raise RuntimeError(msg)
        self._waiting.append((self._encode(data), float(time)))
        self._digests.append(_frame_digest(np.asarray(data, dtype=self.dtype), time))
        self._length += 1
        if self._budget.due():
            self.commit()

    def commit(self) -> None:
        """Write the frames that wait: to the spare, which then replaces the file."""
        import h5py

        if not self._waiting:
            return
        frames, start = self._waiting, self._length - len(self._waiting)
        with self._budget.spending():
            if self._behind is None:  # no hard links: write a copy of the file
                with self._replacing() as hdf:
                    self._write_frames(hdf, frames, start)
            else:
                try:
                    with self._naming_failures():
                        behind = len(self._behind)
                        with h5py.File(self._beside("spare"), "a") as hdf:
                            self._write_frames(
                                hdf, self._behind + frames, start - behind
                            )
                            hdf_write_attributes(hdf, self.info)
                        self._swap()
                except OSError:
                    with contextlib.suppress(OSError):  # the spare may be half written
                        self._remove_beside()
                    raise
                if self._behind is not None:
                    self._behind = frames
        self._waiting = []

    def digest(self, length: int) -> str:
        """The SHA-256 (hex) of the first `length` frames written, their times
        included (:meth:`file_digest` is the same read from the file).

        Args:
            length (int): The number of frames, at most those written
        """
        if not self._is_writing or length > len(self._digests):
            msg = f"{self.filename}: {length} frames were not written in this session"
            raise ValueError(msg)
        return hashlib.sha256(b"".join(self._digests[:length])).hexdigest()

    def file_digest(self, length: int) -> str:
        """The :meth:`digest` of the first `length` frames, read from the file.

        Raises:
            DamagedFileError: if the file cannot be read or holds fewer frames
        """
        return hashlib.sha256(b"".join(self._read_digests(length))).hexdigest()

    def _read_digests(self, length: int) -> list[bytes]:
        """The digest of each of the first `length` frames of the file."""
        import h5py

        self.close()
        try:
            with h5py.File(self.filename, "r") as hdf:
                data, times = hdf["data"], hdf["times"]
                stored = min(len(data), len(times))
                if stored < length:
                    reason = f"{stored} frames, fewer than the {length} recorded"
                    raise DamagedFileError(self.filename, reason)
                return [_frame_digest(data[n], times[n]) for n in range(length)]
        except DamagedFileError:
            raise
        except Exception as err:  # any damage: HDF5's metadata, chunks, filters
            raise DamagedFileError(
                self.filename, f"{type(err).__name__}: {err}"
            ) from None

    def _swap(self) -> None:
        """Rename the spare over the file; the old file becomes the spare."""
        self.close()  # a reading handle would keep the replaced file
        spare, link = self._beside("spare"), self._beside("link")
        try:
            os.link(self.filename, link)  # the old file keeps a name
        except OSError:  # no hard links here: write copies from now on
            os.replace(spare, self.filename)
            self._behind = None
            return
        os.replace(spare, self.filename)
        os.replace(link, spare)

    def truncate(self, length: int) -> None:
        """Drop the frames after the first `length` (e.g. those after a checkpoint).

        Args:
            length (int): Number of frames to keep
        """
        self.commit()
        current = len(self)
        if not 0 <= length <= current:
            msg = f"{self.filename} holds {current} frames, cannot keep {length}"
            raise ValueError(msg)
        if length == current:
            return
        with self._replacing() as hdf:
            for name in ("data", "times"):
                hdf[name].resize(length, axis=0)
            self.info["data_length"] = length
        self._length = length
        del self._digests[length:]
        if self._is_writing:
            self._start_spare()

    def end_writing(self) -> None:
        """Finish writing: store the final information, remove the spare."""
        if not self._is_writing:
            return
        self.commit()
        with self._replacing():
            pass  # the copy takes the current info
        self._remove_beside()
        self._is_writing = False

    def clear(self, clear_data_shape: bool = False) -> None:
        """Remove the file and its stored frames."""
        self.close()
        self.filename.unlink(missing_ok=True)
        self._remove_beside()
        self._length, self._waiting = 0, []
        self._digests = []
        StorageBase.clear(self, clear_data_shape=clear_data_shape)


def _frame_digest(data: np.ndarray, time: float) -> bytes:
    """The SHA-256 of a frame as stored: its time (float64) and its values."""
    digest = hashlib.sha256(np.float64(time).tobytes())
    digest.update(np.ascontiguousarray(data).tobytes())
    return digest.digest()


__all__ = ["DurableFileStorage"]
