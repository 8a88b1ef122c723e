"""Zeros in eta of a tail: sign changes of ``value(eta) -> (signed tail, its error)`` refined by
Brent's method (the solver's projected tail), or of a truncated series at one order held through the
zero (the exact-core prediction's light response), across a range or nearest a measured zero;
shared by the anti-resonance searches of the paper's chain (reports.zeros) and of any model
(reports.model)."""
from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import NanopteraError, PredictionError
from nanoptera.numerics.brent import brentq

EXACT_ZERO_XTOL = 1e-4  # a refined zero to 1e-4 in eta: 20x under the 0.002 it is held to
EXACT_ZERO_REACH = 0.02  # a predicted or solved zero is sought within 0.02 of a measured zero
EXACT_ZERO_POINTS = 9  # signs sampled across that reach before the root is refined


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
    return [refined(value, bracket) for bracket in sign_changes(value, low, high, points)]


def sign_changes(value: Callable[[float], tuple[float, float] | None], low: float, high: float,
                 points: int) -> list[tuple[float, float, float, float]]:
    """The brackets ``(a, b, value(a), value(b))`` where the sign of ``value`` at ``points`` etas
    across ``[low, high]`` changes (a sample with no value, or a value of 0, left out)."""
    etas = np.linspace(low, high, points)
    return _pairs(etas, [value(float(h)) for h in etas])


def _pairs(etas, values: list[tuple[float, float] | None]) -> list[tuple[float, float, float, float]]:
    """The neighbouring samples ``(a, b, value(a), value(b))`` whose signs differ (a sample with no
    value, or a value of 0, left out: a zero lies between its neighbours)."""
    signed = [(float(h), v[0]) for h, v in zip(etas, values) if v is not None and v[0] != 0]
    return [(a, b, va, vb) for (a, va), (b, vb) in zip(signed, signed[1:]) if va * vb < 0]


def zero_near(value: Callable[[float], tuple[float, float] | None], near: float) -> dict:
    """The zero of ``value(eta) -> (signed tail, its error)`` (None where there is none; a tail of 0:
    under its floor) nearest ``near``: the sign change nearest ``near`` (:func:`_bracket_near`)
    refined by Brent's method (:func:`refined`)."""
    bracket = _bracket_near(value, near)
    if isinstance(bracket, str):
        return {"eta": None, "uncertainty": None, "error": bracket}
    return refined(value, bracket)


Orders = Callable[..., list[tuple[int, float]] | None]  # (eta[, up_to]) -> (order, value) at each order, or None


def memoized_orders(compute: Callable[[float, int], list[tuple[int, float]] | None], most: int) -> Orders:
    """``compute(eta, up_to)`` (the orders up to ``up_to``, at most ``most``) computed once an eta:
    a read of more orders answers a later one of fewer, and a read that ended before its ``up_to``
    (the series has no more orders there) answers any."""
    done: dict[float, tuple[int, list[tuple[int, float]] | None]] = {}

    def orders(h: float, up_to: int = most) -> list[tuple[int, float]] | None:
        if h in done:
            reach, read = done[h]
            if read is None or reach >= up_to or (read and read[-1][0] < reach):
                return None if read is None else [(m, v) for m, v in read if m <= up_to]
        done[h] = (up_to, compute(h, up_to))
        return done[h][1]
    return orders


def held_order_zero_near(orders: Orders, near: float) -> dict:
    """The zero nearest ``near`` of a truncated series in ``eta`` (``orders(eta)``: its ``(order,
    value)`` at every order there is, None where there are none; ``orders(eta, m)`` those up to ``m``,
    all a search at a held order ``m`` reads), at one order held through it: the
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
            v = dict(orders(h, m) or ()).get(m)
            return None if v is None else (v, 0.0)
        return value

    etas = near + EXACT_ZERO_REACH * np.linspace(-1.0, 1.0, EXACT_ZERO_POINTS)
    read = [r for r in map(orders, map(float, etas)) if r is not None and len(r) >= 2]
    if not read:
        return {"eta": None, "uncertainty": None, "error": f"no outer expansion within {EXACT_ZERO_REACH}"}
    order = median_low([optimal_truncation(((m, [v]) for m, v in r), LIGHT_ENOUGH).order for r in read])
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
    pairs = _pairs(etas, values)
    if not pairs:
        given = sum(v is not None for v in values)
        return f"no sign change within {EXACT_ZERO_REACH} ({given} of {len(etas)} given)"
    return min(pairs, key=lambda p: abs((p[0] + p[1]) / 2 - near))


def held_order_zeros_between(orders: Callable[[float], list[tuple[int, float]] | None], low: float, high: float,
                             points: int) -> list[dict]:
    """Every zero of a truncated series in eta (``orders(eta)``, as :func:`held_order_zero_near`
    takes) that the sign of its optimal truncation at ``points`` etas across ``[low, high]``
    brackets, each found at one order held through it from the bracket's middle."""
    from nanoptera.numerics.asymptotics import LIGHT_ENOUGH, optimal_truncation

    def truncated(h: float) -> tuple[float, float] | None:
        read = orders(h)
        if read is None or len(read) < 2:
            return None
        cut = optimal_truncation(((m, [v]) for m, v in read), LIGHT_ENOUGH)
        return cut.values[0], cut.errors[0]

    return [held_order_zero_near(orders, (a + b) / 2) for a, b, _, _ in sign_changes(truncated, low, high, points)]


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

    def checked(h: float) -> float:
        v = f(h)
        if not np.isfinite(v):
            raise PredictionError(f"no value at eta = {h:.5f} inside the bracket")
        return v

    try:
        return float(brentq(checked, a, b, xtol=EXACT_ZERO_XTOL))
    except PredictionError as exc:  # the ends' signs differ (the bracket's), so brentq itself refuses nothing
        return str(exc)


