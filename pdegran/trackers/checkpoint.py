"""Checkpoints: continue a killed run exactly, trackers included.

A :class:`CheckpointTracker` saves, at each of its interrupts, the state and its time,
the solver's counters and, for each tracker it is given, what that tracker recorded,
what its storages hold and every call made to its interrupts. A run resumed from the
checkpoint (:meth:`CheckpointTracker.resume`) replays those calls, so each tracker's
next time is where the unbroken run had it, and restores the rest before any tracker
handles the first state. The map models are deterministic, so the resumed run ends
with the same state, times, tracker series and stored frames as an unbroken one, bit
for bit. The checkpoint tracker is handled first at each time (pass
:attr:`CheckpointTracker.trackers` to ``solve``), so what it saves is the moment
before the trackers handle the state.

A checkpoint is a folder. ``state.npz``, a NumPy archive (read without pickles) of the
arrays and one JSON document, is written under another name and then renamed, so it is
complete at every moment and marks what was saved. Frames of a
:class:`~pde.MemoryStorage` are saved once each, in ``frames-*.npz`` files that
``state.npz`` lists, so a checkpoint costs the same however long the run; a
:class:`~pdegran.DurableFileStorage` keeps its own frames and the checkpoint records
how many.
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pde import MemoryStorage
from pde.fields.base import FieldBase
from pde.storage.base import StorageTracker
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import InterruptsBase
from pde.trackers.trackers import ConsistencyTracker, PrintTracker, ProgressTracker

from ..core.budget import WriteBudget
from ..core.io import DamagedFileError, read_npz, write_npz
from ..core.storage import DurableFileStorage

_logger = logging.getLogger(__name__)

if TYPE_CHECKING:
    from collections.abc import Sequence

    from pde.storage.base import StorageBase
    from pde.trackers.base import InfoDict, TrackerDataType
    from pde.trackers.interrupts import InterruptData

FORMAT = 2
"""int: version of the checkpoint file's layout (2: with checksums)"""
STATELESS_TRACKERS = (ProgressTracker, ConsistencyTracker, PrintTracker)
"""tuple: py-pde trackers that keep nothing a resumed run needs"""
STATE = "state.npz"
"""str: the file in a checkpoint folder that holds the state and lists the rest"""
PREVIOUS = "previous.npz"
"""str: the checkpoint before the last one, taken where the last one is damaged"""


class RecordedInterrupts(InterruptsBase):
    """Interrupts that remember each call, so that a resumed run can replay them.

    Replaying the calls on fresh, equal interrupts puts them in the same state for
    every deterministic kind of interrupt (constant, fixed, logarithmic, geometric,
    bursts); real-time interrupts depend on the clock and only resume approximately.
    """

    def __init__(self, interrupts: InterruptsBase):
        """
        Args:
            interrupts (:class:`~pde.trackers.interrupts.InterruptsBase`): The
                interrupts to record
        """
        self.interrupts = interrupts
        self.calls: list[float] = []
        """list: the time passed to ``initialize``, then to each ``next``"""
        self._resumed: float | None = None

    @property
    def dt(self) -> float:
        """float: current time difference between interrupts"""
        return self.interrupts.dt

    def __repr__(self) -> str:
        return f"{self.__class__.__name__}({self.interrupts!r})"

    def copy(self) -> RecordedInterrupts:
        """A fresh copy, as py-pde copies interrupts shared by two trackers."""
        return self.__class__(self.interrupts.copy())

    def initialize(self, t: float) -> float:
        """The first time: the replayed one when resuming, else the interrupts' own."""
        if self._resumed is not None:
            t_next, self._resumed = self._resumed, None
            return t_next
        self.calls = [float(t)]
        return self.interrupts.initialize(t)

    def next(self, t: float) -> float:
        """The time after `t`."""
        self.calls.append(float(t))
        return self.interrupts.next(t)

    def replay(self, calls: Sequence[float]) -> None:
        """Repeat recorded calls; the next ``initialize`` continues where they ended."""
        t_next = self.interrupts.initialize(calls[0])
        for t in calls[1:]:
            t_next = self.interrupts.next(t)
        self.calls = [float(t) for t in calls]
        self._resumed = t_next


