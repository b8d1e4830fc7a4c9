"""Named presets of every model, and the registry that finds them by name.

:mod:`~pdegran.scenes.base` holds what all scenes share (grid, initial conditions,
overrides, the registry); each model's scenes sit in a module of their own:
:mod:`~pdegran.scenes.granular` (Ko, Jeong and Moon), :mod:`~pdegran.scenes.coupled_map`
(``ccm-*``, Venkataramani and Ott) and :mod:`~pdegran.scenes.order_parameter`
(``ta-*``, Tsimring and Aranson). :mod:`~pdegran.scenes.overrides` parses overrides
(``alpha=5``, ``conditions.<i>.<field>``) for the scenes and the command line;
:mod:`~pdegran.scenes.listing` lists the scenes for ``pdegran scenes``.
"""

from __future__ import annotations

from .base import (
    FinalStateOf,
    GaussianBump,
    NoisyFlat,
    PatchOf,
    SceneBase,
    get_scene,
    register_scene,
    registered_scenes,
)
from .granular import GranularScene, OscillonStructure  # registered first
from .seeds import Excitations, RingedBump

# isort: split
from .coupled_map import CoupledMapScene
from .order_parameter import AmplitudeBump, NoisyAmplitude, OrderParameterScene

__all__ = [
    "AmplitudeBump",
    "CoupledMapScene",
    "Excitations",
    "FinalStateOf",
    "GaussianBump",
    "GranularScene",
    "NoisyAmplitude",
    "NoisyFlat",
    "OrderParameterScene",
    "OscillonStructure",
    "PatchOf",
    "RingedBump",
    "SceneBase",
    "get_scene",
    "register_scene",
    "registered_scenes",
]
