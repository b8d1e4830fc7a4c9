"""Files that are complete at every moment: atomic writes, JSON and CSV values.

Every file pdegran writes for a run or a sweep goes through :func:`atomic_file`: the
content is written to a hidden file beside the target (named after the writing
process, so two processes never share one) and renamed over the target when it is
complete. A rename is atomic, so a reader, or a run resumed after a kill, sees the old
file or the new one, never half of one.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterator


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
    try:
        with partial.open("wb") as file:
            yield file
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Write `data` (text as UTF-8) to `path` through :func:`atomic_file`."""
    with atomic_file(path) as file:
        file.write(data.encode() if isinstance(data, str) else data)


def write_json(path: str | Path, data: Any, *, indent: int | None = 2) -> None:
    """Write `data` as JSON (nan and inf refused) through :func:`atomic_file`."""
    write_atomic(path, json.dumps(data, indent=indent, allow_nan=False))


def write_npz(path: str | Path, **arrays: np.ndarray) -> None:
    """Write arrays to an ``.npz`` archive through :func:`atomic_file`."""
    with atomic_file(path) as file:
        np.savez(file, **arrays)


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


__all__ = [
    "atomic_file",
    "csv_table",
    "json_native",
    "write_atomic",
    "write_json",
    "write_npz",
]