@dataclass(frozen=True)
class Checkpoint:
    """What a checkpoint holds (see :func:`read_checkpoint`)."""

    t: float
    """float: time of the saved state"""
    state: FieldBase
    """:class:`~pde.fields.base.FieldBase`: the state at time t"""
    runtime: float
    """float: wall-clock seconds the run had taken up to the checkpoint"""
    solver: dict[str, Any]
    """dict: the solver's information (its JSON values)"""
    trackers: list[dict[str, Any]]
    """list: for each saved tracker its type, interrupt calls and state"""
    storages: dict[str, dict[str, Any]]
    """dict: for each storage ("tracker-storage" index) its length or saved frames"""


class CheckpointTracker(TrackerBase):
    """Save what a run needs to continue exactly after it was killed.

    Give it the trackers whose progress must survive and pass :attr:`trackers`
    (this tracker first) to ``solve``. A tracker can be saved if it defines
    ``checkpoint_state()`` and ``restore_state(state)`` (all of pdegran's trackers
    do), if it is py-pde's storage tracker, or if it keeps no state (progress,
    consistency, print). Storages must be :class:`~pde.MemoryStorage` (their frames
    are saved in the checkpoint; they must only grow) or
    :class:`~pdegran.DurableFileStorage` (the checkpoint records their length, and a
    resumed run drops the frames written after it). Trackers not given to it start
    afresh in a resumed run.

    Example:
        .. code-block:: python

            storage = pdegran.DurableFileStorage("run.h5")
            mass = pdegran.trackers.MassTracker(10)
            checkpoint = pdegran.CheckpointTracker(
                "run.checkpoint", [storage.tracker(10), mass], interrupts=100
            )
            saved = checkpoint.resume()  # None when nothing was saved yet
            if saved is None:
                state, t_start = initial_state, 0
            else:
                state, t_start = saved.state, saved.t
            eq.solve(state, (t_start, 5000), tracker=checkpoint.trackers)
    """

    name = "checkpoint"

    def __init__(
        self,
        folder: str | Path = "checkpoint",
        trackers: Sequence[TrackerDataType] = (),
        *,
        interrupts: InterruptData = 100,
        max_overhead: float | None = None,
    ):
        """
        Args:
            folder (str or :class:`~pathlib.Path`): The checkpoint folder (created)
            trackers (sequence): Trackers (or their names) whose progress is saved;
                their interrupts are wrapped in :class:`RecordedInterrupts`
            interrupts: When to save, as for py-pde's trackers
            max_overhead (float): Largest share of the run's time spent saving, in
                (0, 1]: an interrupt that comes too soon after the last save is
                passed over (:class:`~pdegran.core.budget.WriteBudget`); None saves
                at every interrupt. Which interrupts saved does not change a resumed
                run's results, only how much of it is computed again.
        """
        super().__init__(interrupts=interrupts)
        self._budget = WriteBudget(max_overhead)
        self.folder = Path(folder)
        self.saved_trackers = [TrackerBase.from_data(t) for t in trackers]
        """list: the trackers whose progress is saved"""
        seen: set[int] = set()
        for tracker in self.saved_trackers:
            check_resumable(tracker)
            interrupt = tracker.interrupt
            if isinstance(interrupt, RecordedInterrupts):
                interrupt = interrupt.interrupts  # given to another checkpoint before
            if id(interrupt) in seen:  # shared by two trackers: py-pde copies it too
                interrupt = interrupt.copy()
            seen.add(id(interrupt))
            tracker.interrupt = RecordedInterrupts(interrupt)
        self._segments: dict[str, list[list]] = {}  # saved frames of memory storages
        self._pending: Checkpoint | None = None
        self._frames: dict[str, tuple] = {}  # saved frames read by resume()
        self._runtime_before = 0.0
        self._started = time.perf_counter()
        self._info: dict[str, Any] = {}

    @property
    def trackers(self) -> list[TrackerBase]:
        """list: this tracker, then the saved ones: the trackers to pass to ``solve``"""
        return [self, *self.saved_trackers]

    @property
    def runtime(self) -> float:
        """float: wall-clock seconds of the run so far, earlier sessions included"""
        return self._runtime_before + time.perf_counter() - self._started

    def _storages(self) -> list[tuple[str, StorageBase]]:
        """Each storage of the saved trackers, with a key naming it."""
        return [
            (f"{i}-{j}", storage)
            for i, tracker in enumerate(self.saved_trackers)
            for j, storage in enumerate(_storages(tracker))
        ]

    def resume(self) -> Checkpoint | None:
        """Prepare the trackers to continue from the checkpoint, if there is one.

        Call it before ``solve``, then continue from ``(saved.t, t_end)`` with
        ``saved.state``. Every file the checkpoint needs is checked against the
        checksums it recorded (its own, the saved frames', those of the frames of
        file storages); where the last checkpoint is damaged (by a crash of the
        machine, say) or needs a damaged file, the one before it is taken. File
        storages drop the frames after the checkpoint and switch to appending.

        Returns:
            :class:`Checkpoint`: what was saved, or None when nothing was saved yet

        Raises:
            DamagedFileError: if no saved checkpoint is intact (a
                :class:`ValueError` that names the damaged file)
            ValueError: if the checkpoint saved other trackers
        """
        damaged: list[DamagedFileError] = []
        passed: list[Path] = []  # checkpoints that need a damaged file
        for path in saved_checkpoints(self.folder):
            try:
                saved, frames = self._checked(path)
            except DamagedFileError as err:
                damaged.append(err)
                passed.append(path)
                continue
            for err in damaged:
                _logger.warning("%s: resuming from the checkpoint before", err)
            for earlier in passed:  # not to be taken again
                earlier.unlink()
            break
        else:
            if not damaged:
                return None
            if len(damaged) == 1:
                raise damaged[0]
            others = "; ".join(str(err) for err in damaged[1:])
            raise DamagedFileError(damaged[0].path, f"{damaged[0].reason}; {others}")
        self._segments, self._frames = {}, frames
        for key, storage in self._storages():
            entry = saved.storages[key]
            if isinstance(storage, DurableFileStorage):
                storage.truncate(entry["length"])  # the frames after the checkpoint
                storage.write_mode = "append"  # starting to write keeps its frames
            else:
                self._segments[key] = entry["segments"]
        self._remove_unlisted()
        for tracker, entry in zip(self.saved_trackers, saved.trackers, strict=True):
            tracker.interrupt.replay(entry["calls"])
        self._pending = saved
        self._runtime_before = saved.runtime
        return saved

    def _checked(self, path: Path) -> tuple[Checkpoint, dict[str, tuple]]:
        """The checkpoint in `path` and its saved frames, every file checked.

        Raises:
            DamagedFileError: naming the first damaged file it needs
            ValueError: if it saved other trackers
        """
        saved = read_checkpoint(self.folder, name=path.name)
        kinds = [entry["type"] for entry in saved.trackers]
        if kinds != [_type_name(tracker) for tracker in self.saved_trackers]:
            msg = f"{self.folder} saved other trackers: {', '.join(kinds) or 'none'}"
            raise ValueError(msg)
        frames = {}
        for key, storage in self._storages():
            entry = saved.storages[key]
            if isinstance(storage, DurableFileStorage):
                if storage.file_digest(entry["length"]) != entry["sha256"]:
                    reason = f"its first {entry['length']} frames are not those the "
                    reason += f"checkpoint {path.name} recorded"
                    raise DamagedFileError(storage.filename, reason)
            else:
                for *_, name in entry["segments"]:
                    try:
                        arrays = read_npz(self.folder / name)
                    except FileNotFoundError:
                        raise DamagedFileError(self.folder / name, "missing") from None
                    frames[name] = (arrays["times"], arrays["data"])
        return saved, frames

    def initialize(self, field: FieldBase, info: InfoDict | None = None) -> float:
        """Start timing; a resumed run handles this tracker first, at its start."""
        self._info = info or {}
        self._started = time.perf_counter()
        t_first = super().initialize(field, info)
        if self._pending is None:
            self._segments = {}
            return t_first
        t_start = self._info.get("controller", {}).get("t_start", 0)
        if t_start != self._pending.t:
            msg = f"The checkpoint is at t={self._pending.t:g}, the run starts at "
            msg += f"t={t_start:g}"
            raise ValueError(msg)
        return self._pending.t

    def handle(self, field: FieldBase, t: float) -> None:
        """Save the checkpoint (or, first in a resumed run, restore the trackers)."""
        if self._pending is not None:
            self._restore(self._pending)
            self._pending = None  # the checkpoint holds this very moment
            return
        if self._budget.due():
            with self._budget.spending():
                self._write(field, t)

    def _restore(self, saved: Checkpoint) -> None:
        """Put back the solver's counters and the trackers' progress."""
        self._info.get("solver", {}).update(saved.solver)
        for key, storage in self._storages():
            entry = saved.storages[key]
            if not isinstance(storage, DurableFileStorage):  # file storages: resume
                frames = [self._frames.pop(name) for _, _, name in entry["segments"]]
                storage.times = [float(t) for times, _ in frames for t in times]
                storage.data = [frame for _, data in frames for frame in data]
        for tracker, entry in zip(self.saved_trackers, saved.trackers, strict=True):
            if hasattr(tracker, "restore_state"):
                tracker.restore_state(entry["state"])

    def _save_frames(self, key: str, storage: MemoryStorage, t: float) -> list[list]:
        """Save the frames the storage got since the last checkpoint (at time `t`)."""
        segments = self._segments.get(key, [])
        saved = segments[-1][1] if segments else 0
        if len(storage) < saved:  # the storage was cleared: save it anew
            segments, saved = [], 0
        if len(storage) > saved:  # a new name: the last checkpoint lists the old ones
            name = f"frames-{key}-at-{t:g}.npz"
            times = np.array(storage.times[saved:], dtype=float)
            data = np.array(storage.data[saved:])
            write_npz(self.folder / name, checksum=True, times=times, data=data)
            segments = [*segments, [saved, len(storage), name]]
        self._segments[key] = segments
        return segments

    def _write(self, field: FieldBase, t: float) -> None:
        """Write the checkpoint of time `t`."""
        self.folder.mkdir(parents=True, exist_ok=True)
        storages = {}
        for key, storage in self._storages():
            if isinstance(storage, DurableFileStorage):
                storage.commit()  # the length recorded must be in the file
                length = len(storage)
                storages[key] = {"length": length, "sha256": storage.digest(length)}
            else:
                storages[key] = {"segments": self._save_frames(key, storage, t)}
        trackers = [
            {
                "type": _type_name(tracker),
                "calls": np.array(tracker.interrupt.calls, dtype=float),
                "state": getattr(tracker, "checkpoint_state", dict)(),
            }
            for tracker in self.saved_trackers
        ]
        arrays: dict[str, np.ndarray] = {"state": field.data}
        document = {
            "format": FORMAT,
            "t": float(t),
            "field": field.attributes_serialized,
            "runtime": self.runtime,
            "solver": _json_values(self._info.get("solver", {})),
            "storages": storages,
            "trackers": _pack(trackers, arrays),
        }
        arrays["document"] = np.array(json.dumps(document))
        if (self.folder / STATE).is_file():  # the last one, should this one be lost
            os.replace(self.folder / STATE, self.folder / PREVIOUS)
        write_npz(self.folder / STATE, checksum=True, **arrays)  # the commit
        self._logger.debug("Saved checkpoint at t=%g in %s", t, self.folder)

    def _remove_unlisted(self) -> None:
        """Remove frames a killed run saved after its last checkpoint."""
        listed = {name for segments in self._segments.values() for *_, name in segments}
        for path in self.folder.glob("frames-*.npz"):
            if path.name not in listed:
                path.unlink()


