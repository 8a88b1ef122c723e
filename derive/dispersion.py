"""Linear dispersion relation of a chain about its precompressed rest state.

Plane waves ``u(n, t) = U e^{i(q n - omega t)}``, ``v(n, t) = V e^{i(q n - omega t)}`` in the lattice
equations linearised about ``u = v = 0`` give a 2x2 system; its determinant, solved for
``omega^2``, gives the acoustic and optical branches. The tail of a nanopteron sits where the line
``omega = c q`` crosses a branch.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.core.function import AppliedUndef

from .lattice import MODELS_KEPT
from .models import ChainModel, u, v

q, omega = sp.symbols("q omega", real=True)
_lam = sp.Symbol("lambda")


@lru_cache(maxsize=MODELS_KEPT)
def dispersion_branches(model: ChainModel) -> tuple[sp.Expr, ...]:
    """``omega^2(q)`` for each branch, from the linearised lattice equations (1:gov1-1:gov2)."""
    amps = sp.symbols("U_a V_a")
    fields = {u: amps[0], v: amps[1]}

    def plane(e: AppliedUndef) -> sp.Expr:
        return _lam * fields[e.func] * sp.exp(sp.I * (q * e.args[0] - omega * e.args[1]))

    rows = []
    for eq in (model.heavy_equation, model.light_equation):
        expr = (eq.lhs - eq.rhs).replace(lambda e: e.func in fields, plane).doit()
        lin = sp.diff(expr, _lam).subs(_lam, 0)
        own = next(iter(eq.lhs.atoms(AppliedUndef)))  # normalise by the row's own plane wave
        lin = sp.simplify(sp.expand(lin / plane(own) * _lam * fields[own.func]).rewrite(sp.cos))
        rows.append([sp.expand(lin).coeff(a_) for a_ in amps])
    det = sp.expand(sp.simplify(sp.Matrix(rows).det().rewrite(sp.cos)))
    w2 = sp.Symbol("w2")
    return tuple(sp.simplify(r) for r in sp.solve(det.subs(omega**2, w2).subs(omega**4, w2**2), w2))
