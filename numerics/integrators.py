"""Time integrators, registered in one place.

Every scheme advances ``x'' = a(x)`` from ``(x, p)`` by a span of time and calls ``after_step``
(the moving window) between steps or chunks. Schemes:

``verlet``
    velocity Verlet (the paper's s:woodnum): ``p += a dt/2; x += p dt; p += a(x) dt/2``;
    second order, symplectic, one force evaluation a step.
``dop853``
    scipy's ``solve_ivp`` (Dormand-Prince 8(5,3)) on the first-order system, an independent
    reference. It is advanced in chunks of ``chunk`` time units, and ``after_step`` acts between
    chunks.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
from scipy.integrate import solve_ivp

Accel = Callable[[np.ndarray], np.ndarray]
Hook = Callable[[np.ndarray, np.ndarray], None]


class Scheme(Protocol):
    def __call__(self, accel: Accel, x: np.ndarray, p: np.ndarray, span: float, dt: float,
                 after_step: Hook | None) -> tuple[np.ndarray, np.ndarray, int]: ...


SCHEMES: dict[str, Scheme] = {}


def register(name: str):
    def deco(fn: Scheme) -> Scheme:
        SCHEMES[name] = fn
        return fn
    return deco


@dataclass
class Counter:
    """Counts force evaluations."""

    accel: Accel
    calls: int = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.accel(x)


@register("verlet")
def verlet(accel, x, p, span, dt, after_step=None, a=None):
    """Velocity Verlet over ``round(span/dt)`` steps; returns ``(x, p, force_evaluations)``."""
    steps = max(1, int(round(span / dt)))
    a = accel(x) if a is None else a
    half = 0.5 * dt
    for _ in range(steps):
        p += half * a
        x += dt * p
        if after_step is not None:
            after_step(x, p)
        a = accel(x)
        p += half * a
    return x, p, steps + 1


@register("dop853")
def dop853(accel, x, p, span, dt, after_step=None, rtol=1e-11, atol=1e-13, chunk=1.0):
    """``solve_ivp(method='DOP853')`` in chunks of ``chunk`` time units; ``dt`` is unused."""
    shape = x.shape
    size = x.size
    evals = 0

    def rhs(_t, y):
        return np.concatenate([y[size:], accel(y[:size].reshape(shape)).ravel()])

    y = np.concatenate([x.ravel(), p.ravel()])
    done = 0.0
    while done < span - 1e-12:
        h = min(chunk, span - done)
        sol = solve_ivp(rhs, (0.0, h), y, method="DOP853", rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"DOP853 failed: {sol.message}")
        evals += sol.nfev
        y = sol.y[:, -1].copy()
        done += h
        if after_step is not None:
            xs, ps = y[:size].reshape(shape), y[size:].reshape(shape)
            after_step(xs, ps)
            y = np.concatenate([xs.ravel(), ps.ravel()])
    x[...] = y[:size].reshape(shape)
    p[...] = y[size:].reshape(shape)
    return x, p, evals