def saved_checkpoints(folder: str | Path) -> list[Path]:
    """The checkpoint files in `folder`, the last one first (see :data:`PREVIOUS`)."""
    paths = [Path(folder) / name for name in (STATE, PREVIOUS)]
    return [path for path in paths if path.is_file()]


def read_checkpoint(folder: str | Path, *, name: str = STATE) -> Checkpoint:
    """Read the checkpoint that :class:`CheckpointTracker` saved in `folder`.

    Args:
        folder (str or :class:`~pathlib.Path`): The checkpoint folder
        name (str): The file: :data:`STATE`, or :data:`PREVIOUS` for the one before

    Returns:
        :class:`Checkpoint`: the saved state, its time and the trackers' progress

    Raises:
        DamagedFileError: if the file does not match its checksum (a
            :class:`ValueError`)
        ValueError: if it is not a checkpoint of this format
    """
    path = Path(folder) / name
    try:
        arrays = read_npz(path)
        document = json.loads(str(arrays.pop("document")))
    except FileNotFoundError:
        msg = f"{path} holds no checkpoint"
        raise ValueError(msg) from None
    except (ValueError, KeyError) as err:
        if isinstance(err, DamagedFileError):
            raise
        msg = f"{path} is not a checkpoint pdegran can read ({err})"
        raise ValueError(msg) from None
    if document.get("format") != FORMAT:
        msg = f"{path} has checkpoint format {document.get('format')}, not {FORMAT}"
        raise ValueError(msg)
    attributes = FieldBase.unserialize_attributes(document["field"])
    return Checkpoint(
        t=document["t"],
        state=FieldBase.from_state(attributes, data=arrays["state"]),
        runtime=document["runtime"],
        solver=document["solver"],
        trackers=_unpack(document["trackers"], arrays),
        storages=document["storages"],
    )


