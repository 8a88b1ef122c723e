"""The diatomic chain's Lambda from its inner problem (e:Lambda, f:Lambda).

The inner limit of the outer terms, ``v_j ~ Lambda Gamma(2j + beta) / (sqrt(chi') chi^(2j + beta))``
with ``chi ~ K (xi - xi_s)^(3/4)`` (e:chiloc2), matches the inner series (e:v_inner) for
``beta = 3/2`` (e:v_outer), so that ``Lambda = lim a_j F_j``; scaled by ``c^2 / delta^(3/2)`` the
ratios are free of the parameters, and their limit is extrapolated in ``1/j`` from the recurrence's
coefficients, at ``xi_1-`` (real) or ``xi_1+`` (``-i`` times it).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mpmath
import sympy as sp

from .. import generate
from ..generate import LambdaEstimate
from ..late_order import beta_from_local_behaviour
from ..leading_order import LeadingOrder, derive_leading_order
from ..models import ChainModel, c, delta, diatomic
from ..singularities import Singularity, nearest_singularities
from .diatomic import continue_brackets, diatomic_inner_equation, diatomic_inner_series, inner_series_recurrence
from .local import inner_singulant_squared, jj, richardson_limit, vhat, xb

zeta = sp.Symbol("zeta", positive=True)  # xi - xi_s in the matching region, as a magnitude
K2 = sp.Symbol("K2")  # chi ~ K (xi - xi_s)^(3/4) near xi_s (e:chiloc2); only K^2 enters Lambda


@dataclass(frozen=True)
class DiatomicInnerProblem:
    """Inner problem near one singularity of the diatomic chain (app:local1).

    Attributes
    ----------
    label : str
        Singularity (``xi_1-`` or ``xi_1+``).
    scale_exponent : sympy.Expr
        ``q`` of the inner scaling ``xi - xi_s = eta^q xi_bar`` from the dominant balance (4/3).
    equation : sympy.Expr
        Inner equation ``= 0`` (e:innerequation), brackets continued from the real axis and written
        as ``rho [(4 delta/xi_bar - v_hat)^(3/2) - (4 delta/xi_bar + v_hat)^(3/2)]``.
    rho : sympy.Expr
        Rotation of the right-hand side: 1 at ``xi_1-``, ``-i`` at ``xi_1+``.
    coefficients : tuple of sympy.Expr
        ``a_1, a_2, ...`` of ``v_hat = sum_j a_j xi_bar^-(3j/2+1)`` (e:v_inner).
    kappa : sympy.Expr
        ``a_j / (4 delta) = kappa^j beta_j`` with parameter-free ``beta_j``
        (:func:`inner_series_recurrence`); ``kappa = c^2 / (2 rho sqrt(delta))``.
    singulant_squared : sympy.Expr
        ``K^2`` with ``chi ~ K (xi - xi_s)^(3/4)`` (e:chiloc1, e:chiloc2).
    matching_factor : sympy.Expr
        ``F_j`` with ``Lambda = lim_{j -> oo} a_j F_j`` (e:Lambda).
    scaled_factor : sympy.Expr
        ``G_j = 4 delta kappa^j F_j c^2 / delta^(3/2)``, free of ``delta`` and ``c``:
        ``Lambda c^2 / delta^(3/2) = lim_{j -> oo} beta_j G_j``.
    """

    label: str
    scale_exponent: sp.Expr
    equation: sp.Expr
    rho: sp.Expr
    coefficients: tuple[sp.Expr, ...]
    kappa: sp.Expr
    singulant_squared: sp.Expr
    matching_factor: sp.Expr
    scaled_factor: sp.Expr


def lambda_matching_factor(singulant_squared: sp.Expr, p: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """Matching factor ``F_j`` of (e:Lambda): ``Lambda = lim_{j -> oo} a_j F_j``.

    Inner: ``v_hat / eta^(4/3) = sum_j eta^(2j) a_j (xi - xi_s)^-(2pj + 1)``, so the inner limit of
    ``v_j`` is ``a_j zeta^-(2pj + 1)``, ``zeta = xi - xi_s``. Outer (e:lateorder1, e:V):
    ``v_j ~ Lambda Gamma(2j + beta) / (sqrt(chi') chi^(2j + beta))`` with ``chi = K zeta^p``. The
    exponents agree only for ``p beta - (1 - p)/2 = 1`` (e:v_outer; ``beta = 3/2``), and then
    ``F_j = chi^(2j + beta) sqrt(chi') / (Gamma(2j + beta) zeta^(2pj + 1)) = (sqrt(3)/2) K^(2j+2) / Gamma(2j + 3/2)``,
    a function of ``K^2`` only. (``zeta`` is taken positive here; on the approach ray
    ``arg zeta = -pi/2`` the principal powers obey the same identity, see the tests.)

    Returns
    -------
    beta, F_j
    """
    K = sp.Symbol("K")
    beta = beta_from_local_behaviour(p, (1 - p) / 2, 1)
    chi_loc = K * zeta**p
    outer = sp.gamma(2 * jj + beta) / (sp.sqrt(chi_loc.diff(zeta)) * chi_loc ** (2 * jj + beta))
    factor = sp.powsimp(sp.expand_power_base(zeta ** (-(2 * p * jj + 1)) / outer))
    if factor.has(zeta):
        raise ArithmeticError("outer and inner powers of (xi - xi_s) do not match")
    return beta, factor.subs(K, sp.sqrt(K2)).subs(K2, singulant_squared)


def diatomic_inner_problem(
    model: ChainModel, lo: LeadingOrder, sing: Singularity, terms: int = 4
) -> DiatomicInnerProblem:
    """Inner equation, series, local singulant and matching factor at ``sing`` (app:local1)."""
    q_val, raw = diatomic_inner_equation(model, lo, sing)
    equation = continue_brackets(raw, sing.residue)
    r = sing.residue
    power = next(e.exp for e in equation.atoms(sp.Pow) if e.base.has(vhat(xb)))
    rho = -equation.coeff(sp.expand(-r / xb - vhat(xb)) ** power)
    kappa = sp.simplify(sp.diff(equation, vhat(xb).diff(xb, 2)) / (rho * sp.sqrt(-r)))
    p, k2 = inner_singulant_squared(equation)
    _, factor = lambda_matching_factor(k2, p)
    scaled = sp.powsimp(sp.expand_power_base(-r * kappa**jj * factor * c**2 / delta ** sp.Rational(3, 2)), force=True)
    if scaled.free_symbols - {jj}:
        raise ArithmeticError(f"Lambda c^2/delta^(3/2) still depends on {scaled.free_symbols - {jj}}")
    coeffs = diatomic_inner_series(equation, r, terms)
    return DiatomicInnerProblem(sing.label, q_val, equation, sp.simplify(rho), coeffs, kappa, k2, factor, scaled)


@lru_cache(maxsize=1)
def _diatomic_leading_order() -> LeadingOrder:
    return derive_leading_order(diatomic())


@lru_cache(maxsize=None)
def diatomic_inner(label: str = "xi_1-") -> DiatomicInnerProblem:
    """:func:`diatomic_inner_problem` for the diatomic chain at ``xi_1-`` or ``xi_1+`` (cached)."""
    lo = _diatomic_leading_order()
    sings = nearest_singularities(lo.v0, {0: "1", -1: "0"})
    return diatomic_inner_problem(diatomic(), lo, next(x for x in sings if x.label == label))


def diatomic_partial_lambdas(problem: DiatomicInnerProblem, terms: int, dps: int = 50) -> list:
    """``Lambda_approx c^2 / delta^(3/2) = beta_j G_j`` for ``j = 1 .. terms`` (e:Lambda, f:Lambda)."""
    scaled = generate.function(jj, problem.scaled_factor, "mpmath")
    with mpmath.workdps(dps):
        beta = inner_series_recurrence(terms, 1, dps)
        return [b * scaled(mpmath.mpf(j)) for j, b in enumerate(beta, 1)]


@lru_cache(maxsize=None)
def extrapolate_diatomic_lambda(terms: int = 200, dps: int = 50, order: int = 16,
                                label: str = "xi_1-") -> LambdaEstimate:
    """``Lambda c^2 / delta^(3/2)`` at ``label`` by Richardson extrapolation of (e:Lambda).

    The partial values approach the limit as ``Lambda + c_1/j + c_2/j^2 + ...`` (the corrections
    to the factorial-over-power ansatz are ``Gamma(2j + beta - m) / chi^(2j + beta - m)`` terms,
    relatively ``O(j^-m)`` in the inner limit). The error
    estimate is ``|R(terms) - R(terms // 2)|`` plus round-off, ``R(J)`` the order-``order``
    extrapolate from ``j <= J``; it bounds the error of ``R(terms // 2)`` and so, generously, that
    of ``R(terms)``. At ``xi_1-`` the limit is real; at ``xi_1+`` it is ``rho = -i`` times it.
    """
    partials = diatomic_partial_lambdas(diatomic_inner(label), terms, dps)
    with mpmath.workdps(dps):
        value, roundoff = richardson_limit(partials, order)
        half, _ = richardson_limit(partials[: terms // 2], order)
        return LambdaEstimate(value, abs(value - half) + roundoff, terms, partials)
