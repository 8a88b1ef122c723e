"""The heavy particles' recoil on the light particles' oscillation about the outer state: the
advance-delay part of the light equation linearised on the diatomic chain's outer core
(e:diatomic1-e:diatomic2), its terms (:func:`recoil_terms`), its value on the oscillation's own phase
(:func:`local_recoil`) and on the rest state (:func:`rest_recoil`, the optical branch near the
resonance).
"""
from __future__ import annotations

import numpy as np

from nanoptera.errors import SolverError

from ..spectral import Spectral
from .light import LightSystem, partials

# the recoil's local wavenumber is iterated to this relative change; the iteration contracts (by the
# recoil's relative strength a step), and 30 steps reach the tolerance at any contraction below 0.4
RECOIL_TOL = 1e-12
RECOIL_ITERATIONS = 30


class _Uniform:
    """Shifts on a uniform state (the rest state): the identity."""

    def shift(self, f: np.ndarray, d: float) -> np.ndarray:
        return f


def recoil_terms(ls: LightSystem, op: Spectral | _Uniform, r: np.ndarray,
                 w: np.ndarray, adjoint: bool = False) -> list[tuple[np.ndarray, float]]:
    """The heavy particles' recoil on the light particles' oscillation ``dw ~ exp(i theta)`` about the
    outer state ``(r, w)``, as terms ``(g, s)`` of ``G[dw](x) = sum g(x) dw(x + s)``. Linearised, the
    lattice equations (e:diatomic1-e:diatomic2, as LightSystem writes them) are

        mass c^2 (dV_0'' + dw'') = L_r dr - K dw,
        c^2 dU''(x + h/2) = H_w0(x) dw(x) + H_w1(x) dw(x + h) + O(dr),

    (``L_r`` the light force's partial in the strain, ``H_w0``, ``H_w1`` the heavy accelerations' in
    the light offsets at ``x`` and ``x + h``; the strain terms are ``mass`` smaller). As ``theta' ~
    sqrt(K / mass) / c``, the heavy response is ``dU(y) = -mass sum H dw(z) / K(z)`` over the light
    sites ``z`` that drive it, so ``mass c^2 dw'' + K dw = mass G[dw]`` with, from ``dV_0 = sum_j
    mean_j dU(x + s_j)`` and ``dr(x) = dU(x + h/2) - dU(x - h/2)``,

        G[dw](x) = -sum_j mean_j (H_w0 dw + H_w1 dw(. + h))(x + s_j - h/2)
                   - L_r(x) (H_w0 dw / K + H_w1 dw(. + h) / K(. + h))(x)
                   + L_r(x) (H_w0 dw / K + H_w1 dw(. + h) / K(. + h))(x - h).

    On the rest state with ``theta = q x`` this is the optical branch's dispersion relation to
    O(mass^2); ``L_r`` vanishes with ``w`` for a light particle between two equal contacts.
    With ``adjoint``, the adjoint operator's terms, ``G^T[v](x) = sum g(x - s) v(x - s)``."""
    h = ls.spacing
    _, Hw0, _, Hw1 = partials(ls.heavy, r, w, op.shift(r, h), op.shift(w, h))
    Lr = partials(ls.light, r, w)[0]
    K = -ls.dlight(r, w)
    terms = [(-weight * op.shift(H, s - h / 2), s - h / 2 + lag)
             for weight, s in ls.mean for H, lag in ((Hw0, 0.0), (Hw1, h))]
    terms += [(-Lr * Hw0 / K, 0.0), (-Lr * Hw1 / op.shift(K, h), h),
              (Lr * op.shift(Hw0 / K, -h), -h), (Lr * op.shift(Hw1, -h) / K, 0.0)]
    return [(op.shift(g, -s), -s) for g, s in terms] if adjoint else terms


def local_recoil(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray, K: np.ndarray,
                 q: float, recoil_amplitude: bool = False) -> tuple[np.ndarray, float]:
    """The recoil ``G`` on its own phase: ``G(x) = sum g(x) exp(i (theta(x + s) - theta(x)))`` of
    :func:`recoil_terms` for ``theta' = k = q sqrt((K - mass G) / (K_inf - mass G_inf))``, iterated
    from the light stiffness alone's ``k`` (``G = 0``) to a fixed point (to ``RECOIL_TOL``; SolverError
    where it does not settle in ``RECOIL_ITERATIONS``); and ``G_inf``, its rest-state value at ``theta
    = q x``. ``k`` is complex where ``G`` is; its phase differences are spectral (periodic), real and
    imaginary parts alike. With ``recoil_amplitude``, the adjoint's terms, each with the
    Liouville-Green amplitude's ratio ``(k(x) / k(x + s))^(1/2)`` (:func:`~.response.light_tail`)."""
    K_inf = float(-ls.dlight(np.zeros(1), np.zeros(1))[0])
    G_inf, terms = rest_recoil(ls, q), recoil_terms(ls, op, r, w, adjoint=recoil_amplitude)
    k = q * np.sqrt(K / K_inf).astype(complex)
    lags = sorted({s for _, s in terms})
    for _ in range(RECOIL_ITERATIONS):
        mean_k = complex(np.mean(k))
        P = op.antiderivative((k - mean_k).real) + 1j * op.antiderivative((k - mean_k).imag)
        logk = np.log(k) if recoil_amplitude else np.zeros_like(k)
        phase, amplitude = _shifted(op, P, lags), _shifted(op, logk, lags)
        G = sum(g * np.exp(1j * (mean_k * s + phase[s] - P) - 0.5 * (amplitude[s] - logk)) for g, s in terms)
        k, previous = q * np.sqrt((K - ls.mass * G) / (K_inf - ls.mass * G_inf)), k
        if np.max(np.abs(k - previous)) < RECOIL_TOL * q:
            return G, G_inf
    raise SolverError("the recoil's local wavenumber does not settle (its fixed-point iteration does not contract)")


def _shifted(op: Spectral, f: np.ndarray, lags: list[float]) -> dict[float, np.ndarray]:
    """The complex samples ``f`` shifted by each of ``lags`` (real and imaginary parts' spectra taken
    once, the terms of one lag sharing its shift)."""
    re, im = op.spectrum(f.real), op.spectrum(f.imag)
    return {s: op.shifted(re, s) + 1j * op.shifted(im, s) for s in lags}


def rest_recoil(ls: LightSystem, q: float, derivative: int = 0) -> float:
    """:func:`recoil_terms` on the rest state for ``dw = exp(i q x)``: ``k^2 = (K_inf - mass G) / (mass
    c^2)`` is then the optical branch near ``q`` (real: the rest state is mirror-symmetric); with
    ``derivative``, that many derivatives in ``q``."""
    rest = np.zeros(1)
    return complex(sum(complex(g[0]) * (1j * s) ** derivative * np.exp(1j * q * s)
                       for g, s in recoil_terms(ls, _Uniform(), rest, rest))).real