def check_resumable(tracker: TrackerBase) -> None:
    """Refuse a tracker whose progress a checkpoint cannot restore.

    Args:
        tracker (:class:`~pde.trackers.base.TrackerBase`): The tracker

    Raises:
        ValueError: saying why the tracker cannot be saved
    """
    if isinstance(tracker, CheckpointTracker):
        msg = "A checkpoint tracker cannot save another one"
        raise ValueError(msg)
    resumable = hasattr(tracker, "checkpoint_state") and hasattr(
        tracker, "restore_state"
    )
    if not (resumable or isinstance(tracker, (StorageTracker, *STATELESS_TRACKERS))):
        msg = (
            f"A checkpoint cannot restore {type(tracker).__name__}: it needs "
            "checkpoint_state() and restore_state(state) methods"
        )
        raise ValueError(msg)
    for storage in _storages(tracker):
        if not isinstance(storage, (MemoryStorage, DurableFileStorage)):
            msg = (
                f"A checkpoint cannot restore a {type(storage).__name__}: use a "
                "MemoryStorage or a pdegran.DurableFileStorage (py-pde's FileStorage "
                "leaves no frame when the process is killed)"
            )
            raise ValueError(msg)


def _storages(tracker: TrackerBase) -> list[StorageBase]:
    """The storages a tracker writes to."""
    if isinstance(tracker, StorageTracker):
        return [tracker.storage]
    return list(getattr(tracker, "storages", []))


