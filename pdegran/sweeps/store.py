"""The output directory of a sweep: settings, one file per point, tables, figure.

Layout (the formats are part of the interface, docs/guide/sweeps.md)::

    sweep.json                   settings (SweepSpec.to_dict()) and a format number
    points/up-e00-a0003.json     record of the up ramp's point (epsilon 0, alpha 3)
    points/up-e00-a0003.npy      its final state, for every state carried on
    points/noise-e00-a0015.json  a refined sweep's up point from fresh noise
    points/up-e00-a0003-r01.json the point of noise realization 1 (of several)
    points.csv                   one row per point
    transitions.csv              onset, extinction and changes of kind
    ensemble.csv                 the kinds' probabilities (several realizations)
    phase_diagram.png            the figure

The points are the tasks of a :class:`~pdegran.sweeps.tasks.TaskStore` in
``points/`` (key ``up-e00-a0003``): every file is written to a temporary name and
renamed, so an interrupted sweep (even killed with SIGKILL) leaves only whole files; a
point counts as finished once its record exists, and its state is written before it.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core.io import (
    csv_table,
    locked_directory,
    remove_empty_folders,
    write_atomic,
)
from .ensemble import (
    TRANSITION_FIELDS,
    EnsembleTransition,
    ensemble_points,
    ensemble_table,
    ensemble_transitions,
)
from .point import DIRECTIONS, RECORD_FIELDS
from .tasks import TaskStore
from .transitions import Transition, find_transitions

if TYPE_CHECKING:
    from collections.abc import Iterator

    from .spec import SweepSpec

FORMAT = 1
"""int: version of the directory layout, stored in ``sweep.json``"""

SETTINGS_FILE = "sweep.json"
POINTS_DIR = "points"
RESULT_FILES = ("points.csv", "transitions.csv", "phase_diagram.png", "ensemble.csv")


class SweepDirectoryError(ValueError):
    """The output directory holds something the sweep must not overwrite."""


NOISE = "noise"
"""str: the key prefix of a refined sweep's up points from fresh noise (a dense scan
stores every up point as ``up``)"""


def point_key(
    prefix: str, eps_index: int, alpha_index: int, realization: int = 0
) -> str:
    """str: the key of a point in the store (``up-e00-a0003``, and
    ``up-e00-a0003-r01`` for realization 1): `prefix` is its direction, or
    :data:`NOISE`"""
    key = f"{prefix}-e{eps_index:02d}-a{alpha_index:04d}"
    return f"{key}-r{realization:02d}" if realization else key


def _settings(spec: SweepSpec) -> dict[str, Any]:
    """The content of ``sweep.json``, as JSON reads it back."""
    return json.loads(json.dumps({"format": FORMAT, "sweep": spec.to_dict()}))


class SweepStore:
    """Reads and writes the output directory of one sweep."""

    def __init__(self, path: str | Path, spec: SweepSpec):
        """
        Args:
            path (str or :class:`~pathlib.Path`): The output directory
            spec (:class:`~pdegran.sweeps.SweepSpec`): The sweep's settings
        """
        self.path = Path(path)
        self.spec = spec
        self.points = TaskStore(self.path / POINTS_DIR)
        """:class:`~pdegran.sweeps.tasks.TaskStore`: the finished points"""

    # --- the directory as a whole ----------------------------------------------
    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Create the directory if needed and hold its lock while the block runs.

        One process writes a sweep's directory at a time: another one that asks for
        the lock while this one holds it is refused at once, also when it resumes
        or overwrites; the lock of a process that died is free
        (:class:`~pdegran.core.io.DirectoryLock`). Folders created here are removed
        again if the block fails while they are empty.

        Raises:
            ValueError: if the output is not a directory or cannot be created
            DirectoryBusyError: if another live process writes into the directory
                (a :class:`ValueError`)
        """
        with locked_directory(self.path) as created:
            try:
                yield
            except BaseException:
                remove_empty_folders(created)
                raise

    def holds_sweep(self) -> bool:
        """bool: whether the directory holds the settings of a sweep"""
        return (self.path / SETTINGS_FILE).is_file()

    def check(self, *, resume: bool = False, overwrite: bool = False) -> bool:
        """Decide whether the sweep may use the directory; write nothing.

        A missing or empty directory starts the sweep. A directory with a sweep is
        continued with `resume` if its settings are the same, replaced with
        `overwrite`, and refused otherwise; any other non-empty directory is refused.

        Returns:
            bool: whether finished points are to be continued

        Raises:
            :class:`SweepDirectoryError`: when the directory must not be used
        """
        if self.path.exists() and not self.path.is_dir():
            msg = f"{self.path} is a file, not an output directory"
            raise SweepDirectoryError(msg)
        if not self.path.exists() or not any(self.path.iterdir()):
            return False
        if not self.holds_sweep():
            msg = (
                f"{self.path} is not empty and holds no sweep; choose another directory"
            )
            raise SweepDirectoryError(msg)
        if overwrite:
            return False
        if not resume:
            msg = (
                f"{self.path} holds a sweep: pass --resume to continue it or "
                "--overwrite to replace it"
            )
            raise SweepDirectoryError(msg)
        stored = self._read_settings()
        wanted = _settings(self.spec)
        if stored != wanted:
            old, new = stored.get("sweep", {}), wanted["sweep"]
            keys = sorted(
                k for k in new.keys() | old.keys() if old.get(k) != new.get(k)
            )
            differ = ", ".join(keys) or "format"
            msg = (
                f"{self.path} holds a sweep with other settings ({differ}): --resume "
                "needs the same settings; use --overwrite to replace it"
            )
            raise SweepDirectoryError(msg)
        return True

    def _read_settings(self) -> dict[str, Any]:
        """The stored settings, or a message why they cannot be read."""
        try:
            return json.loads((self.path / SETTINGS_FILE).read_text())
        except (OSError, ValueError) as err:
            msg = f"cannot read {self.path / SETTINGS_FILE}: {err}"
            raise SweepDirectoryError(msg) from None

    def open(self, *, overwrite: bool = False) -> None:
        """Create the directory (clearing an old sweep's files with `overwrite`) and
        write the settings."""
        if overwrite and self.holds_sweep():
            shutil.rmtree(self.path / POINTS_DIR, ignore_errors=True)
            for name in (SETTINGS_FILE, *RESULT_FILES):
                (self.path / name).unlink(missing_ok=True)
        (self.path / POINTS_DIR).mkdir(parents=True, exist_ok=True)
        if not self.holds_sweep():
            text = json.dumps(_settings(self.spec), indent=2, allow_nan=False)
            write_atomic(self.path / SETTINGS_FILE, text.encode())

    # --- points ------------------------------------------------------------------
    def point_path(self, direction: str, eps_index: int, alpha_index: int) -> Path:
        """The record file of a point (its state has the suffix ``.npy``)."""
        return self.points.record_path(point_key(direction, eps_index, alpha_index))

    def write_point(
        self,
        direction: str,
        eps_index: int,
        alpha_index: int,
        result: dict[str, Any],
        *,
        keep_state: bool,
    ) -> None:
        """Write a finished point: its state (if `keep_state`), then its record."""
        state = result["state"] if keep_state else None
        key = point_key(direction, eps_index, alpha_index)
        self.points.write(key, result["record"], state)

    def read_point(
        self,
        prefix: str,
        eps_index: int,
        alpha_index: int,
        realization: int = 0,
        *,
        state: bool = False,
    ) -> dict[str, Any] | None:
        """A finished point (``{"record": ..., "state": ...}``), or None; `prefix` is
        as in :func:`point_key`."""
        key = point_key(prefix, eps_index, alpha_index, realization)
        record = self.points.read(key)
        if record is None:
            return None
        return {
            "record": record,
            "state": self.points.read_array(key) if state else None,
        }

    def records(self) -> list[dict[str, Any]]:
        """The records of all finished points, in table order: per epsilon and
        realization, the up ramp by rising alpha, then the down ramp as it ran
        (falling alpha)."""
        result = []
        n = len(self.spec.alphas)
        for i in range(len(self.spec.epsilons)):
            for r in range(self.spec.realizations):
                if self.spec.refine:
                    result += self._refined_up(i, r)
                for direction in ("down",) if self.spec.refine else DIRECTIONS:
                    order = range(n) if direction == "up" else range(n - 1, -1, -1)
                    for j in order:
                        point = self.read_point(direction, i, j, r)
                        if point is not None:
                            result.append(point["record"])
        return result

    def _refined_up(self, eps_index: int, realization: int) -> list[dict[str, Any]]:
        """The up ramp of a refined sweep as the dense scan would have run it: at
        each alpha the point from fresh noise after a flat point (or none), else the
        one carried on (:func:`~pdegran.sweeps.point.ramp_point`'s rule); the probes
        from noise above the onset, where the ramp carries a pattern, are left
        out, and the flat points the onset search skipped are missing."""
        result, carried = [], False
        for j in range(len(self.spec.alphas)):
            prefix = "up" if carried and self.spec.carry_up else NOISE
            point = self.read_point(prefix, eps_index, j, realization)
            if point is not None:
                result.append(point["record"])
                carried = point["record"]["kind"] != "flat"
        return result

    # --- tables and figure --------------------------------------------------------
    def write_results(
        self, records: list[dict[str, Any]]
    ) -> list[Transition] | list[EnsembleTransition]:
        """Write ``points.csv``, ``transitions.csv`` and ``phase_diagram.png``, and
        for several realizations ``ensemble.csv`` (docs/guide/sweeps.md)."""
        import matplotlib.pyplot as plt

        from .plot import phase_diagram

        fields = list(RECORD_FIELDS)
        if self.spec.realizations > 1:
            fields.insert(fields.index("direction") + 1, "realization")
        rows = [[record[key] for key in fields] for record in records]
        write_atomic(self.path / "points.csv", csv_table(fields, rows))
        if self.spec.realizations > 1:
            header, rows = ensemble_table(ensemble_points(records, self.spec))
            write_atomic(self.path / "ensemble.csv", csv_table(header, rows))
            transitions = ensemble_transitions(records, self.spec)
            header = list(TRANSITION_FIELDS)
        else:
            transitions = find_transitions(records)
            header = ["epsilon", "transition", "alpha_low", "alpha_high"]
        rows = [[getattr(t, key) for key in header] for t in transitions]
        write_atomic(self.path / "transitions.csv", csv_table(header, rows))
        buffer = io.BytesIO()
        figure = phase_diagram(records, transitions, spec=self.spec)
        figure.savefig(buffer, format="png", dpi=120)
        plt.close(figure)
        write_atomic(self.path / "phase_diagram.png", buffer.getvalue())
        return transitions
