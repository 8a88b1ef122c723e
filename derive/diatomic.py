"""The diatomic Hertzian chain, derived step by step (section s:diatomic and Appendix A.2).

Run as a script (``python -m derive.diatomic [--latex]``) to print every step with the paper's
equation label. The steps reuse the general machinery of the woodpile (``leading_order``,
``singularities``, ``late_order``, ``stokes``); only the inner problem and the singulant integral
are specific to this chain.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import late_order, leading_order, singularities
from .models import delta, diatomic, eps, xi


@dataclass(frozen=True)
class DiatomicDerivation:
    """Symbolic results of the diatomic derivation, with the paper's labels in ``steps``."""

    leading: leading_order.LeadingOrder
    singularities: list[singularities.Singularity]
    recursion: late_order.Recursion
    balance: late_order.LateOrderBalance
    prefactor: sp.Expr
    beta2: sp.Expr

    def singularity(self, label: str) -> singularities.Singularity:
        return next(s for s in self.singularities if s.label == label)

    def steps(self) -> list[tuple[str, str, sp.Basic]]:
        lo = self.leading
        s1m = self.singularity("xi_1-")
        model = diatomic()
        return [
            ("e:diatomic1", "diatomic lattice, heavy equation", model.heavy_equation),
            ("e:diatomic2", "diatomic lattice, light equation", model.light_equation),
            ("e:diatomic22", "eta -> 0 in the light equation", lo.light_relation),
            ("e:diatomic12", "effective monoatomic chain", lo.effective_chain),
            ("e:leading", "c_0^2", lo.c0_squared),
            ("e:leading", "leading order u_0(xi)", sp.Eq(sp.Symbol("u_0"), lo.u0)),
            ("e:leading", "leading order v_0(xi)", sp.Eq(sp.Symbol("v_0"), lo.v0)),
            ("e:leading", "wave speed c_eps", sp.Eq(sp.Symbol("c_epsilon"), lo.c_eps)),
            ("e:xi", "singularity xi_1-", sp.Eq(sp.Symbol("xi_1-"), s1m.location)),
            ("e:v0sing", "residue of v_0 there", s1m.residue),
            ("2:govern2", "order eta^{2j}, light equation (linearised)", sp.Eq(self.recursion.light, 0)),
            ("e:lateorder1", "beta_2 - beta_1 from the dominant balance", self.balance.beta_gap),
            ("e:chisquare", "singulant equation", sp.Eq(self.balance.singulant_equation, 0)),
            ("e:V", "prefactor equation", sp.Eq(self.balance.prefactor_equation, 0)),
            ("e:V", "prefactor V", sp.Eq(sp.Symbol("V"), self.prefactor)),
            ("e:v_outer", "beta_2 from the local behaviour", self.beta2),
        ]


@lru_cache(maxsize=1)
def derive() -> DiatomicDerivation:
    """Run the diatomic derivation once per process."""
    model = diatomic()
    lo = leading_order.derive_leading_order(model)
    sings = singularities.nearest_singularities(lo.v0, {0: "1", -1: "0"})
    rec = late_order.order_j_recursion(model, lo)
    bal = late_order.late_order_balance(rec)
    V = late_order.solve_prefactor(bal.prefactor_equation, sp.Symbol("Lambda_1-"))
    # chi ~ (xi - xi_1-)^(3/4) (e:chiloc2); V = Lambda/sqrt(chi') ~ (xi - xi_1-)^(1/8); simple pole
    beta2 = late_order.beta_from_local_behaviour(sp.Rational(3, 4), sp.Rational(1, 8), 1)
    return DiatomicDerivation(lo, sings, rec, bal, V, beta2)


@dataclass(frozen=True)
class DiatomicProfiles:
    """Generated leading order: ``u0, du0, v0, dv0 (xi, delta, eps)`` and ``c_eps(delta, eps)``."""

    u0: object
    du0: object
    v0: object
    dv0: object
    c_eps: object


@lru_cache(maxsize=1)
def profiles() -> DiatomicProfiles:
    lo = derive().leading
    args = (xi, delta, eps)
    fn = lambda e: sp.lambdify(args, e, "numpy")
    return DiatomicProfiles(fn(lo.u0), fn(sp.diff(lo.u0, xi)), fn(lo.v0), fn(sp.diff(lo.v0, xi)),
                            sp.lambdify((delta, eps), lo.c_eps, "numpy"))


def main(argv: list[str] | None = None) -> int:
    """Print the derivation step by step (plain text, or LaTeX with ``--latex``)."""
    parser = argparse.ArgumentParser(prog="python -m derive.diatomic")
    parser.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    args = parser.parse_args(argv)
    for label, text, expr in derive().steps():
        body = sp.latex(expr) if args.latex else sp.sstr(expr)
        print(f"({label}) {text}:\n    {body}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
