"""Numerics: lattice simulation and tail measurement. Knows nothing of SymPy: it is handed the
generated functions of ``derive`` (profiles, speeds, dispersion branches) as plain callables."""
