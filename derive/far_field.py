"""The far field of a period-two model on its KdV leading order (e:chiint, e:diatomic_RN, e:4singularities,
e:diatomicamp), for any law whose inner problem gives Lambda in closed form (:mod:`.inner.linear`).

At each singularity ``xi_s`` of ``v_0`` in the upper half plane:

1. ``chi'`` is the continued ``n``-th root of the single-valued ``chi'^n`` along ``xi_s - i t^4`` (``t``
   from 0 down to the real axis; the power makes the integrand smooth at ``xi_s``), then along the
   real axis to a point far behind the wave. It starts on the local law ``chi ~ K (xi - xi_s)^p``, ``K``
   the principal root of ``K^2`` (for which the inner problem gives Lambda, principal powers on the
   approach ray ``arg(xi - xi_s) = -pi/2``), and the branch is turned by the root of unity for which
   ``chi'^2`` is e:chisquare's at the real end and ``Re(chi) > 0`` there (the Stokes condition, f:contour).
2. ``Y = chi^beta sqrt(chi')`` is continued along the same path from ``sqrt(p) K^(beta + 1/2) (xi - xi_s)``,
   its value in the matching (e:Lambda): the late-order terms are ``Lambda Gamma(2j + beta) / (Y chi^2j)``.
3. Where the Stokes curve meets the real axis ``chi`` is real and positive and ``chi^beta`` is taken
   real (:func:`.stokes.stokes_jump`); the prefactor ``V = Lambda chi^beta / Y`` is continued from there
   along the axis, and the jump is ``[A] = i pi V eta^-beta``.
4. The far field of ``v`` is ``sum_s [A]_s e^{-chi_s/eta}`` plus its complex conjugate (the singularities
   below the axis): an oscillation of amplitude ``2 |sum_s [A]_s e^{-chi_s/eta}|``, the same at every
   point far behind the wave, which vanishes where the contributions interfere (e:ortho).

The diatomic Hertzian chain's own far field (:mod:`.diatomic`, :mod:`.contour`) is this computation with
its Lambda extrapolated from a nonlinear inner problem; the tests check that the two agree. The
quadrature is Gauss-Legendre in double precision on the generated numpy functions.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from nanoptera.errors import PredictionError

from .generate import FarFieldFunctions, function

if TYPE_CHECKING:
    import sympy as sp

    from .singularities import Singularity

PANELS = 64  # Gauss-Legendre panels on each leg of the path (doubling them: tests/test_far_field.py)
NODES = 12
BEHIND = 40.0  # the far field's point, BEHIND / epsilon behind the singularities: e^-40 of the core left in chi'


# ---------------------------------------------------------------- symbolic: what is generated


def upper_singularities(singularities: list) -> list:
    """The singularities above the real axis (their conjugates below give the complex conjugate), from
    left to right: ``xi_1-`` before ``xi_1+``, so that ``Theta = Im(chi_1- - chi_1+)`` (e:diatomicamp)."""
    at_one = lambda s: complex(s.location.subs({x: 1 for x in s.location.free_symbols}))
    return sorted((s for s in singularities if at_one(s).imag > 0), key=lambda s: at_one(s).real)


class InnerConstants(NamedTuple):
    """What the far field takes from the inner problem at a singularity: ``K^2`` of the local singulant
    ``chi ~ K (xi - xi_s)^p``, Lambda for the principal root ``K`` (e:Lambda), ``p`` and ``beta``."""

    singulant_squared: sp.Expr
    Lambda: sp.Expr
    p: sp.Expr
    beta: sp.Expr


def generated(square: sp.Expr, singularities: list[Singularity], law: tuple[sp.Symbol, ...], c_eps: sp.Expr,
              inner: dict[str, InnerConstants]) -> FarFieldFunctions:
    """The far field's functions from a period-two model's ``chi'^2`` (e:chisquare), its singularities,
    the force law's parameters, the leading order's speed and each upper singularity's inner constants
    (by label); the generated functions take the law's parameters by name."""
    import sympy as sp

    from .singulant import at_singularity, single_valued_power
    from .symbols import c, eps, xi

    n, power = single_valued_power(square, xi)
    sings = {s.label: s for s in upper_singularities(singularities) if s.label in inner}
    s_ = sp.Symbol("s")
    local = lambda expr, lab: function((s_, eps, c, *law), at_singularity(expr, sings[lab].location, s_))
    return FarFieldFunctions(
        n, {lab: function((eps, *law), s.location) for lab, s in sings.items()},
        {lab: local(power, lab) for lab in sings}, {lab: local(square, lab) for lab in sings},
        {lab: function((c, *law), i.singulant_squared) for lab, i in inner.items()},
        {lab: function((c, *law), i.Lambda) for lab, i in inner.items()},
        {lab: float(i.p) for lab, i in inner.items()}, {lab: float(i.beta) for lab, i in inner.items()},
        function((eps, *law), c_eps))


