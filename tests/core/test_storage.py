"""The durable file storage: complete after every frame, read by py-pde."""

from __future__ import annotations

import os
import runpy
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pde
import pytest

from pdegran import DurableFileStorage


@pytest.fixture
def fields(rng):
    """Five random fields on a small grid."""
    grid = pde.CartesianGrid([[0, 8], [0, 6]], [8, 6], periodic=True)
    return [pde.ScalarField(grid, rng.uniform(0, 10, (8, 6))) for _ in range(5)]


def test_file_is_complete_after_every_frame(tmp_path, fields):
    """While writing, pde.FileStorage reads every frame appended so far."""
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path, info={"note": "x"})
    storage.start_writing(fields[0], info={"solver": {"steps": 3}})
    for i, field in enumerate(fields):
        storage.append(field, 2.0 * i)
        with pde.FileStorage(path, write_mode="read_only") as reread:
            assert len(reread) == i + 1
            np.testing.assert_array_equal(reread.times, 2.0 * np.arange(i + 1))
            np.testing.assert_array_equal(reread[-1].data, field.data)
            assert reread.info["solver"] == {"steps": 3}
    storage.end_writing()
    reread = pde.FileStorage(path, write_mode="read_only")
    assert reread.info["note"] == "x"
    assert reread.info["data_length"] == len(fields)
    assert reread[0].grid == fields[0].grid
    assert not list(tmp_path.glob(".*"))  # no copy is left behind


def frames_in(path) -> tuple[np.ndarray, np.ndarray]:
    """The times and data a file holds, as py-pde reads them."""
    with pde.FileStorage(path, write_mode="read_only") as reread:
        return np.array(reread.times), np.array(reread.data)


def test_with_max_overhead_frames_wait_and_are_written_together(tmp_path, fields):
    """Frames that come faster than writing allows wait in memory; commit() writes
    them, and the finished file equals one written frame by frame."""
    grouped = DurableFileStorage(tmp_path / "grouped.h5", max_overhead=1e-6)
    plain = DurableFileStorage(tmp_path / "plain.h5")
    for storage in (grouped, plain):
        storage.start_writing(fields[0])
    for t, field in enumerate(fields[:3]):
        grouped.append(field, t)
        plain.append(field, t)
    assert len(grouped) == 3  # counted, though two wait
    assert len(frames_in(grouped.filename)[0]) == 1  # the first is due at once
    grouped.commit()
    np.testing.assert_array_equal(frames_in(grouped.filename)[0], [0, 1, 2])
    for t, field in enumerate(fields[3:], 3):
        grouped.append(field, t)
        plain.append(field, t)
    grouped.truncate(4)  # writes what waits first
    plain.truncate(4)
    for storage in (grouped, plain):
        storage.end_writing()
    (t1, d1), (t2, d2) = frames_in(grouped.filename), frames_in(plain.filename)
    np.testing.assert_array_equal(t1, [0, 1, 2, 3])
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_array_equal(d1, d2)


def test_append_mode_keeps_frames_and_truncate_drops_them(tmp_path, fields):
    """ "append" continues a file (e.g. of a killed run); truncate keeps a prefix."""
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path)
    storage.start_writing(fields[0])
    for t, field in enumerate(fields[:3]):
        storage.append(field, t)
    storage.end_writing()

    storage = DurableFileStorage(path, write_mode="append")
    storage.start_writing(fields[0])
    storage.truncate(2)
    storage.append(fields[4], 2)
    storage.end_writing()
    reread = pde.FileStorage(path, write_mode="read_only")
    np.testing.assert_array_equal(reread.times, [0, 1, 2])
    np.testing.assert_array_equal(reread.data[-1], fields[4].data)
    with pytest.raises(ValueError, match="cannot keep 4"):
        storage.truncate(4)


def test_a_half_written_copy_is_never_read(tmp_path, fields):
    """A copy left by a killed process is removed when writing starts again."""
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path)
    storage.start_writing(fields[0])
    storage.append(fields[0], 0)
    partial = tmp_path / ".run.h5.partial"
    partial.write_bytes(b"half an HDF5 file")  # as a kill during a write leaves it
    assert len(pde.FileStorage(path, write_mode="read_only")) == 1
    DurableFileStorage(path, write_mode="append").start_writing(fields[0])
    assert not partial.exists()


class Killed(Exception):
    """Stands in for a kill at one moment of writing a frame."""


