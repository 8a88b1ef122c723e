"""The diatomic singulant by contour integration (s:chi, f:contour) and the orthogonality condition (e:ortho).

The singulant equation ``c^2 chi'^2 + 3 sqrt(delta) sqrt(w) = 0`` (e:chisquare) has a non-constant
coefficient, so ``chi`` is the contour integral (e:chiint) of a root from a singularity ``xi_s`` of
``v_0`` to a real point:

1. e:chisquare solved for ``chi'^2`` and ``chi'``; ``chi'^4 = (chi'^2)^2`` is free of radicals, hence
   single-valued (rational in ``exp(eps xi)``).
2. On a contour, ``chi'`` is the fourth root of ``chi'^4`` continued from the real end, where it is
   the root of e:chisquare with ``Re(chi) > 0`` (the Stokes condition below f:contour).
3. The branch points, the zeros (at ``|Re xi| > 1``) and poles (``xi_{N+-}``, e:xi) of ``chi'^4``,
   lie on ``Im xi = (2N + 1) pi / eps``: every contour from ``xi_s`` in ``|Im xi| < pi / eps`` gives
   the same ``chi``.
4. ``Re(chi_{1-})`` and ``Theta = Im(chi_{1-} - chi_{1+})`` are constant on the real axis;
   e:diatomicamp vanishes where ``cos(Theta / (2 eta) + phi) = 0`` (e:ortho0: ``phi = pi/4``, from
   the paper's Lambda_1+ = i Lambda_1-; ``derive.diatomic`` derives ``phi`` from the computed ratio).

The contour integrals (steps 2, 3) and the anti-resonant eta (step 4) are numeric, in
:mod:`.contour`. ``tau = xi - xi_{1-}`` of the local forms (e:chiloc, e:chiloc1, e:chiloc2) is
positive so that SymPy keeps the principal powers the paper prints.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from .late_order import chi, late_order_balance, order_j_recursion
from .leading_order import derive_leading_order
from .models import c, diatomic, eps, xi
from .singularities import Singularity, nearest_singularities, residue_at

tau = sp.Symbol("tau", positive=True)
offset = sp.Symbol("s")  # xi - xi_s in the generated functions (complex)
Theta = sp.Symbol("Theta", real=True)
K = sp.Symbol("K", integer=True)
LABELS = ("xi_1-", "xi_1+")


# ---------------------------------------------------------------- symbolic steps


def slope_square(singulant_equation: sp.Expr) -> sp.Expr:
    """``chi'^2`` from the singulant equation, which is linear in it (e:chisquare)."""
    square = sp.Symbol("chi_prime_squared")
    return sp.solve(singulant_equation.subs(chi(xi).diff(xi) ** 2, square), square)[0]


def slope_roots(singulant_equation: sp.Expr) -> tuple[sp.Expr, ...]:
    """The two roots ``chi'`` of e:chisquare, the integrands of e:chiint (principal branches)."""
    p = sp.Symbol("p")
    return tuple(sp.solve(singulant_equation.subs(chi(xi).diff(xi), p), p))