def _type_name(tracker: TrackerBase) -> str:
    """The qualified class name of a tracker."""
    return f"{type(tracker).__module__}.{type(tracker).__qualname__}"


def _json_values(info: dict[str, Any]) -> dict[str, Any]:
    """The entries of `info` that JSON can hold."""
    values = {}
    for key, value in info.items():
        try:
            json.dumps(value)
        except (TypeError, ValueError):
            continue
        values[key] = value
    return values


def _pack(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    """`value` as JSON values, its arrays moved into `arrays` and referenced by key."""
    if isinstance(value, np.ndarray):
        key = f"array_{len(arrays)}"
        arrays[key] = value
        return {"__array__": key}
    if isinstance(value, dict):
        return {str(k): _pack(v, arrays) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_pack(v, arrays) for v in value]
    if isinstance(value, np.generic):
        return value.item()  # exact: a float64 becomes the same Python float
    return value


def _unpack(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    """Undo :func:`_pack`."""
    if isinstance(value, dict):
        if value.keys() == {"__array__"}:
            return arrays[value["__array__"]]
        return {k: _unpack(v, arrays) for k, v in value.items()}
    if isinstance(value, list):
        return [_unpack(v, arrays) for v in value]
    return value


__all__ = [
    "Checkpoint",
    "CheckpointTracker",
    "RecordedInterrupts",
    "check_resumable",
    "read_checkpoint",
    "saved_checkpoints",
]
