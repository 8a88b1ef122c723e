"""Optimal truncation, the Stokes jump and the far-field amplitude (s:woodstokes, s:stokes).

For late-order terms ``v_j ~ V Gamma(2j + beta) / chi^(2j + beta)`` of a series in ``eta^2``:

* the smallest term sits at ``N_opt = |chi| / (2 eta) + omega`` (e:optimal_result);
* across the Stokes curve ``Im(chi) = 0`` the remainder ``R_N = A e^{-chi/eta}`` jumps by
  ``[A] = i pi V eta^-beta`` (the integral of this2 / inter2);
* the far field is the sum of the switched-on exponentials, with their complex conjugates
  (this4, e:woodpile_sn, e:4singularities).
"""
from __future__ import annotations

import sympy as sp

from .models import eta, xi

Nsym, rho, theta = sp.symbols("N rho theta", positive=True)
beta = sp.Symbol("beta", positive=True)


def optimal_truncation() -> sp.Expr:
    """Minimise ``|eta^{2N} v_N|`` over ``N`` at fixed ``rho = |chi|`` (e:optimal_derivative).

    ``d/dN log|eta^{2N} Gamma(2N + beta) / rho^{2N + beta}| = 2 log eta + 2 psi(2N + beta) - 2 log rho``;
    with ``psi(x) ~ log x`` for large ``x`` its zero is ``N_opt ~ rho / (2 eta)`` (e:optimal_result).
    """
    logterm = 2 * Nsym * sp.log(eta) + sp.loggamma(2 * Nsym + beta) - (2 * Nsym + beta) * sp.log(rho)
    slope = sp.diff(logterm, Nsym).replace(sp.polygamma, lambda m, x: sp.log(x))
    n_opt = sp.solve(sp.Eq(slope, 0), Nsym)[0]
    return sp.expand(sp.limit(n_opt - rho / (2 * eta), eta, 0) + rho / (2 * eta))


def stokes_jump(prefactor: sp.Expr, exponent: sp.Expr) -> sp.Expr:
    """Jump ``[A]`` of the Stokes multiplier across ``theta = 0`` (this2-this3, inter-inter2).

    With ``N = N_opt`` and Stirling's formula, ``dA/dtheta ~ (i V / 2) sqrt(2 pi rho / eta)
    eta^-beta exp(rho (e^{i theta} - 1 - i theta) / eta)`` (1:A, e:A). Near ``theta = 0`` the
    exponent is ``-rho theta^2 / (2 eta)``; the Gaussian integral over the inner variable gives the jump.
    """
    exponent_theta = rho * (sp.exp(sp.I * theta) - 1 - sp.I * theta) / eta
    local = sp.series(exponent_theta, theta, 0, 3).removeO()
    rate = sp.I * prefactor / 2 * sp.sqrt(2 * sp.pi * rho / eta) * eta ** (-beta)
    jump = sp.integrate(rate * sp.exp(local), (theta, -sp.oo, sp.oo))
    return sp.simplify(jump.subs(beta, exponent))


def far_field(jump: sp.Expr, singulant: sp.Expr) -> sp.Expr:
    """Switched-on contribution ``[A] e^{-chi/eta}`` plus its complex conjugate (this4)."""
    term = jump * sp.exp(-singulant / eta)
    return term + sp.conjugate(term)


def far_field_amplitude(jump: sp.Expr, singulant: sp.Expr) -> sp.Expr:
    """Amplitude ``2 |[A]| e^{-Re(chi)/eta}`` of ``[A] e^{-chi/eta} + c.c.`` on the real axis (e:woodpile_sn)."""
    x = sp.Symbol("x", real=True)
    re_chi = sp.re(sp.expand(singulant.subs(xi, x)))
    return sp.simplify(2 * sp.Abs(jump) * sp.exp(-re_chi / eta))


def far_field_wavenumber(singulant: sp.Expr) -> sp.Expr:
    """Wavenumber ``d Im(chi)/d xi / eta`` of the far-field oscillation (argument of the cosine in e:woodpile_sn)."""
    x = sp.Symbol("x", real=True)
    return sp.simplify(sp.diff(sp.im(sp.expand(singulant.subs(xi, x))), x) / eta)
