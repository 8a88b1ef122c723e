"""A linear inner equation's series and Lambda, for any local law of the singulant.

Where the light equation's inner balance is linear in ``v_hat`` (the woodpile's, Appendix A.1; a
period-two chain whose law grows as ``r^2`` at large strain, the FPUT law, whose brackets' squares
differ by a term linear in ``v_hat``), its series ``v_hat = sum_j a_j xi_bar^-(2pj+1)`` (``chi ~ K
zeta^p``, e:chiloc; ``p = 1`` the woodpile's e:appendix_inner, ``p = 1/2`` the FPUT law's) has a
first-order recurrence, a closed form, and the matching (e:Lambda) gives Lambda as a limit in closed
form.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .local import inner_singulant_squared, jj, power_of, vhat, xb

a = sp.Function("a")


def is_linear(equation: sp.Expr) -> bool:
    """Whether the inner equation is linear (affine) in ``v_hat``."""
    lam = sp.Symbol("lambda")
    along = sp.expand(equation.subs(vhat(xb), lam * vhat(xb)).doit())
    return sp.diff(along, lam, 2) == 0


def series_recurrence(equation: sp.Expr, p: sp.Expr = sp.Integer(1)) -> tuple[sp.Expr, sp.Expr]:
    """Insert ``v_hat = sum_{j>=1} a_j xi_bar^-(2pj+1)`` (e:appendix_inner for ``p = 1``) into a linear
    inner equation and match powers (recur).

    Returns ``a_1``, from the slowest-decaying power (the series is one as ``xi_bar -> oo``), and
    the recurrence ``F(a_j, a_{j+1}) = 0`` that links consecutive coefficients.
    """
    e = lambda j: 2 * p * j + 1
    first = sp.Add.make_args(sp.expand(equation.subs(vhat(xb), a(1) * xb ** (-e(1))).doit()))
    top = max(power_of(t, xb) for t in first)
    a1 = sp.solve(sum(t for t in first if power_of(t, xb) == top), a(1))[0]
    pair = equation.subs(vhat(xb), a(jj) * xb ** (-e(jj)) + a(jj + 1) * xb ** (-e(jj + 1))).doit()
    general = sp.expand(sp.powsimp(sp.expand(pair) * xb ** (e(jj) + 2), force=True))
    rec = sum(term for term in map(sp.cancel, sp.Add.make_args(general)) if not term.has(xb))
    if not (rec.has(a(jj)) and rec.has(a(jj + 1))):
        raise ArithmeticError("the inner series' consecutive coefficients are not linked at one power")
    return a1, rec


def closed_coefficients(a1: sp.Expr, rec: sp.Expr) -> sp.Expr:
    """``a_j`` in closed form (series_app) from ``a_1`` and a first-order recurrence."""
    m = sp.Symbol("m", integer=True, positive=True)
    step = sp.cancel(sp.solve(rec, a(jj + 1))[0] / a(jj))  # a_{j+1} = step(j) a_j
    return sp.gammasimp(a1 * sp.product(step.subs(jj, m), (m, 1, jj - 1)))


@dataclass(frozen=True)
class LinearInnerProblem:
    """A linear inner equation (``equation = 0``), the singulant's local law ``chi ~ K zeta^p``
    (``K^2``: ``singulant_squared``), the series' first coefficient, recurrence and closed form, the
    late-order exponent ``beta`` it matches and Lambda (e:Lambda; ``K`` the principal root of
    ``K^2``)."""

    equation: sp.Expr
    p: sp.Expr
    singulant_squared: sp.Expr
    first_coefficient: sp.Expr
    recurrence: sp.Expr
    coefficients: sp.Expr
    beta: sp.Expr
    matching_factor: sp.Expr
    Lambda: sp.Expr


def linear_inner_problem(equation: sp.Expr) -> LinearInnerProblem:
    """The series of a linear inner equation and Lambda ``= lim_{j -> oo} a_j F_j`` (e:Lambda), with the
    matching factor ``F_j`` of the local singulant (:func:`.diatomic_lambda.lambda_matching_factor`);
    the limit of the product of Gammas by duplication (:func:`.turning_point.gamma_ratio_limit`)."""
    from .diatomic_lambda import lambda_matching_factor
    from .turning_point import gamma_ratio_limit

    equation = sp.expand(equation.doit())
    if not is_linear(equation):
        raise ArithmeticError("the inner equation is not linear in v_hat")
    p, k2 = inner_singulant_squared(equation)
    a1, rec = series_recurrence(equation, p)
    closed = closed_coefficients(a1, rec)
    beta, factor = lambda_matching_factor(k2, p)
    ratio = sp.powsimp(sp.expand_power_exp((closed * factor).rewrite(sp.gamma)), force=True)
    return LinearInnerProblem(equation, p, k2, a1, rec, sp.simplify(closed), beta, factor,
                              sp.simplify(gamma_ratio_limit(ratio, jj)))
