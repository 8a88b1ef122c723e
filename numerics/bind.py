"""A chain's generated travelling-wave functions bound to a wave's numbers: the objects the solver
and the asymptotics take.

The functions are what ``derive.numeric.travelling_wave_functions`` returns (duck-typed here: this
layer never imports the derivation): the Fourier symbols ``A_ij``, ``B_if`` of the advance-delay
system ``A(kappa) r^ + B(kappa) G^ = 0`` (derive.travelling_wave; 1:gov1, e:diatomic1), of the eta = 0
effective chain (1:woodpile12, e:diatomic12) and of the outer expansion in eta^2 (2:govser1), the
force law ``T(0) - T(y)``, the KdV leading order (1:u0, e:leading) and the light
particles' equations (e:diatomic2). Every generated function is called with its parameters by name
(``kappa, c`` and the model's parameters; ``y`` and the force law's; ``x``, the law's and
``epsilon``...), so a function whose parameters differ from these fails loudly instead of taking the
wrong number. In
long double (``precision="longdouble"``) the systems' parameters are cast to ``np.longdouble`` so that
their symbols carry its digits; the lift, tail, coupling and ratio symbols take the parameters as
given.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np

from nanoptera.errors import NoWaveError, ParameterError

from .advance_delay import AdvanceDelay, Symbol
from .asymptotics import LightSystem, OuterSystem
from .brent import brentq
from .nanopteron import Problem

__all__ = ["eps_of", "light_system", "outer_system", "problem"]

EPS_TOL = 1e-14  # the eps of a speed (the first guess's KdV wave) to 1e-14


def _real_type(precision: str) -> type:
    """The float type of ``precision``: ``"longdouble"`` is ``np.longdouble``, anything else double."""
    return np.longdouble if precision == "longdouble" else np.float64


def _named(functions: Any, params: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """The model's parameters (every one, and the force law's) from ``params``, by the names the
    generated functions take; ParameterError for one missing or one the model does not have."""
    names = tuple(functions.parameters)
    missing, unknown = [n for n in names if n not in params], sorted(set(params) - set(names))
    if missing or unknown:
        raise ParameterError(f"the model's parameters are {', '.join(names)}"
                             + (f"; missing {', '.join(missing)}" if missing else "")
                             + (f"; it has no {', '.join(unknown)}" if unknown else ""))
    every = {n: params[n] for n in names}
    return every, {n: every[n] for n in functions.law_parameters}


def problem(functions: Any, params: Mapping[str, float], *, speed: float, precision: str = "double") -> Problem:
    """The nanopteron solver's problem of the wave of the model's parameters ``params`` (by name,
    ``eta`` among them) at ``speed``: the finite-eta system as a function of ``(eta, speed)`` and the
    eta = 0 one of the speed, in the working ``precision``; the lift from the eta = 0 strain to the
    finite-eta ones and the measured tail's symbol; and the KdV leading order at the eps whose
    ``c_eps`` is the speed (:func:`eps_of`) as the first guess."""
    every, law = _named(functions, params)
    real = _real_type(precision)
    fixed = {n: real(x) for n, x in every.items() if n != "eta"}
    kdv = lambda x, s: functions.kdv(x=x, **law, epsilon=eps_of(functions.c_eps, law, speed=s))
    at = lambda system, e, s: _system(system, functions, fixed | {"c": real(s), "eta": real(e)})
    return Problem(lambda e, s: at(functions.system, e, s), every["eta"], lambda s: at(functions.effective, 0, s),
                   _stacked(functions.lift, every | {"c": speed}), _stacked(functions.tail, every | {"c": speed}),
                   kdv, speed)


def outer_system(functions: Any, params: Mapping[str, float], *, speed: float,
                 precision: str = "double") -> OuterSystem | None:
    """The outer expansion in eta^2 (2:govser1) of the wave at ``speed``: the kept strains' system in
    the working ``precision``, the ``coupling`` and ``ratio`` of its light response's geometric
    series; None where the chain has none (its light particles sit between two contacts)."""
    outer = functions.outer
    if outer is None:
        return None
    every, law = _named(functions, params)
    real = _real_type(precision)
    at = every | {"c": speed}
    return OuterSystem(_system(outer.system, functions, {n: real(x) for n, x in at.items()}),
                       _symbol(outer.coupling, at), _symbol(outer.ratio, at), tuple(outer.kept))


def light_system(functions: Any, params: Mapping[str, float]) -> LightSystem | None:
    """The light particles' equations (e:diatomic2) at the model's parameters, their mass at
    ``eta``; None where the chain's light equations are eliminated exactly (its outer expansion)."""
    light = functions.light
    if light is None:
        return None
    every, law = _named(functions, params)
    return LightSystem(lambda r, w: light.light(r0=r, w0=w, **law),
                       lambda r, w: light.dlight(r0=r, w0=w, **law),
                       lambda r0, w0, r1, w1: light.heavy(r0=r0, w0=w0, r1=r1, w1=w1, **law),
                       float(light.mass(eta=every["eta"])), tuple(light.mean), float(functions.spacing))


def _opening(functions: Any, law: Mapping[str, float]) -> float:
    """The strain at which a bond of scale 1 opens (the law's contact bracket): inf where it never does."""
    return math.inf if functions.opening is None else float(functions.opening(**law))


def _system(system: Any, functions: Any, at: Mapping[str, float]) -> AdvanceDelay:
    """A generated advance-delay system (``linear``, ``nonlinear`` symbols, force law) at the
    parameters ``at`` (``c``, ``eta`` and the model's others); the contact opens where the model's
    law does (:func:`_opening`)."""
    law = {n: at[n] for n in functions.law_parameters}
    return AdvanceDelay(_table(system.linear, at), _table(system.nonlinear, at),
                        tuple((j, s) for j, s in system.forces),
                        lambda y: system.force(y=y, **law), lambda y: system.dforce(y=y, **law),
                        _opening(functions, law), system.mirror)


def eps_of(c_eps: Callable, law: Mapping[str, float], *, speed: float) -> float:
    """The eps whose ``c_eps(law parameters, epsilon)`` (1:u00, e:leading) is ``speed``: the KdV wave of
    that speed, the solver's first guess. NoWaveError for a speed not above the long-wave sound
    speed ``c_eps`` at eps = 0, where there is no solitary wave."""
    f = lambda e: float(c_eps(**law, epsilon=e)) - speed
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
