"""pdegran: pattern formation in vertically vibrated granular layers, for py-pde.

The model of Ko, Jeong and Moon maps the density of a granular layer from one
layer-plate collision to the next: a nonlocal, mass-conserving grain transfer within a
disc, then diffusion. Two further models sit beside it: the continuum coupled map of
Venkataramani and Ott (:class:`CoupledMapPDE`, a map as well) and the order-parameter
model of Tsimring and Aranson (:class:`OrderParameterPDE`, a py-pde PDE). Importing the
package registers its solver (``"granular"``) and its trackers (``"phases"``,
``"mass"``, ``"pattern"``, ``"periodic_state"``, ``"mobility"``, ``"checkpoint"``) with
py-pde; where no ffmpeg is installed it puts the imageio-ffmpeg wheel's binary on the
PATH, so py-pde's movies work (:mod:`pdegran.ffmpeg`). Phase-diagram sweeps on Dask
live in :mod:`pdegran.sweeps` (imported on demand).
"""

from __future__ import annotations

from . import analysis, models, scenes, trackers
from .checkpoint import CheckpointTracker, read_checkpoint
from .ffmpeg import provide_ffmpeg
from .initial import cut_patch, gaussian_bump, initial_state
from .models.coupled_map import CoupledMapCondition, CoupledMapPDE
from .models.granular import (
    Condition,
    GranularPDE,
    case2_fraction,
    diffuse,
    flat_onset,
    paper_mobility,
    paper_slope,
    transfer,
)
from .models.order_parameter import OrderParameterPDE
from .solver import GranularMapSolver
from .storage import DurableFileStorage

__version__ = "0.2.0"

provide_ffmpeg()

__all__ = [
    "CheckpointTracker",
    "Condition",
    "CoupledMapCondition",
    "CoupledMapPDE",
    "DurableFileStorage",
    "GranularMapSolver",
    "GranularPDE",
    "OrderParameterPDE",
    "analysis",
    "case2_fraction",
    "cut_patch",
    "diffuse",
    "flat_onset",
    "gaussian_bump",
    "initial_state",
    "models",
    "paper_mobility",
    "paper_slope",
    "read_checkpoint",
    "scenes",
    "trackers",
    "transfer",
]