def single_valued_power(square: sp.Expr, var: sp.Symbol = xi) -> tuple[int, sp.Expr]:
    """The least even ``n`` with ``(chi'^2)^(n/2)`` free of fractional powers of ``var``, and that power."""
    for n in (2, 4, 8):
        power = sp.expand(square ** (n // 2))
        if not any(p.has(var) and not p.exp.is_integer for p in power.atoms(sp.Pow)):
            return n, power
    raise ArithmeticError("no power chi'^n up to n = 8 is single-valued: the root cannot be continued")


def slope_quartic(square: sp.Expr) -> sp.Expr:
    """``chi'^4 = (chi'^2)^2``; raises if it still holds a fractional power of ``xi``."""
    n, power = single_valued_power(square)
    if n > 4:
        raise ArithmeticError("chi'^4 is not single-valued: the fourth root cannot be continued")
    return sp.expand(power ** (4 // n))


def radicand(expr: sp.Expr) -> sp.Expr:
    """The one ``xi``-dependent base of a fractional power in ``expr``."""
    (base,) = {p.base for p in expr.atoms(sp.Pow) if p.has(xi) and not p.exp.is_integer}
    return base


def at_singularity(expr: sp.Expr, location: sp.Expr, var: sp.Symbol = offset) -> sp.Expr:
    """``expr`` at ``xi = location + var``, with ``tanh`` at ``i pi/2 + ...`` turned into ``coth``.

    The rewriting is exact, so the generated functions stay accurate as ``var -> 0``.
    """
    shifted = expr.subs(xi, location + var)
    return shifted.replace(sp.tanh, lambda a: sp.tanh(sp.expand(a)))


def local_square(square: sp.Expr, location: sp.Expr) -> sp.Expr:
    """Leading behaviour of ``c^2 chi'^2`` as ``xi -> xi_s`` in ``tau = xi - xi_s`` (e:chiloc).

    The radicand has a simple pole, ``w ~ r / tau`` (its residue from a Laurent series).
    """
    w = radicand(square)
    return sp.powsimp(c**2 * square.xreplace({w: residue_at(w, location) / tau}))


def local_slope(local_sq: sp.Expr) -> sp.Expr:
    """``chi' = +sqrt(local c^2 chi'^2) / c`` (e:chiloc1, the sign the paper keeps)."""
    return sp.sqrt(local_sq / c**2)


def local_singulant(slope: sp.Expr) -> sp.Expr:
    """Integrate the local ``chi'`` from ``chi(xi_s) = 0`` (e:chiloc2)."""
    u = sp.Symbol("u", positive=True)
    return sp.integrate(slope.subs(tau, u), (u, 0, tau))


def anti_resonance_families(offset: sp.Expr) -> list[sp.Expr]:
    """``eta`` at the zeros of ``cos(Theta/(2 eta) + offset)`` (e:ortho0 has ``offset = pi/4``), one
    expression in ``(Theta, K)`` per family."""
    eta_, phase_ = sp.symbols("eta phase")
    phase = Theta / (2 * eta_) + offset
    families = []
    for zeros in sp.solveset(sp.cos(phase_), phase_, sp.S.Reals).args:
        (n_,) = zeros.lamda.variables
        families.append(sp.solve(sp.Eq(phase, zeros.lamda.expr.subs(n_, K)), eta_)[0])
    return families


@dataclass(frozen=True)
class DiatomicSingulant:
    """Symbolic results of the diatomic singulant (s:chi).

    Attributes
    ----------
    square : sympy.Expr
        ``chi'^2`` (e:chisquare).
    roots : tuple of sympy.Expr
        The two roots ``chi'`` (integrand of e:chiint with either sign).
    quartic : sympy.Expr
        ``chi'^4``, single-valued.
    singularities : dict
        ``xi_1-`` and ``xi_1+`` (e:xi) by label.
    local_square, local_slope, local_singulant : sympy.Expr
        e:chiloc, e:chiloc1, e:chiloc2 near ``xi_1-`` in ``tau``.
    c_eps : sympy.Expr
        Wave speed (e:leading).
    """

    square: sp.Expr
    roots: tuple[sp.Expr, ...]
    quartic: sp.Expr
    singularities: dict[str, Singularity]
    local_square: sp.Expr
    local_slope: sp.Expr
    local_singulant: sp.Expr
    c_eps: sp.Expr


@lru_cache(maxsize=1)
def derive_singulant() -> DiatomicSingulant:
    """Step 1 and the local forms (e:chiloc-e:chiloc2) for the diatomic chain, from its lattice equations."""
    model = diatomic()
    lo = derive_leading_order(model)
    equation = late_order_balance(order_j_recursion(model, lo)).singulant_equation
    square = slope_square(equation)
    sings = {s.label: s for s in nearest_singularities(lo.v0, {0: "1", -1: "0"}) if s.label in LABELS}
    loc_sq = local_square(square, sings["xi_1-"].location)
    loc_slope = local_slope(loc_sq)
    return DiatomicSingulant(
        square, slope_roots(equation), slope_quartic(square), sings,
        loc_sq, loc_slope, local_singulant(loc_slope), lo.c_eps,
    )


def quartic_zeros_and_poles(quartic: sp.Expr, eps_value: float) -> tuple[list[complex], list[complex]]:
    """Zeros and poles of ``chi'^4`` nearest the real axis with ``Im xi > 0`` (step 3).

    ``chi'^4`` is rational in ``z = exp(eps xi / 2)``; the roots in ``z`` of its numerator and
    denominator give ``xi = 2 log(z) / eps``.
    """
    z = sp.Symbol("z")
    rational = sp.simplify(quartic.rewrite(sp.exp).subs(xi, 2 * sp.log(z) / eps).subs(eps, eps_value))
    num, den = sp.fraction(sp.together(rational))

    def upper(poly: sp.Expr) -> list[complex]:
        locs = [complex(2 * sp.log(r) / eps_value) for r in sp.Poly(poly, z).monic().nroots()]
        return sorted((x for x in locs if x.imag > 0), key=lambda x: x.real)

    return upper(num), upper(den)
