"""The symbols every step of the derivation shares, in the paper's names.

``n``, ``t``: site index and time; ``xi = n - c t``: the co-moving coordinate; ``u``, ``v``: heavy and
light displacements; ``alpha``, ``delta``, ``k``, ``eta``, ``eps``, ``c``: the paper's contact exponent,
precompression, resonator spring, mass-ratio root, long-wave scale and wave speed; ``r``: a bond's
strain (extension), the argument of a model's force law; ``T``: the force law itself, unapplied.
"""
from __future__ import annotations

import sympy as sp

n, t = sp.symbols("n t", real=True)
xi = sp.Symbol("xi")
alpha, delta, k, eta, eps, c = sp.symbols("alpha delta k eta epsilon c", positive=True)
u, v = sp.Function("u"), sp.Function("v")
r = sp.Symbol("r", real=True)
T = sp.Function("T")
