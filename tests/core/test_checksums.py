"""Checksums that find damaged files: archives written with a SHA-256 and the
digest of a durable trajectory's frames."""

from __future__ import annotations

import h5py
import numpy as np
import pde
import pytest

from pdegran import DurableFileStorage
from pdegran.core.io import DamagedFileError, read_npz, write_npz


def test_a_checked_archive_finds_any_cut_or_flipped_byte(tmp_path, rng):
    """Cut at any offset: damaged. A byte flipped: damaged, or (where it hit bytes
    that hold no value, a zip header's date say) the same arrays; never others."""
    path = tmp_path / "state.npz"
    arrays = {"state": rng.random((5, 6)), "document": np.array('{"t": 3}')}
    write_npz(path, checksum=True, **arrays)
    intact = path.read_bytes()
    read = read_npz(path)
    assert read.keys() == arrays.keys()
    for offset in {0, len(intact) - 1, *rng.integers(len(intact), size=40)}:
        path.write_bytes(intact[:offset])
        with pytest.raises(DamagedFileError, match=r"state\.npz is damaged"):
            read_npz(path)
    for offset in rng.integers(len(intact), size=200):
        content = bytearray(intact)
        content[offset] ^= int(rng.integers(1, 256))
        path.write_bytes(bytes(content))
        try:
            read = read_npz(path)
        except DamagedFileError:
            continue
        for name, value in arrays.items():
            np.testing.assert_array_equal(read[name], value)
    write_npz(path, **arrays)  # without its checksum
    with pytest.raises(DamagedFileError, match="no checksum"):
        read_npz(path)


def test_the_frames_digest_finds_a_changed_frame(tmp_path, rng):
    """A frame changed in place (the file still reads): the digest of the frames up
    to it differs from the one recorded while writing, that of those before not."""
    grid = pde.CartesianGrid([[0, 1], [0, 1]], 8, periodic=True)
    storage = DurableFileStorage(tmp_path / "run.h5", compression=False)
    field = pde.ScalarField.random_uniform(grid, rng=rng)
    storage.start_writing(field)
    for t in range(3):
        storage.append(field + t, t)
    recorded = [storage.digest(n) for n in range(4)]
    storage.end_writing()
    assert [storage.file_digest(n) for n in range(4)] == recorded
    with h5py.File(tmp_path / "run.h5", "a") as hdf:
        hdf["data"][1] = hdf["data"][1] * 1.5
    assert storage.file_digest(1) == recorded[1]
    assert storage.file_digest(2) != recorded[2]
    with pytest.raises(DamagedFileError, match="fewer than the 4 recorded"):
        storage.file_digest(4)
    (tmp_path / "run.h5").write_bytes((tmp_path / "run.h5").read_bytes()[:500])
    with pytest.raises(DamagedFileError, match=r"run\.h5 is damaged"):
        storage.file_digest(1)
