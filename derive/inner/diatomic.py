"""The diatomic chain's inner equation and its series (Appendix A.2, app:local1).

Near a singularity ``xi_s`` the light equation, rescaled by ``xi - xi_s = eta^(4/3) xi_bar`` (the
only dominant balance), is the non-linear inner equation (e:UVinner, e:innerequation); its
brackets are continued from the real axis along the vertical paths to ``xi_1-+``
(``Lambda_1+ = -i Lambda_1-``). Its series in ``xi_bar^-(3j/2+1)`` (e:v_inner) is asymptotic as
``|xi_bar| -> infinity``; its coefficients follow from J. C. P. Miller's recurrence for the powers
of the brackets, free of the parameters after one scaling.
"""
from __future__ import annotations

import mpmath
import sympy as sp
from sympy.core.function import AppliedUndef

from ..leading_order import LeadingOrder
from ..models import ChainModel, c, eta, n, u, v
from ..singularities import Singularity, residue_at
from .local import power_of, vhat, xb

ell = sp.Symbol("ell", positive=True)  # inner length: xi - xi_s = ell xi_bar, ell = eta^q
q_exp = sp.Symbol("q", positive=True)
s_var = sp.Symbol("s", positive=True)  # s = xi_bar^(-3/2): the inner series is a power series in s
APPROACH = -sp.I  # direction of xi_bar along which the vertical path from the real axis arrives


def _recentred_light_equation(model: ChainModel) -> tuple[sp.Expr, sp.Expr]:
    """The light equation with its light displacement at ``n`` (``v(n, t)`` on the left)."""
    light = model.light_equation
    lhs_v = next(iter(light.lhs.atoms(AppliedUndef)))
    s0 = sp.simplify(lhs_v.args[0] - n)
    return light.lhs.subs(n, n - s0), light.rhs.subs(n, n - s0)


def diatomic_inner_equation(
    model: ChainModel, lo: LeadingOrder, sing: Singularity
) -> tuple[sp.Expr, sp.Expr]:
    """Rescale the light equation near ``xi_s`` and keep the dominant balance (e:UVinner, e:innerequation).

    In the travelling wave the light equation is
    ``eta^2 c^2 v''(xi) = [delta + u(xi-1) - v(xi)]^(3/2) - [delta + v(xi) - u(xi+1)]^(3/2)``.
    With ``xi - xi_s = ell xi_bar``, ``v = r/(ell xi_bar) + v_hat(xi_bar)/ell`` (r the residue of
    ``v_0``) and each ``u(xi + m) = R_m/(ell xi_bar) + (regular)``, ``R_m`` the residue of
    ``u_0`` at ``xi_s + m`` (``2r`` for the singular neighbour, 0 for the other), the bracket
    ``b`` is written ``(ell b)/ell`` so that ``(.)^(3/2)`` splits off ``ell^(-3/2)``. The leading term
    of each part as ``ell -> 0``, with ``eta = ell^(1/q)``: the inertia balances the most singular
    force for one ``q``, and the terms of that order are the inner equation (for a law ``T ~ r^m`` at
    large strain the forces go as ``ell^-m``: ``q = 4/3`` for the Hertz law, ``q = 2`` for the FPUT
    law, whose inner equation is linear).

    Returns
    -------
    q, equation
        ``q = 4/3`` and the inner equation ``= 0`` with SymPy's principal powers; on the approach
        ray ``arg xi_bar = -pi/2`` these are the continuation from the real axis (see
        :func:`continue_brackets`).
    """
    lhs, rhs = _recentred_light_equation(model)
    v_in = sing.residue / (ell * xb) + vhat(xb) / ell

    def u_in(f: sp.Expr) -> sp.Expr:
        m = sp.simplify(f.args[0] - n)
        return residue_at(lo.u0, sing.location + m) / (ell * xb) + sp.Symbol(f"uhat_{m}")

    lhs = lhs.replace(lambda e: isinstance(e, sp.Derivative), lambda e: c**2 * v_in.diff(xb, 2) / ell**2)
    rhs = rhs.replace(lambda e: e.func == u, u_in).replace(lambda e: e.func == v, lambda e: v_in)
    residual = (lhs - rhs).replace(
        lambda e: e.is_Pow and e.base.has(ell) and not e.exp.is_Integer,
        lambda e: (sp.expand(ell * e.base) / ell) ** e.exp,
    )
    leading = [term.as_leading_term(ell).subs(eta, ell ** (1 / q_exp)) for term in sp.Add.make_args(residual)]
    powers = [(power_of(term, ell), term) for term in leading]
    inertia = {p for p, _ in powers if p.has(q_exp)}
    forces = {p for p, _ in powers if not p.has(q_exp)}
    if len(inertia) != 1 or not forces:
        raise ArithmeticError(f"no dominant balance of the inertia in the inner equation: {inertia | forces}")
    dominant = min(forces)  # the most singular force balances the inertia
    solved = sp.solve(sp.Eq(inertia.pop(), dominant), q_exp)
    if not solved:
        raise ArithmeticError(f"no inner scaling eta^q balances the inertia with forces of order ell^{dominant}")
    q_val = solved[0]
    equation = sp.Add(*[sp.powsimp(term.subs(q_exp, q_val) * ell ** (-dominant), force=True)
                        for p, term in powers if p.subs(q_exp, q_val) == dominant])
    equation = equation.replace(lambda e: e.is_Pow and not e.exp.is_Integer, lambda e: sp.expand(e.base) ** e.exp)
    if equation.has(ell):
        raise ArithmeticError("inner rescaling leaves powers of ell: no balance")
    return q_val, equation