@pytest.mark.parametrize(
    "moment", ["spare written", "linked", "first rename", "second rename"]
)
def test_a_frame_interrupted_at_any_step_leaves_a_complete_file(
    tmp_path, fields, monkeypatch, moment
):
    """The file holds the frames before (or with) the interrupted one, and appending
    continues from it as from any file."""
    import pdegran.core.storage

    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path)
    storage.start_writing(fields[0])
    for t in range(3):
        storage.append(fields[t], t)
    calls = {"replace": 0}
    original = {"link": os.link, "replace": os.replace}

    def attributes(*args):
        raise Killed

    def link(*args):
        raise Killed

    def replace(*args):
        calls["replace"] += 1
        if calls["replace"] == {"first rename": 1, "second rename": 2}[moment]:
            raise Killed
        original["replace"](*args)

    with monkeypatch.context() as patch:
        if moment == "spare written":
            patch.setattr(pdegran.core.storage, "hdf_write_attributes", attributes)
        elif moment == "linked":
            patch.setattr(pdegran.core.storage.os, "link", link)
        else:
            patch.setattr(pdegran.core.storage.os, "replace", replace)
        with pytest.raises(Killed):
            storage.append(fields[3], 3)
    stored = stored_frames(path)
    assert stored == (4 if moment == "second rename" else 3)
    storage = DurableFileStorage(path, write_mode="append")
    storage.start_writing(fields[0])
    for t in range(stored, 5):
        storage.append(fields[t], t)
    storage.end_writing()
    with pde.FileStorage(path, write_mode="read_only") as reread:
        np.testing.assert_array_equal(reread.times, np.arange(5))
        np.testing.assert_array_equal(reread.data, [f.data for f in fields])
    assert not list(tmp_path.glob(".*"))


def test_without_hard_links_frames_go_into_copies(tmp_path, fields, monkeypatch):
    """A file system without hard links: the same file, each frame via a copy."""
    import pdegran.core.storage

    def no_link(*args):
        raise PermissionError

    monkeypatch.setattr(pdegran.core.storage.os, "link", no_link)
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path)
    storage.start_writing(fields[0])
    for t, field in enumerate(fields):
        storage.append(field, t)
        assert stored_frames(path) == t + 1
    storage.end_writing()
    with pde.FileStorage(path, write_mode="read_only") as reread:
        np.testing.assert_array_equal(reread.data, [f.data for f in fields])


@pytest.mark.parametrize("compression", [True, False])
def test_appends_to_a_file_py_pde_wrote(tmp_path, fields, compression):
    """A finished py-pde FileStorage, compressed or not, continues correctly."""
    path = tmp_path / "run.h5"
    storage = pde.FileStorage(path, compression=compression)
    storage.start_writing(fields[0])
    for t in range(2):
        storage.append(fields[t], t)
    storage.end_writing()
    storage = DurableFileStorage(path, write_mode="append")
    storage.start_writing(fields[0])
    for t in range(2, 5):
        storage.append(fields[t], t)
    storage.end_writing()
    with pde.FileStorage(path, write_mode="read_only") as reread:
        np.testing.assert_array_equal(reread.times, np.arange(5))
        np.testing.assert_array_equal(reread.data, [f.data for f in fields])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("compression", [True, False])
def test_frames_read_back_exactly_shuffled_and_deflated(
    tmp_path, rng, dtype, compression
):
    """A new file stores frames through HDF5's shuffle and gzip filters (or none);
    HDF5 decodes the chunks the storage encoded itself to the values appended."""
    import h5py

    grid = pde.CartesianGrid([[0, 8], [0, 6]], [8, 6], periodic=True)
    fields = [
        pde.ScalarField(grid, rng.uniform(0, 10, (8, 6)).astype(dtype), dtype=dtype)
        for _ in range(3)
    ]
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path, compression=compression)
    storage.start_writing(fields[0])
    for t, field in enumerate(fields):
        storage.append(field, t)
    storage.end_writing()
    with h5py.File(path, "r") as hdf:
        assert hdf["data"].shuffle is compression
        assert hdf["data"].compression == ("gzip" if compression else None)
        assert hdf["data"].dtype == dtype
    times, data = frames_in(path)
    np.testing.assert_array_equal(times, np.arange(3))
    np.testing.assert_array_equal(data, [f.data for f in fields])


