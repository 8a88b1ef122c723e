"""Leading order in eta and the long-wave (KdV) reduction (sections s:woodLO and s:leading), for any
chain model (its force law and heavy-particle spacing come from its equations), each step from the last:

1. ``eta -> 0`` in the light equation: the light displacement from the heavy ones (1:leading, e:diatomic22).
2. Eliminating it: an effective monoatomic chain of the heavy particles (1:woodpile12, e:diatomic12).
3. A travelling wave ``u(n, t) = U(xi)``, ``xi = n - c t``: a differential-difference equation.
4. Long waves ``U(xi) = eps W(eps xi)``, ``c^2 = c_0^2 + eps^2 c_2``, shifts Taylor-expanded: the
   travelling-wave KdV balance at ``O(eps^5)`` (1:kdv).
5. Its ``sech^2`` solitary wave: ``u_0`` and ``c_eps`` (1:u0, e:leading).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.core.function import AppliedUndef

from .lattice import MODELS_KEPT, ChainModel
from .symbols import T, c, eps, eta, n, t, u, v, xi

z = sp.Symbol("z", real=True)
U = sp.Function("U")
W = sp.Function("W")
A_amp, c2 = sp.symbols("A c_2")
TAYLOR_ORDER = 6  # shifts expanded to O((eps*s)^6): enough for the O(eps^5) balance


@dataclass(frozen=True)
class LeadingOrder:
    """Results of the leading-order analysis of one chain.

    Attributes
    ----------
    light_relation : sympy.Eq
        Light displacement at ``eta = 0`` (1:leading / e:diatomic22).
    effective_chain : sympy.Eq
        Heavy-particle chain with the light particles eliminated (1:woodpile12 / e:diatomic12).
    travelling_wave : sympy.Eq
        ``c^2 U''(xi) = ...`` with shifted arguments.
    c0_squared : sympy.Expr
        Long-wave sound speed squared (``O(eps^3)`` balance).
    kdv_balance : sympy.Expr
        ``O(eps^5)`` residual, an ODE for ``W = U'`` (the travelling-wave form of 1:kdv).
    amplitude, c2 : sympy.Expr
        ``W = A sech^2(z/h)`` and ``c^2 = c_0^2 + eps^2 c_2`` from the sech^2 balance.
    u0 : sympy.Expr
        Heavy leading order ``u_0(xi)`` (1:u0 / e:leading).
    v0 : sympy.Expr
        Light leading order ``v_0(xi)`` (1:v0 / e:leading).
    c_eps : sympy.Expr
        Wave speed to ``O(eps^2)`` (c_eps below 1:u00; e:leading).
    """

    light_relation: sp.Eq
    effective_chain: sp.Eq
    travelling_wave: sp.Eq
    c0_squared: sp.Expr
    kdv_balance: sp.Expr
    amplitude: sp.Expr
    c2: sp.Expr
    u0: sp.Expr
    v0: sp.Expr
    c_eps: sp.Expr


def _shift_of(arg: sp.Expr) -> sp.Expr:
    return sp.simplify(arg - n)


def light_leading_order(model: ChainModel) -> sp.Eq:
    """Solve the light equation at ``eta = 0`` for the light displacement (1:leading, e:diatomic22).

    A force law with ``T'(0) > 0`` is monotone near rest, so ``T(a) - T(b) = 0`` is solved as ``a = b``.
    """
    lhs_v = next(iter(model.light_form.lhs.atoms(AppliedUndef)))
    balance = (model.light_form.rhs - model.light_form.lhs).subs(eta, 0).doit()
    terms = sp.Add.make_args(sp.expand(balance))
    signed = [(-1, -a) if a.could_extract_minus_sign() else (1, a) for a in terms]
    if len(terms) == 2 and all(a.func == T for _, a in signed) and signed[0][0] == -signed[1][0]:
        (s0, a0), (_, a1) = signed
        balance = s0 * (a0.args[0] - a1.args[0])
    return sp.Eq(lhs_v, sp.solve(model.applied(sp.Eq(balance, 0)).lhs, lhs_v)[0])


def effective_chain(heavy: sp.Eq, light: sp.Eq) -> sp.Eq:
    """Eliminate the light displacement from the heavy equation ``heavy`` (1:woodpile12, e:diatomic12),
    the force law applied or not."""
    s0 = _shift_of(light.lhs.args[0])

    def light_at(arg: sp.Expr, time: sp.Expr) -> sp.Expr:
        return light.rhs.subs(n, n + _shift_of(arg) - s0).subs(t, time)

    rhs = heavy.rhs.replace(lambda e: e.func == v, lambda e: light_at(*e.args))
    return sp.Eq(heavy.lhs, rhs)


def travelling_wave_equation(chain: sp.Eq) -> sp.Eq:
    """Substitute ``u(n + s, t) = U(xi + s)``, ``xi = n - c t`` (co-moving frame below 1:u00)."""
    rhs = chain.rhs.replace(lambda e: e.func == u, lambda e: U(xi + _shift_of(e.args[0])))
    return sp.Eq(c**2 * U(xi).diff(xi, 2), rhs)


def long_wave_balance(wave: sp.Eq) -> tuple[sp.Expr, sp.Expr]:
    """Long-wave expansion of the travelling-wave equation (1:longwave, e:taylor_u0, 1:kdv).

    ``U(xi + s) = eps W(z + eps s)`` with ``z = eps xi``; the shifts are Taylor series in
    ``eps s``. The ``O(eps^3)`` balance gives ``c_0^2``; the ``O(eps^5)`` balance, with
    ``c^2 = c_0^2 + eps^2 c_2``, is the travelling-wave KdV equation for ``W'``.

    Returns
    -------
    c0_squared, kdv_balance
    """
    def taylor(shift: sp.Expr) -> sp.Expr:
        return eps * sum(
            (eps * shift) ** m / sp.factorial(m) * W(z).diff(z, m) for m in range(TAYLOR_ORDER + 1)
        )

    rhs = wave.rhs.replace(lambda e: e.func == U, lambda e: taylor(e.args[0] - xi))
    rhs = sp.series(rhs, eps, 0, 6).removeO()
    lhs = (sp.Symbol("c0sq") + eps**2 * c2) * eps**3 * W(z).diff(z, 2)
    residual = sp.expand(lhs - rhs)
    order3 = residual.coeff(eps, 3)
    c0sq = sp.solve(order3, sp.Symbol("c0sq"))[0]
    order5 = sp.expand(residual.coeff(eps, 5).subs(sp.Symbol("c0sq"), c0sq))
    return sp.simplify(c0sq), order5


def solitary_wave(kdv_balance: sp.Expr, spacing: int) -> tuple[sp.Expr, sp.Expr]:
    """The ``sech^2`` solitary wave of the KdV balance (e:kdv_soliton).

    ``W'(z) = A sech^2(z/h)``, ``h`` the heavy-particle spacing (so that ``eps`` is the inverse
    width in heavy-particle units, as in 1:u00 and e:leading). Substituting and collecting powers of
    ``tanh`` gives ``c_2`` and the non-trivial amplitude ``A``.
    """
    T = sp.Symbol("T")
    h = sp.Integer(spacing)
    profile = A_amp * h * sp.tanh(z / h)  # W with W' = A sech^2(z/h)
    residual = kdv_balance.subs(W(z), profile).doit()
    residual = sp.expand(residual.subs(sp.tanh(z / h), T))  # d tanh = 1 - tanh^2: a polynomial in T
    coeffs = sp.Poly(residual, T).coeffs()
    for sol in sp.solve(coeffs, [A_amp, c2], dict=True):
        if sol[A_amp] != 0:
            return sp.simplify(sol[A_amp]), sp.simplify(sol[c2])
    raise ArithmeticError("no non-trivial sech^2 solitary wave balances the KdV equation")


@lru_cache(maxsize=MODELS_KEPT)
def derive_leading_order(model: ChainModel) -> LeadingOrder:
    """Walk steps 1-5 of the module docstring for ``model``."""
    light = light_leading_order(model)
    chain = effective_chain(model.heavy_equation, light)
    wave = travelling_wave_equation(chain)
    c0sq, kdv = long_wave_balance(wave)
    amp, c2_val = solitary_wave(kdv, model.spacing)
    h = model.spacing
    u0 = sp.simplify(eps * amp * h * sp.tanh(eps * xi / h))
    s0 = _shift_of(light.lhs.args[0])
    v0 = light.rhs.subs(n, n - s0).replace(
        lambda e: e.func == u, lambda e: u0.subs(xi, xi + _shift_of(e.args[0]))
    )
    speed = sp.sqrt(c0sq + eps**2 * c2_val)
    c_eps = sp.expand(sp.powsimp(sp.series(speed, eps, 0, 3).removeO(), force=True))
    return LeadingOrder(light, chain, wave, c0sq, kdv, amp, c2_val, u0, sp.simplify(v0), c_eps)


STEP_KEYS = ("heavy", "light", "leading", "effective", "longwave", "kdv", "soliton", "u0", "v0", "c_eps")


def leading_order_steps(model: ChainModel, lo: LeadingOrder, labels: dict[str, str]) -> list[tuple[str, str, sp.Basic]]:
    """The lattice equations and steps 1-5 as derivation steps, each with its paper label from
    ``labels`` (keys :data:`STEP_KEYS`: a chain's own labels, or the labels of both chains)."""
    rows = [("heavy", "lattice, heavy equation", model.heavy_equation),
            ("light", "lattice, light equation", model.light_equation),
            ("leading", "eta -> 0 in the light equation", lo.light_relation),
            ("effective", "effective monoatomic chain", lo.effective_chain),
            ("longwave", "O(eps^3): c_0^2", lo.c0_squared),
            ("kdv", "O(eps^5): travelling-wave KdV balance for W = U'", sp.Eq(lo.kdv_balance, 0)),
            ("soliton", "sech^2 amplitude A (W' = A sech^2 z)", lo.amplitude),
            ("u0", "leading order u_0(xi)", sp.Eq(sp.Symbol("u_0"), lo.u0)),
            ("v0", "leading order v_0(xi)", sp.Eq(sp.Symbol("v_0"), lo.v0)),
            ("c_eps", "wave speed c_eps", sp.Eq(sp.Symbol("c_epsilon"), lo.c_eps))]
    return [(labels[key], text, expr) for key, text, expr in rows]
