"""The light particles' linear response to the outer expansion's core, where the light equations are
kept (:mod:`.light`): its far-field amplitude by variation of parameters (:func:`light_tail`) on the
solutions of the light equation whose local wavenumber holds the heavy particles' recoil
(:mod:`.recoil`), integrated by Numerov's method (:func:`homogeneous_solution`) from their
Liouville-Green form in the far field, whose phase is the singulant of e:chiint on the outer core.
"""
from __future__ import annotations

import math

import numpy as np

from nanoptera.errors import SolverError

from ..spectral import Grid, Spectral
from .light import LightSystem, heavy_accelerations
from .recoil import local_recoil, rest_recoil

LIGHT_RESOLUTION = 16  # samples a local wavelength in the response integral (trapezoid: spectrally accurate)
# the forcing's content above twice the response's largest local wavenumber is dropped: the response's
# solutions have none there (their spectrum falls as exp(-kappa Im xi) past it), while the outer
# expansion's round-off grows there by (mass c^2 kappa^2 / K)^m an order, 4x to 9x at 2 to 3 q
FORCING_BAND = 2.0
NUMEROV_REFINEMENT = 4  # Numerov's grid: 4x the response integral's (64 samples a wavelength: (k h)^4 / 240 ~ 4e-7)


def light_tail(ls: LightSystem, grid: Grid, r: np.ndarray, w: np.ndarray, speed: float, q: float,
               recoil: bool = False, exact_solutions: bool = False, recoil_amplitude: bool = False,
               light_residual: bool = False) -> float:
    """The light offset's far-field amplitude (signed) that the outer expansion's core drives in the
    light particles' linear response, by variation of parameters on the solutions ``u`` of
    ``w'' + k^2 w = -V_0''``, with ``exact_solutions`` the homogeneous equation's
    (:func:`homogeneous_solution`, matched to ``u = k^(-1/2) exp(i int_0^x k)`` in the far field),
    else that Liouville-Green (WKB) approximation throughout:

        A = k_inf^(-1/2) int (-V_0'') Im(u) dx,
        k = q sqrt((K - mass G) / (K_inf - mass G_inf)),

    ``K = -d light / d w`` the local stiffness (``sqrt(K / mass) / c`` is the singulant's derivative,
    e:chisquare), ``q`` the resonance the far field is matched to (``K_inf`` its far-field value) and,
    with ``recoil``, ``G`` the heavy particles' recoil (:func:`~.recoil.local_recoil`; ``G_inf`` on the
    rest state at ``q``), else 0. ``G`` is complex (its imaginary part odd in ``x`` on the symmetric
    wave), ``k`` with it: ``Im(k^(-1/2) exp(i int k))`` is the real solution ``(w_+ - w_-) / 2i``
    (``w_- = conj(w_+)`` on the real axis). The integral is exponentially small (the exponent is the
    singulant, e:chiint: both singularities of e:4singularities at once, with their interference);
    the trapezoid rule on a grid resolving the local wavelength (``LIGHT_RESOLUTION`` samples) is
    spectrally accurate for the decaying, analytic integrand. Liouville-Green's ``u`` is singular
    where ``k`` vanishes (the turning points off the real axis, where the tail is born), the exact one
    is not.

    The recoil makes the light equation an advance-delay one, ``mass c^2 w'' + K w - mass G[w] =
    -mass c^2 V_0''``, whose tail is the forcing projected on the homogeneous solution of the
    *adjoint* equation (the Green's function's dependence on its source point), normalised by the
    light mode's symbol ``D(k) = -mass (c^2 k^2 - K / mass + G(k))`` at the resonance, ``1 / D'(q)``.
    With ``recoil_amplitude`` (and ``recoil``) both are kept at O(eta), the order the recoil brings to
    the amplitude: ``G`` is the adjoint's (``recoil_terms(adjoint=True)``) with the amplitude's change
    ``(k(x) / k(x + s))^(1/2)`` across each shift (its transport equation), and

        A -> A q / kappa_inf,    kappa_inf = q + G'(q) / (2 c^2) = q (1 - v_g / c),

    ``G'(q)`` the rest-state recoil's slope (:func:`~.recoil.rest_recoil`), ``v_g`` the optical
    branch's group velocity to O(mass^2): the tail is left behind at the relative speed ``c - v_g``.
    Without it ``G`` acts on ``u`` by its phase alone and the residue is the light oscillator's,
    ``1 / (2 mass c^2 q)``.

    With ``light_residual`` the forcing is the light equation's residual on the outer core,

        R = mass c^2 (V_0'' + w'') - light(r, w)

    (the outer offset ``w`` solves it to its order only; the heavy strain solves its own equations),
    and the tail is that of the first correction ``dw`` to the outer state, ``mass c^2 dw'' + K dw -
    mass G[dw] = -R``. The heavy motion alone, ``-mass c^2 V_0''``, is ``-R`` plus ``light(r, w) - mass
    c^2 w''``, which the operator's solutions see as the outer offset's own recoil ``mass G[w]`` and
    the light force's nonlinear part in ``w``: counted a second time, as the core's heavy motion holds
    them already. The outer offset's content at the resonance does not fall with the order (its
    series in ``mass c^2 kappa^2 / K`` diverges there), so that count drifts the tail from order to
    order by about the recoil's relative strength; the residual's orders agree. Either forcing keeps
    only its content up to ``FORCING_BAND`` times the largest local wavenumber.

    SolverError where the response is not finite: a contact opens on the core, or the homogeneous
    solution overflows across it."""
    from scipy.integrate import cumulative_simpson

    op = Spectral(grid)
    with np.errstate(invalid="ignore"):  # an opened contact: refused below, with its reason
        forcing = heavy_accelerations(ls, op, r, w)[1] / speed**2
        K = -ls.dlight(r, w)
        if light_residual:
            forcing = forcing + op.d2(w) - ls.light(r, w) / (ls.mass * speed**2)
    if not (np.all(np.isfinite(K)) and np.all(np.isfinite(forcing))):
        raise SolverError("the light response is not finite: a contact opens on the outer expansion's core")
    K_inf = float(-ls.dlight(np.zeros(1), np.zeros(1))[0])
    forcing = op.band_limited(forcing, FORCING_BAND * q * math.sqrt(float(np.max(K)) / K_inf))
    G, G_inf = local_recoil(ls, op, r, w, K, q, recoil_amplitude) if recoil else (np.zeros_like(K), 0.0)
    samples = LIGHT_RESOLUTION * (NUMEROV_REFINEMENT if exact_solutions else 1)
    fine = max(1, int(math.ceil(samples * q * math.sqrt(float(np.max(K)) / K_inf) * grid.h / (2 * math.pi))))
    x, (K, forcing, G_re, G_im) = op.refined((K, forcing, G.real, G.imag), fine)
    k = q * np.sqrt((K - ls.mass * (G_re + 1j * G_im)) / (K_inf - ls.mass * G_inf))
    h = float(x[1] - x[0])
    phase = cumulative_simpson(k, dx=h, initial=0.0)
    phase -= np.interp(0.0, x, phase.real) + 1j * np.interp(0.0, x, phase.imag)
    u = np.exp(1j * phase) / np.sqrt(k)
    if exact_solutions:
        u = homogeneous_solution(k**2, h, u[-2:])
    tail = float(np.sum(-forcing * u.imag) * h / math.sqrt(q))
    if recoil and recoil_amplitude:
        tail *= q / (q + rest_recoil(ls, q, derivative=1) / (2 * speed**2))
    if not math.isfinite(tail):
        raise SolverError("the light response is not finite: its homogeneous solution overflows across the core "
                          "(its local wavenumber's imaginary part grows it past the floating-point range)")
    return tail


def homogeneous_solution(k2: np.ndarray, h: float, end: np.ndarray) -> np.ndarray:
    """The solution of ``u'' + k^2 u = 0`` on a uniform grid of spacing ``h`` (``k2`` its samples,
    complex allowed) through its last two samples ``end``, by Numerov's method backwards,

        (1 + h^2 k_{n-1}^2 / 12) u_{n-1} = 2 (1 - 5 h^2 k_n^2 / 12) u_n - (1 + h^2 k_{n+1}^2 / 12) u_{n+1},

    fourth order (its local error is h^6 u^(6) / 240)."""
    a = (h * h / 12.0) * np.asarray(k2, complex)
    outer, middle = (1.0 + a).tolist(), (2.0 * (1.0 - 5.0 * a)).tolist()
    u = [0j] * len(outer)
    u[-2], u[-1] = complex(end[0]), complex(end[1])
    for n in range(len(u) - 2, 0, -1):
        u[n - 1] = (middle[n] * u[n] - outer[n + 1] * u[n + 1]) / outer[n - 1]
    return np.array(u)