def continue_brackets(equation: sp.Expr, residue: sp.Expr) -> sp.Expr:
    """Write every bracket as ``(-r/xi_bar +- v_hat)^p`` on the branch continued from the real axis.

    Both brackets are, at leading order, ``B = delta + (u_0(xi-1) - u_0(xi+1))/2``; near ``xi_s``
    they are ``B ~ ell^-1 b``. On the vertical paths ``Re(xi) = -+1``, ``0 <= Im(xi) < pi/eps``,
    from the real axis (``B > 0``) up to ``xi_1-+``, ``tanh a - tanh b = sinh(a-b)/(cosh a cosh b)``
    gives ``Re(B)/delta - 1 = 2 eps sinh(eps) cosh(eps) / |w|^2 > 0`` with
    ``w = cosh(eps) cos(phi) -+ i sinh(eps) sin(phi)``, ``phi = eps Im(xi)/2``. So ``B`` stays in
    the right half-plane: the continuation is the principal branch, reached along
    ``xi - xi_s = -i t`` (:data:`APPROACH`), where ``arg B -> +pi/2`` at ``xi_1-`` and ``-pi/2`` at
    ``xi_1+``. At ``xi_1+`` the brackets are ``b = -(4 delta/xi_bar +- v_hat)``; with
    ``theta = Arg(b_0) - Arg(-b_0)`` on the approach ray (``-pi``), ``b^p = e^(i p theta) (-b)^p``:
    ``(-1)^(3/2) = e^(-3 i pi/2) = i``, not SymPy's principal ``(-1)^(3/2) = -i``.
    """
    def rotate(power: sp.Pow) -> sp.Expr:
        b0 = power.base.subs(vhat(xb), 0)
        if sp.sign(sp.simplify(b0 * xb / -residue)) > 0:
            return power
        theta = sp.arg(b0.subs(xb, APPROACH)) - sp.arg(-b0.subs(xb, APPROACH))
        return sp.exp(sp.I * power.exp * theta) * sp.expand(-power.base) ** power.exp

    return equation.replace(lambda e: e.is_Pow and e.base.has(vhat(xb)), rotate)


