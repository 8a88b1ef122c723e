"""Numeric functions generated from the symbolic results (lambdify); nothing here retypes a formula.

``numerics`` and the command line receive these functions and never see SymPy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import sympy as sp

from .dispersion import dispersion_branches, q
from .models import alpha, c, delta, eps, eta, k, woodpile, xi

if TYPE_CHECKING:
    from .woodpile import WoodpileDerivation

Fn = Callable[..., object]


@dataclass(frozen=True)
class WoodpileFunctions:
    """Generated numeric functions of the woodpile derivation.

    Signatures (numpy broadcasting):

    * ``u0(xi, alpha, delta, eps)``, ``du0(xi, alpha, delta, eps)`` -- (1:u0) and its derivative;
    * ``c_eps(alpha, delta, eps)`` -- (1:u00);
    * ``amplitude(alpha, delta, eps, eta, k, c)`` -- one-sided tail of v (e:woodpile_sn);
      ``amplitude_two_sided`` the same halved;
    * ``wavenumber(eta, k, c)``, ``exponent(eps, eta, k, c)`` -- ``Re(chi)/eta`` on the real axis;
    * ``Lambda(alpha, delta, k, c)`` -- (A:Lambda), complex.
    """

    u0: Fn
    du0: Fn
    c_eps: Fn
    amplitude: Fn
    amplitude_two_sided: Fn
    wavenumber: Fn
    exponent: Fn
    Lambda: Fn


def _fn(args, expr, module="numpy"):
    return sp.lambdify(args, expr, module)


def woodpile_functions(d: "WoodpileDerivation") -> WoodpileFunctions:
    """Lambdify every number the woodpile workbench prints."""
    lo = d.leading
    x = sp.Symbol("x", real=True)
    re_chi = sp.re(sp.expand(d.singulant.subs(xi, x)))
    return WoodpileFunctions(
        u0=_fn((xi, alpha, delta, eps), lo.u0),
        du0=_fn((xi, alpha, delta, eps), sp.diff(lo.u0, xi)),
        c_eps=_fn((alpha, delta, eps), lo.c_eps),
        amplitude=_fn((alpha, delta, eps, eta, k, c), d.amplitude),
        amplitude_two_sided=_fn((alpha, delta, eps, eta, k, c), d.amplitude_two_sided),
        wavenumber=_fn((eta, k, c), d.wavenumber),
        exponent=_fn((eps, eta, k, c), sp.simplify(re_chi / eta)),
        Lambda=_fn((alpha, delta, k, c), d.inner.Lambda),
    )


def woodpile_dispersion() -> tuple[Fn, Fn]:
    """Acoustic and optical ``omega^2(q, alpha, delta, k, eta)`` of the linear woodpile chain."""
    return tuple(_fn((q, alpha, delta, k, eta), b) for b in dispersion_branches(woodpile()))
