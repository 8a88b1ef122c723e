"""nanoptera: a symbolic-numeric workbench for the exponential asymptotics of travelling waves in
granular lattices (Deng, Lustri & Porter, woodpile and diatomic Hertzian chains).

The one installed name. Its subpackages are the repository's top-level folders, mapped in
``pyproject.toml``: :mod:`nanoptera.derive` (SymPy derivations), :mod:`nanoptera.numerics` (the lattice
simulator and measurements, handed generated functions) and :mod:`nanoptera.reports` (chains'
adapters, scenes, the report and the command line); :mod:`nanoptera.errors` holds the exceptions a
user can mend. Importing it sets nothing in the process (the command line's settings are made by
:mod:`nanoptera.reports.entry`). See ARCHITECTURE.md.
"""
