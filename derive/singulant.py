"""The diatomic singulant by contour integration (s:chi, f:contour) and the orthogonality condition (e:ortho).

The diatomic singulant equation ``c^2 chi'^2 + 3 sqrt(delta) sqrt(w) = 0`` (e:chisquare) has a
non-constant coefficient, so ``chi`` is the contour integral (e:chiint) of one of its roots from a
singularity ``xi_s`` of ``v_0`` to a real point. The steps:

1. Solve e:chisquare for ``chi'^2`` and ``chi'``; ``chi'^4 = (chi'^2)^2`` is free of radicals, hence
   single-valued (a rational function of ``exp(eps xi)``).
2. ``chi'`` on a contour is the fourth root of ``chi'^4`` continued from the contour's real end, where
   it equals a root of e:chisquare (real radicand, principal branches). Of the two roots, the one
   with ``Re(chi) > 0`` is kept (the Stokes condition below f:contour).
3. The branch points of the fourth root are the zeros and poles of ``chi'^4``. All lie on the lines
   ``Im xi = (2N + 1) pi / eps``: the poles are the singularities ``xi_{N+-}`` of ``v_0`` (e:xi), the
   zeros sit on the same lines at ``|Re xi| > 1``. Any contour from ``xi_s`` that stays in
   ``|Im xi| < pi / eps`` therefore gives the same ``chi``.
4. ``Re(chi_{1-})`` and ``Theta = Im(chi_{1-} - chi_{1+})`` are constant on the real axis; the
   far-field amplitude (e:diatomicamp) vanishes where ``cos(Theta / (2 eta) + phi) = 0``; the paper's
   e:ortho0 has ``phi = pi/4`` (from its Lambda_1+ = i Lambda_1-); ``derive.diatomic`` derives ``phi``
   from the computed ratio Lambda_1+/Lambda_1-.

The local forms near ``xi_{1-}`` (e:chiloc, e:chiloc1, e:chiloc2) use ``tau = xi - xi_{1-}``,
declared positive so that SymPy keeps the principal-branch powers in which the paper prints them.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, NamedTuple, Sequence

import mpmath
import numpy as np
import sympy as sp

from .late_order import chi, late_order_balance, order_j_recursion
from .leading_order import derive_leading_order
from .models import c, delta, diatomic, eps, xi
from .singularities import Singularity, nearest_singularities, residue_at

tau = sp.Symbol("tau", positive=True)
offset = sp.Symbol("s")  # xi - xi_s in the generated functions (complex)
Theta = sp.Symbol("Theta", real=True)
K = sp.Symbol("K", integer=True)
LABELS = ("xi_1-", "xi_1+")
DPS = 20
PHASE_SAMPLES = 256  # per contour segment, to follow arg(chi'^4) continuously

Vertices = Sequence[mpmath.mpc]
Contour = Callable[[mpmath.mpc, float], list]


# ---------------------------------------------------------------- symbolic steps


def slope_square(singulant_equation: sp.Expr) -> sp.Expr:
    """``chi'^2`` from the singulant equation, which is linear in it (e:chisquare)."""
    square = sp.Symbol("chi_prime_squared")
    return sp.solve(singulant_equation.subs(chi(xi).diff(xi) ** 2, square), square)[0]


def slope_roots(singulant_equation: sp.Expr) -> tuple[sp.Expr, ...]:
    """The two roots ``chi'`` of e:chisquare, the integrands of e:chiint (principal branches)."""
    p = sp.Symbol("p")
    return tuple(sp.solve(singulant_equation.subs(chi(xi).diff(xi), p), p))


def slope_quartic(square: sp.Expr) -> sp.Expr:
    """``chi'^4 = (chi'^2)^2``; raises if it still holds a fractional power of ``xi``."""
    quartic = sp.expand(square**2)
    if any(p.has(xi) and not p.exp.is_integer for p in quartic.atoms(sp.Pow)):
        raise ArithmeticError("chi'^4 is not single-valued: the fourth root cannot be continued")
    return quartic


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


# ---------------------------------------------------------------- generated functions


@dataclass(frozen=True)
class SingulantFunctions:
    """Lambdified pieces of :class:`DiatomicSingulant`.

    * ``location[label](delta, eps)`` -- ``xi_1-``, ``xi_1+`` (e:xi), mpmath;
    * ``quartic[label](s, delta, eps, c)`` -- ``chi'^4`` at ``xi = xi_s + s`` (mpmath), and
      ``quartic_np`` the same with numpy;
    * ``roots[i](xi, delta, eps, c)`` -- the roots of e:chisquare (mpmath; use at real ``xi``);
    * ``c_eps(delta, eps)``.
    """

    location: dict[str, Callable]
    quartic: dict[str, Callable]
    quartic_np: dict[str, Callable]
    roots: tuple[Callable, ...]
    c_eps: Callable


