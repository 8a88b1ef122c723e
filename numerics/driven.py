"""One light oscillator driven by the prescribed leading order: the asymptotics without the lattice.

``eta^2 v'' = k (u_0(-c t) - v)`` at a fixed site (1:gov2 with ``u = u_0``). After the pulse has
passed, ``w = v - u_0`` rings at ``sqrt(k)/eta``; its amplitude is what the late-order analysis of
(2:govser2) predicts, since that analysis uses the light equation alone. The only approximation
left is the ``eta -> 0`` limit, not the lattice's back-reaction.
"""
from __future__ import annotations

from typing import Callable

import numpy as np


def driven_tail_amplitude(u0: Callable[[np.ndarray], np.ndarray], du0: Callable[[np.ndarray], np.ndarray],
                          c: float, eta: float, k: float, width: float, rtol: float = 1e-12) -> float:
    """Amplitude of ``v - u_0`` after the pulse has passed a site, from ``solve_ivp`` (DOP853).

    The site starts ``40 width`` ahead of the pulse at rest on the profile and is followed until
    ``40 width`` behind; the amplitude is ``sqrt(w^2 + (w'/omega)^2)`` there (exact for a free
    oscillator).
    """
    from scipy.integrate import solve_ivp  # on use: slow to import

    omega = np.sqrt(k) / eta
    t0, t1 = -40 * width / c, 40 * width / c

    def rhs(t, y):
        v, vdot = y
        return [vdot, omega**2 * (u0(-c * t) - v)]

    y0 = [float(u0(-c * t0)), float(-c * du0(-c * t0))]
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=rtol, atol=1e-14 * max(1.0, abs(y0[0])),
                    max_step=0.1 / omega)
    v, vdot = sol.y[:, -1]
    w, wdot = v - u0(-c * t1), vdot + c * du0(-c * t1)
    return float(np.hypot(w, wdot / omega))
