"""The output directory of a scene run: its files, and whether a run may start there.

A run writes ``run.json`` (its settings) before anything else and ``summary.json``
last; while it is unfinished, ``checkpoint/`` holds what it needs to resume. A
directory that holds a run is never written over by accident: it is refused unless the
run is resumed (with the same settings) or overwritten.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core.io import (
    DamagedFileError,
    locked_directory,
    remove_empty_folders,
    unwritable_directory,
    write_json,
)
from ..trackers.checkpoint import saved_checkpoints

if TYPE_CHECKING:
    from collections.abc import Iterator, Sequence

SETTINGS = "run.json"
"""str: the settings of the run, written first"""
SUMMARY = "summary.json"
"""str: the summary, written last: its presence marks a finished run"""
CHECKPOINTS = "checkpoint"
"""str: the folder that holds what an unfinished run needs to resume"""


class RunDirectory:
    """Where a scene run writes its results, and the rules for writing there."""

    def __init__(
        self, path: str | Path, *, settings: dict[str, Any], files: Sequence[str]
    ):
        """
        Args:
            path (str or :class:`~pathlib.Path`): The output directory
            settings (dict): What the results depend on, as JSON values; a resumed
                run must have the same
            files (sequence of str): Names of the files the run writes besides
                ``run.json``, ``summary.json`` and ``checkpoint/``
        """
        self.path = Path(path)
        self.settings = json.loads(json.dumps(settings))
        self.files = [*files, SUMMARY]
        self._created: list[Path] = []  # folders that :meth:`locked` made

    @property
    def checkpoint(self) -> Path:
        """:class:`~pathlib.Path`: the checkpoint folder of an unfinished run"""
        return self.path / CHECKPOINTS

    def _recorded(self) -> dict[str, Any] | None:
        """What ``run.json`` holds, or None."""
        try:
            return json.loads((self.path / SETTINGS).read_text())
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as err:
            msg = f"Cannot read {self.path / SETTINGS}: {err}"
            raise ValueError(msg) from None

    def _present(self) -> list[str]:
        """The names of run files the directory holds."""
        names = [SETTINGS, CHECKPOINTS, *self.files]
        return [name for name in names if (self.path / name).exists()]

    def status(self, *, resume: bool = False, overwrite: bool = False) -> str:
        """Decide, without writing anything, how a run starts here.

        Args:
            resume (bool): Whether to continue the run that the directory holds
            overwrite (bool): Whether to replace the results the directory holds

        Returns:
            str: "new" (start from the beginning), "resume" (from the checkpoint) or
            "complete" (the resumed run had finished)

        Raises:
            ValueError: If the directory holds a run that may not be touched, or
                one with other settings than a resumed run
        """
        present = self._present()
        if not present or overwrite:
            return "new"
        if not resume:
            msg = (
                f"{self.path} already holds a run: continue it with --resume or "
                "replace it with --overwrite"
            )
            raise ValueError(msg)
        recorded = self._recorded()
        if recorded is None:
            msg = f"{self.path} holds results without {SETTINGS}: they cannot be "
            msg += "resumed, only replaced (--overwrite)"
            raise ValueError(msg)
        differences = _differences(recorded.get("settings", {}), self.settings)
        if differences:
            msg = f"{self.path} holds a run with other settings ({differences}): "
            msg += "resume it with the same ones, or replace it with --overwrite"
            raise ValueError(msg)
        if (self.path / SUMMARY).is_file():
            return "complete"
        return "resume" if saved_checkpoints(self.checkpoint) else "new"

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Create the directory if needed and hold its lock while the block runs.

        A second process that asks for the lock of a directory while this one holds
        it is refused at once (also when it resumes or overwrites); the lock of a
        process that died is free (:class:`~pdegran.core.io.DirectoryLock`).

        Raises:
            ValueError: if the output is not a directory or cannot be created
            DirectoryBusyError: if another live process writes into the directory
        """
        with locked_directory(self.path) as created:
            self._created = created
            yield

    @contextlib.contextmanager
    def creating(self) -> Iterator[None]:
        """Check the directory can be written; undo what it made if the block fails.

        Call it inside :meth:`locked`; folders that :meth:`locked` created are removed
        again if the block fails, so bad input leaves nothing.

        Raises:
            ValueError: if the directory cannot be written
        """
        made = [self.path / CHECKPOINTS, *self._created]
        try:
            (self.path / CHECKPOINTS).mkdir(exist_ok=True)
            with tempfile.TemporaryFile(dir=self.path / CHECKPOINTS):
                pass
        except OSError as err:
            remove_empty_folders(made)
            raise unwritable_directory(self.path, err) from None
        try:
            yield
        except BaseException:
            remove_empty_folders(made)
            raise

    def start(self) -> None:
        """Remove the results of an earlier run, then write ``run.json``."""
        recorded = self._recorded() or {}
        for name in {*self.files, *recorded.get("files", []), SETTINGS}:
            if Path(name).name == name:  # only files of this directory
                (self.path / name).unlink(missing_ok=True)
        for path in (self.path / CHECKPOINTS).iterdir():
            path.unlink()
        write_json(
            self.path / SETTINGS, {"settings": self.settings, "files": self.files}
        )

    def finish(self, summary: dict[str, Any]) -> None:
        """Write ``summary.json``, which marks the run finished; drop the checkpoint."""
        write_json(self.path / SUMMARY, summary)
        self.clean_up()

    def clean_up(self) -> None:
        """Remove the checkpoint folder of a finished run."""
        shutil.rmtree(self.path / CHECKPOINTS, ignore_errors=True)

    def summary(self) -> dict[str, Any]:
        """The summary of a finished run.

        Raises:
            DamagedFileError: if ``summary.json`` cannot be read (a
                :class:`ValueError` that names it)
        """
        path = self.path / SUMMARY
        try:
            return json.loads(path.read_bytes())
        except ValueError as err:  # UnicodeDecodeError too
            reason = f"{err}; replace the run with --overwrite"
            raise DamagedFileError(path, reason) from None


def _remove_folders(folders: Sequence[Path]) -> None:
    """Remove the folders that are empty, innermost first."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


def _flat(value: Any, prefix: str = "") -> dict[str, Any]:
    """Nested dicts and lists as one dict with dotted keys."""
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list):
        items = enumerate(value)
    else:
        return {prefix: value}
    flat: dict[str, Any] = {}
    for key, item in items:
        flat |= _flat(item, f"{prefix}.{key}" if prefix else str(key))
    return flat


def _differences(recorded: dict[str, Any], current: dict[str, Any]) -> str:
    """The settings that differ, as ``key: recorded -> current``."""
    old, new = _flat(recorded), _flat(current)
    keys = sorted(
        key for key in old.keys() | new.keys() if old.get(key) != new.get(key)
    )
    return "; ".join(f"{key}: {old.get(key)} -> {new.get(key)}" for key in keys)


__all__ = ["RunDirectory"]