@lru_cache(maxsize=1)
def numeric() -> SingulantFunctions:
    """Generate the numeric functions once per process."""
    d = derive_singulant()
    args = (offset, delta, eps, c)
    local = {lab: at_singularity(d.quartic, s.location) for lab, s in d.singularities.items()}
    return SingulantFunctions(
        {lab: sp.lambdify((delta, eps), s.location, "mpmath") for lab, s in d.singularities.items()},
        {lab: sp.lambdify(args, q, "mpmath") for lab, q in local.items()},
        {lab: sp.lambdify(args, q.rewrite(sp.tanh), "numpy") for lab, q in local.items()},
        tuple(sp.lambdify((xi, delta, eps, c), r, "mpmath") for r in d.roots),
        sp.lambdify((delta, eps), d.c_eps, "mpmath"),
    )


# ---------------------------------------------------------------- contours (f:contour)


def vertical_contour(start: mpmath.mpc, x: float) -> list:
    """f:contour: ``C_1`` straight down from ``xi_s`` to the real axis, ``C_2`` along it to ``x``."""
    pts = [mpmath.mpc(start), mpmath.mpc(start.real, 0), mpmath.mpc(x, 0)]
    return [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]


def straight_contour(start: mpmath.mpc, x: float) -> list:
    """The straight segment from ``xi_s`` to ``x``."""
    return [mpmath.mpc(start), mpmath.mpc(x, 0)]


def stepped_contour(start: mpmath.mpc, x: float, height: float) -> list:
    """Down from ``xi_s`` to ``Im = height``, across to ``Re = x``, then down to ``x``."""
    return [mpmath.mpc(start), mpmath.mpc(start.real, height), mpmath.mpc(x, height), mpmath.mpc(x, 0)]


# ---------------------------------------------------------------- continued fourth root (step 2)


def _segment_phases(q_np: Callable, offsets: list, params: tuple, anchor_phase: float) -> list[float]:
    """Centre of the continued ``arg(chi'^4)`` on each segment, anchored at the contour's real end."""
    t = np.linspace(0.0, 1.0, PHASE_SAMPLES)
    segs = [complex(a) + t * complex(b - a) for a, b in zip(offsets, offsets[1:])]
    segs[0][0] = 1e-9 * segs[0][1]  # the first segment starts at the singularity
    values = q_np(np.concatenate(segs), *(float(p) for p in params))
    phase = np.unwrap(np.angle(values))
    if np.max(np.abs(np.diff(phase))) > np.pi / 4:
        raise ArithmeticError("arg(chi'^4) varies too fast along the contour to be followed")
    phase += 2 * np.pi * np.round((anchor_phase - phase[-1]) / (2 * np.pi))
    centres = []
    for k in range(len(segs)):
        seg = phase[k * PHASE_SAMPLES:(k + 1) * PHASE_SAMPLES]
        if seg.max() - seg.min() > 1.5 * np.pi:
            raise ArithmeticError("arg(chi'^4) turns by more than 3 pi / 2 on one segment: split it")
        centres.append(0.5 * (seg.max() + seg.min()))
    return centres


def tracked_slope(label: str, vertices: Vertices, delta_: float, eps_: float, c_: float, root: int) -> list:
    """``chi'`` on each segment of a contour from ``xi_s``, continued from its real end (step 2).

    Returns one function per segment, ``t -> chi'(a + t (b - a))`` for ``t`` in ``[0, 1]``. At the
    real end ``chi'`` equals ``roots[root]``; elsewhere it is the fourth root of ``chi'^4`` whose
    argument is continued along the contour (``exp(i phi/4) (chi'^4 e^{-i phi})^{1/4}`` with the
    segment's central argument ``phi``, so the principal root never meets its cut). The functions
    evaluate at the caller's mpmath precision.
    """
    f = numeric()
    if mpmath.im(vertices[-1]) != 0:
        raise ValueError("the contour must end on the real axis, where the root is fixed")
    params = (delta_, eps_, c_)
    start = f.location[label](*params[:2])
    offsets = [mpmath.mpc(v) - start for v in vertices]
    anchor = f.roots[root](mpmath.mpf(mpmath.re(vertices[-1])), *params)
    centres = _segment_phases(f.quartic_np[label], offsets, params, 4 * float(mpmath.arg(anchor)))
    q = f.quartic[label]

    def on_segment(a, b, phi):
        turn = mpmath.expj(phi)
        return lambda t: mpmath.expj(phi / 4) * mpmath.root(q(a + t * (b - a), *params) / turn, 4)

    return [on_segment(a, b, phi) for a, b, phi in zip(offsets, offsets[1:], centres)]


