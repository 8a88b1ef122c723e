"""The diatomic singulant by contour integration (e:chiint, f:contour), from the generated functions.

``chi`` is the integral of ``chi'`` from a singularity ``xi_s`` of ``v_0`` (e:xi) to a real point;
``chi'`` is the fourth root of the single-valued ``chi'^4``, continued along the contour from its real
end, where it equals a root of e:chisquare (steps 2 and 3 of :mod:`.singulant`, which derives the
expressions). Everything here is numeric: mpmath quadrature of the functions generated in
:func:`.numeric.diatomic_singulant`, so with a warm cache SymPy is never imported.
"""
from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Callable, NamedTuple, Sequence

import mpmath
import numpy as np

from nanoptera.errors import PredictionError

from . import generate, numeric

if TYPE_CHECKING:
    import sympy as sp

DPS = 20
PHASE_SAMPLES = 256  # per contour segment, to follow arg(chi'^4) continuously

Vertices = Sequence[mpmath.mpc]
Contour = Callable[[mpmath.mpc, float], list]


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
        raise PredictionError("the formula gives no number here: arg(chi'^4) varies too fast along the contour "
                              "to be followed (eps far below the range its quadrature is built for)")
    phase += 2 * np.pi * np.round((anchor_phase - phase[-1]) / (2 * np.pi))
    centres = []
    for k in range(len(segs)):
        seg = phase[k * PHASE_SAMPLES:(k + 1) * PHASE_SAMPLES]
        if seg.max() - seg.min() > 1.5 * np.pi:
            raise PredictionError("the formula gives no number here: arg(chi'^4) turns by more than 3 pi / 2 on one "
                                  "segment of the contour")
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
    f = numeric.diatomic_singulant()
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
    c_ = numeric.diatomic_singulant().c_eps(delta_, eps_) if c_ is None else c_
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
    start = numeric.diatomic_singulant().location[label](delta_, eps_)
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
    start = numeric.diatomic_singulant().location[label](delta_, eps_)
    return singulant_on_contour(label, contour(start, x), delta_, eps_, c_)[-1]


class StokesExponents(NamedTuple):
    """``Re(chi_{1-})`` (``= Re(chi_{1+})``) and ``Theta = Im(chi_{1-} - chi_{1+})`` (e:diatomicamp)."""

    re_chi: float
    theta: float


@lru_cache(maxsize=256)
def stokes_exponents(delta_: float, eps_: float, c_: float | None = None, x: float = 0.0) -> StokesExponents:
    """Both real-axis constants of e:diatomicamp, evaluated at real ``x`` on f:contour. Cached: they
    do not depend on eta, so a curve over eta computes their quadratures once."""
    minus = singulant("xi_1-", x, delta_, eps_, c_)
    plus = singulant("xi_1+", x, delta_, eps_, c_)
    return StokesExponents(float(minus.real), float((minus - plus).imag))


@lru_cache(maxsize=4)
def _anti_resonance_functions(offset: sp.Expr) -> list[tuple[Callable, Callable]]:
    """For each family of :func:`.singulant.anti_resonance_families`: ``eta(Theta, K)`` and its inverse
    ``K(Theta, eta)``."""
    import sympy as sp

    from .singulant import K, Theta, anti_resonance_families

    eta_ = sp.Symbol("eta")
    out = []
    for fam in anti_resonance_families(offset):
        inverse = sp.solve(sp.Eq(eta_, fam), K)[0]
        out.append((generate.function((Theta, K), fam), generate.function((Theta, eta_), inverse)))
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
    """``python -m nanoptera.derive.contour``: print ``Re(chi)``, ``Theta`` and the predicted
    anti-resonant ``eta`` in [0.15, 0.4] at delta = 5 (with e:ortho0's phase pi/4)."""
    import sympy as sp

    for eps_ in (0.4, 0.5, 0.6):
        ex = stokes_exponents(5.0, eps_)
        etas = ", ".join(f"{e:.4f}" for e in anti_resonant_eta(5.0, eps_, 0.15, 0.4, sp.pi / 4))
        print(f"delta=5 eps={eps_}: Re(chi)={ex.re_chi:.6f} theta={ex.theta:.6f} eta_K: {etas}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
