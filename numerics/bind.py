"""A chain's generated travelling-wave functions bound to a wave's numbers: the objects the solver
and the asymptotics take.

The functions are what ``derive.numeric.travelling_wave_functions`` returns (duck-typed here: this
layer never imports the derivation): the Fourier symbols ``A_ij``, ``B_if`` of the advance-delay
system ``A(kappa) r^ + B(kappa) G^ = 0`` (derive.travelling_wave; 1:gov1, e:diatomic1), of the eta = 0
effective chain (1:woodpile12, e:diatomic12) and of the outer expansion in eta^2 (2:govser1), the
force law ``F(delta - y) - F(delta)``, the KdV leading order (1:u0, e:leading) and the light
particles' equations (e:diatomic2). Every generated function is called with its parameters by name
(``kappa, c, alpha, delta, eta, k``; ``y, alpha, delta``; ``x, alpha, delta, epsilon``...), so a
function whose parameters differ from these fails loudly instead of taking the wrong number. In
long double (``precision="long"``) the systems' parameters are cast to ``np.longdouble`` so that
their symbols carry its digits; the lift, tail, coupling and ratio symbols take the parameters as
given.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
from scipy.optimize import brentq

from nanoptera.errors import NoWaveError

from .advance_delay import AdvanceDelay, Symbol
from .asymptotics import LightSystem, OuterSystem
from .nanopteron import Problem

__all__ = ["eps_of", "light_system", "outer_system", "problem"]

EPS_TOL = 1e-14  # the eps of a speed (the first guess's KdV wave) to 1e-14


def _real_type(precision: str) -> type:
    """The float type of ``precision``: ``"long"`` is ``np.longdouble``, anything else double."""
    return np.longdouble if precision == "long" else np.float64


def problem(functions: Any, *, alpha: float, delta: float, eta: float, k: float, speed: float,
            precision: str = "double") -> Problem:
    """The nanopteron solver's problem of the wave ``(alpha, delta, eta, k)`` at ``speed``: the
    finite-eta system as a function of ``(eta, speed)`` and the eta = 0 one of the speed, in the
    working ``precision``; the lift from the eta = 0 strain to the finite-eta ones and the measured
    tail's symbol; and the KdV leading order at the eps whose ``c_eps`` is the speed
    (:func:`eps_of`) as the first guess."""
    real = _real_type(precision)
    fixed = {"alpha": real(alpha), "delta": real(delta), "k": real(k)}
    params = {"c": speed, "alpha": alpha, "delta": delta, "eta": eta, "k": k}
    kdv = lambda x, s: functions.kdv(x=x, alpha=alpha, delta=delta,
                                     epsilon=eps_of(functions.c_eps, alpha=alpha, delta=delta, speed=s))
    return Problem(lambda e, s: _system(functions.system, c=real(s), eta=real(e), **fixed), eta,
                   lambda s: _system(functions.effective, c=real(s), eta=real(0), **fixed),
                   _stacked(functions.lift, params), _stacked(functions.tail, params), kdv, speed)


def outer_system(functions: Any, *, alpha: float, delta: float, eta: float, k: float, speed: float,
                 precision: str = "double") -> OuterSystem | None:
    """The outer expansion in eta^2 (2:govser1) of the wave at ``speed``: the kept strains' system in
    the working ``precision``, the ``coupling`` and ``ratio`` of its light response's geometric
    series; None where the chain has none (its light particles sit between two contacts)."""
    outer = functions.outer
    if outer is None:
        return None
    real = _real_type(precision)
    params = {"c": speed, "alpha": alpha, "delta": delta, "eta": eta, "k": k}
    return OuterSystem(_system(outer.system, **{name: real(v) for name, v in params.items()}),
                       _symbol(outer.coupling, params), _symbol(outer.ratio, params), tuple(outer.kept))


def light_system(functions: Any, *, alpha: float, delta: float, eta: float) -> LightSystem | None:
    """The light particles' equations (e:diatomic2) at ``(alpha, delta)`` with their mass at ``eta``;
    None where the chain's light equations are eliminated exactly (its outer expansion)."""
    light = functions.light
    if light is None:
        return None
    contact = {"alpha": alpha, "delta": delta}
    return LightSystem(lambda r, w: light.light(r0=r, w0=w, **contact),
                       lambda r, w: light.dlight(r0=r, w0=w, **contact),
                       lambda r0, w0, r1, w1: light.heavy(r0=r0, w0=w0, r1=r1, w1=w1, **contact),
                       float(light.mass(eta=eta)), tuple(light.mean), float(functions.spacing))


def _system(system: Any, *, c: float, alpha: float, delta: float, eta: float, k: float) -> AdvanceDelay:
    """A generated advance-delay system (``linear``, ``nonlinear`` symbols, force law) at fixed
    parameters; the contact opens at the strain ``delta``."""
    params = {"c": c, "alpha": alpha, "delta": delta, "eta": eta, "k": k}
    return AdvanceDelay(_table(system.linear, params), _table(system.nonlinear, params),
                        tuple((j, s) for j, s in system.forces),
                        lambda y: system.force(y=y, alpha=alpha, delta=delta),
                        lambda y: system.dforce(y=y, alpha=alpha, delta=delta), float(delta), system.mirror)


def eps_of(c_eps: Callable, *, alpha: float, delta: float, speed: float) -> float:
    """The eps whose ``c_eps(alpha, delta, epsilon)`` (1:u00, e:leading) is ``speed``: the KdV wave of
    that speed, the solver's first guess. NoWaveError for a speed not above the long-wave sound
    speed ``c_eps`` at eps = 0, where there is no solitary wave."""
    f = lambda e: float(c_eps(alpha=alpha, delta=delta, epsilon=e)) - speed
    if f(0.0) >= 0:
        raise NoWaveError(f"speed {speed:.6g} is not above the long-wave sound speed {speed + f(0.0):.6g}")
    hi = 1.0
    while f(hi) < 0:
        hi *= 2
    return brentq(f, 0.0, hi, xtol=EPS_TOL)


def _symbol(g: Callable, params: dict) -> Symbol:
    """``kappa -> g(kappa, **params)``, broadcast to kappa's shape (a constant symbol is a scalar)."""
    return lambda kap: np.broadcast_to(g(kappa=kap, **params), np.shape(kap))


def _stacked(fns: list[Callable], params: dict) -> Symbol:
    """Per-strain symbols at fixed parameters, stacked: (strains, len(kappa))."""
    symbols = [_symbol(g, params) for g in fns]
    return lambda kap: np.array([s(kap) for s in symbols])


def _table(rows: list[list[Callable]], params: dict) -> Symbol:
    """A generated matrix of symbols at fixed parameters: (rows, columns, len(kappa))."""
    symbols = [[_symbol(g, params) for g in row] for row in rows]
    return lambda kap: np.array([[s(kap) for s in row] for row in symbols])
