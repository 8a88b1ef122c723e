"""The inner problems at the singular points of the light particles' linear response on the exact
core: its turning points, where the light contacts' stiffness vanishes, and its forcing's branch
points, where a heavy contact opens.

There the outer expansion's terms (the light offset at each order in eta^2, 2:govern2) are singular
while the core is analytic, so the late-order terms are born there. The light equation linearised
about the outer offset gives each order's local power and coefficient; its inner equation gives the
singulant's local law (e:chisquare) and the late-order exponent; matching gives Lambda as a pure
number ``U`` times local factors, ``U`` in closed form by the duplication formula and, as a check,
extrapolated from the recurrence alone.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mpmath
import sympy as sp

from .. import generate
from ..generate import LambdaEstimate
from ..late_order import beta_from_local_behaviour
from ..models import ChainModel, c
from .local import inner_singulant_squared, jj, richardson_limit, vhat, xb

kappa1 = sp.Symbol("kappa1")  # the light stiffness K ~ kappa1 zeta^gamma near xi_*
F0 = sp.Symbol("F0")  # c^2 V_0''(xi_*): the heavy motion's forcing of the light particle there


@dataclass(frozen=True)
class TurningPointInner:
    """Inner problem at a turning point ``xi_*`` of the light particles' linear response: a complex
    point of the exact core where the light contacts' stiffness ``K = -d light/d w`` vanishes (the
    heavy strain reaches ``level``). There the outer expansion's terms ``v_j`` (the light offset at
    order ``eta^(2j)``, 2:govern2) are singular, while the core itself is analytic; the late-order
    terms are born there, not at the core's own singularities (which lie farther from the real axis).

    Attributes
    ----------
    level : sympy.Expr
        The heavy strain ``r_*`` at which ``K`` vanishes (``2 delta``).
    stiffness_exponent : sympy.Expr
        ``gamma`` of ``K ~ k_1 (r_* - r)^gamma``, so ``K ~ kappa1 zeta^gamma`` (``zeta = xi - xi_*``);
        0 at a branch point of the forcing.
    forcing_exponent : sympy.Expr
        ``phi`` of the forcing's singular part ``F0 zeta^phi`` (0 at a turning point).
    singulant_exponent : sympy.Expr
        ``p`` of ``chi ~ K_s zeta^p`` (the singulant's derivative ``i sqrt(K)/c``, e:chisquare).
    inner_exponent : sympy.Expr
        ``s_j`` of the inner limit ``v_j ~ a_j zeta^(-s_j)``, in ``j``.
    step : sympy.Expr
        ``a_(j+1) / a_j`` (the recurrence, read off the linearised light equation), in ``j``.
    first : sympy.Expr
        ``a_1``.
    offset : sympy.Expr
        ``e = 2 p j - s_j`` (independent of ``j``).
    beta : sympy.Expr
        The late-order exponent: ``v_j ~ Lambda Gamma(2j + beta) / (sqrt(chi') chi^(2j + beta))``.
    universal : sympy.Expr
        ``U = lim a_j K_s^(2j) c^2 / (F0 Gamma(2j + beta))``, a pure number, so that
        ``Lambda = U (F0 zeta^phi / c^2) zeta^(e - phi) chi^beta sqrt(chi')`` (independent of
        ``zeta`` as ``zeta -> 0``; its branches are the ones continued from the real axis, with
        ``chi^beta`` real on the Stokes line).
    """

    level: sp.Expr
    stiffness_exponent: sp.Expr
    forcing_exponent: sp.Expr
    singulant_exponent: sp.Expr
    inner_exponent: sp.Expr
    step: sp.Expr
    first: sp.Expr
    offset: sp.Expr
    beta: sp.Expr
    universal: sp.Expr


def light_stiffness_zero(light: sp.Expr, r: sp.Symbol, w: sp.Symbol) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``(r_*, k_1, gamma)``: the strain where the light stiffness ``K(r) = -d light/d w (r, 0)``
    vanishes and its local law ``K ~ k_1 (r_* - r)^gamma`` there."""
    K = sp.simplify(-sp.diff(light, w).subs(w, 0))
    roots = sp.solve(K, r)
    if len(roots) != 1:
        raise ArithmeticError(f"the light stiffness vanishes at {len(roots)} strains, not one")
    s = sp.Symbol("s", positive=True)
    k1, gamma = sp.powsimp(K.subs(r, roots[0] - s).as_leading_term(s), force=True).as_coeff_exponent(s)
    return roots[0], sp.simplify(k1), gamma


def turning_point_series(gamma: sp.Expr, phi: sp.Expr = sp.Integer(0)) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``(s_j, a_(j+1)/a_j, a_1)`` of the outer terms near a singular point of the light response, from
    the light equation linearised about the outer offset, ``eta^2 (F0 zeta^phi + c^2 v'') + kappa1
    zeta^gamma v = 0`` (2:govern2 near it: a turning point, ``gamma > 0 = phi``, or a branch point of
    the forcing, ``gamma = 0 < phi``): in powers of ``eta^2``, ``v_1 = -F / K`` and
    ``v_(j+1) = -c^2 v_j'' / K``; with ``v_j = a_j zeta^(-s_j)`` each order fixes the next power and
    coefficient."""
    m2, z = sp.Symbol("m2"), sp.Symbol("zeta_p", positive=True)  # powers of zeta read formally
    vj = [sp.Function(f"v{i}")(z) for i in range(1, 4)]
    series = sum(m2**i * f for i, f in enumerate(vj, 1))
    equation = sp.expand(m2 * (F0 * z**phi + c**2 * series.diff(z, 2)) + kappa1 * z**gamma * series)
    first = sp.solve(equation.coeff(m2, 1), vj[0])[0]
    a1, minus_s1 = sp.powsimp(first, force=True).as_coeff_exponent(z)
    sj, aj, s_next, a_next = sp.symbols("s_j a_j s_next a_next")
    balance = equation.coeff(m2, 3).subs({vj[1]: aj * z**-sj, vj[2]: a_next * z**-s_next}).doit()
    powers = {sp.powsimp(t, force=True).as_independent(z)[1].as_base_exp()[1] for t in sp.Add.make_args(sp.expand(balance))}
    if len(powers) != 2:
        raise ArithmeticError(f"no two-term balance between consecutive orders: {powers}")
    s_new = sp.solve(sp.Eq(*powers), s_next)[0]
    a_new = sp.solve(sp.powsimp(sp.expand(balance.subs(s_next, s_new) * z ** (sj + 2)), force=True), a_next)[0]
    s_of_j = sp.expand(-minus_s1 + (jj - 1) * (s_new - sj))
    return s_of_j, sp.simplify(a_new.subs(sj, s_of_j) / aj), a1


def local_inner(level: sp.Expr, gamma: sp.Expr, phi: sp.Expr) -> TurningPointInner:
    """:class:`TurningPointInner` where ``K ~ kappa1 zeta^gamma`` and the forcing ``~ F0 zeta^phi``."""
    s_j, step, a1 = turning_point_series(gamma, phi)
    kp = sp.Symbol("kappa1_", positive=True)
    equation = c**2 * vhat(xb).diff(xb, 2) + kp * xb**gamma * vhat(xb) + F0 * xb**phi  # the inner equation
    p, singulant_squared = inner_singulant_squared(equation)
    singulant_squared = singulant_squared.subs(kp, kappa1)
    offset = sp.simplify(2 * p * jj - s_j)
    if offset.has(jj):
        raise ArithmeticError("the inner and outer powers of (xi - xi_*) do not match at every order")
    beta = beta_from_local_behaviour(p, (1 - p) / 2, -offset)
    mm = sp.Symbol("mm", integer=True, positive=True)
    closed = sp.gammasimp(a1 * sp.product(step.subs(jj, mm), (mm, 1, jj - 1)))
    ratio = sp.gammasimp(closed * singulant_squared**jj * c**2 / (F0 * sp.gamma(2 * jj + beta)))
    if ratio.free_symbols - {jj}:
        raise ArithmeticError(f"the matched Lambda still depends on {ratio.free_symbols - {jj}}")
    return TurningPointInner(level, gamma, phi, p, s_j, step, a1, offset, beta, gamma_ratio_limit(ratio, jj))


@lru_cache(maxsize=None)
def turning_point_inner(model: ChainModel) -> TurningPointInner | None:
    """:class:`TurningPointInner` at the zero of the light stiffness; None where the model has no light
    response to linearise (the woodpile, whose light equations are eliminated exactly)."""
    from ..travelling_wave import R0, W0, light_response

    response = light_response(model)
    if response is None:
        return None
    level, _, gamma = light_stiffness_zero(response.light, R0, W0)
    return local_inner(level, gamma, sp.Integer(0))


def forcing_branch_law(heavy: sp.Expr, strain: sp.Symbol, level: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``(h, phi)``: the heavy acceleration's non-analytic part ``h (level - r)^phi`` in one of its
    strains where that reaches ``level`` (the contact through which the light stiffness vanishes
    opens); ``(0, 0)`` where it has none."""
    s = sp.Symbol("s", positive=True)
    near = sp.expand(sp.series(heavy.subs(strain, level - s), s, 0, 3).removeO())
    odd = [t for t in sp.Add.make_args(near) if not sp.powsimp(t, force=True).as_coeff_exponent(s)[1].is_integer]
    if not odd:
        return sp.Integer(0), sp.Integer(0)
    h, phi = min((sp.powsimp(t, force=True).as_coeff_exponent(s) for t in odd), key=lambda hp: hp[1])
    return sp.simplify(h), phi


@lru_cache(maxsize=None)
def forcing_branch_inner(model: ChainModel) -> tuple[TurningPointInner, tuple[tuple[sp.Expr, sp.Expr], ...]] | None:
    """The inner problem at a branch point of the light particle's forcing ``c^2 V_0''`` (where a heavy
    neighbour's contact opens, two light sites from a turning point; the light stiffness is regular
    there) and the heavy acceleration's local law ``(h, phi)`` in each of its strains ``r0``, ``r1``."""
    from ..travelling_wave import R0, R1, W0, W1, light_response

    response = light_response(model)
    if response is None:
        return None
    level, _, _ = light_stiffness_zero(response.light, R0, W0)
    heavy = response.heavy.subs({W0: 0, W1: 0})
    laws = tuple(forcing_branch_law(heavy, r, level) for r in (R0, R1))
    phis = {phi for h, phi in laws if h != 0}
    if len(phis) != 1:
        raise ArithmeticError(f"the heavy forces' branch exponents at the level are not one: {phis}")
    return local_inner(level, sp.Integer(0), phis.pop()), laws


def gamma_ratio_limit(expr: sp.Expr, j: sp.Symbol) -> sp.Expr:
    """``lim_(j -> oo)`` of ``C r^j prod_i Gamma(m_i j + a_i)^(e_i)`` (``m_i`` = 1 or 2): each
    ``Gamma(2j + b)`` split by Legendre's duplication formula, then ``Gamma(j + a) ~ Gamma(j) j^a``, so
    the limit is what remains where ``sum e_i = sum e_i a_i = 0`` and ``r = 1`` (raises otherwise).
    SymPy's ``limit`` (the Gruntz algorithm) finds the same limit, far more slowly on such products."""
    def duplicate(g: sp.gamma) -> sp.Expr:
        x = g.args[0]
        return 2 ** (x - 1) / sp.sqrt(sp.pi) * sp.gamma(x / 2) * sp.gamma(x / 2 + sp.S.Half)

    doubled = lambda e: isinstance(e, sp.gamma) and sp.expand(e.args[0]).coeff(j) == 2
    expr = sp.powsimp(sp.expand_power_base(expr.replace(doubled, duplicate), force=True), force=True)
    count, shift, rest = 0, 0, sp.Integer(1)
    for factor in sp.Mul.make_args(expr):
        base, exp = factor.as_base_exp()
        if isinstance(base, sp.gamma) and base.has(j):
            a = sp.expand(base.args[0] - j)
            if a.has(j):
                raise ArithmeticError(f"not a Gamma(j + a): {base}")
            count, shift = count + exp, shift + exp * a
        else:
            rest *= factor
    rest = sp.simplify(sp.powsimp(rest, force=True))
    if count != 0 or sp.simplify(shift) != 0 or rest.has(j):
        raise ArithmeticError(f"no finite non-zero limit: Gamma(j)^{count} j^{shift} {rest}")
    return rest


def turning_point_partials(problem: TurningPointInner, terms: int, dps: int = 50) -> list:
    """``a_j K_s^(2j) c^2 / (F0 Gamma(2j + beta))`` for ``j = 1 .. terms``, by iterating the recurrence
    alone (``c = kappa1 = F0 = 1``: the ratio is free of them): an independent check of the closed
    ``universal``, extrapolated by :func:`richardson_limit`."""
    p = problem.singulant_exponent
    k2 = -1 / p**2  # K_s^2 = -kappa1 / (c^2 p^2) at c = kappa1 = 1
    unit = {c: 1, kappa1: 1, F0: 1}
    step = generate.function(jj, problem.step.subs(unit), "mpmath")
    with mpmath.workdps(dps):
        aj, out = mpmath.mpf(sp.N(problem.first.subs(unit), dps)), []
        k2m, beta = mpmath.mpf(sp.N(k2, dps)), mpmath.mpf(sp.N(problem.beta, dps))
        for j in range(1, terms + 1):
            out.append(aj * k2m**j / mpmath.gamma(2 * j + beta))
            aj = aj * step(j)
        return out


def extrapolate_turning_point_lambda(problem: TurningPointInner, terms: int = 120, dps: int = 50,
                                     order: int = 12) -> LambdaEstimate:
    """``U`` by Richardson extrapolation of :func:`turning_point_partials` (error estimate as in
    :func:`extrapolate_diatomic_lambda`: the change when the terms are halved, plus round-off)."""
    partials = turning_point_partials(problem, terms, dps)
    with mpmath.workdps(dps):
        value, roundoff = richardson_limit(partials, order)
        half, _ = richardson_limit(partials[: terms // 2], order)
        return LambdaEstimate(value, abs(value - half) + roundoff, terms, partials)
