"""Late-order terms: the factorial-over-power ansatz and its balance (2:ansatz, e:lateorder1).

The order-``eta^{2j}`` recursion is produced from the lattice equations by linearising about the
leading order. Substituting ``v_j ~ V Gamma(2j + beta) / chi^(2j + beta)`` is done exactly in the
basis ``B_q = Gamma(2j + beta - q) / chi^(2j + beta - q)``: each derivative of ``C B_q`` is
``C' B_q - C chi' B_{q-1}``, and ``B_{q+1} / B_q = chi / (2j + beta - q - 1)`` is one order
smaller as ``j -> infinity``. The coefficient of ``B_0`` is the singulant equation, that of ``B_1``
the prefactor equation. Nothing here knows which chain it is working on.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .leading_order import LeadingOrder
from .models import ChainModel, c, eta, n, u, v, xi

uj, vj, vjm1 = sp.Function("u_j"), sp.Function("v_j"), sp.Function("v_jm1")
chi, Vp, Up = sp.Function("chi"), sp.Function("V"), sp.Function("U")
beta1, beta2 = sp.symbols("beta_1 beta_2")
_lam = sp.Symbol("lambda")


def B(q: int) -> sp.Symbol:
    """Basis element ``Gamma(2j + beta_2 - q) / chi^(2j + beta_2 - q)``."""
    return sp.Symbol(f"B_{q}")


@dataclass(frozen=True)
class Recursion:
    """The order-``eta^{2j}`` equations for large ``j`` (2:govser1-2, 2:govern1-2).

    Each is ``lhs - rhs = 0`` in the functions ``u_j``, ``v_j`` (shifted arguments allowed) and
    ``v_{j-1}``; products of lower orders, subdominant as ``j -> infinity``, are dropped.
    """

    heavy: sp.Expr
    light: sp.Expr


def _travelling(expr: sp.Expr, fields: dict) -> sp.Expr:
    """``f(n + s, t) -> F(xi + s)``, ``d^2/dt^2 -> c^2 d^2/dxi^2`` for each field."""
    def field_at(f, arg):
        return fields[f](xi + sp.simplify(arg - n))

    expr = expr.replace(
        lambda e: isinstance(e, sp.Derivative) and e.expr.func in fields,
        lambda e: c**2 * field_at(e.expr.func, e.expr.args[0]).diff(xi, 2),
    )
    return expr.replace(lambda e: e.func in fields, lambda e: field_at(e.func, e.args[0]))


def order_j_recursion(model: ChainModel, lo: LeadingOrder) -> Recursion:
    """Linearise the lattice equations about ``(u_0, v_0)`` at order ``eta^{2j}`` (2:govser1-2).

    The light equation is first re-centred on a light particle (``v(n, t)`` on its left side).
    Its ``eta^2 v''`` term moves one order down: at ``O(eta^{2j})`` it reads ``c^2 v_{j-1}''``.
    """
    light = model.light_equation
    lhs_v = next(iter(light.lhs.atoms(sp.core.function.AppliedUndef)))
    s0 = sp.simplify(lhs_v.args[0] - n)
    light = sp.Eq(light.lhs.subs(n, n - s0), light.rhs.subs(n, n - s0))

    def linear_part(eq: sp.Eq, lhs_field) -> sp.Expr:
        pert = {
            u: sp.Lambda(xi, lo.u0 + _lam * uj(xi)),
            v: sp.Lambda(xi, lo.v0 + _lam * vj(xi)),
        }
        rhs = _travelling(eq.rhs, pert)
        rhs = sp.diff(rhs, _lam).subs(_lam, 0)
        return c**2 * lhs_field(xi).diff(xi, 2) - rhs

    heavy = linear_part(model.heavy_equation, uj)
    light_rec = linear_part(sp.Eq(light.lhs / eta**2, light.rhs), vjm1)
    return Recursion(heavy, light_rec)


def _ansatz_derivative(prefactor: sp.Expr, q0: int, order: int) -> sp.Expr:
    """``d^order/dxi^order`` of ``prefactor * B_q0`` in the ``B`` basis (exact)."""
    terms = {q0: prefactor}
    for _ in range(order):
        new: dict[int, sp.Expr] = {}
        for q, coef in terms.items():
            new[q] = new.get(q, 0) + sp.diff(coef, xi)
            new[q - 1] = new.get(q - 1, 0) - coef * chi(xi).diff(xi)
        terms = new
    return sum(coef * B(q) for q, coef in terms.items())


def substitute_ansatz(expr: sp.Expr, beta_gap: int = 2) -> sp.Expr:
    """Replace ``v_j``, ``v_{j-1}`` and ``u_j`` by the late-order ansatz (2:ansatz).

    ``v_j = V B_0``, ``v_{j-1} = V B_2`` and ``u_j = U B_gap`` (``beta_1 = beta_2 - gap``). As in the
    paper, shifted ``u_j(xi +- 1)`` are counted at the order of ``u_j``.
    """
    families = {vj: (Vp(xi), 0), vjm1: (Vp(xi), 2), uj: (Up(xi), beta_gap)}

    derivs = {
        d: _ansatz_derivative(families[d.expr.func][0], families[d.expr.func][1], d.derivative_count)
        for d in expr.atoms(sp.Derivative)
        if d.expr.func in families
    }
    expr = expr.xreplace(derivs)  # derivatives first: replace() would act on their inner function
    return sp.expand(
        expr.replace(
            lambda e: e.func in families,
            lambda e: families[e.func][0] * B(families[e.func][1]),
        )
    )


def dominant_beta_gap(heavy: sp.Expr) -> sp.Expr:
    """Solve for ``beta_2 - beta_1`` from the heavy recursion's dominant balance (below 2:ansatz).

    With ``u_j ~ Gamma(2j + beta_1)``, ``u_j''`` carries ``Gamma(2j + beta_1 + 2)``: the largest
    ``u_j`` term of the heavy equation balances ``v_j`` (``Gamma(2j + beta_2)``) only if the
    exponents agree.
    """
    orders = []
    for term in sp.Add.make_args(sp.expand(heavy)):
        for d in term.atoms(sp.Derivative):
            if d.expr.func == uj:
                orders.append(beta1 + d.derivative_count)
    return sp.solve(sp.Eq(max(orders, key=lambda o: o.subs(beta1, 0)), beta2), beta2)[0] - beta1


@dataclass(frozen=True)
class LateOrderBalance:
    """Coefficients of ``B_0`` and ``B_1`` in the light recursion (e:chisquare, e:V)."""

    beta_gap: sp.Expr
    singulant_equation: sp.Expr
    prefactor_equation: sp.Expr


def late_order_balance(rec: Recursion) -> LateOrderBalance:
    """The singulant and prefactor equations of a chain's recursion (2:singulant, e:chisquare, e:V)."""
    gap = dominant_beta_gap(rec.heavy)
    light = substitute_ansatz(rec.light, int(gap))
    sing = sp.factor(light.coeff(B(0)) / Vp(xi))
    pref = sp.factor(light.coeff(B(1)))
    return LateOrderBalance(gap, sing, pref)