def test_frames_of_a_file_with_other_filters_are_encoded_by_hdf5(tmp_path, fields):
    """Appending to a file whose filters the storage does not encode itself (here a
    checksum filter) leaves the encoding to HDF5."""
    import h5py

    path = tmp_path / "run.h5"
    storage = pde.FileStorage(path)
    storage.start_writing(fields[0])
    storage.append(fields[0], 0)
    storage.end_writing()
    with h5py.File(path, "a") as hdf:  # the same frames, with a checksum per chunk
        old = hdf["data"]
        values, attrs = old[...], dict(old.attrs)
        del hdf["data"]
        new = hdf.create_dataset(
            "data",
            data=values,
            maxshape=(None, *values.shape[1:]),
            chunks=(1, *values.shape[1:]),
            fletcher32=True,
        )
        new.attrs.update(attrs)
    storage = DurableFileStorage(path, write_mode="append")
    storage.start_writing(fields[0])
    for t in range(1, 5):
        storage.append(fields[t], t)
    storage.end_writing()
    times, data = frames_in(path)
    np.testing.assert_array_equal(times, np.arange(5))
    np.testing.assert_array_equal(data, [f.data for f in fields])


def test_other_data_shapes_are_refused_in_append_mode(tmp_path, fields):
    """Appending to a file of another grid fails before anything is written."""
    path = tmp_path / "run.h5"
    storage = DurableFileStorage(path)
    storage.start_writing(fields[0])
    storage.append(fields[0], 0)
    storage.end_writing()
    other = pde.ScalarField(pde.CartesianGrid([[0, 4], [0, 4]], 4, periodic=True))
    with pytest.raises(ValueError, match="shape"):
        DurableFileStorage(path, write_mode="append").start_writing(other)
    assert len(pde.FileStorage(path, write_mode="read_only")) == 1


def stored_frames(path):
    """The number of frames in a (possibly growing) file, 0 if there is none."""
    if not path.exists():
        return 0
    with pde.FileStorage(path, write_mode="read_only") as stored:
        return len(stored)


RECIPE = Path(__file__).parents[2] / "examples" / "restart" / "continue_killed_run.py"

KILLER = """
import os, runpy, signal, sys

count, when, recipe = int(sys.argv[1]), sys.argv[2], sys.argv[3]
replace, calls = os.replace, []


def replace_then_die(src, dst):
    hit = os.path.basename(dst) == "run.h5" and len(calls) == count - 1
    if os.path.basename(dst) == "run.h5":
        calls.append(dst)
    if hit and when == "before":  # the new frame is written, not yet in place
        os.kill(os.getpid(), signal.SIGKILL)
    replace(src, dst)
    if hit and when == "after":
        os.kill(os.getpid(), signal.SIGKILL)


os.replace = replace_then_die
runpy.run_path(recipe, run_name="__main__")
"""
"""str: runs the recipe and kills it with SIGKILL at the `count`-th renaming onto
run.h5, before or after it: the first renaming puts the file without frames in place,
each later one a file with one more frame."""


def run_recipe(folder, monkeypatch):
    """Run the README's recipe in `folder`, in this process."""
    monkeypatch.chdir(folder)
    runpy.run_path(str(RECIPE), run_name="__main__")


@pytest.fixture(scope="module")
def unbroken_recipe(tmp_path_factory):
    """The recipe's frames, run once without a kill."""
    folder = tmp_path_factory.mktemp("unbroken")
    with pytest.MonkeyPatch.context() as monkeypatch:
        run_recipe(folder, monkeypatch)
    with pde.FileStorage(folder / "run.h5", write_mode="read_only") as stored:
        return stored.times[:], stored.data[:]


@pytest.mark.slow
@pytest.mark.parametrize("when", ["after", "before"])
def test_restart_recipe_continues_a_killed_process(
    tmp_path, monkeypatch, unbroken_recipe, when
):
    """The README's recipe, killed with SIGKILL as its third frame lands or as its
    fourth is about to, holds three whole frames and continues to the unbroken run."""
    count = 4 if when == "after" else 5  # the file, then frames t = 0, 25, 50 (, 75)
    env = os.environ | {"MPLBACKEND": "agg"}
    killed = subprocess.run(
        [sys.executable, "-c", KILLER, str(count), when, str(RECIPE)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        timeout=600,
    )
    assert killed.returncode == -signal.SIGKILL, killed.stderr.decode()
    with pde.FileStorage(tmp_path / "run.h5", write_mode="read_only") as stored:
        np.testing.assert_array_equal(stored.times[:], [0, 25, 50])
    run_recipe(tmp_path, monkeypatch)  # continue the killed run
    times, data = unbroken_recipe
    assert len(times) == 41
    with pde.FileStorage(tmp_path / "run.h5", write_mode="read_only") as resumed:
        np.testing.assert_array_equal(resumed.times[:], times)
        np.testing.assert_array_equal(resumed.data[:], data)
