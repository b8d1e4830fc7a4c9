"""Analysis of two-dimensional patterns: spectra, pattern class, oscillons, period.

One module per job: :mod:`~pdegran.analysis.spectra`,
:mod:`~pdegran.analysis.classification`, :mod:`~pdegran.analysis.oscillons`,
:mod:`~pdegran.analysis.fronts` (kinks), :mod:`~pdegran.analysis.period` and
:mod:`~pdegran.analysis.region` (the window analysed in a container); their
public names are re-exported here. The analysis
knows fields and arrays only, not the models, the solver or the kernels.

In a container the functions take its mask as an array (``inside=``) and analyse
the largest rectangle inside it (:mod:`~pdegran.analysis.region`); on a grid with
walls the whole grid is that window.

The functions work on any scalar field on a two-dimensional periodic
:class:`~pde.grids.CartesianGrid` and on plain two-dimensional arrays, which are
treated as fields on a periodic grid with unit spacing whose cell :math:`i` sits at
coordinate :math:`i`; a :class:`~pde.FieldCollection` is analysed by its first field
(:func:`pattern_field`). All length scales used internally (smoothing, the size of the
neighbourhood in which extrema are sought, the window of the amplitude envelope) are
measured in units of the pattern's own dominant wavelength, so the same thresholds
apply to patterns of any size and on any grid spacing.

.. autosummary::
   :nosignatures:

   structure_factor
   dominant_wavelength
   classify
   find_oscillons
   inscribed_window
   census
   structure_centre
   period
   pattern_field
"""

from __future__ import annotations

# the thresholds are public too: each one's docstring says why it has its value
from .classification import (
    ANGLE_TOLERANCE,
    COHERENCE_WINDOW,
    COVERAGE_LEVEL,
    ENVELOPE_WINDOW,
    LOCALIZED_COVERAGE,
    ORDER_THRESHOLD,
    SPOT_LEVEL,
    SPOT_NEIGHBOURHOOD,
    STRIPE_COHERENCE,
    PatternClass,
    PatternKind,
    classify,
)
from .fronts import DEMODULATION_WINDOW, Fronts, find_fronts, signed_envelope
from .oscillons import (
    LENGTH_TOLERANCE,
    OSCILLON_BOND_RANGE,
    OSCILLON_LEVEL,
    Arrangement,
    Oscillons,
    census,
    find_oscillons,
    structure_centre,
)
from .period import STATIC_ATOL, period
from .region import inscribed_window
from .spectra import (
    FLAT_AMPLITUDE,
    MIN_REPEATS,
    PEAK_POWER_FLOOR,
    SMOOTHING,
    StructureFactor,
    dominant_wavelength,
    is_flat,
    pattern_field,
    structure_factor,
)

__all__ = [
    "ANGLE_TOLERANCE",
    "COHERENCE_WINDOW",
    "COVERAGE_LEVEL",
    "DEMODULATION_WINDOW",
    "ENVELOPE_WINDOW",
    "FLAT_AMPLITUDE",
    "LENGTH_TOLERANCE",
    "LOCALIZED_COVERAGE",
    "MIN_REPEATS",
    "ORDER_THRESHOLD",
    "OSCILLON_BOND_RANGE",
    "OSCILLON_LEVEL",
    "PEAK_POWER_FLOOR",
    "SMOOTHING",
    "SPOT_LEVEL",
    "SPOT_NEIGHBOURHOOD",
    "STATIC_ATOL",
    "STRIPE_COHERENCE",
    "Arrangement",
    "Fronts",
    "Oscillons",
    "PatternClass",
    "PatternKind",
    "StructureFactor",
    "census",
    "classify",
    "dominant_wavelength",
    "find_fronts",
    "find_oscillons",
    "inscribed_window",
    "is_flat",
    "pattern_field",
    "period",
    "signed_envelope",
    "structure_centre",
    "structure_factor",
]
