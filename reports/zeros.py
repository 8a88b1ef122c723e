"""The zeros in eta of the predictions nearest a measured anti-resonance (``reports.antiresonance``
finds those): the exact-core prediction's, on the light response's orders with one order held
through the zero, and the nanopteron solver's, each a sign change refined by Brent's method.

Each search is one job of the anti-resonance scene (``reports.sweep``'s ``exact-zero`` and
``solver-zero`` tasks), run on the pool and cached apart, keyed on its wave, the measured zero it
starts from and this module's code with the solver's or the asymptotics' (``reports.cache.SOURCES``).
"""
from __future__ import annotations

from nanoptera.errors import NanopteraError
from nanoptera.numerics.asymptotics import MAX_ORDER

from .adapter import Chain
from .roots import EXACT_ZERO_REACH, held_order_zero_near, memoized_orders, projected_tail, zero_near

NEAR_DIGITS = 4  # a search starts from the measured zero to 1e-4 (well inside its bracket), as its key names it


def zero_start(near: float) -> float:
    """Where a search for the zero near the measured ``near`` starts: ``near`` to ``NEAR_DIGITS``."""
    return round(float(near), NEAR_DIGITS)


def zero_key(delta_: float, eps_: float, near: float) -> dict:
    """A zero search's cache key: its wave, where it starts (:func:`zero_start`) and its reach."""
    return {"delta": delta_, "eps": eps_, "near": zero_start(near), "reach": EXACT_ZERO_REACH}


def exact_core_zero(chain: Chain, delta_: float, eps_: float, near: float) -> dict:
    """The exact-core prediction's zero nearest a measured zero ``near`` (:func:`held_order_zero_near`
    of the light response's orders at the nominal speed, ``StokesPredictor.light_orders``):
    ``{"eta", "uncertainty", "error"}``."""
    speed = chain.speed(delta=delta_, eps=eps_)

    def orders(h: float, up_to: int) -> list[tuple[int, float]] | None:
        try:
            return chain.stokes_predictor(chain.config(delta=delta_, eps=eps_, eta=h), speed).light_orders(up_to=up_to)
        except NanopteraError:  # no outer expansion at this eta (Newton's method fails past the first order)
            return None

    out = held_order_zero_near(memoized_orders(orders, MAX_ORDER), near)
    return {k: out[k] for k in ("eta", "uncertainty", "error")}


def solver_zero_near(chain: Chain, delta_: float, eps_: float, near: float) -> dict:
    """The nanopteron solver's zero nearest a measured zero ``near`` at the nominal speed
    (:func:`zero_near`; ``Chain.nanopteron_resolved``: long double where double leaves the tail
    unresolved), its tail as :func:`projected_tail` gives it."""
    speed = chain.speed(delta=delta_, eps=eps_)
    value = projected_tail(lambda h: chain.nanopteron_resolved(delta=delta_, eta=h, speed=speed))
    out = zero_near(value, near)
    return {k: out[k] for k in ("eta", "uncertainty", "error")}
