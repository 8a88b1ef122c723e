"""The diatomic Hertzian chain, derived step by step (section s:diatomic and Appendix A.2).

Run as a script (``python -m nanoptera.derive.diatomic [--latex]``) to print every step with the paper's
equation label. The steps reuse the general machinery of the woodpile (``leading_order``,
``singularities``, ``late_order``, ``stokes``); only the inner problem and the singulant integral
are specific to this chain.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mpmath
import sympy as sp

from . import inner, late_order, leading_order, singularities, stokes, travelling_wave
from .method import shared_steps
from .models import c, delta, diatomic, eta, xi
from .steps import print_steps

R, Theta = sp.symbols("R Theta", real=True)
Lam = sp.Symbol("Lambda_scaled", positive=True)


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
        ] + travelling_wave.derivation_steps(model, "e:diatomic1", "e:diatomic12")

    def far_field_steps(self) -> list[tuple[str, str, sp.Basic]]:
        ff = far_field()
        lam = inner.extrapolate_diatomic_lambda()
        return [
            ("e:Lambda", "Lambda_1- c^2 / delta^(3/2) (Richardson, error estimate "
             f"{mpmath.nstr(lam.error_estimate, 2)})", sp.Float(mpmath.nstr(lam.value, 15), 15)),
            ("app:local1", "Lambda_1+ / Lambda_1- (inner problem at xi_1+, branch continued from the real axis)",
             ff.lambda_ratio),
            ("e:chisquare", "chi'(xi -> -oo)", ff.far_slope),
            ("e:diatomic_RN", "Stokes jump [A]", ff.jump),
            ("e:diatomic_oscillation", "interference phase offset", ff.offset),
            ("e:diatomicamp", "far-field envelope", ff.envelope),
            ("e:diatomicamp", "far-field amplitude", ff.amplitude),
        ]


@lru_cache(maxsize=1)
def derive() -> DiatomicDerivation:
    """Run the diatomic derivation once per process."""
    shared = shared_steps(diatomic(), {0: "1", -1: "0"})
    lo, sings, rec, bal = shared.leading, shared.singularities, shared.recursion, shared.balance
    V = late_order.solve_prefactor(bal.prefactor_equation, sp.Symbol("Lambda_1-"))
    # chi ~ (xi - xi_1-)^(3/4) (e:chiloc2); V = Lambda/sqrt(chi') ~ (xi - xi_1-)^(1/8); simple pole
    beta2 = late_order.beta_from_local_behaviour(sp.Rational(3, 4), sp.Rational(1, 8), 1)
    return DiatomicDerivation(lo, sings, rec, bal, V, beta2)


@dataclass(frozen=True)
class DiatomicFarField:
    """The far field of the four switched-on exponentials (e:4singularities to e:diatomicamp).

    Attributes
    ----------
    lambda_ratio : Lambda_1+ / Lambda_1-, from the two inner problems (Appendix A.2).
    far_slope : chi'(xi -> -infinity), the Stokes root of e:chisquare there.
    jump : Stokes jump [A] for V = Lambda / sqrt(chi') with beta = 3/2 (e:diatomic_RN).
    offset : phase of the interference factor, cos(Theta/(2 eta) + offset).
    envelope, amplitude : in R = Re(chi), Theta = Im(chi_1- - chi_1+), Lambda_scaled = Lambda_1- c^2/delta^(3/2).
    """

    lambda_ratio: sp.Expr
    far_slope: sp.Expr
    jump: sp.Expr
    offset: sp.Expr
    envelope: sp.Expr
    amplitude: sp.Expr


def lambda_ratio() -> sp.Expr:
    """``Lambda_1+ / Lambda_1-`` from the two inner problems, as an exact unit if it is one."""
    lam = inner.extrapolate_diatomic_lambda
    ratio = complex(lam(label="xi_1+").value / lam().value)
    exact = sp.nsimplify(sp.Float(ratio.real, 15) + sp.I * sp.Float(ratio.imag, 15), tolerance=1e-12)
    if abs(complex(exact) - ratio) > 1e-12:
        return sp.Float(ratio.real) + sp.I * sp.Float(ratio.imag)
    return exact


def interference_offset(ratio: sp.Expr) -> sp.Expr:
    """``phi`` with ``|e^{-iB} + ratio e^{iB}| = 2 |cos(B + phi)|`` for a unit ``ratio``, checked by SymPy."""
    B = sp.Symbol("B", real=True)
    phi = sp.arg(ratio) / 2
    lhs = sp.expand_complex(sp.Abs(sp.exp(-sp.I * B) + ratio * sp.exp(sp.I * B)) ** 2)
    if sp.simplify(sp.expand_trig(lhs - 4 * sp.cos(B + phi) ** 2)) != 0:
        raise ArithmeticError("interference factor is not a single cosine")
    return phi


@lru_cache(maxsize=1)
def far_slope() -> sp.Expr:
    """``chi'`` far behind the wave (xi -> -oo): the root of the singulant equation's limit there whose
    singulant has Re chi > 0 (f:contour); ``Im chi' / eta`` is the tail's wavenumber (e:diatomicamp)."""
    slope = sp.Symbol("slope")
    far = sp.limit(derive().balance.singulant_equation.subs(late_order.chi(xi).diff(xi), slope), xi, -sp.oo)
    return next(r for r in sp.solve(far, slope) if sp.im(r).is_positive)


@lru_cache(maxsize=1)
def far_field() -> DiatomicFarField:
    """Sum the contributions of xi_1- and xi_1+ (and conjugates) far behind the wave (e:4singularities)."""
    d = derive()
    chi_p = far_slope()
    ratio = lambda_ratio()
    Lam1m = Lam * delta ** sp.Rational(3, 2) / c**2
    jump = stokes.stokes_jump(Lam1m / sp.sqrt(chi_p), d.beta2)
    offset = interference_offset(ratio)
    envelope, amplitude = far_field_amplitude(jump, offset)
    return DiatomicFarField(ratio, chi_p, jump, offset, envelope, amplitude)


def far_field_amplitude(jump: sp.Expr, offset: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``[A] e^{-chi_1-/eta} + ratio [A] e^{-chi_1+/eta} + c.c.`` on the real axis: envelope
    ``2 |[A]| e^{-R/eta} * 2`` and the signed amplitude with ``cos(Theta/(2 eta) + offset)`` (e:diatomicamp)."""
    envelope = sp.simplify(4 * sp.Abs(jump) * sp.exp(-R / eta))
    return envelope, envelope * sp.cos(Theta / (2 * eta) + offset)




def main(argv: list[str] | None = None) -> int:
    """Print the derivation step by step (plain text, or LaTeX with ``--latex``)."""
    return print_steps(lambda: derive().steps() + derive().far_field_steps(), "python -m nanoptera.derive.diatomic", argv)


if __name__ == "__main__":
    raise SystemExit(main())
