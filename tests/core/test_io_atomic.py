"""Atomic writes: a file is complete at every moment, its partial never left behind."""

from __future__ import annotations

import pytest

from pdegran.core.io import atomic_file, atomic_path


def _fail_in_path(target):
    with atomic_path(target) as partial:
        partial.write_bytes(b"half")
        raise RuntimeError("stop")


def _fail_in_file(target):
    with atomic_file(target) as file:
        file.write(b"half")
        raise RuntimeError("stop")


def test_atomic_path_keeps_the_suffix_and_replaces_only_on_success(tmp_path):
    """Another program writes at the partial path (same folder and suffix); the file
    is replaced when the block ends."""
    target = tmp_path / "movie.mp4"
    target.write_bytes(b"earlier")
    with atomic_path(target) as partial:
        assert (partial.parent, partial.suffix) == (tmp_path, ".mp4")
        partial.write_bytes(b"new")
        assert target.read_bytes() == b"earlier"  # not in place before the end
    assert target.read_bytes() == b"new"
    assert sorted(tmp_path.iterdir()) == [target]


@pytest.mark.parametrize("write", [_fail_in_path, _fail_in_file])
def test_a_failed_block_leaves_the_earlier_file_and_no_partial(tmp_path, write):
    target = tmp_path / "movie.mp4"
    target.write_bytes(b"earlier")
    with pytest.raises(RuntimeError, match="stop"):
        write(target)
    assert target.read_bytes() == b"earlier"
    assert sorted(tmp_path.iterdir()) == [target]
