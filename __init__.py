"""nanoptera: a symbolic-numeric workbench for the exponential asymptotics of travelling waves in
granular lattices (Deng, Lustri & Porter, woodpile and diatomic Hertzian chains).

The one installed name. Its subpackages are the repository's top-level folders, mapped in
``pyproject.toml``: :mod:`nanoptera.derive` (SymPy derivations), :mod:`nanoptera.numerics` (the lattice
simulator and measurements, handed generated functions) and :mod:`nanoptera.reports` (chains'
adapters, scenes, the report and the command line); :mod:`nanoptera.errors` holds the exceptions a
user can mend. Importing it sets nothing in the process (the command line's settings are made by
:mod:`nanoptera.reports.entry`). Its one export is the Python API: ``nanoptera.model(name, **values)``
(:mod:`nanoptera.reports.api`), whose questions return :class:`Answer` objects. See ARCHITECTURE.md.
"""

__all__ = ["model", "Lattice", "Answer"]


def __getattr__(name: str):
    """The Python API (:mod:`nanoptera.reports.api`), imported on first use: ``nanoptera.model``."""
    if name in ("model", "Lattice"):
        from .reports import api
        return getattr(api, name)
    if name == "Answer":
        from .reports.output import Answer
        return Answer
    raise AttributeError(f"module 'nanoptera' has no attribute {name!r}")
