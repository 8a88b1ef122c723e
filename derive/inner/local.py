"""What every inner problem shares: its variables, the local singulant of a linearised inner
equation and the extrapolation of the matched partial Lambdas.

The inner variable ``xi_bar`` (``xi - xi_s`` rescaled by a power of eta), the inner correction
``v_hat(xi_bar)`` and the order ``j`` of the late-order terms. Linearising an inner equation about
``v_hat = 0`` and solving it by WKB gives the singulant's local law ``chi ~ K zeta^p``
(e:chiloc, e:chiloc1, e:chiloc2), which fixes the late-order exponent the inner series must match;
the matched ratios approach Lambda as a series in ``1/j`` (e:Lambda), extrapolated by Richardson's
method.
"""
from __future__ import annotations

import mpmath
import sympy as sp

xb = sp.Symbol("xibar")
vhat = sp.Function("vhat")
jj = sp.Symbol("j", integer=True, positive=True)


def power_of(term: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """The power of ``x`` in one term of a sum (0 for a term without it), read off the term's
    factored form (so that ``1/(a x^3 - x^3)`` is ``x^-3``)."""
    if not term.has(x):
        return sp.Integer(0)
    return sp.powsimp(sp.factor(term), force=True).as_independent(x)[1].as_base_exp()[1]


def inner_singulant_squared(equation: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """Local singulant from the inner equation linearised about ``v_hat = 0`` (e:chiloc, e:chiloc1, e:chiloc2).

    The linearisation is ``A g'' + C(xi_bar) g = 0``; WKB, ``g = e^(-chi)``, gives
    ``chi'^2 = -C/A ~ xi_bar^(2p - 2)``, hence ``chi = K xi_bar^p`` with ``K^2 = (-C/A) xi_bar^(2 - 2p) / p^2``.
    As ``chi/eta`` is the same in inner and outer variables, ``chi ~ K (xi - xi_s)^p`` outside.

    Returns
    -------
    p, K^2
        ``p = 3/4`` and ``K^2`` (``-32 sqrt(delta) / (3 c^2)`` at ``xi_1-``, i.e. e:chiloc2).
    """
    g, lam, xp = sp.Function("g"), sp.Symbol("lambda"), sp.Symbol("xibar_p", positive=True)
    lin = sp.diff(equation.subs(vhat(xb), lam * g(xb)).doit(), lam).subs(lam, 0)
    lin = sp.expand(lin.subs(xb, xp))
    slope2 = sp.simplify(-lin.coeff(g(xp)) / lin.coeff(g(xp).diff(xp, 2)))
    power = slope2.as_independent(xp)[1]
    p = sp.simplify((0 if power == 1 else power.as_base_exp()[1]) / sp.Integer(2) + 1)
    return p, sp.simplify(slope2 * xp ** (2 - 2 * p) / p**2)


def richardson_limit(partials: list, order: int) -> tuple[mpmath.mpf | mpmath.mpc, mpmath.mpf]:
    """Richardson extrapolation of ``S_j = S + sum_k c_k j^-k`` from its last ``order + 1`` terms.

    ``partials[i]`` is ``S_(i+1)``; with ``n = len(partials) - order``,
    ``S ~ sum_{k=0}^{order} S_(n+k) (n+k)^order (-1)^(k+order) / (k! (order-k)!)``.

    Returns
    -------
    value, roundoff
        The extrapolate and the rounding error of the weighted sum (working precision times
        ``sum |w_k S_(n+k)|``).
    """
    n0 = len(partials) - order
    weights = [
        (-1) ** (k_ + order) * mpmath.mpf(n0 + k_) ** order / (mpmath.factorial(k_) * mpmath.factorial(order - k_))
        for k_ in range(order + 1)
    ]
    tail = partials[n0 - 1 :]
    roundoff = mpmath.eps * mpmath.fsum(abs(w * t) for w, t in zip(weights, tail))
    return mpmath.fdot(weights, tail), roundoff
