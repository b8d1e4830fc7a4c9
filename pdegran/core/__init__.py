"""What every part of pdegran stands on: the map solver, argument checks and files.

========================= ==============================================================
module                    what it holds
========================= ==============================================================
``solver``                :class:`~pdegran.MapSolver`, py-pde's solver for map models
``validation``            the checks of every argument at the library's boundary
``io``                    atomic writes (files complete at every moment), JSON and CSV
``storage``               :class:`~pdegran.DurableFileStorage`: HDF5 that survives kills
``fourier``               the wave vectors of a grid, in py-pde's axis order
========================= ==============================================================
"""
