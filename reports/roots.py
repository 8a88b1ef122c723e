"""Zeros in eta of a tail: sign changes of ``value(eta) -> (signed tail, its error)`` refined by
Brent's method (the solver's projected tail, the exact-core prediction's signed amplitude), shared by
the anti-resonance searches of the paper's chain (reports.zeros) and of any model (reports.model)."""
from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import NanopteraError, PredictionError

EXACT_ZERO_XTOL = 1e-4  # a refined zero to 1e-4 in eta: 20x under the 0.002 it is held to


def refined(value: Callable[[float], tuple[float, float] | None], bracket: tuple) -> dict:
    """The zero of ``value`` in a sign change ``(a, b, value(a), value(b))`` by Brent's method (which
    stops where the tail is under its floor): ``{"eta", "uncertainty", "error"}``, the uncertainty the
    error at the zero over the tail's slope there (at least the tolerance); eta None with the reason
    where the bracket holds none."""
    a, b, va, vb = bracket
    root = brent(lambda h: (value(h) or (float("nan"), 0.0))[0], a, b)
    if isinstance(root, str):
        return {"eta": None, "uncertainty": None, "error": root}
    error = (value(root) or (0.0, 0.0))[1]
    return {"eta": root, "uncertainty": max(error * (b - a) / abs(vb - va), EXACT_ZERO_XTOL), "error": None}


def zeros_between(value: Callable[[float], tuple[float, float] | None], low: float, high: float,
                  points: int) -> list[dict]:
    """Every zero of ``value`` that its sign at ``points`` etas across ``[low, high]`` brackets, each
    :func:`refined`."""
    etas = np.linspace(low, high, points)
    signed = [(h, v[0]) for h, v in ((float(h), value(float(h))) for h in etas) if v is not None and v[0] != 0]
    return [refined(value, (a, b, va, vb)) for (a, va), (b, vb) in zip(signed, signed[1:]) if va * vb < 0]


def projected_tail(solve: Callable[[float], dict]) -> Callable[[float], tuple[float, float] | None]:
    """``eta -> (tail, floor)`` of the solver's wave ``solve(eta)`` (a ``nanopteron`` result, resolved
    in long double where double is not): its tail projected on the tail's direction at the first
    resolved sample (the phase turns slowly with eta and by pi through a zero), the solver's floor as
    the error; a tail under its floor is 0 (the zero to within it); None where there is no wave."""
    reference: list[float] = []

    def value(h: float) -> tuple[float, float] | None:
        try:
            r = solve(h)
        except NanopteraError:  # no wave, or the solver does not converge: no value here
            return None
        if not r["resolved"]:
            return 0.0, r["floor"]
        if not reference:
            reference.append(r["phase"])
        return r["raw_amplitude_v"] * float(np.cos(r["phase"] - reference[0])), r["floor"]
    return lru_cache(maxsize=None)(value)


def brent(f: Callable[[float], float], a: float, b: float) -> float | str:
    """``f``'s zero in ``[a, b]`` by Brent's method to ``EXACT_ZERO_XTOL``, or why there is none."""
    from scipy.optimize import brentq

    def checked(h: float) -> float:
        v = f(h)
        if not np.isfinite(v):
            raise PredictionError(f"no value at eta = {h:.5f} inside the bracket")
        return v

    try:
        return float(brentq(checked, a, b, xtol=EXACT_ZERO_XTOL))
    except PredictionError as exc:  # the ends' signs differ (the bracket's), so brentq itself refuses nothing
        return str(exc)


