"""The module paths of pdegran 0.2 that moved in 0.3, kept importable.

``import pdegran.runner`` (and the others in :data:`MOVED`) gives the module at its new
place, with a :class:`DeprecationWarning` that names it. Nothing else refers to the old
paths; the CHANGELOG lists them.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    "pdegran.checkpoint": "pdegran.trackers.checkpoint",
    "pdegran.rundir": "pdegran.runs.directory",
    "pdegran.runner": "pdegran.runs.runner",
    "pdegran.scenes.seeds": "pdegran.scenes.initial",
    "pdegran.solver": "pdegran.core.solver",
    "pdegran.storage": "pdegran.core.storage",
    "pdegran.trackers._series": "pdegran.trackers.base",
    "pdegran.validation": "pdegran.core.validation",
}
"""dict: old module path -> new module path"""


class _Alias(importlib.abc.Loader):
    """Loads an old path as the module at its new place."""

    def __init__(self, target: str):
        self.target = target
        self._spec = None

    def create_module(self, spec):
        msg = f"{spec.name} moved to {self.target}; import it from there"
        warnings.warn(msg, DeprecationWarning, stacklevel=2)
        module = importlib.import_module(self.target)
        self._spec = module.__spec__  # importlib sets the old path's spec on it
        return module

    def exec_module(self, module) -> None:
        """Nothing to run: give the module back its own spec."""
        module.__spec__ = self._spec


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old module paths of :data:`MOVED`."""

    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        return importlib.util.spec_from_loader(fullname, _Alias(new))


def install() -> None:
    """Make the old module paths importable (once per process)."""
    if not any(isinstance(finder, _MovedFinder) for finder in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
