"""nanoptera: a symbolic-numeric workbench for the exponential asymptotics of travelling waves in
granular lattices (Deng, Lustri & Porter, woodpile and diatomic Hertzian chains).

The one installed name. Its subpackages are the repository's top-level folders, mapped in
``pyproject.toml``: :mod:`nanoptera.derive` (SymPy derivations), :mod:`nanoptera.numerics` (the lattice
simulator and measurements, handed generated functions) and :mod:`nanoptera.reports` (chains'
adapters, scenes, the report and the command line). See ARCHITECTURE.md.
"""
import os as _os

# The workbench runs its work in processes, one a core (reports.sweep, the bench); BLAS threads on top
# of them oversubscribe the cores (the nanopteron solver's dense Newton matrices factorised ~10x slower
# in a two-process pool on two cores). One BLAS thread a process, unless the environment says otherwise;
# it takes effect where numpy is imported after this package (the command line, the report, the sweeps).
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_name, "1")