def far_field_steps(square: sp.Expr, betas: dict[str, sp.Expr]) -> list[tuple[str, str, sp.Basic]]:
    """The far field's steps as the derivation prints them, from ``chi'^2`` (e:chisquare) and each upper
    singularity's ``beta`` (by label): ``chi'`` far behind the wave, each Stokes jump with ``V = Lambda /
    sqrt(chi')`` (the root continued from it, step 3), their sum and the zeros where they cancel (e:ortho)."""
    import sympy as sp

    from .late_order import chi
    from .stokes import stokes_jump
    from .symbols import eta, xi

    far = sp.limit(square, xi, -sp.oo)
    slope = sp.Symbol("chi_xi")  # chi' far behind the wave
    out = [("e:chisquare", "chi_xi = chi' far behind the wave (xi -> -oo)", sp.Eq(slope**2, far))]
    jumps = []
    for lab, beta_ in betas.items():
        jump = stokes_jump(sp.Symbol(f"Lambda_{lab}") / sp.sqrt(slope), beta_)
        jumps.append(jump * sp.exp(-chi(xi).subs(chi, sp.Function(f"chi_{lab}")) / eta))
        out.append(("e:diatomic_RN", f"Stokes jump [A] of {lab} (sqrt(chi') continued from {lab})",
                    sp.Eq(sp.Symbol(f"[A]_{lab}"), jump)))
    K, theta, dphi = sp.Symbol("K", integer=True), sp.Symbol("Theta"), sp.Symbol("Delta_phi")
    return out + [("e:4singularities, e:diatomicamp", "far-field amplitude of v", 2 * sp.Abs(sp.Add(*jumps))),
                  ("e:ortho", "zeros: Theta = Im(chi_1- - chi_1+), Delta_phi = arg(V_1-/V_1+)",
                   sp.Eq(sp.Symbol("eta_K"), theta / (dphi - (2 * K + 1) * sp.pi)))]


# ---------------------------------------------------------------- numeric: the contour integrals


class Contribution(NamedTuple):
    """One singularity's switched-on exponential far behind the wave: ``[A] = i pi prefactor eta^-beta``
    times ``exp(-singulant/eta)``, ``slope`` the ``chi'`` there."""

    prefactor: complex
    singulant: complex
    slope: complex
    beta: float


