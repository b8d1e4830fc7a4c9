"""The models of vibrated granular layers, one subpackage or module each.

The map models share :mod:`~pdegran.models.base` (conditions applied in turn, time in
collisions), :mod:`~pdegran.models.spectral` (Fourier filters) and the map solver
:class:`~pdegran.GranularMapSolver`; the continuous-time model is a py-pde PDE solved by
py-pde's own solvers. All share the trackers, the analysis, the scenes and the command
line.

========================= ============================================ ==============
model                     where                                        time
========================= ============================================ ==============
Ko, Jeong and Moon        :mod:`pdegran.models.granular`               collisions
                          (:class:`GranularPDE`)
Venkataramani and Ott     :mod:`pdegran.models.coupled_map`            collisions
                          (:class:`CoupledMapPDE`)
Tsimring and Aranson      :mod:`pdegran.models.order_parameter`        continuous
                          (:class:`OrderParameterPDE`)
========================= ============================================ ==============
"""

from __future__ import annotations

from .base import MapCondition, MapPDE, MapStepError, step_index
from .coupled_map import CoupledMapCondition, CoupledMapPDE
from .granular import Condition, GranularCondition, GranularPDE
from .order_parameter import OrderParameterPDE
from .spectral import SpectralFilter

__all__ = [
    "Condition",
    "CoupledMapCondition",
    "CoupledMapPDE",
    "GranularCondition",
    "GranularPDE",
    "MapCondition",
    "MapPDE",
    "MapStepError",
    "OrderParameterPDE",
    "SpectralFilter",
    "step_index",
]
