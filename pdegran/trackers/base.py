"""Time series that trackers collect, with NumPy, dict and file access."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..core.io import json_native, write_atomic, write_npz


class TrackedSeries:
    """Mixin for trackers that record named values at each handled time.

    The values are available as NumPy arrays (:attr:`data`), as a JSON-native dict
    (:meth:`to_dict`), and in a ``.json`` or ``.npz`` file (:meth:`to_file`, read back
    by :func:`read_tracker_data`); a tracker given a `filename` writes it when the
    simulation ends.
    """

    filename: str | Path | None = None

    def _clear_series(self) -> None:
        """Forget what was recorded (a tracker starts afresh in each run)."""
        self._series: dict[str, list] = {"time": []}

    @property
    def _columns(self) -> dict[str, list]:
        """The recorded lists by name (empty before the first run)."""
        if not hasattr(self, "_series"):
            self._clear_series()
        return self._series

    def _record(self, t: float, **values: Any) -> None:
        """Append the values observed at time `t`."""
        self._columns["time"].append(float(t))
        for key, value in values.items():
            self._columns.setdefault(key, []).append(value)

    @property
    def times(self) -> np.ndarray:
        """:class:`~numpy.ndarray`: the times at which values were recorded"""
        return self.data["time"]

    @property
    def data(self) -> dict[str, np.ndarray]:
        """dict: each recorded quantity as an array, with the key "time" for times"""
        return {key: column(values) for key, values in self._columns.items()}

    def to_dict(self) -> dict[str, list]:
        """The recorded values as lists of JSON-native values (nan and inf as None)."""
        columns = self._columns
        return {
            key: [json_native(v) for v in values] for key, values in columns.items()
        }

    def to_file(self, filename: str | Path) -> None:
        """Write the recorded values to a ``.json`` or ``.npz`` file.

        Args:
            filename (str or :class:`~pathlib.Path`): Where to write; the extension
                selects the format
        """
        path = Path(filename)
        if path.suffix == ".json":
            write_atomic(path, json.dumps(self.to_dict(), allow_nan=False))
        elif path.suffix == ".npz":
            data = self.data
            ragged = sorted(key for key, value in data.items() if value.dtype == object)
            if ragged:
                msg = (
                    f"{', '.join(ragged)} hold lists of varying length, which .npz "
                    "cannot store without pickles: write a .json file"
                )
                raise ValueError(msg)
            write_npz(path, **data)
        else:
            msg = f"Tracker data can be written to .json or .npz, not {path.name!r}"
            raise ValueError(msg)

    def checkpoint_state(self) -> dict[str, Any]:
        """What a :class:`~pdegran.CheckpointTracker` saves to continue the series."""
        return {"series": {key: list(values) for key, values in self._columns.items()}}

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue the series saved by :meth:`checkpoint_state` (after initialize)."""
        self._series = {key: list(values) for key, values in state["series"].items()}

    def finalize(self, info: dict | None = None) -> None:
        """Finish the tracker and write the file it was asked for, if any."""
        super().finalize(info)
        if self.filename is not None:
            self.to_file(self.filename)


def column(values: list) -> np.ndarray:
    """A recorded quantity as an array: of numbers, or of arrays where the values are
    lists of varying length (e.g. the positions of a varying number of fronts)."""
    try:
        return np.array(values)
    except ValueError:  # ragged lists
        ragged = np.empty(len(values), dtype=object)
        ragged[:] = [np.asarray(value) for value in values]
        return ragged


def read_tracker_data(filename: str | Path) -> dict[str, np.ndarray]:
    """Read what :meth:`TrackedSeries.to_file` wrote.

    Args:
        filename (str or :class:`~pathlib.Path`): A ``.json`` or ``.npz`` file

    Returns:
        dict: each quantity as an array, with the key "time" for the times
    """
    path = Path(filename)
    if path.suffix == ".json":
        data = json.loads(path.read_text())  # None stands for nan or inf
        return {
            k: column([np.nan if v is None else v for v in values])
            for k, values in data.items()
        }
    if path.suffix == ".npz":
        with np.load(path) as data:
            return {key: data[key] for key in data.files}
    msg = f"Tracker data are read from .json or .npz files, not {path.name!r}"
    raise ValueError(msg)
