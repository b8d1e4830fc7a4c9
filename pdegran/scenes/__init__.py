"""Named presets of every model, and the registry that finds them by name.

:mod:`~pdegran.scenes.base` holds what all scenes share (grid, overrides, running),
:mod:`~pdegran.scenes.initial` every initial condition and
:mod:`~pdegran.scenes.registry` the registry; each model's scenes sit in a module of
their own:
:mod:`~pdegran.scenes.granular` (Ko, Jeong and Moon), :mod:`~pdegran.scenes.coupled_map`
(``ccm-*``, Venkataramani and Ott) and :mod:`~pdegran.scenes.order_parameter`
(``ta-*``, Tsimring and Aranson). :mod:`~pdegran.scenes.overrides` parses overrides
(``alpha=5``, ``conditions.<i>.<field>``) for the scenes and the command line;
:mod:`~pdegran.scenes.listing` lists the scenes for ``pdegran scenes``.
"""

from __future__ import annotations

from .base import SceneBase
from .initial import (
    AmplitudeBump,
    Excitations,
    FinalStateOf,
    GaussianBump,
    KinkOf,
    NoisyAmplitude,
    NoisyFlat,
    PatchOf,
    PlaneWave,
    RingedBump,
)
from .registry import get_scene, register_scene, registered_scenes

# isort: split
from .granular import GranularScene, OscillonStructure  # registered first

# isort: split
from .coupled_map import CoupledMapScene
from .order_parameter import OrderParameterScene

__all__ = [
    "AmplitudeBump",
    "CoupledMapScene",
    "Excitations",
    "FinalStateOf",
    "GaussianBump",
    "GranularScene",
    "KinkOf",
    "NoisyAmplitude",
    "NoisyFlat",
    "OrderParameterScene",
    "OscillonStructure",
    "PatchOf",
    "PlaneWave",
    "RingedBump",
    "SceneBase",
    "get_scene",
    "register_scene",
    "registered_scenes",
]
