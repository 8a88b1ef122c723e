"""The zeros in eta of the predictions nearest a measured anti-resonance (``reports.antiresonance``
finds those): the exact-core prediction's, on the light response's orders with one order held
through the zero, and the nanopteron solver's, each a sign change refined by Brent's method.

Each search is one job of the anti-resonance scene (``reports.sweep``'s ``exact-zero`` and
``solver-zero`` tasks), run on the pool and cached apart, keyed on its wave, the measured zero it
starts from and this module's code with the solver's or the asymptotics' (``reports.cache.SOURCES``).
"""
from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import NanopteraError

from .adapter import Chain
from .roots import EXACT_ZERO_XTOL, projected_tail, refined

EXACT_ZERO_REACH = 0.02  # a predicted or solved zero is sought within 0.02 of a measured zero
EXACT_ZERO_POINTS = 9  # signs sampled across that reach before the root is refined


def zero_near(value: Callable[[float], tuple[float, float] | None], near: float) -> dict:
    """The zero of ``value(eta) -> (signed tail, its error)`` (None where there is none; a tail of 0:
    under its floor) nearest ``near``: the sign change nearest ``near`` (:func:`_bracket_near`)
    refined by Brent's method (:func:`refined`)."""
    bracket = _bracket_near(value, near)
    if isinstance(bracket, str):
        return {"eta": None, "uncertainty": None, "error": bracket}
    return refined(value, bracket)


def held_order_zero_near(orders: Callable[[float], list[tuple[int, float]] | None], near: float) -> dict:
    """The zero nearest ``near`` of a truncated series in ``eta`` (``orders(eta)``: its ``(order,
    value)`` at every order there is, None where there are none), at one order held through it: the
    optimal truncation's order (:func:`~nanoptera.numerics.asymptotics.optimal_truncation`) at the
    ``EXACT_ZERO_POINTS`` samples across ``near +- EXACT_ZERO_REACH``, their median (the lower); the
    zero is that order's (:func:`zero_near`), its uncertainty what the orders after it would still
    move it (:func:`order_remainder`, from the two orders' zeros before it). Near a zero the value is
    small and the pointwise choice jumps (the difference of two orders vanishes where both cross
    zero), so the order is taken over the reach, where the value is mostly not small, and held."""
    from statistics import median_low

    from nanoptera.numerics.asymptotics import LIGHT_ENOUGH, optimal_truncation

    def at(m: int) -> Callable[[float], tuple[float, float] | None]:
        def value(h: float) -> tuple[float, float] | None:
            v = dict(orders(h) or ()).get(m)
            return None if v is None else (v, 0.0)
        return value

    etas = near + EXACT_ZERO_REACH * np.linspace(-1.0, 1.0, EXACT_ZERO_POINTS)
    read = [r for r in map(orders, map(float, etas)) if r is not None and len(r) >= 2]
    if not read:
        return {"eta": None, "uncertainty": None, "error": f"no outer expansion within {EXACT_ZERO_REACH}"}
    order = median_low([optimal_truncation(((m, [v]) for m, v in r), LIGHT_ENOUGH)[0] for r in read])
    held = zero_near(at(order), near)
    if held["eta"] is None:
        return held
    before = [zero_near(at(m), near)["eta"] for m in (order - 1, order - 2) if m >= 1]
    return held | {"uncertainty": max(order_remainder(held["eta"], before), EXACT_ZERO_XTOL), "order": order}


def order_remainder(zero: float, before: list[float | None]) -> float:
    """How far the orders after a truncated series' zero would still move it, from the zeros of the
    orders before it (``before``: the previous order's, then the one before that; None where one has
    none): the last step, or, where the steps shrink (ratio ``r < 1``), their geometric remainder
    ``step r / (1 - r)`` if that is larger (a step shrinking by 0.75 an order leaves three of it to
    come), at most ``EXACT_ZERO_REACH``, which is also the answer where the previous order has no zero."""
    if not before or before[0] is None:
        return EXACT_ZERO_REACH
    step = abs(zero - before[0])
    previous = abs(before[0] - before[1]) if len(before) > 1 and before[1] is not None else 0.0
    ratio = step / previous if previous > 0 else 1.0
    return min(max(step, step * ratio / (1 - ratio)) if ratio < 1 else step, EXACT_ZERO_REACH)


def _bracket_near(value: Callable[[float], tuple[float, float] | None], near: float) -> tuple | str:
    """The sign change of ``value`` nearest ``near``, its sign sampled at ``EXACT_ZERO_POINTS`` across
    ``near +- EXACT_ZERO_REACH``: ``(a, b, value(a), value(b))``, or why there is none."""
    etas = near + EXACT_ZERO_REACH * np.linspace(-1.0, 1.0, EXACT_ZERO_POINTS)
    values = [value(float(h)) for h in etas]
    signed = [(h, v[0]) for h, v in zip(etas, values) if v is not None and v[0] != 0]  # a zero lies between
    pairs = [(a, b, va, vb) for (a, va), (b, vb) in zip(signed, signed[1:]) if va * vb < 0]
    if not pairs:
        given = sum(v is not None for v in values)
        return f"no sign change within {EXACT_ZERO_REACH} ({given} of {len(etas)} given)"
    return min(pairs, key=lambda p: abs((p[0] + p[1]) / 2 - near))


def zero_key(delta_: float, eps_: float, near: float) -> dict:
    """A zero search's cache key: its wave, the measured zero it starts from and its reach."""
    return {"delta": delta_, "eps": eps_, "near": round(float(near), 4), "reach": EXACT_ZERO_REACH}


def exact_core_zero(chain: Chain, delta_: float, eps_: float, near: float) -> dict:
    """The exact-core prediction's zero nearest a measured zero ``near`` (:func:`held_order_zero_near`
    of the light response's orders at the nominal speed, ``StokesPredictor.light_orders``):
    ``{"eta", "uncertainty", "error"}``."""
    speed = chain.speed(delta=delta_, eps=eps_)

    @lru_cache(maxsize=None)
    def orders(h: float) -> list[tuple[int, float]] | None:
        try:
            return chain.stokes_predictor(chain.config(delta=delta_, eps=eps_, eta=h), speed).light_orders()
        except NanopteraError:  # no outer expansion at this eta (Newton's method fails past the first order)
            return None

    out = held_order_zero_near(orders, near)
    return {k: out[k] for k in ("eta", "uncertainty", "error")}


def solver_zero_near(chain: Chain, delta_: float, eps_: float, near: float) -> dict:
    """The nanopteron solver's zero nearest a measured zero ``near`` at the nominal speed
    (:func:`zero_near`; ``Chain.nanopteron_resolved``: long double where double leaves the tail
    unresolved), its tail as :func:`projected_tail` gives it."""
    speed = chain.speed(delta=delta_, eps=eps_)
    value = projected_tail(lambda h: chain.nanopteron_resolved(delta=delta_, eta=h, speed=speed))
    out = zero_near(value, near)
    return {k: out[k] for k in ("eta", "uncertainty", "error")}