def solve_prefactor(prefactor_equation: sp.Expr, Lambda: sp.Symbol) -> sp.Expr:
    """Solve the prefactor equation ``2 chi' V' + chi'' V = 0``: ``V = Lambda / sqrt(chi')`` (e:V)."""
    sol = sp.dsolve(prefactor_equation, Vp(xi))
    general = sol.rhs
    const = next(iter(general.free_symbols - prefactor_equation.free_symbols - {xi}))
    return general.subs(const, Lambda)


def beta_from_local_behaviour(
    singulant_power: sp.Expr, prefactor_power: sp.Expr, pole_order: sp.Expr
) -> sp.Expr:
    """``beta_2`` from consistency with the leading-order singularity (below 1:Lambda, e:v_outer).

    Near the singularity ``chi ~ (xi - xi_s)^p`` and ``V ~ (xi - xi_s)^q``; ``v_j`` then has a
    singularity of order ``p (2j + beta_2) - q``, which at ``j = 0`` must be the pole order of the
    leading order: ``p beta_2 - q = pole_order``.
    """
    return sp.solve(sp.Eq(singulant_power * beta2 - prefactor_power, pole_order), beta2)[0]


def solve_singulant(singulant_equation: sp.Expr, location: sp.Expr) -> sp.Expr:
    """Integrate a singulant equation with constant coefficients from ``chi(location) = 0`` (2:singulant).

    Of the two roots ``chi'``, the one with ``Re(chi) > 0`` on the real axis is kept: only it can
    switch on an exponentially small term (the Stokes condition below 2:singulant).
    """
    slope = sp.Symbol("slope")
    roots = sp.solve(singulant_equation.subs(chi(xi).diff(xi), slope), slope)
    for root in roots:
        if root.has(xi):
            raise ValueError("singulant equation has non-constant coefficients: integrate it numerically")
        candidate = sp.expand(root * (xi - location))
        if sp.re(candidate.subs(xi, 0)).is_positive:
            return candidate
    raise ArithmeticError("no root of the singulant equation gives Re(chi) > 0 on the real axis")