def diatomic_inner_series(equation: sp.Expr, residue: sp.Expr, terms: int = 4) -> tuple[sp.Expr, ...]:
    """Coefficients ``a_1 .. a_terms`` of ``v_hat = sum_j a_j xi_bar^-(3j/2+1)`` (e:v_inner).

    With ``s = xi_bar^(-3/2)`` the brackets are ``s^(2/3) (4 delta -+ sum_j a_j s^j)`` and
    ``c^2 (-8 delta/xi_bar^3 + v_hat'') = c^2 s^2 (-8 delta + sum_j p_j a_j s^j)``,
    ``p_j = (3j/2 + 1)(3j/2 + 2)``: the equation is a power series in ``s`` and each order fixes one
    ``a_j``. So (e:v_inner) is an expansion as ``s -> 0``, i.e. as ``|xi_bar| -> infinity``, not as
    ``xi_bar -> 0`` as the paper writes: each term is smaller than the one before only for large
    ``|xi_bar|`` (``a_{j+1}/a_j = O(j^2)``, so the series diverges for every ``xi_bar`` and is
    asymptotic as ``|xi_bar| -> infinity``), and that is the limit in which the inner solution
    matches the outer late-order terms.
    """
    coeffs = sp.symbols(f"a1:{terms + 1}")
    series = sum(a_j * xb ** (-(sp.Rational(3, 2) * j + 1)) for j, a_j in enumerate(coeffs, 1))
    expr = equation.subs(vhat(xb), series).doit().subs(xb, s_var ** sp.Rational(-2, 3))
    expr = expr.replace(
        lambda e: e.is_Pow and not e.exp.is_Integer and e.base.has(*coeffs),
        lambda e: (s_var ** sp.Rational(2, 3) * sp.expand(e.base * s_var ** sp.Rational(-2, 3))) ** e.exp,
    )
    expanded = sp.expand(sp.series(sp.expand(expr / s_var), s_var, 0, terms + 1).removeO())
    solved: dict[sp.Symbol, sp.Expr] = {}
    for order, a_j in enumerate(coeffs, 1):
        balance = expanded.coeff(s_var, order).subs(solved)
        solved[a_j] = sp.simplify(sp.solve(balance, a_j)[0])
    return tuple(solved[a_j] for a_j in coeffs)


def inner_series_recurrence(terms: int, kappa: mpmath.mpf | mpmath.mpc | int = 1, dps: int = 30) -> list:
    """``b_j = a_j / (4 delta)``, ``j = 1 .. terms``, by an O(terms^2) recurrence (e:innerequation, e:v_inner).

    With ``x = v_hat xi_bar / (4 delta) = sum_j b_j s^j`` and ``s = xi_bar^(-3/2)``, (e:innerequation)
    divided by ``rho (4 delta / xi_bar)^(3/2)`` reads
    ``kappa s (-2 + sum_j p_j b_j s^j) = (1 - x)^(3/2) - (1 + x)^(3/2)``,
    ``kappa = c^2 / (2 rho sqrt(delta))``, ``p_j = (3j/2 + 1)(3j/2 + 2)``. The powers
    ``y = (1 + x)^(3/2) = sum y_m s^m``, ``z = (1 - x)^(3/2)`` follow J. C. P. Miller's recurrence
    from ``(1 + x) y' = (3/2) y x'``: ``y_m = (3/2) x_m + (1/m) sum_{k<m} ((5/2) k - m) x_k y_{m-k}``
    (and ``x -> -x`` for ``z``). ``b_m`` enters the order-``s^m`` balance only through
    ``z_m - y_m = -3 b_m + ...``, so it is solved for directly. The equation is homogeneous under
    ``b_j -> kappa^j b_j``: ``kappa = 1`` gives the parameter-free ``beta_j``.
    """
    with mpmath.workdps(dps):
        b = [mpmath.mpf(0)]
        y, z = [mpmath.mpf(1)], [mpmath.mpf(1)]
        for m in range(1, terms + 1):
            weights = [(mpmath.mpf(5) * k_ / 2 - m) * b[k_] for k_ in range(1, m)]
            conv_y = mpmath.fdot(weights, y[m - 1 : 0 : -1]) / m
            conv_z = mpmath.fdot(weights, z[m - 1 : 0 : -1]) / m
            previous = -2 if m == 1 else (mpmath.mpf(3 * m - 1) / 2) * (mpmath.mpf(3 * m + 1) / 2) * b[m - 1]
            b.append((-conv_y - conv_z - kappa * previous) / 3)
            y.append(mpmath.mpf(3) / 2 * b[m] + conv_y)
            z.append(-mpmath.mpf(3) / 2 * b[m] - conv_z)
        return b[1:]
