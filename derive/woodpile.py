"""The woodpile chain, derived step by step (section s:woodpile and Appendix A.1), and with it every
chain of its family: the inner problem (e:appendix_rescaled) is the resonator's linear light
equation near a pole of the leading order, whatever the heavy chain's force law, so the Stokes jump
and the far-field formula (e:woodpile_sn) follow for any resonator model (the Toda woodpile's).

Run as a script (``python -m nanoptera.derive.woodpile [--latex]``) to print every step with the paper's
equation label. :func:`derive` returns the symbolic results; :func:`.numeric.woodpile` the functions
generated from them, which are what every number of the command line comes from.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import inner, late_order, leading_order, singularities, stokes, travelling_wave
from .dispersion import dispersion_branches, q
from .method import shared_steps
from .lattice import RESONATOR, ChainModel
from .models import chain_model, woodpile
from .symbols import T, alpha, eta, xi
from .steps import print_steps


LABELS = {"heavy": "1:gov1-1:gov2", "light": "1:gov2", "leading": "1:leading", "effective": "1:woodpile12",
          "longwave": "1:longwave", "kdv": "1:kdv", "soliton": "e:kdv_soliton", "u0": "1:u0", "v0": "1:v0",
          "c_eps": "1:u00"}  # the leading order's steps' labels in s:woodLO


@dataclass(frozen=True)
class WoodpileDerivation:
    """Every symbolic result of the derivation of a resonator chain (the woodpile's), with the paper's
    labels in ``steps``."""

    model: ChainModel
    leading: leading_order.LeadingOrder
    singularities: list[singularities.Singularity]
    recursion: late_order.Recursion
    balance: late_order.LateOrderBalance
    singulant: sp.Expr
    prefactor: sp.Expr
    beta2: sp.Expr
    inner: inner.InnerProblem
    n_opt: sp.Expr
    jump: sp.Expr
    far_field: sp.Expr
    amplitude: sp.Expr
    amplitude_two_sided: sp.Expr
    wavenumber: sp.Expr

    def steps(self) -> list[tuple[str, str, sp.Basic]]:
        """(label, description, expression) for each step, in the paper's order."""
        lo = self.leading
        xs = self.singularities[0]
        return leading_order.leading_order_steps(self.model, lo, LABELS) + [
            ("1:u0loc", f"singularity {xs.label}", sp.Eq(sp.Symbol(xs.label), xs.location)),
            ("1:u0loc", "residue of v_0 there", xs.residue),
            ("2:govser1", "order eta^{2j}, heavy equation (linearised)", sp.Eq(self.recursion.heavy, 0)),
            ("2:govser2", "order eta^{2j}, light equation", sp.Eq(self.recursion.light, 0)),
            ("2:ansatz", "beta_2 - beta_1 from the dominant balance", self.balance.beta_gap),
            ("2:singulant", "singulant equation", sp.Eq(self.balance.singulant_equation, 0)),
            ("2:singulant", "singulant chi for xi_0+", sp.Eq(sp.Symbol("chi"), self.singulant)),
            ("2:singulant", "prefactor equation", sp.Eq(self.balance.prefactor_equation, 0)),
            ("2:singulant", "prefactor V", sp.Eq(sp.Symbol("V"), self.prefactor)),
            ("1:Lambda", "beta_2 from the local behaviour", self.beta2),
            ("e:appendix_rescaled", "inner equation", sp.Eq(self.inner.equation, 0)),
            ("recur", "recurrence", sp.Eq(self.inner.recurrence, 0)),
            ("recur", "first coefficient", self.inner.first_coefficient),
            ("series_app", "inner coefficients", self.inner.coefficients),
            ("A:Lambda", "Lambda_+", self.inner.Lambda),
            ("e:optimal_result", "optimal truncation N_opt", self.n_opt),
            ("this3", "Stokes jump [A]", self.jump),
            ("this4", "far field [R_N]", self.far_field),
            ("e:woodpile_sn", "far-field amplitude of v (one-sided)", self.amplitude),
            ("e:woodpile_sn", "far-field amplitude (two-sided nanopteron)", self.amplitude_two_sided),
            ("e:woodpile_sn", "wavenumber", self.wavenumber),
        ] + travelling_wave.derivation_steps(self.model, "1:gov1", "1:woodpile12")


@lru_cache(maxsize=None)
def derive(spec: str = "woodpile") -> WoodpileDerivation:
    """Run the derivation of a resonator chain (by model name, default the woodpile) once per process."""
    model = chain_model(spec)
    if model.light_form.has(T):
        raise ArithmeticError(f"{spec}: the inner problem of Appendix A.1 is the resonator's linear light equation")
    shared = shared_steps(model, RESONATOR.singularity_names)
    lo, sings, rec, bal = shared.leading, shared.singularities, shared.recursion, shared.balance
    upper = next(s for s in sings if s.label == "xi_0+")
    chi = late_order.solve_singulant(bal.singulant_equation, upper.location)
    Lam = sp.Symbol("Lambda")
    V = late_order.solve_prefactor(bal.prefactor_equation, Lam).subs(late_order.chi(xi), chi).doit()
    if sp.diff(V, xi) != 0:
        raise ArithmeticError("woodpile prefactor is not constant")
    # chi ~ (xi - xi_0)^1 and V ~ (xi - xi_0)^0 locally; v_0 has a simple pole.
    beta2 = late_order.beta_from_local_behaviour(1, 0, 1)
    inn = inner.woodpile_inner_problem(upper.residue)
    V = inn.Lambda  # V is constant (2:singulant): the matched Lambda_+ of (A:Lambda) is V itself
    jump = stokes.stokes_jump(V, beta2)
    positive = {sp.Abs(alpha - 1): alpha - 1}  # alpha > 1 for a KdV solitary wave
    amp = stokes.far_field_amplitude(jump, chi).subs(positive)
    return WoodpileDerivation(
        model, lo, sings, rec, bal, chi, V, beta2, inn, stokes.optimal_truncation(), jump,
        stokes.far_field(jump, chi), amp, amp / 2, stokes.far_field_wavenumber(chi),
    )


def frozen_band_edge() -> sp.Expr:
    """Top of the acoustic branch with the resonators frozen: ``omega`` at ``q = pi`` as ``eta -> 0``
    (the linearised 1:gov1-1:gov2)."""
    top = dispersion_branches(woodpile())[0].subs(q, sp.pi)
    return sp.sqrt(sp.limit(top, eta, 0))


def main(argv: list[str] | None = None) -> int:
    """Print the derivation step by step (plain text, or LaTeX with ``--latex``)."""
    return print_steps(lambda: derive().steps(), "python -m nanoptera.derive.woodpile", argv)


if __name__ == "__main__":
    raise SystemExit(main())
