"""Loading the baselines kept beside the benchmarks as data (earlier kernels and
classifiers), which are modules but not a package."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType


def load_baseline(name: str) -> ModuleType:
    """The module `name` beside this file (a baseline kept as data)."""
    path = Path(__file__).with_name(f"{name}.py")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
