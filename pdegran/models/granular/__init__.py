"""The Ko-Jeong-Moon map: grain transfer within a disc, then diffusion.

========================= ==============================================================
module                    what it holds
========================= ==============================================================
``model``                 :class:`GranularPDE`, the map as a py-pde PDE
``condition``             :class:`Condition`, the parameters of one collision
``functions``             the slope function G and the mobility function M_eps
``disc``                  the interaction disc: lattice points or covered cell areas
``domain``                which cells are inside (walls, a container), for the kernel
``transfer``              the first stage (:class:`TransferStage`, :func:`transfer`)
``diffusion``             the second stage and its methods, a subpackage
                          (:class:`DiffusionStage`, :func:`diffuse`)
``stability``             linear stability of the flat layer (:func:`flat_onset`)
``_transfer_kernel``      the compiled first stage and loop over steps (numba)
``_transfer_numpy``       its readable NumPy twin
========================= ==============================================================
"""

from __future__ import annotations

from .condition import Condition, GranularCondition
from .diffusion import DiffusionStage, diffuse, method_class
from .disc import check_disc_kind
from .functions import paper_mobility, paper_slope
from .model import GranularPDE
from .stability import FlatOnset, flat_growth_factors, flat_onset, linear_evolution
from .transfer import TransferStage, case2_fraction, transfer

__all__ = [
    "Condition",
    "DiffusionStage",
    "FlatOnset",
    "GranularCondition",
    "GranularPDE",
    "TransferStage",
    "case2_fraction",
    "check_disc_kind",
    "diffuse",
    "flat_growth_factors",
    "flat_onset",
    "linear_evolution",
    "method_class",
    "paper_mobility",
    "paper_slope",
    "transfer",
]