def singulant_on_contour(
    label: str,
    vertices: Vertices,
    delta_: float,
    eps_: float,
    c_: float | None = None,
    root: int | None = None,
) -> list[mpmath.mpc]:
    """``chi`` at every vertex of a contour from ``xi_s`` to a real point (e:chiint, ``chi(xi_s) = 0``).

    ``root=None`` takes the root of e:chisquare with ``Re(chi) > 0`` (:func:`stokes_root`).
    """
    c_ = numeric().c_eps(delta_, eps_) if c_ is None else c_
    root = stokes_root(label, float(delta_), float(eps_), float(c_)) if root is None else root
    with mpmath.workdps(DPS):
        values = [mpmath.mpc(0)]
        segments = tracked_slope(label, vertices, delta_, eps_, c_, root)
        for (a, b), g in zip(zip(vertices, vertices[1:]), segments):
            step = mpmath.mpc(b) - mpmath.mpc(a)
            values.append(values[-1] + step * _bisecting_quad(g, mpmath.mpf(0), mpmath.mpf(1)))
    return values


def _bisecting_quad(g: Callable, a: mpmath.mpf, b: mpmath.mpf, depth: int = 8) -> mpmath.mpc:
    """Tanh-sinh quadrature, halving the interval where its error estimate is too large.

    Tanh-sinh copes with the ``(xi - xi_s)^{-1/4}`` end point; halving copes with a contour passing
    close to a branch point.
    """
    value, error = mpmath.quad(g, [a, b], error=True)
    if error <= mpmath.mpf(10) ** (4 - DPS) * max(abs(value), 1) or depth == 0:
        return value
    mid = (a + b) / 2
    return _bisecting_quad(g, a, mid, depth - 1) + _bisecting_quad(g, mid, b, depth - 1)


@lru_cache(maxsize=256)
def stokes_root(label: str, delta_: float, eps_: float, c_: float) -> int:
    """Index of the root of e:chisquare whose singulant has ``Re(chi) > 0`` on f:contour."""
    start = numeric().location[label](delta_, eps_)
    chi_end = singulant_on_contour(label, vertical_contour(start, float(start.real)), delta_, eps_, c_, 0)[-1]
    return 0 if chi_end.real > 0 else 1


def singulant(
    label: str,
    x: float,
    delta_: float,
    eps_: float,
    c_: float | None = None,
    contour: Contour = vertical_contour,
) -> mpmath.mpc:
    """``chi_label(x)`` at real ``x`` with the Stokes root, on ``contour`` (f:contour by default)."""
    start = numeric().location[label](delta_, eps_)
    return singulant_on_contour(label, contour(start, x), delta_, eps_, c_)[-1]


class StokesExponents(NamedTuple):
    """``Re(chi_{1-})`` (``= Re(chi_{1+})``) and ``Theta = Im(chi_{1-} - chi_{1+})`` (e:diatomicamp)."""

    re_chi: float
    theta: float


@lru_cache(maxsize=256)
def stokes_exponents(delta_: float, eps_: float, c_: float | None = None, x: float = 0.0) -> StokesExponents:
    """Both real-axis constants of e:diatomicamp, evaluated at real ``x`` on f:contour. Cached: they
    do not depend on eta, and each costs ~0.1 s of quadrature, so a curve over eta computes them once."""
    minus = singulant("xi_1-", x, delta_, eps_, c_)
    plus = singulant("xi_1+", x, delta_, eps_, c_)
    return StokesExponents(float(minus.real), float((minus - plus).imag))


@lru_cache(maxsize=4)
def _anti_resonance_functions(offset: sp.Expr) -> list[tuple[Callable, Callable]]:
    """For each family: ``eta(Theta, K)`` and its inverse ``K(Theta, eta)``."""
    eta_ = sp.Symbol("eta")
    out = []
    for fam in anti_resonance_families(offset):
        inverse = sp.solve(sp.Eq(eta_, fam), K)[0]
        out.append((sp.lambdify((Theta, K), fam), sp.lambdify((Theta, eta_), inverse)))
    return out


def anti_resonant_eta(
    delta_: float, eps_: float, eta_min: float, eta_max: float, offset: sp.Expr, c_: float | None = None
) -> list[float]:
    """All ``eta`` in ``[eta_min, eta_max]`` where ``cos(Theta/(2 eta) + offset)`` vanishes, ascending."""
    theta = stokes_exponents(delta_, eps_, c_).theta
    found = []
    for eta_of, k_of in _anti_resonance_functions(offset):
        k_bounds = sorted((k_of(theta, eta_min), k_of(theta, eta_max)))
        for k_ in range(int(np.ceil(k_bounds[0])), int(np.floor(k_bounds[1])) + 1):
            found.append(float(eta_of(theta, k_)))
    return sorted(e for e in found if eta_min <= e <= eta_max)


def main() -> int:
    """Print ``Re(chi)``, ``Theta`` and the predicted anti-resonant ``eta`` in [0.15, 0.4] at delta = 5."""
    for eps_ in (0.4, 0.5, 0.6):
        ex = stokes_exponents(5.0, eps_)
        etas = ", ".join(f"{e:.4f}" for e in anti_resonant_eta(5.0, eps_, 0.15, 0.4, sp.pi / 4))
        print(f"delta=5 eps={eps_}: Re(chi)={ex.re_chi:.6f} theta={ex.theta:.6f} eta_K: {etas}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