def _path(start: complex, behind: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Offsets from ``xi_s`` and weights: ``-i t^4`` down to the real axis, then along it to ``behind``;
    and which nodes lie on the real axis."""
    x, w = np.polynomial.legendre.leggauss(NODES)
    top = start.imag ** 0.25
    edges = np.linspace(0.0, top, PANELS + 1)
    t = ((edges[:-1] + edges[1:])[:, None] + np.diff(edges)[:, None] * x) / 2
    down, d_down = -1j * t.ravel() ** 4, (-4j * t**3 * np.diff(edges)[:, None] * w / 2).ravel()
    edges = np.linspace(start.real, behind, PANELS + 1)
    along = ((edges[:-1] + edges[1:])[:, None] + np.diff(edges)[:, None] * x) / 2
    d_along = (np.diff(edges)[:, None] * w / 2 * np.ones_like(x)).ravel()
    offsets = np.concatenate([down, along.ravel() - start])
    return offsets, np.concatenate([d_down, d_along]), np.arange(offsets.size) >= down.size


def _continued_root(values: np.ndarray, n: int, first: complex) -> np.ndarray:
    """The ``n``-th root of ``values`` continued node by node from the root nearest ``first``."""
    roots = np.power(values, 1.0 / n)[:, None] * np.exp(2j * np.pi * np.arange(n) / n)
    out = np.empty(values.size, complex)
    prev = first
    for i, row in enumerate(roots):
        prev = out[i] = row[np.argmin(np.abs(row - prev))]
    return out


def _continued_log(values: np.ndarray) -> np.ndarray:
    """``log(values)`` with its imaginary part continued along the nodes."""
    return np.log(np.abs(values)) + 1j * np.unwrap(np.angle(values))


def behind(f: FarFieldFunctions, law: dict[str, float], eps: float) -> float:
    """The real point where the far field is read: ``BEHIND / eps`` behind every singularity."""
    return min(complex(loc(epsilon=eps, **law)).real for loc in f.location.values()) - BEHIND / eps


def contribution(f: FarFieldFunctions, label: str, law: dict[str, float], eps: float, c: float,
                 x: float) -> Contribution:
    """The switched-on exponential of the singularity ``label`` at ``law``, ``eps`` and speed ``c``, at
    the real point ``x`` far behind the wave (steps 1-3 of the module); PredictionError where no
    branch gives a decaying tail on the real axis."""
    start = complex(f.location[label](epsilon=eps, **law))
    offsets, weights, on_axis = _path(start, x)
    K, p, beta = np.sqrt(complex(f.singulant_squared[label](c=c, **law))), f.p[label], f.beta[label]
    slope = _stokes_slope(f, label, offsets, weights, K * p * offsets[0] ** (p - 1), epsilon=eps, c=c, **law)
    chi = np.cumsum(slope * weights)  # partial sums: chi's value at the end, its argument continued along
    if np.any(chi[on_axis].real <= 0):
        raise PredictionError(f"the formula has no tail here: Re(chi) from {label} is not positive along the "
                              "real axis, so its exponential does not decay behind the wave")
    log_chi = _continued_log(chi)
    log_y = beta * log_chi + _continued_log(slope) / 2
    anchor = np.log(np.sqrt(p) * K ** (beta + 0.5) * offsets[0])  # Y's sign: the matching's (step 2)
    log_y += 1j * np.pi * np.round((anchor - log_y[0]).imag / np.pi)
    # on the axis chi stays in the right half plane, so its continued argument is 2 pi m at the crossing
    turn = 2j * np.pi * np.round(log_chi[-1].imag / (2 * np.pi))
    prefactor = complex(f.Lambda[label](c=c, **law)) * np.exp(beta * (log_chi[-1] - turn) - log_y[-1])
    return Contribution(prefactor, complex(chi[-1]), complex(slope[-1]), beta)


def _stokes_slope(f: FarFieldFunctions, label: str, offsets: np.ndarray, weights: np.ndarray, first: complex,
                  **values: float) -> np.ndarray:
    """``chi'`` at the nodes (step 1): continued from ``first``, turned by the root of unity that makes
    it e:chisquare's root with ``Re(chi) > 0`` at the real end."""
    slope = _continued_root(np.asarray(f.slope_power[label](s=offsets, **values), complex), f.power, first)
    end_square = complex(f.slope_squared[label](s=offsets[-1], **values))
    turns = [u for u in np.exp(2j * np.pi * np.arange(f.power) / f.power)
             if abs((u * slope[-1]) ** 2 - end_square) < 1e-8 * abs(end_square)
             and (u * np.dot(slope, weights)).real > 0]
    if len(turns) != 1:
        raise PredictionError(f"the formula has no tail here: at {label} no branch of chi' is e:chisquare's root "
                              "with Re(chi) > 0 behind the wave")
    return turns[0] * slope


class FarField(NamedTuple):
    """The far field of ``v`` at one eta (step 4): ``amplitude`` of its oscillation (and its
    ``log10_amplitude``, finite where the amplitude underflows), ``exponent`` ``Re(chi)/eta``,
    ``wavenumber`` ``Im(chi')/eta``, ``phase_difference`` ``Theta = Im(chi_a - chi_b)`` of the first two
    singularities (e:diatomicamp) and each singularity's ``Lambda``."""

    amplitude: float
    log10_amplitude: float
    exponent: float
    wavenumber: float
    phase_difference: float
    Lambda: dict[str, complex]


def far_field(f: FarFieldFunctions, law: dict[str, float], eps: float, eta: float, c: float) -> FarField:
    """The sum of every upper singularity's contribution and its conjugate (e:4singularities), with
    ``exp(-min Re(chi)/eta)`` taken out of the sum so that its logarithm survives an underflow."""
    x = behind(f, law, eps)
    parts = {lab: contribution(f, lab, law, eps, c, x) for lab in f.location}
    least = min(part.singulant.real for part in parts.values())
    scaled = sum(1j * np.pi * part.prefactor * eta ** -part.beta * np.exp(-(part.singulant - least) / eta)
                 for part in parts.values())
    log10_amplitude = float(np.log10(2 * abs(scaled)) - least / (eta * np.log(10)))
    first = next(iter(parts.values()))
    singulants = [part.singulant for part in parts.values()]
    theta = (singulants[0] - singulants[1]).imag if len(singulants) > 1 else 0.0
    return FarField(float(2 * abs(scaled) * np.exp(-least / eta)), log10_amplitude, first.singulant.real / eta,
                    abs(first.slope.imag) / eta, float(theta), {lab: complex(f.Lambda[lab](c=c, **law)) for lab in parts})


def antiresonances(f: FarFieldFunctions, law: dict[str, float], eps: float, c: float, eta_min: float,
                   eta_max: float) -> list[float]:
    """The orthogonality condition (e:ortho): the eta in ``[eta_min, eta_max]`` where the two upper
    singularities' contributions cancel. Mirror images, they have one modulus; their phases
    ``arg V_s - Im(chi_s)/eta`` differ by ``dphi - Theta/eta``, an odd multiple of pi at a zero:
    ``eta_K = Theta / (dphi - (2K + 1) pi)``. PredictionError where the two do not cancel."""
    x = behind(f, law, eps)
    parts = [contribution(f, lab, law, eps, c, x) for lab in f.location]
    if len(parts) != 2 or not np.isclose(abs(parts[0].prefactor), abs(parts[1].prefactor), rtol=1e-9):
        raise PredictionError("the formula's far field is not two contributions of one modulus: they never cancel")
    theta = (parts[0].singulant - parts[1].singulant).imag
    dphi = np.angle(parts[0].prefactor) - np.angle(parts[1].prefactor)
    ends = sorted(dphi - theta / e for e in (eta_min, eta_max))  # (2K + 1) pi lies between
    odd = range(int(np.ceil((ends[0] / np.pi - 1) / 2)), int(np.floor((ends[1] / np.pi - 1) / 2)) + 1)
    return sorted(float(theta / (dphi - (2 * k + 1) * np.pi)) for k in odd)
